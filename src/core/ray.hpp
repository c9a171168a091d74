// World-space rays as raypick traces them: unit direction, valid for t in [tnear, tfar].
#pragma once

#include <cmath>

namespace rp {

// Embree works within this of zero in every coordinate (its FLT_LARGE). A ray from farther out
// makes Debian's build abort, so such a click or ray is invalid input; geometry beyond it is
// missed or hit wrongly, so adding it is an error.
constexpr float kMaxCoordinate = 1.844e18f;
constexpr const char* kMaxCoordinateText = "1.844e18";                          // for messages
inline bool traceable_origin(const float o[3], float limit = kMaxCoordinate) {  // false for NaN and infinities too
  return std::fabs(o[0]) <= limit && std::fabs(o[1]) <= limit && std::fabs(o[2]) <= limit;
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
