// What raypick is measured against, in the same run: the loop an engine writes by hand, and the
// tutorial's brute force.
#pragma once

#include <raypick/raypick.h>

#include <embree3/rtcore.h>

#include <vector>

namespace bench {

// Clicks in input order on one thread, each unprojected in float with GLM as the tutorial does
// and traced with one rtcIntersect1 on `scene`; hits written as raypick writes them. `ids` maps
// (geometry, primitive) to the caller's id like raypick's registry.
struct NaiveTarget {
  RTCScene scene;
  const void* snapshot;  // rp::Snapshot, for the id lookup
};
void naive_pick(const NaiveTarget& target, const rp_camera& camera, const float* xy, size_t count, rp_hit* hits);
// World rays in input order on one thread, each normalised and traced with one rtcIntersect1.
void naive_intersect(const NaiveTarget& target, const rp_ray* rays, size_t count, rp_hit* hits);

// Tests every sphere with the textbook float formula (b^2 - c, nearest positive root), as the
// tutorial does; only the id and distance are written.
void brute_force_spheres(const std::vector<rp_sphere>& spheres, const rp_camera& camera, const float* xy,
                         size_t count, rp_hit* hits);

}  // namespace bench
