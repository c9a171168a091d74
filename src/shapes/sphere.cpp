// Ray-sphere intersection as Embree user geometry.
#include "shapes.hpp"
#include "user_geometry.hpp"

#include "../validate.hpp"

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
    prims[i] = SpherePrim{{s.center[0], s.center[1], s.center[2]}, s.radius};
  }
  return prims;
}

namespace {

void sphere_bounds(const RTCBoundsFunctionArguments* args) {
  const SpherePrim& s = static_cast<const SpherePrim*>(args->geometryUserPtr)[args->primID];
  RTCBounds* b = args->bounds_o;
  b->lower_x = s.center[0] - s.radius;
  b->lower_y = s.center[1] - s.radius;
  b->lower_z = s.center[2] - s.radius;
  b->upper_x = s.center[0] + s.radius;
  b->upper_y = s.center[1] + s.radius;
  b->upper_z = s.center[2] + s.radius;
}

// Roots of |f + t d|^2 = r^2 with f = origin - center, in the numerically stable form: the
// discriminant comes from the ray's perpendicular distance to the centre (not b^2 - ac, which
// cancels catastrophically for small spheres far away), and the two roots from q = -(b + sign(b)
// sqrt(disc)) so that neither is a difference of nearly equal numbers.
void sphere_intersect(const RTCIntersectFunctionNArguments* args) {
  const SpherePrim& s = static_cast<const SpherePrim*>(args->geometryUserPtr)[args->primID];
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
  const unsigned n = args->N;
  for (unsigned i = 0; i < n; ++i) {
    if (args->valid[i] != -1) continue;
    const float dx = RTCRayN_dir_x(ray, n, i), dy = RTCRayN_dir_y(ray, n, i), dz = RTCRayN_dir_z(ray, n, i);
    const float fx = RTCRayN_org_x(ray, n, i) - s.center[0];
    const float fy = RTCRayN_org_y(ray, n, i) - s.center[1];
    const float fz = RTCRayN_org_z(ray, n, i) - s.center[2];
    const float a = dx * dx + dy * dy + dz * dz;
    const float b = fx * dx + fy * dy + fz * dz;
    const float along = -b / a;
    const float px = fx + along * dx, py = fy + along * dy, pz = fz + along * dz;
    const float r2 = s.radius * s.radius;
    const float h2 = r2 - (px * px + py * py + pz * pz);
    if (h2 < 0.0f) continue;
    const float c = fx * fx + fy * fy + fz * fz - r2;
    const float q = -(b + std::copysign(std::sqrt(a * h2), b));
    float t0, t1;
    if (q == 0.0f) {
      t0 = t1 = along;
    } else {
      t0 = c / q;
      t1 = q / a;
      if (t0 > t1) { float tmp = t0; t0 = t1; t1 = tmp; }
    }
    const float tnear = RTCRayN_tnear(ray, n, i), tfar = RTCRayN_tfar(ray, n, i);
    float t;
    if (t0 >= tnear && t0 <= tfar) t = t0;
    else if (t1 >= tnear && t1 <= tfar) t = t1;
    else continue;
    float nx = fx + t * dx, ny = fy + t * dy, nz = fz + t * dz;
    const float len = std::sqrt(nx * nx + ny * ny + nz * nz);
    const float facing = (nx * dx + ny * dy + nz * dz) > 0.0f ? -1.0f : 1.0f;
    const float scale = len > 0.0f ? facing / len : 0.0f;
    store_user_hit(args, i, t, nx * scale, ny * scale, nz * scale);
  }
}

}  // namespace

RTCGeometry new_sphere_geometry(RTCDevice device, const std::vector<SpherePrim>& prims) {
  return new_user_geometry(device, prims.data(), prims.size(), sphere_bounds, sphere_intersect);
}

}  // namespace rp
