// What every user-geometry shape shares: making the RTCGeometry and reporting a hit to Embree.
#pragma once

#include "shapes/traversal.hpp"

#include "core/compiler.hpp"

#include <embree3/rtcore.h>

#include <cmath>
#include <string>

namespace rp {

RTCGeometry new_user_geometry(RTCDevice device, const void* prims, size_t count, RTCBoundsFunction bounds,
                              RTCIntersectFunctionN intersect);

// Writes the box [lo, hi] widened by two float steps of each bound's own size (and 1e-30 at zero):
// never a single point, which Embree's two-level builder (that of dynamic levels) asserts on when
// the shapes of a level all lie at one point. A wider box only costs a test.
inline void write_bounds(RTCBounds* out, const float lo[3], const float hi[3]) {
  auto widen = [](float v) { return (v < 0.0f ? -v : v) * 2.4e-7f + 1e-30f; };
  out->lower_x = lo[0] - widen(lo[0]);
  out->lower_y = lo[1] - widen(lo[1]);
  out->lower_z = lo[2] - widen(lo[2]);
  out->upper_x = hi[0] + widen(hi[0]);
  out->upper_y = hi[1] + widen(hi[1]);
  out->upper_z = hi[2] + widen(hi[2]);
}

// One ray of a packet as a shape's lane test reads it.
struct LaneRay {
  float origin[3], direction[3], tnear, tfar;
};

// What a lane test found: t, the unit normal facing the ray origin, and whether the ray starts
// inside the shape (and so hits its far side).
struct LaneHit {
  float t, normal[3];
  bool from_inside;
};

// Runs test(ray, hit, early_out) -> bool on the valid lanes and stores their hits (with kChecked,
// those the traversal's keep_shape_hit keeps); lanes without a hit keep what Embree gave them. A test
// is written once, as straight-line code (selects), with optional exits where a miss is already
// certain: if (early_out && ...) return false. Single rays, and every lane when kVectorPackets is
// false, are tested one by one with early_out true. With kVectorPackets, a packet is tested with
// early_out false, branch-free across lanes so that the loop vectorises, and the hits stored in a
// second pass (few lanes hit any one primitive). The arithmetic is the same either way, so a ray
// gets the same bits alone or in a packet.
template <bool kVectorPackets, bool kChecked, class Test>
RP_ALWAYS_INLINE void lanes(const RTCIntersectFunctionNArguments* args, const Test& test) {
  constexpr unsigned kBlock = 16;  // Embree's widest packet; N is 1, 4, 8 or 16
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
  const unsigned n = args->N;
  const unsigned instance = args->context->instID[0];
  auto lane_ray = [&](unsigned i) {
    return LaneRay{{RTCRayN_org_x(ray, n, i), RTCRayN_org_y(ray, n, i), RTCRayN_org_z(ray, n, i)},
                   {RTCRayN_dir_x(ray, n, i), RTCRayN_dir_y(ray, n, i), RTCRayN_dir_z(ray, n, i)},
                   RTCRayN_tnear(ray, n, i),
                   RTCRayN_tfar(ray, n, i)};
  };
  auto store = [&](unsigned i, float t, float nx, float ny, float nz, bool from_inside) {
    if (kChecked) {
      const float normal[3] = {nx, ny, nz};
      const Traversal& traversal = traversal_of(args->context);
      if (!traversal.keep_shape_hit(traversal, instance, args->geomID, args->primID, from_inside, t, normal)) return;
    }
    RTCRayN_tfar(ray, n, i) = t;
    RTCHitN_Ng_x(hit, n, i) = nx;
    RTCHitN_Ng_y(hit, n, i) = ny;
    RTCHitN_Ng_z(hit, n, i) = nz;
    RTCHitN_u(hit, n, i) = 0.0f;
    RTCHitN_v(hit, n, i) = 0.0f;
    RTCHitN_primID(hit, n, i) = args->primID;
    RTCHitN_geomID(hit, n, i) = args->geomID;
    RTCHitN_instID(hit, n, i, 0) = instance;
  };
  if (n == 1 || !kVectorPackets) {
    for (unsigned i = 0; i < n; ++i) {
      LaneHit h;
      if (args->valid[i] == -1 && test(lane_ray(i), h, true))
        store(i, h.t, h.normal[0], h.normal[1], h.normal[2], h.from_inside);
    }
    return;
  }
  for (unsigned base = 0; base < n; base += kBlock) {
    const unsigned lanes = n - base < kBlock ? n - base : kBlock;
    alignas(64) float t[kBlock], nx[kBlock], ny[kBlock], nz[kBlock];
    alignas(64) int found[kBlock];
    alignas(64) bool inside[kBlock];
    for (unsigned j = 0; j < lanes; ++j) {
      LaneHit h;
      const bool got = test(lane_ray(base + j), h, false);
      found[j] = got & (args->valid[base + j] == -1);
      t[j] = h.t;
      nx[j] = h.normal[0];
      ny[j] = h.normal[1];
      nz[j] = h.normal[2];
      inside[j] = h.from_inside;
    }
    for (unsigned j = 0; j < lanes; ++j)
      if (found[j]) store(base + j, t[j], nx[j], ny[j], nz[j], inside[j]);
  }
}

// A query that filters or collects takes this copy of the loop, out of line, so that the plain one
// stays a leaf function (no call, no saved registers) for every other query.
template <bool kVectorPackets, class Test>
RP_NOINLINE void checked_lanes(const RTCIntersectFunctionNArguments* args, const Test& test) {
  lanes<kVectorPackets, true>(args, test);
}

template <bool kVectorPackets, class Test>
RP_ALWAYS_INLINE void intersect_lanes(const RTCIntersectFunctionNArguments* args,
                                                           const Test& test) {
  if (traversal_of(args->context).keep_shape_hit) return checked_lanes<kVectorPackets>(args, test);
  lanes<kVectorPackets, false>(args, test);
}

// Slab test of a ray against the box [lo, hi] (one flat axis allowed), a lane test as
// intersect_lanes wants it. On a hit in [tnear, tfar] returns true with t and the axis (0..2) of
// the face hit; a ray starting inside hits the far side (from_inside).
RP_ALWAYS_INLINE bool slab_hit(const float o[3], const float d[3], const float lo[3],
                                                    const float hi[3], float tnear, float tfar, bool early_out,
                                                    float& t, int& axis, bool& from_inside) {
  float enter = -INFINITY, leave = INFINITY;
  int enter_axis = 0, leave_axis = 0;
  bool outside = false;
RP_UNROLL_3  // unrolled, the lane loop around it vectorises
  for (int k = 0; k < 3; ++k) {
    // Parallel to this slab: inside it for every t (no bound from this axis), or never.
    const bool parallel = d[k] == 0.0f;
    outside |= parallel & ((o[k] < lo[k]) | (o[k] > hi[k]));
    const float inv = 1.0f / d[k];
    const float t0 = (lo[k] - o[k]) * inv, t1 = (hi[k] - o[k]) * inv;
    const float near_k = t0 > t1 ? t1 : t0, far_k = t0 > t1 ? t0 : t1;
    const bool later = !parallel & (near_k > enter), sooner = !parallel & (far_k < leave);
    enter = later ? near_k : enter;
    enter_axis = later ? k : enter_axis;
    leave = sooner ? far_k : leave;
    leave_axis = sooner ? k : leave_axis;
  }
  if (early_out && (outside || enter > leave)) return false;
  const bool from_enter = enter >= tnear;
  t = from_enter ? enter : leave;
  from_inside = !from_enter;
  axis = from_enter ? enter_axis : leave_axis;
  const bool inside = !outside, crosses = !(enter > leave);
  return inside & crosses & (t >= tnear) & (t <= tfar);
}

}  // namespace rp
