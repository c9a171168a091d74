// A grid's clicks need no sort: its 4 x 4-pixel blocks are packets as they stand, traced by the
// very packet code that traces a batch's sorted clicks (so every answer is rp_pick's), written
// straight to their places in the output, with nothing to un-sort.
#include "query/pixel_grid.hpp"

#include "query/batch.hpp"
#include "query/packet_trace.hpp"

#include <tbb/blocked_range.h>

#include <algorithm>
#include <vector>

namespace rp {

namespace {

constexpr size_t kBlock = 4;  // 4 x 4 pixels: Embree's 16-wide packet
static_assert(kBlock * kBlock == kPacket, "a block is one packet");
// Blocks per parallel task: enough work to amortise scheduling.
constexpr size_t kBlocksPerTask = 16;
// Grids this small go through rp_pick's path, and so do those that need its passes after the
// surfaces (points and lines, the pick radius), which work on lists of clicks.
constexpr size_t kSmallGrid = 256;

// One batch of all the grid's clicks, so that they see one committed state.
template <class Out>
void pick_as_clicks(const Scene& scene, const Camera& camera, const PixelGrid& grid, Out* out,
                    const QueryOptions& options) {
  std::vector<float> xy(2 * grid.size());
  for (size_t k = 0; k < grid.size(); ++k) {
    xy[2 * k] = grid.x(k % grid.columns);
    xy[2 * k + 1] = grid.y(k / grid.columns);
  }
  pick(scene, camera, xy.data(), grid.size(), out, options);
}

// Blocks [begin, end) of the grid's block_columns-wide rows of blocks.
template <class Out>
void trace_blocks(const Snapshot& snapshot, const Camera& camera, const PixelGrid& grid, size_t block_columns,
                  size_t begin, size_t end, Out* out, const QueryOptions& options) {
  float xy[2 * kPacket];
  size_t at[kPacket];
  Out answers[kPacket];
  uint8_t outcome[kPacket];
  for (size_t b = begin; b < end; ++b) {
    const size_t column0 = (b % block_columns) * kBlock, row0 = (b / block_columns) * kBlock;
    size_t n = 0;
    for (size_t row = row0; row < std::min(row0 + kBlock, grid.rows); ++row)
      for (size_t column = column0; column < std::min(column0 + kBlock, grid.columns); ++column) {
        xy[2 * n] = grid.x(column);
        xy[2 * n + 1] = grid.y(row);
        at[n++] = row * grid.columns + column;
      }
    trace_click_packet(snapshot, camera, xy, n, options, answers, outcome);
    for (size_t lane = 0; lane < n; ++lane) write_outcome(out[at[lane]], outcome[lane], answers[lane]);
  }
}

size_t block_columns_of(const PixelGrid& grid) { return (grid.columns + kBlock - 1) / kBlock; }
size_t blocks_of(const PixelGrid& grid) { return block_columns_of(grid) * ((grid.rows + kBlock - 1) / kBlock); }

}  // namespace

template <class Out>
void trace_grid(Context& context, const Snapshot& snapshot, const Camera& camera, const PixelGrid& grid, Out* out,
                const QueryOptions& options) {
  Stats& stats = context.stats();
  if (stats.enabled()) stats.count_batch(grid.size());
  const PhaseTimer timer(stats, Stats::trace);
  const size_t columns = block_columns_of(grid);
  context.parallel_for(tbb::blocked_range<size_t>(0, blocks_of(grid), kBlocksPerTask),
                       [&](const tbb::blocked_range<size_t>& blocks) {
                         trace_blocks(snapshot, camera, grid, columns, blocks.begin(), blocks.end(), out, options);
                       });
}

template <class Out>
void trace_grid_here(const Snapshot& snapshot, const Camera& camera, const PixelGrid& grid, Out* out,
                     const QueryOptions& options) {
  trace_blocks(snapshot, camera, grid, block_columns_of(grid), 0, blocks_of(grid), out, options);
}
template void trace_grid_here(const Snapshot&, const Camera&, const PixelGrid&, rp_id*, const QueryOptions&);

template void trace_grid(Context&, const Snapshot&, const Camera&, const PixelGrid&, rp_hit*, const QueryOptions&);
template void trace_grid(Context&, const Snapshot&, const Camera&, const PixelGrid&, rp_id*, const QueryOptions&);

template <class Out>
void pick_grid(const Scene& scene, const Camera& camera, const PixelGrid& grid, Out* out, const QueryOptions& options) {
  if (grid.size() == 0) return;
  if (grid.size() > kSmallGrid && !(options.pick_radius > 0.0f)) {
    const QueryState state = scene.begin_query();
    const Snapshot* snapshot = state.snapshot.get();
    if (snapshot && snapshot->top && !snapshot->has_wires()) {
      report_origin(options, snapshot);
      trace_grid(scene.context(), *snapshot, camera, grid, out, options);
      return;
    }
  }  // the query's share of the scene is let go before rp_pick's path takes its own
  pick_as_clicks(scene, camera, grid, out, options);
}
template void pick_grid(const Scene&, const Camera&, const PixelGrid&, rp_hit*, const QueryOptions&);
template void pick_grid(const Scene&, const Camera&, const PixelGrid&, rp_id*, const QueryOptions&);

}  // namespace rp
