// Spheres, axis-aligned boxes and oriented boxes as Embree user geometry: one RTCGeometry per
// shape kind per scene holds every primitive of that kind, and its intersect callback handles all
// N lanes of a packet in one call (boxes in one vector pass, spheres lane by lane: see why there).
#pragma once

#include <raypick/raypick.h>

#include <embree3/rtcore.h>

#include <vector>

namespace rp {

struct SpherePrim {
  float center[3];
  float radius;
};

struct AabbPrim {
  float min[3];
  float max[3];
};

struct ObbPrim {
  float center[3];
  float half_extents[3];
  float axes[3][3];  // axes[k] = world direction of the box's local axis k (unit, orthogonal)
};

// The point a level's spatial order keys a shape by.
inline void center_of(const SpherePrim& s, float c[3]) {
  for (int k = 0; k < 3; ++k) c[k] = s.center[k];
}
inline void center_of(const AabbPrim& b, float c[3]) {
  for (int k = 0; k < 3; ++k) c[k] = 0.5f * b.min[k] + 0.5f * b.max[k];  // halves first: no overflow
}
inline void center_of(const ObbPrim& b, float c[3]) {
  for (int k = 0; k < 3; ++k) c[k] = b.center[k];
}

// Validate the caller's array and convert it; on the first bad element throw rp::Error naming
// it, e.g. "spheres[17].radius is -1". `name` is the array's name in the message.
std::vector<SpherePrim> make_sphere_prims(const rp_sphere* spheres, size_t count, const char* name);
std::vector<AabbPrim> make_aabb_prims(const rp_aabb* boxes, size_t count, const char* name);
std::vector<ObbPrim> make_obb_prims(const rp_obb* boxes, size_t count, const char* name);

// New user geometries over prims (which must outlive the geometry and not move), committed and
// ready to attach. The caller owns the returned reference.
RTCGeometry new_sphere_geometry(RTCDevice device, const std::vector<SpherePrim>& prims);
RTCGeometry new_aabb_geometry(RTCDevice device, const std::vector<AabbPrim>& prims);
RTCGeometry new_obb_geometry(RTCDevice device, const std::vector<ObbPrim>& prims);

}  // namespace rp
