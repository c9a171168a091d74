// Spheres, boxes, capsules, cylinders and the engine's own shapes as Embree user geometry: one
// RTCGeometry per shape kind per BLAS holds every primitive of that kind, and its intersect
// callback handles all N lanes of a packet in one call (boxes in one vector pass, the others lane
// by lane: see why in sphere.cpp).
#pragma once

#include <raypick/raypick.h>

#include <embree3/rtcore.h>

#include <memory>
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

// The segment a-b swept by a sphere of the radius (a capsule), or the capped cylinder with axis a-b.
struct CapsulePrim {
  float a[3], b[3];
  float radius;
};
struct CylinderPrim {
  float a[3], b[3];
  float radius;
};
// The hull of the sphere of radius_a at a and that of radius_b at b; the capped truncated cone.
struct TaperedCapsulePrim {
  float a[3], b[3];
  float radius_a, radius_b;
};
struct TaperedCylinderPrim {
  float a[3], b[3];
  float radius_a, radius_b;
};

class Stats;

// One rp_custom_desc's callbacks, shared by its primitives (custom.cpp).
struct CustomKind {
  void* user;
  rp_custom_bounds_fn bounds;
  rp_custom_intersect_fn intersect;
  rp_custom_select_fn select;  // may be null: then never in a marquee
  Stats* stats;                // counts callbacks that failed
};

// Primitive `index` of a custom kind, with the box its bounds callback gave when added or updated.
struct CustomPrim {
  float lo[3], hi[3];
  std::shared_ptr<const CustomKind> kind;
  size_t index;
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
inline void center_of(const CapsulePrim& s, float c[3]) {
  for (int k = 0; k < 3; ++k) c[k] = 0.5f * s.a[k] + 0.5f * s.b[k];
}
inline void center_of(const CylinderPrim& s, float c[3]) {
  for (int k = 0; k < 3; ++k) c[k] = 0.5f * s.a[k] + 0.5f * s.b[k];
}
inline void center_of(const TaperedCapsulePrim& s, float c[3]) {
  for (int k = 0; k < 3; ++k) c[k] = 0.5f * s.a[k] + 0.5f * s.b[k];
}
inline void center_of(const TaperedCylinderPrim& s, float c[3]) {
  for (int k = 0; k < 3; ++k) c[k] = 0.5f * s.a[k] + 0.5f * s.b[k];
}
inline void center_of(const CustomPrim& s, float c[3]) {
  for (int k = 0; k < 3; ++k) c[k] = 0.5f * s.lo[k] + 0.5f * s.hi[k];
}

// Validate the caller's array and convert it; on the first bad element throw rp::Error naming
// it, e.g. "spheres[17].radius is -1". `name` is the array's name in the message.
std::vector<SpherePrim> make_sphere_prims(const rp_sphere* spheres, size_t count, const char* name);
std::vector<AabbPrim> make_aabb_prims(const rp_aabb* boxes, size_t count, const char* name);
std::vector<ObbPrim> make_obb_prims(const rp_obb* boxes, size_t count, const char* name);
std::vector<CapsulePrim> make_capsule_prims(const rp_capsule* capsules, size_t count, const char* name);
std::vector<CylinderPrim> make_cylinder_prims(const rp_cylinder* cylinders, size_t count, const char* name);
std::vector<TaperedCapsulePrim> make_tapered_capsule_prims(const rp_tapered_capsule* capsules, size_t count,
                                                           const char* name);
std::vector<TaperedCylinderPrim> make_tapered_cylinder_prims(const rp_tapered_cylinder* cylinders, size_t count,
                                                             const char* name);
// The desc's callbacks as a kind, and its primitives with the boxes its bounds callback gives
// (asked here, on the caller's thread); throws naming the desc field or primitive that is wrong.
std::shared_ptr<const CustomKind> make_custom_kind(const rp_custom_desc& desc, Stats* stats);
std::vector<CustomPrim> make_custom_prims(const std::shared_ptr<const CustomKind>& kind, size_t count);
// The same primitives asked for their boxes again (their engine data changed): prims[i] anew.
std::vector<CustomPrim> remake_custom_prims(const std::vector<CustomPrim>& prims);

// New user geometries over prims (which must outlive the geometry and not move), committed and
// ready to attach. The caller owns the returned reference.
RTCGeometry new_sphere_geometry(RTCDevice device, const std::vector<SpherePrim>& prims);
RTCGeometry new_aabb_geometry(RTCDevice device, const std::vector<AabbPrim>& prims);
RTCGeometry new_obb_geometry(RTCDevice device, const std::vector<ObbPrim>& prims);
RTCGeometry new_capsule_geometry(RTCDevice device, const std::vector<CapsulePrim>& prims);
RTCGeometry new_cylinder_geometry(RTCDevice device, const std::vector<CylinderPrim>& prims);
RTCGeometry new_tapered_capsule_geometry(RTCDevice device, const std::vector<TaperedCapsulePrim>& prims);
RTCGeometry new_tapered_cylinder_geometry(RTCDevice device, const std::vector<TaperedCylinderPrim>& prims);
RTCGeometry new_custom_geometry(RTCDevice device, const std::vector<CustomPrim>& prims);

}  // namespace rp
