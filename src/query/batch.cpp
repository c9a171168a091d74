// How a batch is scheduled. Up to kSmallBatch queries run on the calling thread, one by one.
// Larger ones go through the sorted path, a chunk at a time:
//   1. sort: clicks by screen tile, world rays by the key their sort plan chose (a counting sort
//      into scratch), so that each packet of 16 is neighbouring rays;
//   2. trace: packets of 16 in sorted order, in parallel on the context's threads, each writing
//      its hits and outcomes at its own sorted positions;
//   3. unsort: hits gathered back into input order.
// World rays that no sort would make coherent are traced one by one, in parallel blocks.
#include "query/batch.hpp"

#include "core/compiler.hpp"
#include "core/counting_sort.hpp"
#include "query/embree_rays.hpp"
#include "query/near_pick.hpp"
#include "query/packet_trace.hpp"
#include "query/ray_sort.hpp"
#include "query/rays.hpp"
#include "query/screen_tiles.hpp"
#include "query/wire_pick.hpp"

#include <tbb/blocked_range.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

namespace rp {

namespace {

// Batches up to this size run on the calling thread, unsorted, one ray at a time: for a click
// per frame, a sort and a thread hand-off would cost more than the trace.
constexpr size_t kSmallBatch = 256;
// Clicks sorted and traced together: scratch stays bounded, sort indices fit 32 bits.
constexpr size_t kChunk = size_t(1) << 19;
// Queries per parallel task: enough work to amortise scheduling.
constexpr size_t kQueriesPerTask = 128;
// The hit this many clicks ahead is prefetched while un-sorting.
constexpr size_t kGatherAhead = 32;

// Packets in each chunk are formed from its own queries.
size_t packets_of(size_t count) {
  const size_t full = count / kChunk, rest = count % kChunk;
  return full * ((kChunk + kPacket - 1) / kPacket) + (rest + kPacket - 1) / kPacket;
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

// ---- 1. sort ----

template <class KeyOf, class Place, class Destination>
void sort_on_context(Context& context, size_t n, size_t keys, Scratch& scratch, const KeyOf& key_of, const Place& place,
                     const Destination& destination) {
  const auto for_each_block = [&context](size_t blocks, const auto& body) {
    context.parallel_for(tbb::blocked_range<size_t>(0, blocks, 1), [&](const tbb::blocked_range<size_t>& range) {
      for (size_t b = range.begin(); b < range.end(); ++b) body(b);
    });
  };
  counting_sort(for_each_block, counting_sort_blocks(context.thread_count(), n), n, keys, scratch.sort, key_of, place,
                destination);
}

// Clicks by screen tile into scratch.sorted_xy.
void sort_clicks(Context& context, const ScreenTiles& tiles, const float* xy, size_t n, Scratch& scratch) {
  scratch.sorted_xy.resize(2 * n);
  float* sorted = scratch.sorted_xy.data();
  sort_on_context(
      context, n, tiles.count(), scratch, [tiles, xy](size_t i) { return tiles.tile(xy[2 * i], xy[2 * i + 1]); },
      [sorted, xy](size_t i, uint32_t at) {
        sorted[2 * at] = xy[2 * i];
        sorted[2 * at + 1] = xy[2 * i + 1];
      },
      [sorted](uint32_t at) { return &sorted[2 * at]; });
}

// World rays by the plan's key into scratch.sorted_rays.
void sort_rays(Context& context, const RaySortPlan& plan, const rp_ray* rays, size_t n, Scratch& scratch) {
  scratch.sorted_rays.resize(n);
  rp_ray* sorted = scratch.sorted_rays.data();
  sort_on_context(
      context, n, plan.key_count(), scratch,
      [&plan, rays](size_t begin, size_t end, uint32_t* keys) { plan.keys(rays + begin, end - begin, keys); },
      [sorted, rays](size_t i, uint32_t at) { sorted[at] = rays[i]; }, [sorted](uint32_t at) { return &sorted[at]; });
}

// ---- 2. trace ----

// n sorted queries in packets of 16 formed from positions in order (so results do not depend on
// how threads are scheduled): trace_packet(begin, count) traces positions [begin, begin + count).
template <class TracePacket>
void trace_packets(Context& context, size_t n, const TracePacket& trace_packet) {
  context.parallel_for(tbb::blocked_range<size_t>(0, (n + kPacket - 1) / kPacket, kQueriesPerTask / kPacket),
                       [&](const tbb::blocked_range<size_t>& packets) {
                         for (size_t p = packets.begin(); p < packets.end(); ++p) {
                           const size_t begin = p * kPacket;
                           trace_packet(begin, std::min(kPacket, n - begin));
                         }
                       });
}

// ---- 3. unsort ----

// hits[i] = sorted[rank[i]], a gather: random reads, writes in sequence. A miss is rewritten from
// its outcome byte rather than read back, and only hits are prefetched. The pointers are copied
// into the task, or they would be reloaded through the lambda's references on every query.
template <class Out>
void unsort(Context& context, const Out* sorted_hits, const uint8_t* sorted_outcome, const uint32_t* ranks, size_t n,
            Out* input_order_hits) {
  context.parallel_for(tbb::blocked_range<size_t>(0, n, 4096), [&](const tbb::blocked_range<size_t>& r) {
    const Out* const sorted = sorted_hits;
    const uint8_t* const outcome = sorted_outcome;
    const uint32_t* const rank = ranks;
    Out* const hits = input_order_hits;
    const size_t end = r.end();
    for (size_t i = r.begin(); i < end; ++i) {
      if (i + kGatherAhead < end) {
        const uint32_t ahead = rank[i + kGatherAhead];
        if (outcome[ahead] == kHit) {  // both lines it may span
          const char* line = reinterpret_cast<const char*>(sorted + ahead);
          RP_PREFETCH(line);
          RP_PREFETCH(line + sizeof(Out) - 1);
        }
      }
      const uint32_t at = rank[i];
      write_outcome(hits[i], outcome[at], sorted[at]);
    }
  });
}

// The sorted path, chunk by chunk: sort(base, n, scratch) puts the chunk's queries in trace order
// (writing scratch.sort.rank), trace(scratch, begin, lanes, hits, outcome) traces one packet of them
// in that order, and the hits go back to input order.
std::vector<rp_hit>& sorted_buffer(Scratch& scratch, const rp_hit*) { return scratch.sorted_hits; }
std::vector<rp_id>& sorted_buffer(Scratch& scratch, const rp_id*) { return scratch.sorted_ids; }

template <class Out, class Sort, class Trace>
void trace_sorted(Context& context, size_t count, Out* hits, const Sort& sort, const Trace& trace) {
  Stats& stats = context.stats();
  if (stats.enabled()) stats.count_sorted(count, packets_of(count), (count + kChunk - 1) / kChunk);
  ScratchLease scratch(context);
  for (size_t base = 0; base < count; base += kChunk) {
    const size_t n = std::min(kChunk, count - base);
    {
      const PhaseTimer timer(stats, Stats::sort);
      sort(base, n, *scratch);
    }
    // Queries straight from their sorted copies, hits in sorted order: both in sequence in memory.
    std::vector<Out>& sorted = sorted_buffer(*scratch, hits);
    sorted.resize(n);
    scratch->sorted_outcome.resize(n);
    Out* sorted_hits = sorted.data();
    uint8_t* sorted_outcome = scratch->sorted_outcome.data();
    {
      const PhaseTimer timer(stats, Stats::trace);
      trace_packets(context, n, [&](size_t begin, size_t lanes) {
        trace(*scratch, begin, lanes, sorted_hits + begin, sorted_outcome + begin);
      });
    }
    const PhaseTimer timer(stats, Stats::unsort);
    unsort(context, sorted_hits, sorted_outcome, scratch->sort.rank.data(), n, hits + base);
  }
}

// Missed clicks (not invalid ones) look around themselves within options.pick_radius.
bool missed(const rp_hit& hit) { return hit.id == RP_INVALID_ID && hit.flags == 0; }
bool missed(rp_id id) { return id == RP_INVALID_ID; }

template <class Out>
void pick_near_misses(Context& context, const Snapshot& snapshot, const Camera& camera, const float* xy, size_t count,
                      Out* out, const QueryOptions& options) {
  const DiscSamples samples(options.pick_radius);
  if (samples.size() == 0) return;
  auto look = [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i)
      if (missed(out[i])) near_pick(snapshot, camera, xy[2 * i], xy[2 * i + 1], samples, options, out[i]);
  };
  if (count <= kSmallBatch) {
    look(0, count);
    return;
  }
  // Few queries per task: a missed click traces up to hundreds of rays.
  context.parallel_for(tbb::blocked_range<size_t>(0, count, 16),
                       [&](const tbb::blocked_range<size_t>& r) { look(r.begin(), r.end()); });
}

// The surfaces' nearest hits of each click (pick, before points and lines and the pick radius).
template <class Out>
void pick_surfaces(Context& context, const Snapshot* snapshot, const Camera& camera, const float* xy, size_t count,
                   Out* out, const QueryOptions& options) {
  if (count <= kSmallBatch || !snapshot || !snapshot->top) {
    const ClickRays clicks{camera, xy, options.limit, snapshot ? snapshot->origin_limit : kMaxCoordinate};
    trace_one_by_one(snapshot, clicks, options, 0, count, out);
  } else {
    const ScreenTiles tiles(camera.viewport());
    trace_sorted(
        context, count, out,
        [&](size_t base, size_t n, Scratch& scratch) { sort_clicks(context, tiles, xy + 2 * base, n, scratch); },
        [&](Scratch& scratch, size_t begin, size_t lanes, Out* sorted_out, uint8_t* outcome) {
          trace_click_packet(*snapshot, camera, scratch.sorted_xy.data() + 2 * begin, lanes, options, sorted_out,
                             outcome);
        });
  }
}

// The clicks' indices by screen tile, for the points and lines pass.
std::vector<uint32_t> tile_order(const Camera& camera, const float* xy, size_t count) {
  const ScreenTiles tiles(camera.viewport());
  std::vector<uint64_t> keyed(count);
  for (size_t i = 0; i < count; ++i) keyed[i] = uint64_t(tiles.tile(xy[2 * i], xy[2 * i + 1])) << 32 | i;
  std::sort(keyed.begin(), keyed.end());
  std::vector<uint32_t> order(count);
  for (size_t i = 0; i < count; ++i) order[i] = static_cast<uint32_t>(keyed[i]);
  return order;
}

WidthSource camera_widths(const Camera& camera) { return WidthSource{true, PixelWidth::of_camera(camera), 0.0, 0.0}; }
WidthSource cone_widths(const QueryOptions& options) {
  return WidthSource{false, PixelWidth{}, options.pixel_width, options.pixel_spread};
}

void copy_ids(const rp_hit* hits, size_t count, rp_hit*) { (void)hits, (void)count; }
void copy_ids(const rp_hit* hits, size_t count, rp_id* ids) {
  for (size_t i = 0; i < count; ++i) ids[i] = hits[i].id;
}

void intersect_surfaces(Context& context, const Snapshot* snapshot, const WorldRays& world_rays, const rp_ray* rays,
                        size_t count, rp_hit* hits, const QueryOptions& options) {
  if (count <= kSmallBatch || !snapshot || !snapshot->top) {
    trace_one_by_one(snapshot, world_rays, options, 0, count, hits);
    return;
  }
  RTCBounds bounds;
  rtcGetSceneBounds(snapshot->top, &bounds);
  const float dx = bounds.upper_x - bounds.lower_x, dy = bounds.upper_y - bounds.lower_y,
              dz = bounds.upper_z - bounds.lower_z;
  const RaySortPlan plan = plan_ray_sort(context, rays, count, std::sqrt(dx * dx + dy * dy + dz * dz));
  if (plan.key_kind == RaySortKey::none) {
    // No order that would pay for sorting: one by one, in parallel blocks.
    context.parallel_for(tbb::blocked_range<size_t>(0, count, kQueriesPerTask),
                         [&](const tbb::blocked_range<size_t>& r) {
                           trace_one_by_one(snapshot, world_rays, options, r.begin(), r.end(), hits);
                         });
    return;
  }
  trace_sorted(
      context, count, hits,
      [&](size_t base, size_t n, Scratch& scratch) { sort_rays(context, plan, rays + base, n, scratch); },
      [&](Scratch& scratch, size_t begin, size_t lanes, rp_hit* out, uint8_t* outcome) {
        trace_ray_packet(*snapshot, scratch.sorted_rays.data() + begin, lanes, options, plan.spread, out, outcome);
      });
}

}  // namespace

template <class Out>
void pick(const Scene& scene, const Camera& camera, const float* xy, size_t count, Out* out,
          const QueryOptions& options) {
  Context& context = scene.context();
  if (context.stats().enabled()) context.stats().count_batch(count);
  const QueryState state = scene.begin_query();
  const Snapshot* snapshot = state.snapshot.get();
  report_origin(options, snapshot);
  if (snapshot && snapshot->has_wires()) {
    // Points and lines are weighed against the surfaces' distances: ids alone need full hits first.
    std::vector<rp_hit> own;
    rp_hit* hits = nullptr;
    if constexpr (std::is_same_v<Out, rp_hit>) {
      hits = out;
    } else {
      own.resize(count);
      hits = own.data();
    }
    pick_surfaces(context, snapshot, camera, xy, count, hits, options);
    const ClickRays clicks{camera, xy, options.limit, snapshot->origin_limit};
    const bool sort = count > kSmallBatch && count <= std::numeric_limits<uint32_t>::max();
    const std::vector<uint32_t> order = sort ? tile_order(camera, xy, count) : std::vector<uint32_t>{};
    pick_wires(context, *snapshot, clicks, camera_widths(camera), count, hits, options,
               order.empty() ? nullptr : order.data());
    copy_ids(hits, count, out);
  } else {
    pick_surfaces(context, snapshot, camera, xy, count, out, options);
  }
  if (options.pick_radius > 0.0f && snapshot && snapshot->top)
    pick_near_misses(context, *snapshot, camera, xy, count, out, options);
}
template void pick(const Scene&, const Camera&, const float*, size_t, rp_hit*, const QueryOptions&);
template void pick(const Scene&, const Camera&, const float*, size_t, rp_id*, const QueryOptions&);

void intersect(const Scene& scene, const rp_ray* rays, size_t count, rp_hit* hits, const QueryOptions& options) {
  Context& context = scene.context();
  if (context.stats().enabled()) context.stats().count_batch(count);
  const QueryState state = scene.begin_query();
  const Snapshot* snapshot = state.snapshot.get();
  report_origin(options, snapshot);
  const WorldRays world_rays{rays, options.limit, snapshot ? snapshot->origin_limit : kMaxCoordinate};
  intersect_surfaces(context, snapshot, world_rays, rays, count, hits, options);
  // Then points and lines, weighed against the surfaces' distances.
  if (snapshot && snapshot->has_wires())
    pick_wires(context, *snapshot, world_rays, cone_widths(options), count, hits, options);
}

namespace {

// Every hit along a ray must be collected, so rays go one by one (no packets), in parallel blocks.
template <class Rays>
void all_hits(Context& context, const Snapshot* snapshot, const Rays& rays, size_t count, size_t max_hits, rp_hit* hits,
              const QueryOptions& options) {
  if (context.stats().enabled()) context.stats().count_batch(count);
  if (count <= kSmallBatch) {
    trace_all_hits(snapshot, rays, options, max_hits, 0, count, hits);
    return;
  }
  context.parallel_for(tbb::blocked_range<size_t>(0, count, kQueriesPerTask / 4),
                       [&](const tbb::blocked_range<size_t>& r) {
                         trace_all_hits(snapshot, rays, options, max_hits, r.begin(), r.end(), hits);
                       });
}

}  // namespace

void pick_all(const Scene& scene, const Camera& camera, const float* xy, size_t count, size_t max_hits, rp_hit* hits,
              const QueryOptions& options) {
  const QueryState state = scene.begin_query();
  const Snapshot* snapshot = state.snapshot.get();
  report_origin(options, snapshot);
  const ClickRays clicks{camera, xy, options.limit, snapshot ? snapshot->origin_limit : kMaxCoordinate};
  all_hits(scene.context(), snapshot, clicks, count, max_hits, hits, options);
  if (snapshot && snapshot->has_wires())
    all_wires_into(scene.context(), *snapshot, clicks, camera_widths(camera), count, max_hits, hits, options);
}

void intersect_all(const Scene& scene, const rp_ray* rays, size_t count, size_t max_hits, rp_hit* hits,
                   const QueryOptions& options) {
  const QueryState state = scene.begin_query();
  const Snapshot* snapshot = state.snapshot.get();
  report_origin(options, snapshot);
  const WorldRays world_rays{rays, options.limit, snapshot ? snapshot->origin_limit : kMaxCoordinate};
  all_hits(scene.context(), snapshot, world_rays, count, max_hits, hits, options);
  if (snapshot && snapshot->has_wires())
    all_wires_into(scene.context(), *snapshot, world_rays, cone_widths(options), count, max_hits, hits, options);
}

}  // namespace rp
