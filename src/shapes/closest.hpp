// The nearest point of each shape's surface to a point, in the shape's own space and in double:
// what rp_closest_points asks of every kind. A point inside a solid gets the nearest point of its
// surface, and `inside` set.
#pragma once

#include "shapes/shapes.hpp"

#include <glm/vec3.hpp>

namespace rp {

struct Nearest3 {
  glm::dvec3 point;   // on the surface
  glm::dvec3 normal;  // unit, outward: from outside, toward the query point (at an edge, a rim, a tip too)
  bool inside;        // the query point lies inside the solid
};

Nearest3 nearest_on(const SpherePrim& s, const glm::dvec3& q);
Nearest3 nearest_on(const AabbPrim& b, const glm::dvec3& q);
Nearest3 nearest_on(const ObbPrim& b, const glm::dvec3& q);
Nearest3 nearest_on(const CapsulePrim& c, const glm::dvec3& q);
Nearest3 nearest_on(const CylinderPrim& c, const glm::dvec3& q);
Nearest3 nearest_on(const TaperedCapsulePrim& c, const glm::dvec3& q);
Nearest3 nearest_on(const TaperedCylinderPrim& c, const glm::dvec3& q);

// The nearest point of triangle abc (Ericson, Real-Time Collision Detection 5.1.5) with its
// barycentrics (point = (1-u-v) a + u b + v c).
glm::dvec3 nearest_on_triangle(const glm::dvec3& q, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
                               double& u, double& v);
// The nearest point of segment ab: a + s (b - a).
double nearest_on_segment(const glm::dvec3& q, const glm::dvec3& a, const glm::dvec3& b);

}  // namespace rp
