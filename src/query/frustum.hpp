// The frustum of a screen rectangle as a convex polytope of 8 corners and 6 inward planes, and
// the exact tests of rp_select_rect against it, in double: sphere, box, triangle, capsule, cylinder.
#pragma once

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace rp {

class Polytope {
 public:
  // Corners 0-3 on the near face and 4-7 on the far one, each face's in order around it, corner
  // k + 4 behind corner k.
  explicit Polytope(const glm::dvec3 corners[8]);
  // The same polytope in the space that `transform` maps to this one's (an affine image of a
  // convex polytope is one).
  Polytope transformed(const glm::dmat4& transform) const;

  bool contains(const glm::dvec3& p) const;
  bool sphere_touches(const glm::dvec3& center, double radius) const;
  bool sphere_inside(const glm::dvec3& center, double radius) const;
  // A box given by its 8 corners (any order as long as corner i has bits i of axes 0, 1, 2).
  bool box_touches(const glm::dvec3 corners[8]) const;
  bool box_inside(const glm::dvec3 corners[8]) const;
  bool triangle_touches(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) const;
  // Whether some point of the segment a-b is inside (the segment clipped by every plane).
  bool segment_touches(const glm::dvec3& a, const glm::dvec3& b) const;
  // The segment a-b swept by a sphere of radius r.
  bool capsule_touches(const glm::dvec3& a, const glm::dvec3& b, double radius) const;
  bool capsule_inside(const glm::dvec3& a, const glm::dvec3& b, double radius) const;
  // The capped cylinder of axis a-b (a != b).
  bool cylinder_touches(const glm::dvec3& a, const glm::dvec3& b, double radius) const;
  bool cylinder_inside(const glm::dvec3& a, const glm::dvec3& b, double radius) const;
  // The hull of the sphere of radius ra at a and that of rb at b; the capped cone frustum with a
  // disc of radius ra at a and one of rb at b (a != b).
  bool tapered_capsule_touches(const glm::dvec3& a, const glm::dvec3& b, double ra, double rb) const;
  bool tapered_capsule_inside(const glm::dvec3& a, const glm::dvec3& b, double ra, double rb) const;
  bool tapered_cylinder_touches(const glm::dvec3& a, const glm::dvec3& b, double ra, double rb) const;
  bool tapered_cylinder_inside(const glm::dvec3& a, const glm::dvec3& b, double ra, double rb) const;
  // The six inward planes: p is inside where dot(xyz, p) + w >= 0.
  const glm::dvec4* planes() const { return plane_; }

 private:
  // Whether the convex polygon points[0, n) keeps any point once cut by every plane.
  bool polygon_touches(const glm::dvec3* points, int n) const;
  double distance_to_face(int face, const glm::dvec3& p) const;
  double distance(const glm::dvec3& p) const;  // 0 inside

  glm::dvec3 corner_[8];
  glm::dvec4 plane_[6];  // inside where dot(xyz, p) + w >= 0; xyz unit
};

}  // namespace rp
