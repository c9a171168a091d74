// The order world rays are traced in: sort keys that put rays which walk the same BVH nodes next
// to each other, and the test of whether a batch (or a packet) is coherent enough to gain from it.
#pragma once

#include "core/context.hpp"
#include "core/grid.hpp"
#include "core/ray.hpp"

#include <raypick/raypick.h>

#include <cstddef>
#include <cstdint>

namespace rp {

enum class RaySortKey {
  none,                // incoherent: traced one by one in input order, as sorting would not pay
  views,               // rays as cameras see them (below): keyed by view, then screen tile
  direction,           // from one eye, but too wide a fan for a view: keyed by direction
  eye_then_direction,  // from a few eyes, one fan too wide for a view: keyed by eye, then direction
};

// Rays seen as a camera sees its clicks: from one eye through a plane across `forward`
// (perspective), or along `forward` from a plane of origins (parallel), binned on that plane's
// grid of cells as clicks are on screen tiles, so that a packet's rays are as close as a tile's.
struct RayView {
  float right[3] = {}, up[3] = {}, forward[3] = {};
  bool parallel = false;
  float u0 = 0, v0 = 0, columns_per_unit = 0, rows_per_unit = 0;
  uint32_t columns = 1, rows = 1, first_key = 0;

  uint32_t key(const rp_ray& ray) const { return parallel ? parallel_key(ray) : perspective_key(ray); }
  // Both without branches, so that a loop of them is vector code. A ray behind the view's plane,
  // or not finite, takes the view's first cell.
  uint32_t perspective_key(const rp_ray& ray) const {
    const float depth = dot3(ray.direction, forward), inverse = 1.0f / depth;
    const uint32_t cell = cell_of(dot3(ray.direction, right) * inverse, dot3(ray.direction, up) * inverse);
    return first_key + (depth > 0.0f ? cell : 0u);
  }
  uint32_t parallel_key(const rp_ray& ray) const {
    return first_key + cell_of(dot3(ray.origin, right), dot3(ray.origin, up));
  }
  uint32_t cell_of(float u, float v) const {
    return grid_cell((v - v0) * rows_per_unit, rows) * columns + grid_cell((u - u0) * columns_per_unit, columns);
  }
  static float dot3(const float a[3], const float b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
};

struct RaySortPlan {
  static constexpr unsigned kMaxEyes = 8;
  RaySortKey key_kind = RaySortKey::none;
  float spread = 0;  // how far apart a coherent packet's origins may be, in every axis
  // The points rays start from (found in a sample), and how near a ray's origin must be.
  float eyes[kMaxEyes][3] = {};
  unsigned eye_count = 0;
  float eye_radius = 0;
  // views: one per eye, or one for parallel rays.
  RayView views[kMaxEyes];
  unsigned view_count = 0;
  uint32_t view_keys = 0;

  // The first eye within eye_radius of an origin; eye_count for none.
  unsigned eye_of(const float origin[3]) const;

  size_t key_count() const;
  // < key_count(); bad rays go anywhere. Inline for views, the keys of camera-like batches.
  uint32_t key(const rp_ray& ray) const {
    if (key_kind != RaySortKey::views) return key_by_direction(ray);
    if (view_count == 1) return views[0].key(ray);
    const unsigned eye = eye_of(ray.origin);
    return eye < view_count ? views[eye].key(ray) : view_keys;  // from no eye: a key of its own
  }
  uint32_t key_by_direction(const rp_ray& ray) const;
  // The keys of rays[0, count): as key() gives them, in straight vector code for a single view.
  void keys(const rp_ray* rays, size_t count, uint32_t* keys) const;
};

// Looks at the batch (its origins' extent, and a sample of its rays) to choose an order.
// scene_size is the diagonal of the scene's bounds.
RaySortPlan plan_ray_sort(Context& context, const rp_ray* rays, size_t n, float scene_size);

// Whether the valid lanes of a packet (valid[i] == -1; unit directions) point within about two
// degrees of each other and start within `spread` of each other: an incoherent packet is slower
// than its rays traced one by one.
bool packet_coherent(const Ray* rays, const int* valid, size_t n, float spread);

}  // namespace rp
