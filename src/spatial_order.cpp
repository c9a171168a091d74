#include "spatial_order.hpp"

#include "grid.hpp"

#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>

namespace rp {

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
  // Morton code above, index below: the keys are distinct, so a parallel sort gives the one order.
  std::vector<uint64_t> keyed(count);
  for (size_t i = 0; i < count; ++i) {
    uint32_t code = 0;
    for (int k = 0; k < 3; ++k)
      code |= morton_spread(grid_cell((points[3 * i + k] - lo[k]) * cells_per_unit[k], kCells), 10) << k;
    keyed[i] = uint64_t(code) << 32 | i;
  }
  context.run([&] { tbb::parallel_sort(keyed.begin(), keyed.end()); });
  std::vector<uint32_t> order(count);
  for (size_t i = 0; i < count; ++i) order[i] = static_cast<uint32_t>(keyed[i]);
  return order;
}

}  // namespace rp
