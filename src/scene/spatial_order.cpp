#include "scene/spatial_order.hpp"

#include "core/grid.hpp"

#include <tbb/blocked_range.h>

#include <algorithm>
#include <cmath>

namespace rp {

namespace {

// Sorts blocks of values on the context's threads, then merges neighbouring blocks in rounds; its
// tasks are handed over as handover.hpp says, which tbb::parallel_sort's cannot be.
void sort_in_parallel(Context& context, std::vector<uint64_t>& values) {
  const size_t n = values.size();
  const size_t blocks = std::max<size_t>(1, std::min<size_t>(context.thread_count(), n / 65536));
  const size_t block_size = (n + blocks - 1) / blocks;
  auto bound = [&](size_t b) { return values.begin() + std::min(n, b * block_size); };
  context.parallel_for(tbb::blocked_range<size_t>(0, blocks, 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t b = r.begin(); b < r.end(); ++b) std::sort(bound(b), bound(b + 1));
  });
  for (size_t width = 1; width < blocks; width *= 2) {
    const size_t merges = (blocks + 2 * width - 1) / (2 * width);
    context.parallel_for(tbb::blocked_range<size_t>(0, merges, 1), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t m = r.begin(); m < r.end(); ++m) {
        const size_t first = 2 * width * m;
        if (first + width < blocks)
          std::inplace_merge(bound(first), bound(first + width), bound(std::min(blocks, first + 2 * width)));
      }
    });
  }
}

}  // namespace

std::vector<uint32_t> spatial_order(Context& context, const float* points, size_t count) {
  constexpr uint32_t kCells = 1024;
  float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < count; ++i)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], points[3 * i + k]);
      hi[k] = std::max(hi[k], points[3 * i + k]);
    }
  float cells_per_unit[3];
  for (int k = 0; k < 3; ++k) {
    // Computed in double: the extent of finite floats may overflow a float.
    const double extent = double(hi[k]) - double(lo[k]);
    cells_per_unit[k] = extent > 0 ? static_cast<float>(kCells / extent) : 0.0f;
  }
  // Morton code above, index below: the keys are distinct, so any sort gives the one order.
  std::vector<uint64_t> keyed(count);
  for (size_t i = 0; i < count; ++i) {
    uint32_t code = 0;
    for (int k = 0; k < 3; ++k)
      code |= morton_spread(grid_cell((points[3 * i + k] - lo[k]) * cells_per_unit[k], kCells), 10) << k;
    keyed[i] = uint64_t(code) << 32 | i;
  }
  sort_in_parallel(context, keyed);
  std::vector<uint32_t> order(count);
  for (size_t i = 0; i < count; ++i) order[i] = static_cast<uint32_t>(keyed[i]);
  return order;
}

}  // namespace rp
