// World-from-local transforms given by the caller: checked, and kept in double.
#pragma once

#include <glm/mat4x4.hpp>

#include <string>

namespace rp {

// 16 floats, column-major; must be finite, affine (last row 0 0 0 1) and invertible. Throws
// rp::Error (RP_ERROR_INVALID_ARGUMENT) naming `name` otherwise.
glm::dmat4 affine_transform(const float* m, const char* name);

// The matrix that takes local normals to world normals (the inverse transpose of the linear
// part), column-major 3x3.
void normal_matrix(const glm::dmat4& transform, float out[9]);

// The world box that `transform` puts the local box [lo, hi] in must lie within Embree's range;
// throws rp::Error (RP_ERROR_INVALID_ARGUMENT) naming `what` otherwise. An empty box passes.
void require_placed_in_range(const float lo[3], const float hi[3], const glm::dmat4& transform,
                             const std::string& what);

// As Embree's RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR wants it.
void to_floats(const glm::dmat4& transform, float out[16]);

}  // namespace rp
