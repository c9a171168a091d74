// Where clicks' rays meet a plane: the ground under a drag, no scene needed.
#pragma once

#include "query/camera.hpp"

#include <cstddef>
#include <cstdint>

namespace rp {

// plane is a x + b y + c z + d = 0, finite, with a non-zero normal (checked by the caller). For
// click i, points[3i..3i+2] is the point and flags[i] (when flags is not null) 0, RP_PLANE_MISS or
// RP_HIT_INVALID_INPUT, the point NaN for both.
void pick_plane(const Camera& camera, const double plane[4], const float* xy, size_t count, float* points,
                uint32_t* flags);

}  // namespace rp
