#include "query/near_pick.hpp"

#include "query/embree_rays.hpp"
#include "query/filters.hpp"

#include <algorithm>
#include <cmath>

namespace rp {

namespace {
constexpr size_t kPacketLanes = RayPacket::kLanes;
}  // namespace

DiscSamples::DiscSamples(float radius) {
  const int reach = static_cast<int>(std::floor(radius / kSamplePitch));
  const double limit = double(radius) / kSamplePitch;
  struct Sample {
    int i, j;
    uint32_t ring;
    double angle;
  };
  std::vector<Sample> all;
  for (int j = -reach; j <= reach; ++j)
    for (int i = -reach; i <= reach; ++i) {
      const uint32_t ring = static_cast<uint32_t>(i * i + j * j);
      if (ring == 0 || ring > limit * limit) continue;
      all.push_back(Sample{i, j, ring, std::atan2(double(j), double(i))});
    }
  // Within a ring by angle, so that a packet of 16 is neighbouring rays.
  std::sort(all.begin(), all.end(),
            [](const Sample& a, const Sample& b) { return a.ring != b.ring ? a.ring < b.ring : a.angle < b.angle; });
  for (const Sample& s : all) {
    xy_.push_back(s.i * kSamplePitch);
    xy_.push_back(s.j * kSamplePitch);
    ring_.push_back(s.ring);
  }
}

namespace {

void mark_near(rp_hit& hit) { hit.flags |= RP_HIT_NEAR; }
void mark_near(rp_id&) {}

}  // namespace

template <class Out>
bool near_pick(const Snapshot& snapshot, const Camera& camera, float x, float y, const DiscSamples& samples,
               const QueryOptions& options, Out& out) {
  Ray exact;  // the click itself must be one that can be traced (rp_pick_ids cannot tell)
  if (!snapshot.top || !camera.ray(x, y, exact) || !traceable_origin(exact.origin, snapshot.origin_limit)) return false;
  QueryContext context;
  init_query_context(context, snapshot, options, nullptr, true);
  bool found = false;
  uint32_t best_ring = 0;
  float best_t = 0.0f;
  rp_id best_id = RP_INVALID_ID;
  const size_t n = samples.size();
  // Whole rings are traced until one has a hit: no later ring can be nearer on screen.
  for (size_t begin = 0; begin < n && !(found && samples.ring(begin) > best_ring); begin += kPacketLanes) {
    const size_t lanes = std::min(kPacketLanes, n - begin);
    alignas(64) float xy[2 * kPacketLanes];
    for (size_t k = 0; k < lanes; ++k) {
      xy[2 * k] = x + samples.xy()[2 * (begin + k)];
      xy[2 * k + 1] = y + samples.xy()[2 * (begin + k) + 1];
    }
    alignas(64) int valid[kPacketLanes];
    alignas(64) RTCRayHit16 rh;
    RayPacket rays;
    camera.rays(xy, static_cast<int>(lanes), rays, valid);
    for (size_t lane = 0; lane < kPacketLanes; ++lane) {
      const float origin[3] = {rays.org_x[lane], rays.org_y[lane], rays.org_z[lane]};
      const float direction[3] = {rays.dir_x[lane], rays.dir_y[lane], rays.dir_z[lane]};
      if (valid[lane] && !traceable_origin(origin, snapshot.origin_limit)) valid[lane] = 0;
      if (valid[lane])
        set_lane(rh, lane, origin, direction, 0.0f, std::min(rays.tfar[lane], options.limit));
      else
        set_inactive_lane(rh, lane);
    }
    rtcIntersect16(valid, snapshot.top, &context.traversal.embree, &rh);
    for (size_t lane = 0; lane < lanes; ++lane) {
      if (!valid[lane] || rh.hit.geomID[lane] == RTC_INVALID_GEOMETRY_ID) continue;
      const uint32_t ring = samples.ring(begin + lane);
      const float t = rh.ray.tfar[lane];
      const rp_id id = snapshot.object_id(rh.hit.instID[0][lane], rh.hit.geomID[lane], rh.hit.primID[lane]);
      if (found && (ring > best_ring || (ring == best_ring && (t > best_t || (t == best_t && id >= best_id)))))
        continue;
      found = true;
      best_ring = ring;
      best_t = t;
      best_id = id;
      const float origin[3] = {rays.org_x[lane], rays.org_y[lane], rays.org_z[lane]};
      const float direction[3] = {rays.dir_x[lane], rays.dir_y[lane], rays.dir_z[lane]};
      write_lane_hit(snapshot, rh, lane, origin, direction, out);
    }
  }
  if (found) mark_near(out);
  return found;
}
template bool near_pick(const Snapshot&, const Camera&, float, float, const DiscSamples&, const QueryOptions&, rp_hit&);
template bool near_pick(const Snapshot&, const Camera&, float, float, const DiscSamples&, const QueryOptions&, rp_id&);

}  // namespace rp
