// A dense grid of clicks: every pixel centre of a rectangle of pixels, answered as rp_pick answers
// those clicks, for ID buffers, RP_SELECT_VISIBLE and raypick-render.
#pragma once

#include "query/camera.hpp"
#include "query/options.hpp"
#include "scene/scene.hpp"

#include <raypick/raypick.h>

#include <cstddef>

namespace rp {

// The centres (first_column + c * step + 0.5, first_row + r * step + 0.5) for c < columns, r < rows:
// every pixel of a rectangle, or with step > 1 every step-th pixel of every step-th row.
struct PixelGrid {
  double first_column = 0, first_row = 0;
  size_t columns = 0, rows = 0;
  double step = 1;

  size_t size() const { return columns * rows; }
  // Rows [row, row + count) of this grid, as a grid of their own.
  PixelGrid rows_from(size_t row, size_t count) const {
    return PixelGrid{first_column, first_row + double(row) * step, columns, count, step};
  }
  float x(size_t column) const { return static_cast<float>(first_column + double(column) * step + 0.5); }
  float y(size_t row) const { return static_cast<float>(first_row + double(row) * step + 0.5); }
};

// out[r * columns + c] = what rp_pick gives at centre (c, r), bit for bit. Inputs are validated by
// the caller.
template <class Out>
void pick_grid(const Scene& scene, const Camera& camera, const PixelGrid& grid, Out* out, const QueryOptions& options);

// The same on a snapshot the caller holds, which has surfaces and no points or lines, for a query
// without a pick radius: the grid's 4 x 4 blocks as packets, on the context's threads.
template <class Out>
void trace_grid(Context& context, const Snapshot& snapshot, const Camera& camera, const PixelGrid& grid, Out* out,
                const QueryOptions& options);
// The same on the calling thread alone, for work already shared out among threads.
template <class Out>
void trace_grid_here(const Snapshot& snapshot, const Camera& camera, const PixelGrid& grid, Out* out,
                     const QueryOptions& options);

}  // namespace rp
