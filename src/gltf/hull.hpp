// The convex hull of a collider mesh's vertices (KHR_physics_rigid_bodies convexHull,
// OMI_physics_shape convex), as triangles over those same vertices.
#pragma once

#include <cstdint>
#include <vector>

namespace rp {

// Triangles (3 indices into xyz's points each) wound outward, covering the hull of the points
// xyz holds (x, y, z each); empty when the points span no volume (flat, a line, one point).
std::vector<uint32_t> convex_hull(const std::vector<double>& xyz);

}  // namespace rp
