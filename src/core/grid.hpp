// Cells of a regular grid, and their Morton order: what the sorts of clicks, world rays and shapes
// key on.
#pragma once

#include <cstdint>

namespace rp {

// The cell of [0, count) that a grid coordinate falls in, clamped to the grid; NaN goes to cell 0
// (a bad query goes anywhere: it is not traced). Click tiles, world-ray cells and shape cells alike.
// Written as selects, so that a loop of them can be vector code.
inline uint32_t grid_cell(float value, uint32_t count) {
  const float inside = value >= 0.0f ? value : 0.0f;  // NaN too
  return inside < float(count) ? static_cast<uint32_t>(inside) : count - 1;
}

// The low `bits` bits of x moved to every third bit: OR three of them, shifted by 0, 1 and 2, for a
// cell's Morton code (bits at most 10).
inline uint32_t morton_spread(uint32_t x, int bits) {
  uint32_t r = 0;
  for (int b = 0; b < bits; ++b) r |= ((x >> b) & 1u) << (3 * b);
  return r;
}

}  // namespace rp
