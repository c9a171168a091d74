// A query's options (rp_query) once validated: the distance limit, the layer mask, the objects
// never hit, back-face culling and the pick radius.
#pragma once

#include <raypick/raypick.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace rp {

// The ids of an ignore list, looked up in constant time: a candidate hit is checked against it
// while Embree traverses, so a long list must cost no more per hit than a mask does.
class IdSet {
 public:
  IdSet() = default;
  IdSet(const rp_id* ids, size_t count);
  bool empty() const { return slots_.empty(); }
  bool contains(rp_id id) const {
    if (slots_.empty()) return false;
    for (size_t at = slot_of(id);; at = (at + 1) & (slots_.size() - 1)) {
      if (slots_[at] == id) return true;
      if (slots_[at] == RP_INVALID_ID) return false;  // never an object id, so it marks a free slot
    }
  }

 private:
  size_t slot_of(rp_id id) const { return static_cast<size_t>((id * 0x9E3779B97F4A7C15ull) >> shift_); }
  std::vector<rp_id> slots_;  // a power of two, at most half full
  unsigned shift_ = 64;
};

struct QueryOptions {
  float limit = INFINITY;  // the farthest a hit may be (max_distance, or no limit)
  uint32_t mask = 0;       // 0: every object; else objects whose mask shares a bit with it
  bool cull_back_faces = false;
  float pick_radius = 0.0f;  // pixels
  IdSet ignore;
  double* traced_origin = nullptr;  // where the query writes its snapshot's origin; may be null
  // World rays' cone for points and lines: a pixel is pixel_width + pixel_spread * t wide at t.
  float pixel_width = 0.0f, pixel_spread = 0.0f;
  // Whether candidate hits must be checked one by one as Embree finds them.
  bool filters() const { return mask != 0 || cull_back_faces || !ignore.empty(); }
};

// The largest pick_radius: the disc's samples grow with its square, and a click must stay a
// bounded amount of work.
constexpr float kMaxPickRadius = 64.0f;

}  // namespace rp
