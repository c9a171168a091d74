// RP_SELECT_VISIBLE's set: the ids seen at a grid's pixel centres, with the parts of the screen
// that can show nothing new left untraced.
#pragma once

#include "query/camera.hpp"
#include "query/options.hpp"
#include "query/pixel_grid.hpp"
#include "scene/scene.hpp"

#include <raypick/raypick.h>

#include <vector>

namespace rp {

// Ascending, without RP_INVALID_ID: the set of ids rp_pick gives at the grid's centres.
std::vector<rp_id> visible_ids(const Scene& scene, const Camera& camera, const PixelGrid& grid,
                               const QueryOptions& options);

}  // namespace rp
