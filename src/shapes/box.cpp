// Ray-box intersection (slabs) as Embree user geometry: axis-aligned boxes directly, oriented
// boxes by moving the ray into the box's frame.
#include "shapes/shapes.hpp"
#include "shapes/user_geometry.hpp"

#include "core/handover.hpp"
#include "core/compiler.hpp"

#include "core/validate.hpp"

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
    for (int k = 0; k < 3; ++k)
      if (!in_range(b.min[k], b.max[k])) fail_out_of_range(b.min[k], b.max[k], k, element(name, i));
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
      fail(RP_ERROR_INVALID_ARGUMENT, element_field(name, i, "half_extents") + "[" + std::to_string(k) + "] is " +
                                          show(b.half_extents[k]) + "; half extents must be >= 0");
    }
    // glm::dquat takes (w, x, y, z); the API's order is x, y, z, w.
    glm::dquat q(b.rotation[3], b.rotation[0], b.rotation[1], b.rotation[2]);
    const double length = glm::length(q);
    if (!(length > 0.0) || !std::isfinite(length))
      fail(RP_ERROR_INVALID_ARGUMENT,
           element_field(name, i, "rotation") + " is a zero quaternion; it must have a non-zero length");
    const glm::dmat3 axes = glm::mat3_cast(q / length);
    for (int j = 0; j < 3; ++j) {
      const double extent = std::fabs(axes[0][j]) * b.half_extents[0] + std::fabs(axes[1][j]) * b.half_extents[1] +
                            std::fabs(axes[2][j]) * b.half_extents[2];
      const double lo = b.center[j] - extent, hi = b.center[j] + extent;
      if (!in_range(lo, hi)) fail_out_of_range(lo, hi, j, element(name, i));
    }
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
  take_over(build_token());
  const AabbPrim& b = static_cast<const AabbPrim*>(args->geometryUserPtr)[args->primID];
  write_bounds(args->bounds_o, b.min, b.max);
  hand_over(build_token());
}

// Boxes test a packet's lanes in one vector pass: slab tests have no early exit worth keeping.
RAYPICK_TARGET_CLONES
void aabb_intersect(const RTCIntersectFunctionNArguments* args) {
  const AabbPrim& b = static_cast<const AabbPrim*>(args->geometryUserPtr)[args->primID];
  intersect_lanes<true>(args, [&b](const LaneRay& r, LaneHit& hit, bool early_out) {
    int axis = 0;
    const bool got =
        slab_hit(r.origin, r.direction, b.min, b.max, r.tnear, r.tfar, early_out, hit.t, axis, hit.from_inside);
    if (early_out && !got) return false;
    // The face's normal that points back at the origin (one select per component: vectorises).
    for (int k = 0; k < 3; ++k) {
      const float facing = r.direction[k] > 0.0f ? -1.0f : 1.0f;
      hit.normal[k] = axis == k ? facing : 0.0f;
    }
    return got;
  });
}

void obb_bounds(const RTCBoundsFunctionArguments* args) {
  take_over(build_token());
  const ObbPrim& b = static_cast<const ObbPrim*>(args->geometryUserPtr)[args->primID];
  float extent[3];
  for (int j = 0; j < 3; ++j)
    extent[j] = std::fabs(b.axes[0][j]) * b.half_extents[0] + std::fabs(b.axes[1][j]) * b.half_extents[1] +
                std::fabs(b.axes[2][j]) * b.half_extents[2];
  // Rounding in the rotated extents must never cut a corner off the box.
  for (int j = 0; j < 3; ++j) extent[j] = extent[j] * (1.0f + 4e-7f) + 1e-30f;
  const float lo[3] = {b.center[0] - extent[0], b.center[1] - extent[1], b.center[2] - extent[2]};
  const float hi[3] = {b.center[0] + extent[0], b.center[1] + extent[1], b.center[2] + extent[2]};
  write_bounds(args->bounds_o, lo, hi);
  hand_over(build_token());
}

RAYPICK_TARGET_CLONES
void obb_intersect(const RTCIntersectFunctionNArguments* args) {
  const ObbPrim& b = static_cast<const ObbPrim*>(args->geometryUserPtr)[args->primID];
  const float lo[3] = {-b.half_extents[0], -b.half_extents[1], -b.half_extents[2]};
  intersect_lanes<true>(args, [&b, &lo](const LaneRay& r, LaneHit& hit, bool early_out) {
    const float f[3] = {r.origin[0] - b.center[0], r.origin[1] - b.center[1], r.origin[2] - b.center[2]};
    const float* d = r.direction;
    float o_local[3], d_local[3];
    for (int k = 0; k < 3; ++k) {
      const float* a = b.axes[k];
      o_local[k] = a[0] * f[0] + a[1] * f[1] + a[2] * f[2];
      d_local[k] = a[0] * d[0] + a[1] * d[1] + a[2] * d[2];
    }
    int axis = 0;
    const bool got =
        slab_hit(o_local, d_local, lo, b.half_extents, r.tnear, r.tfar, early_out, hit.t, axis, hit.from_inside);
    if (early_out && !got) return false;
    const float along = axis == 0 ? d_local[0] : axis == 1 ? d_local[1] : d_local[2];
    const float sign = along > 0.0f ? -1.0f : 1.0f;
    for (int j = 0; j < 3; ++j) {
      const float a = axis == 0 ? b.axes[0][j] : axis == 1 ? b.axes[1][j] : b.axes[2][j];
      hit.normal[j] = sign * a;
    }
    return got;
  });
}

}  // namespace

RTCGeometry new_aabb_geometry(RTCDevice device, const std::vector<AabbPrim>& prims) {
  return new_user_geometry(device, prims.data(), prims.size(), aabb_bounds, aabb_intersect);
}

RTCGeometry new_obb_geometry(RTCDevice device, const std::vector<ObbPrim>& prims) {
  return new_user_geometry(device, prims.data(), prims.size(), obb_bounds, obb_intersect);
}

}  // namespace rp
