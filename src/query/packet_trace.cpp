#include "query/packet_trace.hpp"

#include "query/embree_rays.hpp"
#include "query/filters.hpp"
#include "query/ray_sort.hpp"
#include "core/compiler.hpp"

#include <algorithm>

namespace rp {

namespace {

template <class Rays, class Out>
void trace_each(const Snapshot* snapshot, const Rays& rays, const QueryOptions& options, size_t begin, size_t end,
                Out* out) {
  QueryContext context;
  if (snapshot) init_query_context(context, *snapshot, options, nullptr, false);
  for (size_t j = begin; j < end; ++j) {
    Ray ray;
    const RayStatus status = rays.make(j, ray);
    if (status != RayStatus::ok || !snapshot || !snapshot->top) {
      write_miss(out[j], miss_flags(status));
      continue;
    }
    RTCRayHit rh;
    to_embree(ray, rh);
    rtcIntersect1(snapshot->top, &context.traversal.embree, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID)
      write_miss(out[j], 0);
    else
      write_hit(*snapshot, ray, rh, out[j]);
  }
}

// The packet's slots in the sorted output, fetched for writing while it is traced: they are cold
// (the hits of a chunk span tens of MB), and written after the trace.
template <class Out>
void prefetch_for_writing(const Out* out, size_t n) {
  constexpr uintptr_t kLine = 64;
  const uintptr_t first = reinterpret_cast<uintptr_t>(out) & ~(kLine - 1);
  const uintptr_t last = reinterpret_cast<uintptr_t>(out + n) - 1;
  for (uintptr_t line = first; line <= last; line += kLine) RP_PREFETCH_FOR_WRITE(reinterpret_cast<const void*>(line));
}

}  // namespace

template <class Out>
void trace_one_by_one(const Snapshot* snapshot, const ClickRays& clicks, const QueryOptions& options, size_t begin,
                      size_t end, Out* out) {
  trace_each(snapshot, clicks, options, begin, end, out);
}
template void trace_one_by_one(const Snapshot*, const ClickRays&, const QueryOptions&, size_t, size_t, rp_hit*);
template void trace_one_by_one(const Snapshot*, const ClickRays&, const QueryOptions&, size_t, size_t, rp_id*);

void trace_one_by_one(const Snapshot* snapshot, const WorldRays& rays, const QueryOptions& options, size_t begin,
                      size_t end, rp_hit* hits) {
  trace_each(snapshot, rays, options, begin, end, hits);
}

template <class Out>
void trace_click_packet(const Snapshot& snapshot, const Camera& camera, const float* xy, size_t n,
                        const QueryOptions& options, Out* out, uint8_t* outcome) {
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
    set_lane(rh, lane, origin, direction, 0.0f, std::min(rays.tfar[lane], options.limit));
  }
  for (size_t lane = 0; lane < kPacket; ++lane)
    if (!valid[lane]) set_inactive_lane(rh, lane);
  QueryContext context;
  init_query_context(context, snapshot, options, nullptr, true);
  prefetch_for_writing(out, n);
  rtcIntersect16(valid, snapshot.top, &context.traversal.embree, &rh);
  for (size_t lane = 0; lane < n; ++lane) {
    if (!valid[lane]) {
      outcome[lane] = kInvalid;
    } else if (rh.hit.geomID[lane] == RTC_INVALID_GEOMETRY_ID) {
      outcome[lane] = kMiss;
    } else {
      outcome[lane] = kHit;
      const float origin[3] = {rays.org_x[lane], rays.org_y[lane], rays.org_z[lane]};
      const float direction[3] = {rays.dir_x[lane], rays.dir_y[lane], rays.dir_z[lane]};
      write_lane_hit(snapshot, rh, lane, origin, direction, out[lane]);
    }
  }
}
template void trace_click_packet(const Snapshot&, const Camera&, const float*, size_t, const QueryOptions&, rp_hit*,
                                 uint8_t*);
template void trace_click_packet(const Snapshot&, const Camera&, const float*, size_t, const QueryOptions&, rp_id*,
                                 uint8_t*);

void trace_ray_packet(const Snapshot& snapshot, const rp_ray* in, size_t n, const QueryOptions& options, float spread,
                      rp_hit* hits, uint8_t* outcome) {
  const WorldRays source{in, options.limit, snapshot.origin_limit};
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
  const bool coherent = packet_coherent(rays, valid, n, spread);
  QueryContext context;
  init_query_context(context, snapshot, options, nullptr, coherent);
  prefetch_for_writing(hits, n);
  if (coherent) {
    rtcIntersect16(valid, snapshot.top, &context.traversal.embree, &rh);
  } else {
    for (size_t lane = 0; lane < n; ++lane) {
      if (!valid[lane]) continue;
      RTCRayHit single;
      to_embree(rays[lane], single);
      rtcIntersect1(snapshot.top, &context.traversal.embree, &single);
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

template <class Rays>
void trace_all_hits(const Snapshot* snapshot, const Rays& rays, const QueryOptions& options, size_t max_hits,
                    size_t begin, size_t end, rp_hit* hits) {
  HitCollector collector(max_hits);
  QueryContext context;
  if (snapshot) init_query_context(context, *snapshot, options, &collector, false);
  for (size_t j = begin; j < end; ++j) {
    rp_hit* slots = hits + j * max_hits;
    Ray ray;
    const RayStatus status = rays.make(j, ray);
    size_t written = 0;
    if (status == RayStatus::ok && snapshot && snapshot->top) {
      collector.clear();
      RTCRayHit rh;
      to_embree(ray, rh);
      rtcIntersect1(snapshot->top, &context.traversal.embree, &rh);  // every hit is collected and refused
      for (const RawHit& raw : collector.hits())
        write_hit(*snapshot, ray.origin, ray.direction, raw.t, raw.ng[0], raw.ng[1], raw.ng[2], raw.u, raw.v,
                  raw.instance, raw.geometry, raw.primitive, slots[written++]);
    }
    for (; written < max_hits; ++written) write_miss(slots[written], miss_flags(status));
  }
}
template void trace_all_hits(const Snapshot*, const ClickRays&, const QueryOptions&, size_t, size_t, size_t, rp_hit*);
template void trace_all_hits(const Snapshot*, const WorldRays&, const QueryOptions&, size_t, size_t, size_t, rp_hit*);

}  // namespace rp
