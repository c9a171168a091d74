// Square tiles of the viewport: the sort key of clicks, so that a packet's rays are neighbours
// and walk the same BVH nodes.
#pragma once

#include "core/grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace rp {

struct ScreenTiles {
  static constexpr double kPixels = 6;  // tile side; see bench/PERFORMANCE.md
  float x0, y0, inverse_size;
  uint32_t columns, rows;

  // At most 2^16 tiles, so that the counting sort's buckets stay small for huge viewports.
  explicit ScreenTiles(const float* viewport, double size = kPixels) {
    constexpr double kMaxTiles = 1 << 16;
    const double area = double(viewport[2]) * viewport[3];
    if (area / (size * size) > kMaxTiles) size = std::ceil(std::sqrt(area / kMaxTiles));
    x0 = viewport[0];
    y0 = viewport[1];
    inverse_size = static_cast<float>(1.0 / size);
    columns = static_cast<uint32_t>(std::max(1.0, std::ceil(viewport[2] / size)));
    rows = static_cast<uint32_t>(std::max(1.0, std::ceil(viewport[3] / size)));
  }

  // Row-major; clicks outside the viewport go to the nearest edge tile.
  uint32_t tile(float x, float y) const {
    return grid_cell((y - y0) * inverse_size, rows) * columns + grid_cell((x - x0) * inverse_size, columns);
  }
  uint32_t count() const { return columns * rows; }
};

}  // namespace rp
