// rp_query.pick_radius: a click whose exact ray misses takes the object hit nearest to it on
// screen, found by sampling the disc around it.
#pragma once

#include "query/camera.hpp"
#include "query/options.hpp"
#include "scene/scene.hpp"

#include <raypick/raypick.h>

#include <cstdint>
#include <vector>

namespace rp {

// Pixel offsets on a square grid of kSamplePitch around the click (the click itself excluded),
// every one within the radius, in order of distance: ring[i] = (dx^2 + dy^2) / pitch^2, exactly.
class DiscSamples {
 public:
  static constexpr float kSamplePitch = 0.5f;
  explicit DiscSamples(float radius);
  size_t size() const { return ring_.size(); }
  const float* xy() const { return xy_.data(); }  // interleaved dx, dy
  uint32_t ring(size_t i) const { return ring_[i]; }

 private:
  std::vector<float> xy_;
  std::vector<uint32_t> ring_;
};

// For a click (x, y) whose exact ray missed: the hit on the sample ray nearest the click on
// screen (ties: the nearer distance, then the smaller id), flagged RP_HIT_NEAR, into out; false,
// leaving out alone, when no sample hits.
template <class Out>
bool near_pick(const Snapshot& snapshot, const Camera& camera, float x, float y, const DiscSamples& samples,
               const QueryOptions& options, Out& out);

}  // namespace rp
