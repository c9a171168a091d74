// rp_select_rect: the objects in the frustum of a screen rectangle (TOUCHING, ENCLOSED), or seen
// through its pixel centres (VISIBLE).
#pragma once

#include "query/camera.hpp"
#include "query/options.hpp"
#include "scene/scene.hpp"

#include <raypick/raypick.h>

#include <glm/vec3.hpp>

#include <vector>

namespace rp {

// The selected ids, ascending. Inputs are already validated, but for the size of a VISIBLE
// rectangle (throws rp::Error).
// The frustum of the rectangle [x0, x1] x [y0, y1] in world space, corners as Polytope takes
// them; without a far plane (or with one beyond everything) it is cut behind the whole scene.
// false where a corner's ray leaves the range raypick traces in.
bool rect_frustum(const Camera& camera, const Snapshot& snapshot, double x0, double y0, double x1, double y1,
                  glm::dvec3 corners[8]);

std::vector<rp_id> select_rect(const Scene& scene, const Camera& camera, const float rect[4], rp_select_mode mode,
                               const QueryOptions& options);

}  // namespace rp
