// Tapered capsules and tapered cylinders as Embree user geometry. A tapered cylinder is a cone
// frustum between two discs; a tapered capsule, the hull of two spheres, is the union of those
// spheres and the frustum of the cone tangent to both, between its circles of contact.
#include "shapes/segment.hpp"
#include "shapes/shapes.hpp"

#include "core/compiler.hpp"
#include "core/handover.hpp"

namespace rp {

std::vector<TaperedCapsulePrim> make_tapered_capsule_prims(const rp_tapered_capsule* capsules, size_t count,
                                                           const char* name) {
  std::vector<TaperedCapsulePrim> prims(count);
  for (size_t i = 0; i < count; ++i) {
    const rp_tapered_capsule& c = capsules[i];
    check_tapered(c, i, name);
    prims[i] = TaperedCapsulePrim{{c.a[0], c.a[1], c.a[2]}, {c.b[0], c.b[1], c.b[2]}, c.radius_a, c.radius_b};
  }
  return prims;
}

std::vector<TaperedCylinderPrim> make_tapered_cylinder_prims(const rp_tapered_cylinder* cylinders, size_t count,
                                                             const char* name) {
  std::vector<TaperedCylinderPrim> prims(count);
  for (size_t i = 0; i < count; ++i) {
    const rp_tapered_cylinder& c = cylinders[i];
    check_tapered(c, i, name);
    check_axis(c, i, name);
    prims[i] = TaperedCylinderPrim{{c.a[0], c.a[1], c.a[2]}, {c.b[0], c.b[1], c.b[2]}, c.radius_a, c.radius_b};
  }
  return prims;
}

namespace {

void tapered_capsule_bounds(const RTCBoundsFunctionArguments* args) {
  take_over(build_token());
  const TaperedCapsulePrim& c = static_cast<const TaperedCapsulePrim*>(args->geometryUserPtr)[args->primID];
  float lo[3], hi[3];
  for (int k = 0; k < 3; ++k) {
    lo[k] = std::min(c.a[k] - c.radius_a, c.b[k] - c.radius_b);
    hi[k] = std::max(c.a[k] + c.radius_a, c.b[k] + c.radius_b);
  }
  write_bounds(args->bounds_o, lo, hi);
  hand_over(build_token());
}

void tapered_cylinder_bounds(const RTCBoundsFunctionArguments* args) {
  take_over(build_token());
  const TaperedCylinderPrim& c = static_cast<const TaperedCylinderPrim*>(args->geometryUserPtr)[args->primID];
  float lo[3], hi[3];
  disc_bounds(c.a, c.b, c.radius_a, c.radius_b, lo, hi);
  write_bounds(args->bounds_o, lo, hi);
  hand_over(build_token());
}

RP_ALWAYS_INLINE bool tapered_capsule_hit(const TaperedCapsulePrim& c, const LaneRay& r,
                                                               bool early_out, LaneHit& hit) {
  const AxisRay ray(c.a, c.b, r);
  const float ra = c.radius_a, rb = c.radius_b;
  if (ray.hh == 0.0f) {
    const bool a_larger = ra >= rb;
    return sphere_lane_hit(SpherePrim{{c.a[0], c.a[1], c.a[2]}, a_larger ? ra : rb}, r, early_out, hit);
  }
  const float half_length = std::sqrt(ray.hh);
  const float reach = half_length + (ra > rb ? ra : rb);
  if (early_out && AxisRay::dot(ray.p, ray.p) > reach * reach * 1.0001f) return false;
  ConvexUnion hull;
  const float sine = (ra - rb) / (2.0f * half_length);  // of the tangent cone's half angle
  if (sine >= 1.0f || sine <= -1.0f) {
    hull.take_sphere(ray, sine > 0.0f ? -1.0f : 1.0f, sine > 0.0f ? ra : rb);  // one sphere holds the other
  } else {
    // The circles of contact: on sphere a at y = -1 + ra sine / half_length, radius ra cosine;
    // on b at 1 + rb sine / half_length, radius rb cosine.
    const float cosine = std::sqrt((1.0f - sine) * (1.0f + sine));
    const float ya = -1.0f + ra * sine / half_length, yb = 1.0f + rb * sine / half_length;
    const float k = (rb - ra) * cosine / (yb - ya), centre = ra * cosine - k * ya;
    float s0, s1, n0[3], n1[3];
    if (ray.frustum(centre, k, ya, yb, s0, s1, n0, n1)) hull.take(s0, s1, n0, n1);
    hull.take_sphere(ray, -1.0f, ra);
    hull.take_sphere(ray, 1.0f, rb);
  }
  if (!(hull.enter <= hull.leave)) return false;
  return convex_hit(ray, r, hull.enter, hull.leave, hull.n_enter, hull.n_leave, hit);
}

RP_ALWAYS_INLINE bool tapered_cylinder_hit(const TaperedCylinderPrim& c, const LaneRay& r,
                                                                bool early_out, LaneHit& hit) {
  const AxisRay ray(c.a, c.b, r);
  const float ra = c.radius_a, rb = c.radius_b;
  const float reach = std::sqrt(ray.hh) + (ra > rb ? ra : rb);
  if (early_out && AxisRay::dot(ray.p, ray.p) > reach * reach * 1.0001f) return false;
  float s0, s1, n0[3], n1[3];
  if (!ray.frustum(0.5f * ra + 0.5f * rb, 0.5f * rb - 0.5f * ra, -1.0f, 1.0f, s0, s1, n0, n1)) return false;
  return convex_hit(ray, r, s0, s1, n0, n1, hit);
}

void tapered_capsule_intersect(const RTCIntersectFunctionNArguments* args) {
  const TaperedCapsulePrim& c = static_cast<const TaperedCapsulePrim*>(args->geometryUserPtr)[args->primID];
  intersect_lanes<false>(
      args, [&c](const LaneRay& r, LaneHit& hit, bool early_out) { return tapered_capsule_hit(c, r, early_out, hit); });
}

void tapered_cylinder_intersect(const RTCIntersectFunctionNArguments* args) {
  const TaperedCylinderPrim& c = static_cast<const TaperedCylinderPrim*>(args->geometryUserPtr)[args->primID];
  intersect_lanes<false>(args, [&c](const LaneRay& r, LaneHit& hit, bool early_out) {
    return tapered_cylinder_hit(c, r, early_out, hit);
  });
}

}  // namespace

RTCGeometry new_tapered_capsule_geometry(RTCDevice device, const std::vector<TaperedCapsulePrim>& prims) {
  return new_user_geometry(device, prims.data(), prims.size(), tapered_capsule_bounds, tapered_capsule_intersect);
}

RTCGeometry new_tapered_cylinder_geometry(RTCDevice device, const std::vector<TaperedCylinderPrim>& prims) {
  return new_user_geometry(device, prims.data(), prims.size(), tapered_cylinder_bounds, tapered_cylinder_intersect);
}

}  // namespace rp
