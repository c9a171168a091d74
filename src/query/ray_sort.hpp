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
  direction,           // origins close together (rays from one eye): keyed by direction
  origin,              // nearly parallel rays from spread origins: keyed by origin
  eye_then_direction,  // rays from a few points apart (several cameras): keyed by point, then direction
};

struct RaySortPlan {
  static constexpr unsigned kMaxEyes = 8;
  RaySortKey key_kind = RaySortKey::none;
  float lo[3] = {0, 0, 0}, cells_per_unit[3] = {0, 0, 0};  // the origins' grid, for origin keys
  float spread = 0;  // how far apart a coherent packet's origins may be, in every axis
  // eye_then_direction: the points rays start from (found in a sample), and how near a ray's origin must be.
  float eyes[kMaxEyes][3] = {};
  unsigned eye_count = 0;
  float eye_radius = 0;

  // The first eye within eye_radius of an origin; eye_count for none.
  unsigned eye_of(const float origin[3]) const;

  size_t key_count() const;
  uint32_t key(const rp_ray& ray) const;  // < key_count(); bad rays go anywhere
};

// Looks at the batch (its origins' extent, and a sample of its rays) to choose an order.
// scene_size is the diagonal of the scene's bounds.
RaySortPlan plan_ray_sort(Context& context, const rp_ray* rays, size_t n, float scene_size);

// Whether the valid lanes of a packet (valid[i] == -1; unit directions) point within about two
// degrees of each other and start within `spread` of each other: an incoherent packet is slower
// than its rays traced one by one.
bool packet_coherent(const Ray* rays, const int* valid, size_t n, float spread);

}  // namespace rp
