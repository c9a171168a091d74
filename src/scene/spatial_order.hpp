// The order a BLAS stores its shapes in: neighbours in space next to each other in memory.
#pragma once

#include "core/context.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace rp {

// The indices of `count` points (x, y, z each, finite) in Morton order of a 1024^3 grid over their
// bounds, ties in index order, sorted on the context's threads. Shapes stored so, in whatever order
// they were added, are read from fewer cache lines by a coherent packet's intersect callbacks.
std::vector<uint32_t> spatial_order(Context& context, const float* points, size_t count);

}  // namespace rp
