// rp_closest_points: for each point, the nearest point of any object, through Embree's point
// query for the surfaces and the box trees of points and lines.
#pragma once

#include "query/options.hpp"
#include "scene/scene.hpp"

#include <raypick/raypick.h>

namespace rp {

// points: xyz each, relative to the scene's origin like rays; max_distance > 0 (INFINITY: none).
void closest_points(const Scene& scene, const float* points, size_t count, float max_distance, rp_hit* hits,
                    const QueryOptions& options);

}  // namespace rp
