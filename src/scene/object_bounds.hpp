// The world box around an object's geometry (rp_scene_bounds): tight for every kind, through
// any affine transform, in double, rounded outward to float.
#pragma once

#include "scene/blas.hpp"

#include <glm/mat4x4.hpp>

#include <cmath>

namespace rp {

struct Bounds {
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  void add(const glm::dvec3& point);
};

void add_bounds(Bounds& bounds, const SpherePrim& sphere, const glm::dmat4& transform);
void add_bounds(Bounds& bounds, const AabbPrim& box, const glm::dmat4& transform);
void add_bounds(Bounds& bounds, const ObbPrim& box, const glm::dmat4& transform);
void add_bounds(Bounds& bounds, const CapsulePrim& capsule, const glm::dmat4& transform);
void add_bounds(Bounds& bounds, const CylinderPrim& cylinder, const glm::dmat4& transform);
void add_bounds(Bounds& bounds, const TaperedCapsulePrim& capsule, const glm::dmat4& transform);
void add_bounds(Bounds& bounds, const TaperedCylinderPrim& cylinder, const glm::dmat4& transform);
// The box its bounds callback gave, through the transform.
void add_bounds(Bounds& bounds, const CustomPrim& custom, const glm::dmat4& transform);
// The vertices its triangles use; of points and lines, their points or segments grown by the world radius.
void add_bounds(Bounds& bounds, const MeshData& mesh, const glm::dmat4& transform);
void add_bounds(Bounds& bounds, const BlasContents& contents, const glm::dmat4& transform);

// Each float bound on the outer side of the double one; empty bounds stay +inf / -inf.
void to_floats(const Bounds& bounds, float lo[3], float hi[3]);

}  // namespace rp
