// The batch engine: clicks or world rays -> Embree -> one rp_hit per query, in input order.
#pragma once

#include "camera.hpp"
#include "scene.hpp"

#include <raypick/raypick.h>

namespace rp {

// Hits beyond max_distance (0 = no limit) are misses. Inputs are already validated by the caller.
void pick(const Scene& scene, const Camera& camera, const float* xy, size_t count, rp_hit* hits, float max_distance);
// Large batches of coherent world rays (from one eye, or nearly parallel) are sorted and traced in
// packets like clicks; others one by one.
void intersect(const Scene& scene, const rp_ray* rays, size_t count, rp_hit* hits, float max_distance);

}  // namespace rp
