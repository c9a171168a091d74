#include "pick.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <x86intrin.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>

namespace rp {

namespace {

// Batches up to this size run on the calling thread, unsorted, one ray at a time: for a click
// per frame, a sort and a thread hand-off would cost more than the trace.
constexpr size_t kSmallBatch = 256;
// Larger batches are cut into chunks so that sort indices fit 32 bits and scratch stays bounded.
constexpr size_t kChunk = size_t(1) << 22;
constexpr size_t kPacket = 16;
// Packets per parallel task: enough work to amortise scheduling.
constexpr size_t kPacketsPerTask = 8;

enum class RayStatus { ok, invalid, empty };

struct ClickSource {
  const Camera& camera;
  const float* xy;
  float limit;  // max_distance, or infinity

  RayStatus make(size_t i, Ray& ray) const {
    if (!camera.ray(xy[2 * i], xy[2 * i + 1], ray)) return RayStatus::invalid;
    ray.tfar = std::min(ray.tfar, limit);
    return RayStatus::ok;
  }
};

struct WorldRaySource {
  const rp_ray* rays;
  float limit;

  RayStatus make(size_t i, Ray& ray) const {
    const rp_ray& in = rays[i];
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(in.origin[k]) || !std::isfinite(in.direction[k])) return RayStatus::invalid;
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

void write_miss(rp_hit& hit, uint32_t flags) {
  hit = rp_hit{};
  hit.id = RP_INVALID_ID;
  hit.distance = INFINITY;
  hit.flags = flags;
}

void write_hit(const Snapshot& snapshot, const Ray& ray, float t, float nx, float ny, float nz, float u,
               float v, unsigned geometry, unsigned primitive, rp_hit& hit) {
  hit.id = snapshot.object_id(geometry, primitive);
  const bool triangle = geometry >= kFirstMeshGeometry;
  hit.primitive = triangle ? primitive : 0;
  hit.flags = 0;
  hit.distance = t;
  for (int k = 0; k < 3; ++k) hit.position[k] = ray.origin[k] + t * ray.direction[k];
  // Embree's triangle normal is unnormalised and faces whichever way the winding says.
  float scale = 1.0f / std::sqrt(nx * nx + ny * ny + nz * nz);
  if (nx * ray.direction[0] + ny * ray.direction[1] + nz * ray.direction[2] > 0.0f) scale = -scale;
  hit.normal[0] = nx * scale;
  hit.normal[1] = ny * scale;
  hit.normal[2] = nz * scale;
  hit.uv[0] = triangle ? u : 0.0f;
  hit.uv[1] = triangle ? v : 0.0f;
  hit.part = 0;
}

uint32_t status_flags(RayStatus status) { return status == RayStatus::invalid ? RP_HIT_INVALID_INPUT : 0u; }

// One query at a time with rtcIntersect1; index(j) maps the j-th traced query to its input index.
template <class Source, class Index>
void trace_single(const Snapshot* snapshot, const Source& source, size_t begin, size_t end, Index index,
                  rp_hit* hits) {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  for (size_t j = begin; j < end; ++j) {
    const size_t i = index(j);
    Ray ray;
    const RayStatus status = source.make(i, ray);
    if (status != RayStatus::ok || !snapshot) {
      write_miss(hits[i], status_flags(status));
      continue;
    }
    RTCRayHit rh;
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
    rtcIntersect1(snapshot->scene, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID)
      write_miss(hits[i], 0);
    else
      write_hit(*snapshot, ray, rh.ray.tfar, rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z, rh.hit.u, rh.hit.v,
                rh.hit.geomID, rh.hit.primID, hits[i]);
  }
}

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

// Up to 16 queries as one coherent packet: the queries order[begin..end) of a tile-sorted chunk.
template <class Source>
void trace_packet(const Snapshot& snapshot, const Source& source, const uint32_t* order, size_t base,
                  size_t begin, size_t end, rp_hit* hits, PhaseTicks* ticks) {
  const uint64_t t0 = ticks ? __rdtsc() : 0;
  alignas(64) int valid[kPacket];
  alignas(64) RTCRayHit16 rh;
  Ray rays[kPacket];
  size_t input[kPacket];
  for (size_t lane = 0; lane < kPacket; ++lane) {
    valid[lane] = 0;
    rh.ray.org_x[lane] = rh.ray.org_y[lane] = rh.ray.org_z[lane] = 0.0f;
    rh.ray.dir_x[lane] = rh.ray.dir_y[lane] = 0.0f;
    rh.ray.dir_z[lane] = 1.0f;
    rh.ray.tnear[lane] = 0.0f;
    rh.ray.tfar[lane] = -1.0f;
    rh.ray.time[lane] = 0.0f;
    rh.ray.mask[lane] = 0xFFFFFFFFu;
    rh.ray.id[lane] = 0;
    rh.ray.flags[lane] = 0;
    rh.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
    const size_t j = begin + lane;
    if (j >= end) continue;
    const size_t i = base + order[j];
    input[lane] = i;
    Ray& ray = rays[lane];
    const RayStatus status = source.make(i, ray);
    if (status != RayStatus::ok) {
      write_miss(hits[i], status_flags(status));
      input[lane] = std::numeric_limits<size_t>::max();
      continue;
    }
    valid[lane] = -1;
    rh.ray.org_x[lane] = ray.origin[0];
    rh.ray.org_y[lane] = ray.origin[1];
    rh.ray.org_z[lane] = ray.origin[2];
    rh.ray.dir_x[lane] = ray.direction[0];
    rh.ray.dir_y[lane] = ray.direction[1];
    rh.ray.dir_z[lane] = ray.direction[2];
    rh.ray.tnear[lane] = ray.tnear;
    rh.ray.tfar[lane] = ray.tfar;
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  const uint64_t t1 = ticks ? __rdtsc() : 0;
  rtcIntersect16(valid, snapshot.scene, &context, &rh);
  const uint64_t t2 = ticks ? __rdtsc() : 0;
  for (size_t lane = 0; lane < kPacket; ++lane) {
    if (!valid[lane]) continue;
    rp_hit& hit = hits[input[lane]];
    if (rh.hit.geomID[lane] == RTC_INVALID_GEOMETRY_ID)
      write_miss(hit, 0);
    else
      write_hit(snapshot, rays[lane], rh.ray.tfar[lane], rh.hit.Ng_x[lane], rh.hit.Ng_y[lane], rh.hit.Ng_z[lane],
                rh.hit.u[lane], rh.hit.v[lane], rh.hit.geomID[lane], rh.hit.primID[lane], hit);
  }
  if (ticks) {
    const uint64_t t3 = __rdtsc();
    ticks->setup += t1 - t0;
    ticks->trace += t2 - t1;
    ticks->write += t3 - t2;
  }
}

// Screen tiles for bucketing clicks: neighbouring rays walk the same BVH nodes.
struct Tiling {
  float x0, y0, inverse_size;
  uint32_t columns, rows;

  explicit Tiling(const float* viewport) {
    constexpr double kMaxTiles = 1 << 16;
    double size = 8.0;
    const double area = double(viewport[2]) * viewport[3];
    if (area / (size * size) > kMaxTiles) size = std::ceil(std::sqrt(area / kMaxTiles));
    x0 = viewport[0];
    y0 = viewport[1];
    inverse_size = static_cast<float>(1.0 / size);
    columns = static_cast<uint32_t>(std::max(1.0, std::ceil(viewport[2] / size)));
    rows = static_cast<uint32_t>(std::max(1.0, std::ceil(viewport[3] / size)));
  }

  static uint32_t clamp(float value, uint32_t count) {
    if (!(value >= 0.0f)) return 0;  // also NaN: invalid clicks go anywhere, they are not traced
    if (value >= float(count)) return count - 1;
    return static_cast<uint32_t>(value);
  }

  uint32_t tile(float x, float y) const {
    return clamp((y - y0) * inverse_size, rows) * columns + clamp((x - x0) * inverse_size, columns);
  }
  uint32_t count() const { return columns * rows; }
};

// Counting sort of clicks[0..n) by tile into scratch.order: O(n), stable, so deterministic.
void sort_by_tile(const Tiling& tiling, const float* xy, size_t n, Scratch& scratch) {
  std::vector<uint32_t>& start = scratch.bucket_start;
  start.assign(tiling.count() + 1, 0);
  scratch.tile.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const uint32_t tile = tiling.tile(xy[2 * i], xy[2 * i + 1]);
    scratch.tile[i] = tile;
    ++start[tile + 1];
  }
  for (size_t t = 1; t < start.size(); ++t) start[t] += start[t - 1];
  scratch.order.resize(n);
  for (size_t i = 0; i < n; ++i) scratch.order[start[scratch.tile[i]]++] = static_cast<uint32_t>(i);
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

 private:
  Context& context_;
  std::unique_ptr<Scratch> scratch_;
};

template <class Source>
void trace_packets_parallel(Context& context, const Snapshot& snapshot, const Source& source,
                            const uint32_t* order, size_t base, size_t n, rp_hit* hits, PickStats* stats) {
  const size_t packets = (n + kPacket - 1) / kPacket;
  std::atomic<uint64_t> setup{0}, trace{0}, write{0};
  context.run([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, packets, kPacketsPerTask), [&](const tbb::blocked_range<size_t>& r) {
      PhaseTicks ticks;
      for (size_t p = r.begin(); p < r.end(); ++p)
        trace_packet(snapshot, source, order, base, p * kPacket, std::min(n, (p + 1) * kPacket), hits,
                     stats ? &ticks : nullptr);
      if (stats) {
        setup += ticks.setup;
        trace += ticks.trace;
        write += ticks.write;
      }
    });
  });
  if (stats) {
    const double tick = seconds_per_tick();
    stats->setup += tick * double(setup.load());
    stats->trace += tick * double(trace.load());
    stats->write += tick * double(write.load());
  }
}

float limit_of(float max_distance) { return max_distance > 0.0f ? max_distance : INFINITY; }

}  // namespace

void pick(const Scene& scene, const Camera& camera, const float* xy, size_t count, rp_hit* hits,
          float max_distance, Context* threads, PickStats* stats) {
  const ClickSource source{camera, xy, limit_of(max_distance)};
  const std::shared_ptr<const Snapshot> snapshot = scene.snapshot();
  if (count <= kSmallBatch || !snapshot) {
    trace_single(snapshot.get(), source, 0, count, [](size_t j) { return j; }, hits);
    return;
  }
  Context& context = threads ? *threads : scene.context();
  ScratchLease scratch(context);
  const Tiling tiling(camera.viewport());
  for (size_t base = 0; base < count; base += kChunk) {
    const size_t n = std::min(kChunk, count - base);
    const auto sort_start = std::chrono::steady_clock::now();
    sort_by_tile(tiling, xy + 2 * base, n, *scratch);
    if (stats) stats->sort += std::chrono::duration<double>(std::chrono::steady_clock::now() - sort_start).count();
    trace_packets_parallel(context, *snapshot, source, (*scratch).order.data(), base, n, hits, stats);
  }
}

void intersect(const Scene& scene, const rp_ray* rays, size_t count, rp_hit* hits, float max_distance) {
  const WorldRaySource source{rays, limit_of(max_distance)};
  const std::shared_ptr<const Snapshot> snapshot = scene.snapshot();
  const auto identity = [](size_t j) { return j; };
  if (count <= kSmallBatch || !snapshot) {
    trace_single(snapshot.get(), source, 0, count, identity, hits);
    return;
  }
  // World rays come in no known order, so they are traced one by one, in parallel blocks.
  scene.context().run([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, count, kPacket * kPacketsPerTask),
                      [&](const tbb::blocked_range<size_t>& r) {
                        trace_single(snapshot.get(), source, r.begin(), r.end(), identity, hits);
                      });
  });
}

}  // namespace rp
