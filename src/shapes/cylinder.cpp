// Ray-cylinder intersection (capped) as Embree user geometry: a ray is inside the cylinder where
// it is both within the radius of the axis line and between the planes of the two discs.
#include "shapes/segment.hpp"
#include "shapes/shapes.hpp"

#include "core/compiler.hpp"
#include "core/handover.hpp"

namespace rp {

std::vector<CylinderPrim> make_cylinder_prims(const rp_cylinder* cylinders, size_t count, const char* name) {
  std::vector<CylinderPrim> prims(count);
  for (size_t i = 0; i < count; ++i) {
    const rp_cylinder& c = cylinders[i];
    check_swept(c, i, name);
    check_axis(c, i, name);
    prims[i] = CylinderPrim{{c.a[0], c.a[1], c.a[2]}, {c.b[0], c.b[1], c.b[2]}, c.radius};
  }
  return prims;
}

namespace {

void cylinder_bounds(const RTCBoundsFunctionArguments* args) {
  take_over(build_token());
  const CylinderPrim& c = static_cast<const CylinderPrim*>(args->geometryUserPtr)[args->primID];
  float lo[3], hi[3];
  disc_bounds(c.a, c.b, c.radius, c.radius, lo, hi);
  write_bounds(args->bounds_o, lo, hi);
  hand_over(build_token());
}

RP_ALWAYS_INLINE bool cylinder_hit(const CylinderPrim& c, const LaneRay& r, bool early_out,
                                                        LaneHit& hit) {
  const AxisRay ray(c.a, c.b, r);
  const float reach = std::sqrt(ray.hh) + c.radius;
  if (early_out && AxisRay::dot(ray.p, ray.p) > reach * reach * 1.0001f) return false;
  float mid = 0.0f, half = 0.0f, q[3], e[3], slab0, slab1;
  bool parallel_inside;
  const bool crosses = ray.body(c.radius, mid, half, q, e, parallel_inside);
  if (!ray.slab(slab0, slab1)) return false;
  float body0 = -INFINITY, body1 = INFINITY;
  if (crosses) {
    body0 = mid - half;
    body1 = mid + half;
  } else if (!parallel_inside || AxisRay::dot(e, e) > 0.0f) {
    return false;
  }
  // Entering or leaving through a disc: the normal is the axis, pointing out of that disc.
  float n_enter[3], n_leave[3];
  const float toward = AxisRay::dot(ray.d, ray.h) > 0.0f ? 1.0f : -1.0f;  // the disc the ray leaves by
  const bool disc_enter = slab0 > body0, disc_leave = slab1 < body1;
  const float enter = disc_enter ? slab0 : body0, leave = disc_leave ? slab1 : body1;
  if (!(enter <= leave)) return false;
  for (int k = 0; k < 3; ++k) {
    n_enter[k] = disc_enter ? -toward * ray.h[k] : q[k] + (enter - mid) * e[k];
    n_leave[k] = disc_leave ? toward * ray.h[k] : q[k] + (leave - mid) * e[k];
  }
  return convex_hit(ray, r, enter, leave, n_enter, n_leave, hit);
}

void cylinder_intersect(const RTCIntersectFunctionNArguments* args) {
  const CylinderPrim& c = static_cast<const CylinderPrim*>(args->geometryUserPtr)[args->primID];
  intersect_lanes<false>(
      args, [&c](const LaneRay& r, LaneHit& hit, bool early_out) { return cylinder_hit(c, r, early_out, hit); });
}

}  // namespace

RTCGeometry new_cylinder_geometry(RTCDevice device, const std::vector<CylinderPrim>& prims) {
  return new_user_geometry(device, prims.data(), prims.size(), cylinder_bounds, cylinder_intersect);
}

}  // namespace rp
