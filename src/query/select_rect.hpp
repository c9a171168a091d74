// rp_select_rect: the objects in the frustum of a screen rectangle (TOUCHING, ENCLOSED), or seen
// through its pixel centres (VISIBLE).
#pragma once

#include "query/camera.hpp"
#include "query/options.hpp"
#include "scene/scene.hpp"

#include <raypick/raypick.h>

#include <vector>

namespace rp {

// The selected ids, ascending. Inputs are already validated, but for the size of a VISIBLE
// rectangle (throws rp::Error).
std::vector<rp_id> select_rect(const Scene& scene, const Camera& camera, const float rect[4], rp_select_mode mode,
                               const QueryOptions& options);

}  // namespace rp
