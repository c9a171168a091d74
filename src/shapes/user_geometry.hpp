// What every user-geometry shape shares: making the RTCGeometry and reporting a hit to Embree.
#pragma once

#include <embree3/rtcore.h>

#include <string>

namespace rp {

RTCGeometry new_user_geometry(RTCDevice device, const void* prims, size_t count,
                              RTCBoundsFunction bounds, RTCIntersectFunctionN intersect);

// Records a hit for lane i: t, the unit normal facing the ray origin, and the ids Embree expects.
inline void store_user_hit(const RTCIntersectFunctionNArguments* args, unsigned i, float t,
                           float nx, float ny, float nz) {
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
  const unsigned n = args->N;
  RTCRayN_tfar(ray, n, i) = t;
  RTCHitN_Ng_x(hit, n, i) = nx;
  RTCHitN_Ng_y(hit, n, i) = ny;
  RTCHitN_Ng_z(hit, n, i) = nz;
  RTCHitN_u(hit, n, i) = 0.0f;
  RTCHitN_v(hit, n, i) = 0.0f;
  RTCHitN_primID(hit, n, i) = args->primID;
  RTCHitN_geomID(hit, n, i) = args->geomID;
  RTCHitN_instID(hit, n, i, 0) = args->context->instID[0];
}

// Slab test of a ray against the box [lo, hi] (one flat axis allowed). On a hit in [tnear, tfar]
// returns true with t and the axis (0..2) of the face hit; a ray starting inside hits the far side.
inline bool slab_hit(const float o[3], const float d[3], const float lo[3], const float hi[3],
                     float tnear, float tfar, float& t, int& axis) {
  float enter = -__builtin_inff(), leave = __builtin_inff();
  int enter_axis = 0, leave_axis = 0;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0.0f) {
      // Parallel to this slab: inside it for every t, or never.
      if (o[k] < lo[k] || o[k] > hi[k]) return false;
      continue;
    }
    const float inv = 1.0f / d[k];
    float t0 = (lo[k] - o[k]) * inv, t1 = (hi[k] - o[k]) * inv;
    if (t0 > t1) { float s = t0; t0 = t1; t1 = s; }
    if (t0 > enter) { enter = t0; enter_axis = k; }
    if (t1 < leave) { leave = t1; leave_axis = k; }
  }
  if (enter > leave) return false;
  if (enter >= tnear) {
    t = enter;
    axis = enter_axis;
  } else {
    t = leave;
    axis = leave_axis;
  }
  return t >= tnear && t <= tfar;
}

}  // namespace rp
