// Conversions between raypick's rays and hits and Embree's RTCRayHit and RTCRayHit16.
#pragma once

#include "core/compiler.hpp"
#include "core/ray.hpp"
#include "scene/scene.hpp"

#include <raypick/raypick.h>

#include <embree3/rtcore.h>

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace rp {

inline void to_embree(const Ray& ray, RTCRayHit& rh) {
  rh.ray.org_x = ray.origin[0];
  rh.ray.org_y = ray.origin[1];
  rh.ray.org_z = ray.origin[2];
  rh.ray.dir_x = ray.direction[0];
  rh.ray.dir_y = ray.direction[1];
  rh.ray.dir_z = ray.direction[2];
  rh.ray.tnear = ray.tnear;
  rh.ray.tfar = ray.tfar;
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

// Lane `lane` of a packet: its ray, and no hit yet.
RP_ALWAYS_INLINE void set_lane(RTCRayHit16& rh, size_t lane, const float origin[3],
                                                    const float direction[3], float tnear, float tfar) {
  rh.ray.org_x[lane] = origin[0];
  rh.ray.org_y[lane] = origin[1];
  rh.ray.org_z[lane] = origin[2];
  rh.ray.dir_x[lane] = direction[0];
  rh.ray.dir_y[lane] = direction[1];
  rh.ray.dir_z[lane] = direction[2];
  rh.ray.tnear[lane] = tnear;
  rh.ray.tfar[lane] = tfar;
  rh.ray.time[lane] = 0.0f;
  rh.ray.mask[lane] = 0xFFFFFFFFu;
  rh.ray.id[lane] = 0;
  rh.ray.flags[lane] = 0;
  rh.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
}

// A lane that is not traced. Only the AVX-512 path honours the valid mask alone: the narrower ones
// trace a 16-wide packet as a stream of 4- or 8-wide ones, which take every lane with
// tnear <= tfar as active and assert on a NaN, infinite or far-out ray. So an inactive lane holds
// a ray Embree accepts on every path and skips on every path (tfar < tnear).
inline void set_inactive_lane(RTCRayHit16& rh, size_t lane) {
  const float origin[3] = {0.0f, 0.0f, 0.0f}, direction[3] = {0.0f, 0.0f, 1.0f};
  set_lane(rh, lane, origin, direction, 0.0f, -1.0f);
}

// A single ray's result into lane `lane` of a packet.
inline void store_in_lane(const RTCRayHit& single, RTCRayHit16& rh, size_t lane) {
  rh.ray.tfar[lane] = single.ray.tfar;
  rh.hit.Ng_x[lane] = single.hit.Ng_x;
  rh.hit.Ng_y[lane] = single.hit.Ng_y;
  rh.hit.Ng_z[lane] = single.hit.Ng_z;
  rh.hit.u[lane] = single.hit.u;
  rh.hit.v[lane] = single.hit.v;
  rh.hit.primID[lane] = single.hit.primID;
  rh.hit.geomID[lane] = single.hit.geomID;
  rh.hit.instID[0][lane] = single.hit.instID[0];
}

inline void write_miss(rp_hit& hit, uint32_t flags) {
  hit = rp_hit{};
  hit.id = RP_INVALID_ID;
  hit.distance = INFINITY;
  hit.flags = flags;
}

inline void write_miss(rp_id& id, uint32_t) { id = RP_INVALID_ID; }

// Embree's hit as an rp_hit: ids from the snapshot, world-space unit normal facing the ray.
inline void write_hit(const Snapshot& snapshot, const float origin[3], const float direction[3], float t, float nx,
                      float ny, float nz, float u, float v, unsigned instance, unsigned geometry, unsigned primitive,
                      rp_hit& hit) {
  float normal[3] = {nx, ny, nz};
  ResolvedHit resolved;
  snapshot.resolve(instance, geometry, primitive, normal, resolved);
  hit.id = resolved.id;
  hit.primitive = resolved.primitive;
  hit.flags = 0;
  hit.distance = t;
  for (int k = 0; k < 3; ++k) hit.position[k] = origin[k] + t * direction[k];
  // Embree's triangle normal is unnormalised (its square overflows a float for a triangle 1e10
  // wide and underflows for one 1e-12 wide, hence double) and faces whichever way the winding
  // says; under an instance, the transform may have scaled and turned it.
  const double gx = normal[0], gy = normal[1], gz = normal[2];
  const double length = std::sqrt(gx * gx + gy * gy + gz * gz);
  if (length > 0.0 && length < INFINITY) {
    double scale = 1.0 / length;
    if (gx * direction[0] + gy * direction[1] + gz * direction[2] > 0.0) scale = -scale;
    hit.normal[0] = static_cast<float>(gx * scale);
    hit.normal[1] = static_cast<float>(gy * scale);
    hit.normal[2] = static_cast<float>(gz * scale);
  } else {
    // No direction to be had (a surface too small for float): the one facing the ray.
    for (int k = 0; k < 3; ++k) hit.normal[k] = -direction[k];
  }
  hit.uv[0] = resolved.triangle ? u : 0.0f;
  hit.uv[1] = resolved.triangle ? v : 0.0f;
  hit.part = resolved.part;
}

inline void write_hit(const Snapshot& snapshot, const Ray& ray, const RTCRayHit& rh, rp_hit& hit) {
  write_hit(snapshot, ray.origin, ray.direction, rh.ray.tfar, rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z, rh.hit.u, rh.hit.v,
            rh.hit.instID[0], rh.hit.geomID, rh.hit.primID, hit);
}

inline void write_lane_hit(const Snapshot& snapshot, const RTCRayHit16& rh, size_t lane, const float origin[3],
                           const float direction[3], rp_hit& hit) {
  write_hit(snapshot, origin, direction, rh.ray.tfar[lane], rh.hit.Ng_x[lane], rh.hit.Ng_y[lane], rh.hit.Ng_z[lane],
            rh.hit.u[lane], rh.hit.v[lane], rh.hit.instID[0][lane], rh.hit.geomID[lane], rh.hit.primID[lane], hit);
}

// rp_pick_ids: the id alone, without the normal's arithmetic.
inline void write_hit(const Snapshot& snapshot, const Ray&, const RTCRayHit& rh, rp_id& id) {
  id = snapshot.object_id(rh.hit.instID[0], rh.hit.geomID, rh.hit.primID);
}

inline void write_lane_hit(const Snapshot& snapshot, const RTCRayHit16& rh, size_t lane, const float*, const float*,
                           rp_id& id) {
  id = snapshot.object_id(rh.hit.instID[0][lane], rh.hit.geomID[lane], rh.hit.primID[lane]);
}

}  // namespace rp
