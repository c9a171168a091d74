// World-space rays as raypick traces them: unit direction, valid for t in [tnear, tfar].
#pragma once

#include <cmath>

namespace rp {

// Embree traces a ray only from an origin within this of zero in every coordinate (its FLT_LARGE;
// Debian's build asserts beyond it): a click or ray starting farther out is invalid input.
constexpr float kMaxOrigin = 1.844e18f;
inline bool traceable_origin(const float o[3]) {  // false for NaN and infinities too
  return std::fabs(o[0]) <= kMaxOrigin && std::fabs(o[1]) <= kMaxOrigin && std::fabs(o[2]) <= kMaxOrigin;
}

struct Ray {
  float origin[3];
  float direction[3];
  float tnear;
  float tfar;
};

// Sixteen camera rays (tnear = 0) as structure of arrays, the layout a packet is traced in, so
// that making them and copying them into Embree's packet are plain vector loads and stores.
struct RayPacket {
  static constexpr int kLanes = 16;
  alignas(64) float org_x[kLanes];
  alignas(64) float org_y[kLanes];
  alignas(64) float org_z[kLanes];
  alignas(64) float dir_x[kLanes];
  alignas(64) float dir_y[kLanes];
  alignas(64) float dir_z[kLanes];
  alignas(64) float tfar[kLanes];
};

}  // namespace rp
