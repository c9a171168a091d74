// Ray-box intersection (slabs) as Embree user geometry: axis-aligned boxes directly, oriented
// boxes by moving the ray into the box's frame.
#include "shapes.hpp"
#include "user_geometry.hpp"

#include "../validate.hpp"

#include <glm/gtc/quaternion.hpp>

#include <cmath>

namespace rp {

std::vector<AabbPrim> make_aabb_prims(const rp_aabb* boxes, size_t count, const char* name) {
  std::vector<AabbPrim> prims(count);
  for (size_t i = 0; i < count; ++i) {
    const rp_aabb& b = boxes[i];
    require_finite(b.min, 3, name, i, "min");
    require_finite(b.max, 3, name, i, "max");
    for (int k = 0; k < 3; ++k) {
      if (b.min[k] <= b.max[k]) continue;
      const std::string axis = "[" + std::to_string(k) + "]";
      fail(RP_ERROR_INVALID_ARGUMENT, element_field(name, i, "min") + axis + " is " + show(b.min[k]) +
                                          ", greater than max" + axis + " " + show(b.max[k]));
    }
    AabbPrim& p = prims[i];
    for (int k = 0; k < 3; ++k) {
      p.min[k] = b.min[k];
      p.max[k] = b.max[k];
    }
  }
  return prims;
}

std::vector<ObbPrim> make_obb_prims(const rp_obb* boxes, size_t count, const char* name) {
  std::vector<ObbPrim> prims(count);
  for (size_t i = 0; i < count; ++i) {
    const rp_obb& b = boxes[i];
    require_finite(b.center, 3, name, i, "center");
    require_finite(b.half_extents, 3, name, i, "half_extents");
    require_finite(b.rotation, 4, name, i, "rotation");
    for (int k = 0; k < 3; ++k) {
      if (b.half_extents[k] >= 0.0f) continue;
      fail(RP_ERROR_INVALID_ARGUMENT, element_field(name, i, "half_extents") + "[" + std::to_string(k) +
                                          "] is " + show(b.half_extents[k]) + "; half extents must be >= 0");
    }
    // glm::dquat takes (w, x, y, z); the API's order is x, y, z, w.
    glm::dquat q(b.rotation[3], b.rotation[0], b.rotation[1], b.rotation[2]);
    const double length = glm::length(q);
    if (!(length > 0.0) || !std::isfinite(length))
      fail(RP_ERROR_INVALID_ARGUMENT, element_field(name, i, "rotation") +
                                          " is a zero quaternion; it must have a non-zero length");
    const glm::dmat3 axes = glm::mat3_cast(q / length);
    ObbPrim& p = prims[i];
    for (int k = 0; k < 3; ++k) {
      p.center[k] = b.center[k];
      p.half_extents[k] = b.half_extents[k];
      for (int j = 0; j < 3; ++j) p.axes[k][j] = static_cast<float>(axes[k][j]);  // column k
    }
  }
  return prims;
}

namespace {

void aabb_bounds(const RTCBoundsFunctionArguments* args) {
  const AabbPrim& b = static_cast<const AabbPrim*>(args->geometryUserPtr)[args->primID];
  RTCBounds* o = args->bounds_o;
  o->lower_x = b.min[0];
  o->lower_y = b.min[1];
  o->lower_z = b.min[2];
  o->upper_x = b.max[0];
  o->upper_y = b.max[1];
  o->upper_z = b.max[2];
}

void aabb_intersect(const RTCIntersectFunctionNArguments* args) {
  const AabbPrim& b = static_cast<const AabbPrim*>(args->geometryUserPtr)[args->primID];
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
  const unsigned n = args->N;
  for (unsigned i = 0; i < n; ++i) {
    if (args->valid[i] != -1) continue;
    const float o[3] = {RTCRayN_org_x(ray, n, i), RTCRayN_org_y(ray, n, i), RTCRayN_org_z(ray, n, i)};
    const float d[3] = {RTCRayN_dir_x(ray, n, i), RTCRayN_dir_y(ray, n, i), RTCRayN_dir_z(ray, n, i)};
    float t;
    int axis;
    if (!slab_hit(o, d, b.min, b.max, RTCRayN_tnear(ray, n, i), RTCRayN_tfar(ray, n, i), t, axis)) continue;
    float normal[3] = {0.0f, 0.0f, 0.0f};
    normal[axis] = d[axis] > 0.0f ? -1.0f : 1.0f;  // the face's normal that points back at the origin
    store_user_hit(args, i, t, normal[0], normal[1], normal[2]);
  }
}

void obb_bounds(const RTCBoundsFunctionArguments* args) {
  const ObbPrim& b = static_cast<const ObbPrim*>(args->geometryUserPtr)[args->primID];
  RTCBounds* o = args->bounds_o;
  float extent[3];
  for (int j = 0; j < 3; ++j)
    extent[j] = std::fabs(b.axes[0][j]) * b.half_extents[0] + std::fabs(b.axes[1][j]) * b.half_extents[1] +
                std::fabs(b.axes[2][j]) * b.half_extents[2];
  // Rounding in the rotated extents must never cut a corner off the box.
  for (int j = 0; j < 3; ++j) extent[j] = extent[j] * (1.0f + 4e-7f) + 1e-30f;
  o->lower_x = b.center[0] - extent[0];
  o->lower_y = b.center[1] - extent[1];
  o->lower_z = b.center[2] - extent[2];
  o->upper_x = b.center[0] + extent[0];
  o->upper_y = b.center[1] + extent[1];
  o->upper_z = b.center[2] + extent[2];
}

void obb_intersect(const RTCIntersectFunctionNArguments* args) {
  const ObbPrim& b = static_cast<const ObbPrim*>(args->geometryUserPtr)[args->primID];
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
  const unsigned n = args->N;
  const float lo[3] = {-b.half_extents[0], -b.half_extents[1], -b.half_extents[2]};
  for (unsigned i = 0; i < n; ++i) {
    if (args->valid[i] != -1) continue;
    const float f[3] = {RTCRayN_org_x(ray, n, i) - b.center[0], RTCRayN_org_y(ray, n, i) - b.center[1],
                        RTCRayN_org_z(ray, n, i) - b.center[2]};
    const float d[3] = {RTCRayN_dir_x(ray, n, i), RTCRayN_dir_y(ray, n, i), RTCRayN_dir_z(ray, n, i)};
    float o_local[3], d_local[3];
    for (int k = 0; k < 3; ++k) {
      const float* a = b.axes[k];
      o_local[k] = a[0] * f[0] + a[1] * f[1] + a[2] * f[2];
      d_local[k] = a[0] * d[0] + a[1] * d[1] + a[2] * d[2];
    }
    float t;
    int axis;
    if (!slab_hit(o_local, d_local, lo, b.half_extents, RTCRayN_tnear(ray, n, i), RTCRayN_tfar(ray, n, i), t,
                  axis))
      continue;
    const float sign = d_local[axis] > 0.0f ? -1.0f : 1.0f;
    const float* a = b.axes[axis];
    store_user_hit(args, i, t, sign * a[0], sign * a[1], sign * a[2]);
  }
}

}  // namespace

RTCGeometry new_aabb_geometry(RTCDevice device, const std::vector<AabbPrim>& prims) {
  return new_user_geometry(device, prims.data(), prims.size(), aabb_bounds, aabb_intersect);
}

RTCGeometry new_obb_geometry(RTCDevice device, const std::vector<ObbPrim>& prims) {
  return new_user_geometry(device, prims.data(), prims.size(), obb_bounds, obb_intersect);
}

}  // namespace rp
