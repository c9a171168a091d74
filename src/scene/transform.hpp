// World-from-local transforms given by the caller: checked, and kept in double.
#pragma once

#include <glm/mat4x4.hpp>

#include <string>

namespace rp {

// 16 floats or doubles, column-major; must be finite, affine (last row 0 0 0 1) and invertible. Throws
// rp::Error (RP_ERROR_INVALID_ARGUMENT) naming `name` otherwise.
glm::dmat4 affine_transform(const float* m, const char* name);
glm::dmat4 affine_transform(const double* m, const char* name);

// The transform as traced in the frame of `origin` (rp_scene_set_origin): the same, translated by
// -origin, in double.
glm::dmat4 relative_to(const glm::dvec3& origin, const glm::dmat4& world_from_local);

// Whether a transform's linear part can be inverted and traced: its columns are far from linearly
// dependent whatever their lengths (|det| against the product of the column lengths, so that a
// stretch of 1e-6 by 1e6 is as invertible as a rotation), and its inverse, which takes rays into
// the local space and normals out, fits in floats.
bool invertible(const glm::dmat3& linear);

// The matrix that takes local normals to world normals (the inverse transpose of the linear
// part), column-major 3x3.
void normal_matrix(const glm::dmat4& transform, float out[9]);

// Embree traces an instance in its local space: a ray's origin becomes M^-1 (o - t) and its
// direction M^-1 d, and both must stay within Embree's range. This is how far from the world
// origin (in every coordinate) a ray may start for that to hold under `transform`.
double origin_limit(const glm::dmat4& transform);
// Every placement leaves at least this much (a placement that shrinks by 1e-9 at the origin).
constexpr double kMinOriginLimit = 1e9;
constexpr const char* kMinOriginLimitText = "1e9";

// The world box that `transform` puts the local box [lo, hi] in must lie within Embree's range,
// and the transform must let rays from within kMinOriginLimit into its space; throws rp::Error
// (RP_ERROR_INVALID_ARGUMENT) naming `what` otherwise. An empty box passes the first check.
void require_placed_in_range(const float lo[3], const float hi[3], const glm::dmat4& transform,
                             const std::string& what);

// As Embree's RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR wants it.
void to_floats(const glm::dmat4& transform, float out[16]);

}  // namespace rp
