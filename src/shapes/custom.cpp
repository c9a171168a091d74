// The engine's own shapes as Embree user geometry: the engine answers one ray for one primitive,
// and raypick does the lanes, the checks of its answer and everything around them. Nothing the
// engine's callbacks do (throw, return NaN) may leave them.
#include "shapes/shapes.hpp"
#include "shapes/user_geometry.hpp"

#include "core/handover.hpp"
#include "core/stats.hpp"
#include "core/validate.hpp"

#include <cmath>

namespace rp {

std::shared_ptr<const CustomKind> make_custom_kind(const rp_custom_desc& desc, Stats* stats) {
  if (desc.count > 0 && !desc.ids) fail(RP_ERROR_INVALID_ARGUMENT, "desc->ids is NULL with desc->count > 0");
  if (!desc.bounds) fail(RP_ERROR_INVALID_ARGUMENT, "desc->bounds is NULL; custom shapes need a bounds callback");
  if (!desc.intersect)
    fail(RP_ERROR_INVALID_ARGUMENT, "desc->intersect is NULL; custom shapes need an intersect callback");
  return std::make_shared<const CustomKind>(CustomKind{desc.user, desc.bounds, desc.intersect, desc.select, stats});
}

namespace {

// Asks the kind's bounds callback for primitive `index` and checks what it says.
CustomPrim bounded(const std::shared_ptr<const CustomKind>& kind, size_t index) {
  CustomPrim prim{{0, 0, 0}, {0, 0, 0}, kind, index};
  const std::string what = "custom primitive " + std::to_string(index);
  int given = 0;
  try {
    given = kind->bounds(kind->user, index, prim.lo, prim.hi);
  } catch (...) {
    fail(RP_ERROR_INVALID_ARGUMENT, "the bounds callback threw for " + what);
  }
  if (!given) fail(RP_ERROR_INVALID_ARGUMENT, "the bounds callback returned 0 for " + what);
  for (int k = 0; k < 3; ++k) {
    const std::string axis = "[" + std::to_string(k) + "]";
    if (!std::isfinite(prim.lo[k]) || !std::isfinite(prim.hi[k]))
      fail(RP_ERROR_INVALID_ARGUMENT, "the bounds callback gave " + what + " lo" + axis + " " + show(prim.lo[k]) +
                                          ", hi" + axis + " " + show(prim.hi[k]) + "; bounds must be finite");
    if (!(prim.lo[k] <= prim.hi[k]))
      fail(RP_ERROR_INVALID_ARGUMENT, "the bounds callback gave " + what + " lo" + axis + " " + show(prim.lo[k]) +
                                          " > hi" + axis + " " + show(prim.hi[k]));
    if (!in_range(prim.lo[k], prim.hi[k])) fail_out_of_range(prim.lo[k], prim.hi[k], k, what);
  }
  return prim;
}

}  // namespace

std::vector<CustomPrim> make_custom_prims(const std::shared_ptr<const CustomKind>& kind, size_t count) {
  std::vector<CustomPrim> prims;
  prims.reserve(count);
  for (size_t i = 0; i < count; ++i) prims.push_back(bounded(kind, i));
  return prims;
}

std::vector<CustomPrim> remake_custom_prims(const std::vector<CustomPrim>& prims) {
  std::vector<CustomPrim> out;
  out.reserve(prims.size());
  for (const CustomPrim& prim : prims) out.push_back(bounded(prim.kind, prim.index));
  return out;
}

namespace {

void custom_bounds(const RTCBoundsFunctionArguments* args) {
  take_over(build_token());
  const CustomPrim& c = static_cast<const CustomPrim*>(args->geometryUserPtr)[args->primID];
  write_bounds(args->bounds_o, c.lo, c.hi);
  hand_over(build_token());
}

void count_failure(const CustomKind& kind) {
  if (kind.stats && kind.stats->enabled()) kind.stats->count_custom_failure();
}

// The engine's answer for one ray, checked: a hit in [tnear, tfar] with a finite, non-zero normal,
// else a miss (and, unless it was an honest miss, a failure counted).
bool custom_hit(const CustomPrim& c, const LaneRay& r, LaneHit& hit) {
  const CustomKind& kind = *c.kind;
  float t = 0.0f, n[3] = {0.0f, 0.0f, 0.0f};
  int got = 0;
  try {
    got = kind.intersect(kind.user, c.index, r.origin, r.direction, r.tnear, r.tfar, &t, n);
  } catch (...) {
    count_failure(kind);
    return false;
  }
  if (!got) return false;
  const float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (!(t >= r.tnear && t <= r.tfar) || !(len > 0.0f) || !std::isfinite(len)) {
    count_failure(kind);
    return false;
  }
  const float out = n[0] * r.direction[0] + n[1] * r.direction[1] + n[2] * r.direction[2];
  const float scale = (out > 0.0f ? -1.0f : 1.0f) / len;
  hit.t = t;
  hit.from_inside = out > 0.0f;
  for (int k = 0; k < 3; ++k) hit.normal[k] = n[k] * scale;
  return true;
}

void custom_intersect(const RTCIntersectFunctionNArguments* args) {
  const CustomPrim& c = static_cast<const CustomPrim*>(args->geometryUserPtr)[args->primID];
  intersect_lanes<false>(args, [&c](const LaneRay& r, LaneHit& hit, bool) { return custom_hit(c, r, hit); });
}

}  // namespace

RTCGeometry new_custom_geometry(RTCDevice device, const std::vector<CustomPrim>& prims) {
  return new_user_geometry(device, prims.data(), prims.size(), custom_bounds, custom_intersect);
}

}  // namespace rp
