// The batch engine: clicks or rays -> Embree -> one rp_hit per query, in input order.
#pragma once

#include "camera.hpp"
#include "scene.hpp"

#include <raypick/raypick.h>

namespace rp {

// hits beyond max_distance (0 = no limit) are misses. Inputs are already validated by the caller.
void pick(const Scene& scene, const Camera& camera, const float* xy, size_t count, rp_hit* hits,
          float max_distance);
void intersect(const Scene& scene, const rp_ray* rays, size_t count, rp_hit* hits, float max_distance);

}  // namespace rp
