#include "pick.hpp"

#include "ray_order.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <x86intrin.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>

namespace rp {

PickTuning& pick_tuning() {
  static PickTuning tuning;
  return tuning;
}

namespace {

// Batches up to this size run on the calling thread, unsorted, one ray at a time: for a click
// per frame, a sort and a thread hand-off would cost more than the trace.
constexpr size_t kSmallBatch = 256;
// Larger batches are sorted and traced in chunks (PickTuning::chunk), at most this many clicks so
// that sort indices fit 32 bits and scratch stays bounded.
constexpr size_t kMaxChunk = size_t(1) << 22;
// Rays per parallel task: enough work to amortise scheduling.
constexpr size_t kRaysPerTask = 128;

enum class RayStatus { ok, invalid, empty };

struct WorldRaySource {
  const rp_ray* rays;
  float limit;
  float origin_limit;  // Snapshot::origin_limit

  RayStatus make(size_t i, Ray& ray) const {
    const rp_ray& in = rays[i];
    if (!traceable_origin(in.origin, origin_limit)) return RayStatus::invalid;
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(in.direction[k])) return RayStatus::invalid;
    if (std::isnan(in.tmin) || in.tmin < 0.0f || std::isnan(in.tmax)) return RayStatus::invalid;
    const double dx = in.direction[0], dy = in.direction[1], dz = in.direction[2];
    const double length = std::sqrt(dx * dx + dy * dy + dz * dz);  // double: no overflow, no underflow
    if (length == 0.0) return RayStatus::invalid;
    for (int k = 0; k < 3; ++k) {
      ray.origin[k] = in.origin[k];
      ray.direction[k] = static_cast<float>(in.direction[k] / length);
    }
    ray.tnear = in.tmin;
    ray.tfar = std::min(in.tmax, limit);
    return ray.tnear <= ray.tfar ? RayStatus::ok : RayStatus::empty;
  }
};

RayStatus click_ray(const Camera& camera, float x, float y, float limit, float origin_limit, Ray& ray) {
  if (!camera.ray(x, y, ray) || !traceable_origin(ray.origin, origin_limit)) return RayStatus::invalid;
  ray.tfar = std::min(ray.tfar, limit);
  return RayStatus::ok;
}

void write_miss(rp_hit& hit, uint32_t flags) {
  hit = rp_hit{};
  hit.id = RP_INVALID_ID;
  hit.distance = INFINITY;
  hit.flags = flags;
}

void write_hit(const Snapshot& snapshot, const float origin[3], const float direction[3], float t, float nx, float ny,
               float nz, float u, float v, unsigned instance, unsigned geometry, unsigned primitive, rp_hit& hit) {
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

uint32_t status_flags(RayStatus status) { return status == RayStatus::invalid ? RP_HIT_INVALID_INPUT : 0u; }

// Time-stamp-counter phases of packets, summed; only when the benchmark asks for a breakdown.
struct PhaseTicks {
  uint64_t setup = 0, trace = 0, write = 0;
};

double seconds_per_tick() {
  static const double value = [] {
    const auto start = std::chrono::steady_clock::now();
    const uint64_t ticks = __rdtsc();
    while (std::chrono::steady_clock::now() - start < std::chrono::milliseconds(20)) {
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return seconds / double(__rdtsc() - ticks);
  }();
  return value;
}

void init_single(RTCRayHit& rh, const Ray& ray) {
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

// Queries [begin, end) one at a time with rtcIntersect1. make(j, ray) builds query j's ray and
// out(j) is where its hit goes.
template <class Make, class Out>
void trace_single(const Snapshot* snapshot, size_t begin, size_t end, const Make& make, const Out& out) {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  for (size_t j = begin; j < end; ++j) {
    Ray ray;
    const RayStatus status = make(j, ray);
    rp_hit& hit = out(j);
    if (status != RayStatus::ok || !snapshot || !snapshot->top) {
      write_miss(hit, status_flags(status));
      continue;
    }
    RTCRayHit rh;
    init_single(rh, ray);
    rtcIntersect1(snapshot->top, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID)
      write_miss(hit, 0);
    else
      write_hit(*snapshot, ray.origin, ray.direction, rh.ray.tfar, rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z, rh.hit.u,
                rh.hit.v, rh.hit.instID[0], rh.hit.geomID, rh.hit.primID, hit);
  }
}

constexpr size_t kPacket = RayPacket::kLanes;

// What became of a sorted click; only hits are written out in full before going back to input order.
enum Outcome : uint8_t { kHit, kMiss, kInvalid };

// Lane `lane` of a packet: its ray, and no hit yet.
__attribute__((always_inline)) inline void set_lane(RTCRayHit16& rh, size_t lane, const float origin[3],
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
void set_inactive_lane(RTCRayHit16& rh, size_t lane) {
  const float origin[3] = {0.0f, 0.0f, 0.0f}, direction[3] = {0.0f, 0.0f, 1.0f};
  set_lane(rh, lane, origin, direction, 0.0f, -1.0f);
}

// The hit Embree found for lane `lane` of a packet, as an rp_hit.
void write_lane_hit(const Snapshot& snapshot, const RTCRayHit16& rh, size_t lane, const float origin[3],
                    const float direction[3], rp_hit& hit) {
  write_hit(snapshot, origin, direction, rh.ray.tfar[lane], rh.hit.Ng_x[lane], rh.hit.Ng_y[lane], rh.hit.Ng_z[lane],
            rh.hit.u[lane], rh.hit.v[lane], rh.hit.instID[0][lane], rh.hit.geomID[lane], rh.hit.primID[lane], hit);
}

// The packet's slots in the sorted hits, fetched for writing while it is traced: they are cold
// (the hits of a chunk span tens of MB), and written after the trace. x1.03-1.04 on every scene.
void prefetch_for_writing(const rp_hit* hits, size_t n) {
  constexpr uintptr_t kLine = 64;
  const uintptr_t first = reinterpret_cast<uintptr_t>(hits) & ~(kLine - 1);
  const uintptr_t last = reinterpret_cast<uintptr_t>(hits + n) - 1;
  for (uintptr_t line = first; line <= last; line += kLine) __builtin_prefetch(reinterpret_cast<const void*>(line), 1);
}

void add_ticks(PhaseTicks* ticks, uint64_t start, uint64_t traced_from, uint64_t traced_to) {
  if (!ticks) return;
  const uint64_t end = __rdtsc();
  ticks->setup += traced_from - start;
  ticks->trace += traced_to - traced_from;
  ticks->write += end - traced_to;
}

// Up to 16 sorted clicks as one coherent packet; their outcomes go to outcome[0, n) and the hits
// among them to hits[0, n).
void trace_click_packet(const Snapshot& snapshot, const Camera& camera, const float* xy, size_t n, float limit,
                        rp_hit* hits, uint8_t* outcome, PhaseTicks* ticks) {
  const uint64_t t0 = ticks ? __rdtsc() : 0;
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
  const uint64_t t1 = ticks ? __rdtsc() : 0;
  rtcIntersect16(valid, snapshot.top, &context, &rh);
  const uint64_t t2 = ticks ? __rdtsc() : 0;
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
  add_ticks(ticks, t0, t1, t2);
}

// Up to 16 sorted world rays: as one packet, like trace_click_packet, where they are coherent,
// and one by one where they are not. A ray that fails the checks of WorldRaySource is an
// invalid-input miss, one with tmin > tmax a plain miss.
void trace_ray_packet(const Snapshot& snapshot, const rp_ray* in, size_t n, float limit, float spread, rp_hit* hits,
                      uint8_t* outcome, PhaseTicks* ticks) {
  const uint64_t t0 = ticks ? __rdtsc() : 0;
  const WorldRaySource source{in, limit, snapshot.origin_limit};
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
  const uint64_t t1 = ticks ? __rdtsc() : 0;
  if (packet_coherent(rays, valid, n, spread)) {
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcIntersect16(valid, snapshot.top, &context, &rh);
  } else {
    for (size_t lane = 0; lane < n; ++lane) {
      if (!valid[lane]) continue;
      RTCRayHit single;
      init_single(single, rays[lane]);
      rtcIntersect1(snapshot.top, &context, &single);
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
  }
  const uint64_t t2 = ticks ? __rdtsc() : 0;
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
  add_ticks(ticks, t0, t1, t2);
}

// Screen tiles for bucketing clicks: neighbouring rays walk the same BVH nodes. Even clicks that
// arrive in scanlines are sorted: traced in input order (packets of 16 x 1 pixels, no sort, no
// un-permute) they measured no faster (x0.9-1.1 on the terrain and 100k spheres).
struct Tiling {
  float x0, y0, inverse_size;
  uint32_t columns, rows;

  Tiling(const float* viewport, double size) {
    constexpr double kMaxTiles = 1 << 16;
    const double area = double(viewport[2]) * viewport[3];
    if (area / (size * size) > kMaxTiles) size = std::ceil(std::sqrt(area / kMaxTiles));
    x0 = viewport[0];
    y0 = viewport[1];
    inverse_size = static_cast<float>(1.0 / size);
    columns = static_cast<uint32_t>(std::max(1.0, std::ceil(viewport[2] / size)));
    rows = static_cast<uint32_t>(std::max(1.0, std::ceil(viewport[3] / size)));
  }

  uint32_t tile(float x, float y) const {
    return grid_cell((y - y0) * inverse_size, rows) * columns + grid_cell((x - x0) * inverse_size, columns);
  }
  uint32_t count() const { return columns * rows; }
};

// Counting sort of n items by key (key_of(i) < keys): each item's position in key order into
// scratch.rank (written in input order), and place(i, at) copies item i to that position, so that
// tracing reads the items in sequence; destination(at) is where it goes, for prefetching. O(n), in
// parallel over `blocks` contiguous blocks of the input (each counts, then scatters its own
// items), and stable: the result is the one stable order, however many blocks or threads computed
// it. (Sorting clicks by row of tiles first, then each row by column in cache, measured
// x0.85-0.96.) Each block's task works on its own copies of the closures and pointers: read
// through references, they were reloaded for every item (x1.01-1.07 on the click sort).
// key_of, place and destination are copied, so they should hold values, not references.
template <class KeyOf, class Place, class Destination>
void counting_sort(Context& context, size_t n, size_t keys, Scratch& scratch, const KeyOf& key_of, const Place& place,
                   const Destination& destination) {
  const unsigned wanted = pick_tuning().sort_blocks ? pick_tuning().sort_blocks : context.thread_count();
  const size_t blocks = std::min<size_t>(std::max<size_t>(wanted, 1), std::max<size_t>(n / 65536, 1));
  const size_t block_size = (n + blocks - 1) / blocks;
  scratch.key.resize(n);
  scratch.rank.resize(n);
  // bucket_start[b * keys + k]: how many items of block b have key k, then where they go.
  std::vector<uint32_t>& start = scratch.bucket_start;
  start.assign(blocks * keys, 0);
  uint32_t* const key_data = scratch.key.data();
  uint32_t* const rank_data = scratch.rank.data();
  context.parallel_for(tbb::blocked_range<size_t>(0, blocks, 1), [&](const tbb::blocked_range<size_t>& blocks_here) {
    for (size_t b = blocks_here.begin(); b < blocks_here.end(); ++b) {
      const KeyOf key_of_local = key_of;
      uint32_t* const key = key_data;
      uint32_t* count = &start[b * keys];
      for (size_t i = b * block_size, end = std::min(n, i + block_size); i < end; ++i) {
        const uint32_t k = key_of_local(i);
        key[i] = k;
        ++count[k];
      }
    }
  });
  uint32_t position = 0;
  for (size_t k = 0; k < keys; ++k)
    for (size_t b = 0; b < blocks; ++b) {
      const uint32_t count = start[b * keys + k];
      start[b * keys + k] = position;
      position += count;
    }
  context.parallel_for(tbb::blocked_range<size_t>(0, blocks, 1), [&](const tbb::blocked_range<size_t>& blocks_here) {
    for (size_t b = blocks_here.begin(); b < blocks_here.end(); ++b) {
      const Place place_local = place;
      const Destination destination_local = destination;
      const uint32_t* const key = key_data;
      uint32_t* const rank = rank_data;
      uint32_t* next = &start[b * keys];
      for (size_t i = b * block_size, end = std::min(n, i + block_size); i < end; ++i) {
        // The counter 16 items ahead, and the destination 32 ahead from its counter as it stands
        // now (the same or the next cache line): x1.02-1.08; either alone gained less or nothing.
        if (i + 32 < end) {
          __builtin_prefetch(&next[key[i + 16]], 1);
          __builtin_prefetch(destination_local(next[key[i + 32]]), 1);
        }
        const uint32_t at = next[key[i]]++;
        rank[i] = at;
        place_local(i, at);
      }
    }
  });
}

// Clicks by screen tile into scratch.sorted_xy.
void sort_by_tile(Context& context, const Tiling& tiling, const float* xy, size_t n, Scratch& scratch) {
  scratch.sorted_xy.resize(2 * n);
  float* sorted = scratch.sorted_xy.data();
  counting_sort(
      context, n, tiling.count(), scratch, [tiling, xy](size_t i) { return tiling.tile(xy[2 * i], xy[2 * i + 1]); },
      [sorted, xy](size_t i, uint32_t at) {
        sorted[2 * at] = xy[2 * i];
        sorted[2 * at + 1] = xy[2 * i + 1];
      },
      [sorted](uint32_t at) { return &sorted[2 * at]; });
}

// World rays by the ordering's key into scratch.sorted_rays.
void sort_rays(Context& context, const RayOrdering& ordering, const rp_ray* rays, size_t n, Scratch& scratch) {
  scratch.sorted_rays.resize(n);
  rp_ray* sorted = scratch.sorted_rays.data();
  counting_sort(
      context, n, ordering.key_count(), scratch, [ordering, rays](size_t i) { return ordering.key(rays[i]); },
      [sorted, rays](size_t i, uint32_t at) { sorted[at] = rays[i]; }, [sorted](uint32_t at) { return &sorted[at]; });
}

// Back to input order: hits[i] = sorted[rank[i]]. A gather (random reads, writes in sequence)
// measured x1.05-1.12 faster than scattering by the inverse permutation; streaming the writes
// past the cache gained nothing. A miss is rewritten from its outcome byte rather than read back
// (x1.05-1.19: fewer random reads, and misses are never stored). The hit kGatherAhead clicks
// ahead is prefetched, both lines it may span: x1.01-1.07 on every scene (16 and 64 ahead gained
// less; prefetching misses too lost x0.87-0.96 where few clicks hit). The pointers are copied into
// the task: read through the lambda's references, they were reloaded on every click (x1.04 where
// the un-permute weighs most, 1k spheres and instances).
constexpr size_t kGatherAhead = 32;

void unpermute(Context& context, const rp_hit* sorted_hits, const uint8_t* sorted_outcome, const uint32_t* ranks,
               size_t n, rp_hit* input_order_hits) {
  context.parallel_for(tbb::blocked_range<size_t>(0, n, 4096), [&](const tbb::blocked_range<size_t>& r) {
      const rp_hit* const sorted = sorted_hits;
      const uint8_t* const outcome = sorted_outcome;
      const uint32_t* const rank = ranks;
      rp_hit* const hits = input_order_hits;
      const size_t end = r.end();
      for (size_t i = r.begin(); i < end; ++i) {
        if (i + kGatherAhead < end) {
          const uint32_t ahead = rank[i + kGatherAhead];
          if (outcome[ahead] == kHit) {
            const char* line = reinterpret_cast<const char*>(sorted + ahead);
            __builtin_prefetch(line);
            __builtin_prefetch(line + sizeof(rp_hit) - 1);
          }
        }
        const uint32_t at = rank[i];
        const uint8_t what = outcome[at];
        if (what == kHit)
          hits[i] = sorted[at];
        else
          write_miss(hits[i], what == kInvalid ? RP_HIT_INVALID_INPUT : 0);
      }
  });
}

// Returns scratch to the context however the batch ends.
class ScratchLease {
 public:
  explicit ScratchLease(Context& context) : context_(context), scratch_(context.acquire_scratch()) {}
  ~ScratchLease() {
    try {
      context_.release_scratch(std::move(scratch_));
    } catch (...) {
      // Out of memory while keeping it: the scratch is simply freed.
    }
  }
  Scratch& operator*() { return *scratch_; }
  Scratch* operator->() { return scratch_.get(); }

 private:
  Context& context_;
  std::unique_ptr<Scratch> scratch_;
};

// Traces n sorted queries in parallel packets of 16, formed from positions in order (so results do
// not depend on how threads are scheduled): trace_packet(begin, count, ticks) traces positions
// [begin, begin + count) and writes their outcomes and hits at the same positions.
template <class TracePacket>
void trace_parallel(Context& context, size_t n, PickStats* stats, const TracePacket& trace_packet) {
  std::atomic<uint64_t> setup{0}, trace{0}, write{0};
  context.parallel_for(tbb::blocked_range<size_t>(0, (n + kPacket - 1) / kPacket, kRaysPerTask / kPacket),
                       [&](const tbb::blocked_range<size_t>& r) {
                        PhaseTicks ticks;
                        for (size_t p = r.begin(); p < r.end(); ++p) {
                          const size_t begin = p * kPacket;
                          trace_packet(begin, std::min(kPacket, n - begin), stats ? &ticks : nullptr);
                        }
                        if (stats) {
                          setup += ticks.setup;
                          trace += ticks.trace;
                          write += ticks.write;
                        }
                       });
  if (stats) {
    const double tick = seconds_per_tick();
    stats->setup += tick * double(setup.load());
    stats->trace += tick * double(trace.load());
    stats->write += tick * double(write.load());
  }
}

// The sorted path that clicks and world rays share, chunk by chunk: sort(base, n, scratch) puts
// the chunk's queries in trace order (writing scratch.rank), trace(scratch, begin, lanes, hits,
// outcome, ticks) traces a packet of them in that order, and the hits go back to input order.
template <class Sort, class Trace>
void trace_sorted(Context& context, size_t count, rp_hit* hits, PickStats* stats, const Sort& sort,
                  const Trace& trace) {
  ScratchLease scratch(context);
  const size_t chunk = std::min<size_t>(std::max(pick_tuning().chunk, 1u), kMaxChunk);
  // Parallel passes are timed on the wall clock; times threads, they compare with summed packet time.
  const double threads_used = double(context.thread_count());
  for (size_t base = 0; base < count; base += chunk) {
    const size_t n = std::min(chunk, count - base);
    const auto sort_start = std::chrono::steady_clock::now();
    sort(base, n, *scratch);
    if (stats) stats->sort += threads_used * std::chrono::duration<double>(std::chrono::steady_clock::now() - sort_start).count();

    // Queries straight from their sorted copies, hits in sorted order: both in sequence in memory.
    scratch->sorted_hits.resize(n);
    scratch->sorted_outcome.resize(n);
    rp_hit* sorted_hits = scratch->sorted_hits.data();
    uint8_t* sorted_outcome = scratch->sorted_outcome.data();
    trace_parallel(context, n, stats, [&](size_t begin, size_t lanes, PhaseTicks* ticks) {
      trace(*scratch, begin, lanes, sorted_hits + begin, sorted_outcome + begin, ticks);
    });

    // Back to input order in a pass of its own.
    const auto write_start = std::chrono::steady_clock::now();
    unpermute(context, sorted_hits, sorted_outcome, scratch->rank.data(), n, hits + base);
    if (stats) stats->write += threads_used * std::chrono::duration<double>(std::chrono::steady_clock::now() - write_start).count();
  }
}

float limit_of(float max_distance) { return max_distance > 0.0f ? max_distance : INFINITY; }

}  // namespace

void pick(const Scene& scene, const Camera& camera, const float* xy, size_t count, rp_hit* hits,
          float max_distance, Context* threads, PickStats* stats) {
  const float limit = limit_of(max_distance);
  QueryState state = scene.begin_query();
  const std::shared_ptr<const Snapshot>& snapshot = state.snapshot;
  if (count <= kSmallBatch || !snapshot || !snapshot->top) {
    const float origin_limit = snapshot ? snapshot->origin_limit : kMaxCoordinate;
    trace_single(
        snapshot.get(), 0, count,
        [&](size_t j, Ray& ray) { return click_ray(camera, xy[2 * j], xy[2 * j + 1], limit, origin_limit, ray); },
        [&](size_t j) -> rp_hit& { return hits[j]; });
    return;
  }
  Context& context = threads ? *threads : scene.context();
  const Tiling tiling(camera.viewport(), pick_tuning().tile);
  trace_sorted(
      context, count, hits, stats,
      [&](size_t base, size_t n, Scratch& scratch) { sort_by_tile(context, tiling, xy + 2 * base, n, scratch); },
      [&](Scratch& scratch, size_t begin, size_t lanes, rp_hit* out, uint8_t* outcome, PhaseTicks* ticks) {
        trace_click_packet(*snapshot, camera, scratch.sorted_xy.data() + 2 * begin, lanes, limit, out, outcome,
                           ticks);
      });
}

void intersect(const Scene& scene, const rp_ray* rays, size_t count, rp_hit* hits, float max_distance) {
  const float limit = limit_of(max_distance);
  QueryState state = scene.begin_query();
  const std::shared_ptr<const Snapshot>& snapshot = state.snapshot;
  const WorldRaySource source{rays, limit, snapshot ? snapshot->origin_limit : kMaxCoordinate};
  auto make = [&](size_t j, Ray& ray) { return source.make(j, ray); };
  auto out = [&](size_t j) -> rp_hit& { return hits[j]; };
  if (count <= kSmallBatch || !snapshot || !snapshot->top) {
    trace_single(snapshot.get(), 0, count, make, out);
    return;
  }
  RTCBounds bounds;
  rtcGetSceneBounds(snapshot->top, &bounds);
  const float dx = bounds.upper_x - bounds.lower_x, dy = bounds.upper_y - bounds.lower_y,
              dz = bounds.upper_z - bounds.lower_z;
  Context& context = scene.context();
  const RayOrdering ordering = plan_ray_order(context, rays, count, std::sqrt(dx * dx + dy * dy + dz * dz));
  if (ordering.order == RayOrder::input) {
    // No order that would pay for sorting: one by one, in parallel blocks.
    context.parallel_for(tbb::blocked_range<size_t>(0, count, kRaysPerTask), [&](const tbb::blocked_range<size_t>& r) {
      trace_single(snapshot.get(), r.begin(), r.end(), make, out);
    });
    return;
  }
  // As pick, with rays bucketed by the ordering's key instead of clicks by tile.
  trace_sorted(
      context, count, hits, nullptr,
      [&](size_t base, size_t n, Scratch& scratch) { sort_rays(context, ordering, rays + base, n, scratch); },
      [&](Scratch& scratch, size_t begin, size_t lanes, rp_hit* out, uint8_t* outcome, PhaseTicks* ticks) {
        trace_ray_packet(*snapshot, scratch.sorted_rays.data() + begin, lanes, limit, ordering.spread, out, outcome,
                         ticks);
      });
}

}  // namespace rp
