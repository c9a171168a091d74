// Ray-capsule intersection as Embree user geometry. A capsule is convex, and the union of its
// body (the finite cylinder) and its two end spheres: a ray is inside it from the first entry into
// any of the three to the last exit from any.
#include "shapes/segment.hpp"
#include "shapes/shapes.hpp"

#include "core/compiler.hpp"
#include "core/handover.hpp"

namespace rp {

std::vector<CapsulePrim> make_capsule_prims(const rp_capsule* capsules, size_t count, const char* name) {
  std::vector<CapsulePrim> prims(count);
  for (size_t i = 0; i < count; ++i) {
    const rp_capsule& c = capsules[i];
    check_swept(c, i, name);
    prims[i] = CapsulePrim{{c.a[0], c.a[1], c.a[2]}, {c.b[0], c.b[1], c.b[2]}, c.radius};
  }
  return prims;
}

namespace {

void capsule_bounds(const RTCBoundsFunctionArguments* args) {
  take_over(build_token());
  const CapsulePrim& c = static_cast<const CapsulePrim*>(args->geometryUserPtr)[args->primID];
  float lo[3], hi[3];
  for (int k = 0; k < 3; ++k) {
    lo[k] = std::min(c.a[k], c.b[k]) - c.radius;
    hi[k] = std::max(c.a[k], c.b[k]) + c.radius;
  }
  write_bounds(args->bounds_o, lo, hi);
  hand_over(build_token());
}

RP_ALWAYS_INLINE bool capsule_hit(const CapsulePrim& c, const LaneRay& r, bool early_out,
                                                       LaneHit& hit) {
  const AxisRay ray(c.a, c.b, r);
  if (ray.hh == 0.0f) return sphere_lane_hit(SpherePrim{{c.a[0], c.a[1], c.a[2]}, c.radius}, r, early_out, hit);
  // The ray passes the middle farther than any point of the capsule lies from it.
  const float reach = std::sqrt(ray.hh) + c.radius;
  if (early_out && AxisRay::dot(ray.p, ray.p) > reach * reach * 1.0001f) return false;
  ConvexUnion hull;
  float mid, half, q[3], e[3], slab0, slab1;
  bool parallel_inside;
  // The body counts only between the end planes (beyond them the spheres cover it); parallel to
  // the axis it adds nothing the spheres do not span.
  if (ray.body(c.radius, mid, half, q, e, parallel_inside) && ray.slab(slab0, slab1)) {
    const float s0 = std::max(mid - half, slab0), s1 = std::min(mid + half, slab1);
    float n0[3], n1[3];
    for (int k = 0; k < 3; ++k) n0[k] = q[k] + (s0 - mid) * e[k], n1[k] = q[k] + (s1 - mid) * e[k];
    if (s0 <= s1) hull.take(s0, s1, n0, n1);
  }
  hull.take_sphere(ray, -1.0f, c.radius);
  hull.take_sphere(ray, 1.0f, c.radius);
  if (!(hull.enter <= hull.leave)) return false;
  return convex_hit(ray, r, hull.enter, hull.leave, hull.n_enter, hull.n_leave, hit);
}

// Lane by lane, as spheres: most lanes leave at the reach test.
void capsule_intersect(const RTCIntersectFunctionNArguments* args) {
  const CapsulePrim& c = static_cast<const CapsulePrim*>(args->geometryUserPtr)[args->primID];
  intersect_lanes<false>(
      args, [&c](const LaneRay& r, LaneHit& hit, bool early_out) { return capsule_hit(c, r, early_out, hit); });
}

}  // namespace

RTCGeometry new_capsule_geometry(RTCDevice device, const std::vector<CapsulePrim>& prims) {
  return new_user_geometry(device, prims.data(), prims.size(), capsule_bounds, capsule_intersect);
}

}  // namespace rp
