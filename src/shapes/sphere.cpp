// Ray-sphere intersection as Embree user geometry.
#include "shapes/shapes.hpp"
#include "shapes/user_geometry.hpp"

#include "core/compiler.hpp"
#include "core/handover.hpp"

#include "core/validate.hpp"

#include <cmath>

namespace rp {

std::vector<SpherePrim> make_sphere_prims(const rp_sphere* spheres, size_t count, const char* name) {
  std::vector<SpherePrim> prims(count);
  for (size_t i = 0; i < count; ++i) {
    const rp_sphere& s = spheres[i];
    require_finite(s.center, 3, name, i, "center");
    require_finite(&s.radius, 1, name, i, "radius");
    if (!(s.radius > 0.0f))
      fail(RP_ERROR_INVALID_ARGUMENT,
           element_field(name, i, "radius") + " is " + show(s.radius) + "; a radius must be > 0");
    for (int k = 0; k < 3; ++k) {
      const double lo = double(s.center[k]) - s.radius, hi = double(s.center[k]) + s.radius;
      if (!in_range(lo, hi)) fail_out_of_range(lo, hi, k, element(name, i));
    }
    prims[i] = SpherePrim{{s.center[0], s.center[1], s.center[2]}, s.radius};
  }
  return prims;
}

namespace {

void sphere_bounds(const RTCBoundsFunctionArguments* args) {
  take_over(build_token());
  const SpherePrim& s = static_cast<const SpherePrim*>(args->geometryUserPtr)[args->primID];
  const float lo[3] = {s.center[0] - s.radius, s.center[1] - s.radius, s.center[2] - s.radius};
  const float hi[3] = {s.center[0] + s.radius, s.center[1] + s.radius, s.center[2] + s.radius};
  write_bounds(args->bounds_o, lo, hi);
  hand_over(build_token());
}

// Roots of |f + t d|^2 = r^2 with f = origin - center, in the numerically stable form: the
// discriminant comes from the ray's perpendicular distance to the center (not b^2 - ac, which
// cancels catastrophically for small spheres far away), and the two roots from q = -(b + sign(b)
// sqrt(disc)) so that neither is a difference of nearly equal numbers. A lane test as
// intersect_lanes wants it.
RP_ALWAYS_INLINE bool sphere_hit(const SpherePrim& s, const LaneRay& r, bool early_out,
                                                      LaneHit& hit) {
  const float dx = r.direction[0], dy = r.direction[1], dz = r.direction[2];
  const float fx = r.origin[0] - s.center[0], fy = r.origin[1] - s.center[1], fz = r.origin[2] - s.center[2];
  const float a = dx * dx + dy * dy + dz * dz;
  const float b = fx * dx + fy * dy + fz * dz;
  const float along = -b / a;
  const float px = fx + along * dx, py = fy + along * dy, pz = fz + along * dz;
  const float r2 = s.radius * s.radius;
  const float h2 = r2 - (px * px + py * py + pz * pz);
  if (early_out && h2 < 0.0f) return false;
  const float c = fx * fx + fy * fy + fz * fz - r2;
  const float root = std::sqrt(a * h2);  // NaN where h2 < 0: no hit then
  const float q = -(b + std::copysign(root, b));
  const float root0 = q == 0.0f ? along : c / q, root1 = q == 0.0f ? along : q / a;
  const float t0 = root0 > root1 ? root1 : root0, t1 = root0 > root1 ? root0 : root1;
  const bool first = (t0 >= r.tnear) & (t0 <= r.tfar), second = (t1 >= r.tnear) & (t1 <= r.tfar);
  if (early_out && !(first || second)) return false;
  const float t = first ? t0 : t1;
  // The normal from the perpendicular and the half chord, not from f + t d: its length is the
  // radius however far the origin is (f + t d cancels to nothing for a small sphere far away).
  const float half_chord = root / a, along_chord = first ? -half_chord : half_chord;
  const float nx = px + along_chord * dx, ny = py + along_chord * dy, nz = pz + along_chord * dz;
  const float len = std::sqrt(nx * nx + ny * ny + nz * nz);
  const float facing = (nx * dx + ny * dy + nz * dz) > 0.0f ? -1.0f : 1.0f;
  const float scale = len > 0.0f ? facing / len : 0.0f;
  hit.t = t;
  hit.from_inside = !first;
  hit.normal[0] = nx * scale;
  hit.normal[1] = ny * scale;
  hit.normal[2] = nz * scale;
  const bool real_roots = !(h2 < 0.0f);
  return real_roots & (first | second);
}

}  // namespace

bool sphere_lane_hit(const SpherePrim& s, const LaneRay& r, bool early_out, LaneHit& hit) {
  return sphere_hit(s, r, early_out, hit);
}

namespace {

// Lane by lane, not vectorised: most lanes miss a small sphere and leave early (the variants
// that lost are in bench/PERFORMANCE.md).
void sphere_intersect(const RTCIntersectFunctionNArguments* args) {
  const SpherePrim& s = static_cast<const SpherePrim*>(args->geometryUserPtr)[args->primID];
  intersect_lanes<false>(
      args, [&s](const LaneRay& r, LaneHit& hit, bool early_out) { return sphere_hit(s, r, early_out, hit); });
}

}  // namespace

RTCGeometry new_sphere_geometry(RTCDevice device, const std::vector<SpherePrim>& prims) {
  return new_user_geometry(device, prims.data(), prims.size(), sphere_bounds, sphere_intersect);
}

}  // namespace rp
