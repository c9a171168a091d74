#include "packet_trace.hpp"

#include "embree_rays.hpp"
#include "ray_sort.hpp"

#include <algorithm>

namespace rp {

namespace {

template <class Rays>
void trace_each(const Snapshot* snapshot, const Rays& rays, size_t begin, size_t end, rp_hit* hits) {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  for (size_t j = begin; j < end; ++j) {
    Ray ray;
    const RayStatus status = rays.make(j, ray);
    rp_hit& hit = hits[j];
    if (status != RayStatus::ok || !snapshot || !snapshot->top) {
      write_miss(hit, miss_flags(status));
      continue;
    }
    RTCRayHit rh;
    to_embree(ray, rh);
    rtcIntersect1(snapshot->top, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID)
      write_miss(hit, 0);
    else
      write_hit(*snapshot, ray, rh, hit);
  }
}

// The packet's slots in the sorted hits, fetched for writing while it is traced: they are cold
// (the hits of a chunk span tens of MB), and written after the trace.
void prefetch_for_writing(const rp_hit* hits, size_t n) {
  constexpr uintptr_t kLine = 64;
  const uintptr_t first = reinterpret_cast<uintptr_t>(hits) & ~(kLine - 1);
  const uintptr_t last = reinterpret_cast<uintptr_t>(hits + n) - 1;
  for (uintptr_t line = first; line <= last; line += kLine) __builtin_prefetch(reinterpret_cast<const void*>(line), 1);
}

}  // namespace

void trace_one_by_one(const Snapshot* snapshot, const ClickRays& clicks, size_t begin, size_t end, rp_hit* hits) {
  trace_each(snapshot, clicks, begin, end, hits);
}

void trace_one_by_one(const Snapshot* snapshot, const WorldRays& rays, size_t begin, size_t end, rp_hit* hits) {
  trace_each(snapshot, rays, begin, end, hits);
}

void trace_click_packet(const Snapshot& snapshot, const Camera& camera, const float* xy, size_t n, float limit,
                        rp_hit* hits, uint8_t* outcome) {
  alignas(64) int valid[kPacket];
  alignas(64) RTCRayHit16 rh;
  RayPacket rays;
  camera.rays(xy, static_cast<int>(n), rays, valid);
  if (snapshot.origin_limit < kMaxCoordinate)  // instances that cannot take far-out rays
    for (size_t lane = 0; lane < n; ++lane) {
      const float origin[3] = {rays.org_x[lane], rays.org_y[lane], rays.org_z[lane]};
      if (!traceable_origin(origin, snapshot.origin_limit)) valid[lane] = 0;
    }
  // Every lane, valid or not, so that the loop is straight vector code.
  for (size_t lane = 0; lane < kPacket; ++lane) {
    const float origin[3] = {rays.org_x[lane], rays.org_y[lane], rays.org_z[lane]};
    const float direction[3] = {rays.dir_x[lane], rays.dir_y[lane], rays.dir_z[lane]};
    set_lane(rh, lane, origin, direction, 0.0f, std::min(rays.tfar[lane], limit));
  }
  for (size_t lane = 0; lane < kPacket; ++lane)
    if (!valid[lane]) set_inactive_lane(rh, lane);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  prefetch_for_writing(hits, n);
  rtcIntersect16(valid, snapshot.top, &context, &rh);
  for (size_t lane = 0; lane < n; ++lane) {
    if (!valid[lane]) {
      outcome[lane] = kInvalid;
    } else if (rh.hit.geomID[lane] == RTC_INVALID_GEOMETRY_ID) {
      outcome[lane] = kMiss;
    } else {
      outcome[lane] = kHit;
      const float origin[3] = {rays.org_x[lane], rays.org_y[lane], rays.org_z[lane]};
      const float direction[3] = {rays.dir_x[lane], rays.dir_y[lane], rays.dir_z[lane]};
      write_lane_hit(snapshot, rh, lane, origin, direction, hits[lane]);
    }
  }
}

void trace_ray_packet(const Snapshot& snapshot, const rp_ray* in, size_t n, float limit, float spread, rp_hit* hits,
                      uint8_t* outcome) {
  const WorldRays source{in, limit, snapshot.origin_limit};
  alignas(64) int valid[kPacket];
  alignas(64) RTCRayHit16 rh;
  Ray rays[kPacket];
  RayStatus status[kPacket];
  for (size_t lane = 0; lane < kPacket; ++lane) {
    status[lane] = lane < n ? source.make(lane, rays[lane]) : RayStatus::empty;
    valid[lane] = status[lane] == RayStatus::ok ? -1 : 0;
    if (valid[lane])
      set_lane(rh, lane, rays[lane].origin, rays[lane].direction, rays[lane].tnear, rays[lane].tfar);
    else
      set_inactive_lane(rh, lane);
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  prefetch_for_writing(hits, n);
  if (packet_coherent(rays, valid, n, spread)) {
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcIntersect16(valid, snapshot.top, &context, &rh);
  } else {
    for (size_t lane = 0; lane < n; ++lane) {
      if (!valid[lane]) continue;
      RTCRayHit single;
      to_embree(rays[lane], single);
      rtcIntersect1(snapshot.top, &context, &single);
      store_in_lane(single, rh, lane);
    }
  }
  for (size_t lane = 0; lane < n; ++lane) {
    if (status[lane] == RayStatus::invalid) {
      outcome[lane] = kInvalid;
    } else if (!valid[lane] || rh.hit.geomID[lane] == RTC_INVALID_GEOMETRY_ID) {
      outcome[lane] = kMiss;
    } else {
      outcome[lane] = kHit;
      write_lane_hit(snapshot, rh, lane, rays[lane].origin, rays[lane].direction, hits[lane]);
    }
  }
}

}  // namespace rp
