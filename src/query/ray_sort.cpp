#include "query/ray_sort.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <bitset>
#include <cmath>

namespace rp {

namespace {

// Directions are binned on the faces of a cube, kDirectionCells to a face's edge: rays from one
// camera then sort much as their clicks would (about 80 rays to a cell for 1M clicks at 60 degrees).
constexpr uint32_t kDirectionCells = 256;
// Origins on a grid of kOriginCells to an axis over the batch's origins, in Morton order.
constexpr uint32_t kOriginCells = 64;
// The coarse grids that a sample of the batch is counted on to judge its coherence.
constexpr uint32_t kCoarseDirectionCells = 16, kCoarseOriginCells = 16;
constexpr size_t kCoarseDirectionCount = 6 * kCoarseDirectionCells * kCoarseDirectionCells;
// eye_then_direction: each eye's directions binned finer than the coarse grid and coarser than
// direction keys (one camera of several has fewer rays; 96 keeps the key space near theirs).
constexpr uint32_t kEyeDirectionCells = 96;
constexpr size_t kEyeDirectionCount = 6 * kEyeDirectionCells * kEyeDirectionCells;
constexpr size_t kSample = 4096;
// Smaller batches are not sorted: the key space is large (393k direction cells), and below this
// sorting did not pay (bench/PERFORMANCE.md).
constexpr size_t kMinSorted = size_t(1) << 18;
static_assert(kMinSorted >= 2 * kSample, "the sample of pairs is sized for batches this large");

bool finite3(const float v[3]) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

// Cube face and cell of a direction; 0 for a zero or non-finite one.
uint32_t direction_cell(const float d[3], uint32_t cells) {
  const float ax = std::fabs(d[0]), ay = std::fabs(d[1]), az = std::fabs(d[2]);
  uint32_t face;
  float major, u, v;
  if (ax >= ay && ax >= az) {
    face = d[0] < 0.0f;
    major = ax, u = d[1], v = d[2];
  } else if (ay >= az) {
    face = 2 + (d[1] < 0.0f);
    major = ay, u = d[0], v = d[2];
  } else {
    face = 4 + (d[2] < 0.0f);
    major = az, u = d[0], v = d[1];
  }
  if (!(major > 0.0f) || !(major < INFINITY)) return 0;
  const float scale = 0.5f * float(cells) / major, half = 0.5f * float(cells);
  return (face * cells + grid_cell(u * scale + half, cells)) * cells + grid_cell(v * scale + half, cells);
}

struct Extent {
  float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
};

Extent origin_extent(Context& context, const rp_ray* rays, size_t n) {
  return context.parallel_reduce(
      tbb::blocked_range<size_t>(0, n, 65536), Extent{},
      [&](const tbb::blocked_range<size_t>& r, Extent e) {
        for (size_t i = r.begin(); i < r.end(); ++i) {
          if (!traceable_origin(rays[i].origin)) continue;  // invalid: it goes anywhere
          for (int k = 0; k < 3; ++k) {
            e.lo[k] = std::min(e.lo[k], rays[i].origin[k]);
            e.hi[k] = std::max(e.hi[k], rays[i].origin[k]);
          }
        }
        return e;
      },
      [](Extent a, const Extent& b) {
        for (int k = 0; k < 3; ++k) {
          a.lo[k] = std::min(a.lo[k], b.lo[k]);
          a.hi[k] = std::max(a.hi[k], b.hi[k]);
        }
        return a;
      });
}

}  // namespace

size_t RaySortPlan::key_count() const {
  if (key_kind == RaySortKey::direction) return 6 * kDirectionCells * kDirectionCells;
  if (key_kind == RaySortKey::origin) return size_t(kOriginCells) * kOriginCells * kOriginCells;
  if (key_kind == RaySortKey::eye_then_direction) return (kMaxEyes + 1) * kEyeDirectionCount;
  return 1;
}

unsigned RaySortPlan::eye_of(const float origin[3]) const {
  for (unsigned e = 0; e < eye_count; ++e)
    if (std::fabs(origin[0] - eyes[e][0]) <= eye_radius && std::fabs(origin[1] - eyes[e][1]) <= eye_radius &&
        std::fabs(origin[2] - eyes[e][2]) <= eye_radius)
      return e;
  return eye_count;  // also for NaN
}

uint32_t RaySortPlan::key(const rp_ray& ray) const {
  if (key_kind == RaySortKey::direction) return direction_cell(ray.direction, kDirectionCells);
  if (key_kind == RaySortKey::eye_then_direction)
    return eye_of(ray.origin) * uint32_t(kEyeDirectionCount) + direction_cell(ray.direction, kEyeDirectionCells);
  if (key_kind != RaySortKey::origin) return 0;
  uint32_t key = 0;
  for (int k = 0; k < 3; ++k)
    key |= morton_spread(grid_cell((ray.origin[k] - lo[k]) * cells_per_unit[k], kOriginCells), 6) << k;
  return key;
}

// Coherent enough to sort: a large batch and, with origins close together, many rays to each
// direction (a coarse cell spans about six degrees; 1M camera rays at 60 degrees put about 12k in
// each); with origins apart, nearly parallel rays (a sample within four coarse direction cells)
// and many to each region of origins; or rays from at most kMaxEyes points (several cameras'
// rays in one batch: every sampled origin within 1% of the batch's extent of one of them) and
// many to each point and direction. Anything else, random rays above all, is traced in input order.
RaySortPlan plan_ray_sort(Context& context, const rp_ray* rays, size_t n, float scene_size) {
  RaySortPlan plan;
  if (n < kMinSorted) return plan;
  const Extent extent = origin_extent(context, rays, n);
  float widest = 0.0f;
  for (int k = 0; k < 3; ++k)
    if (extent.hi[k] >= extent.lo[k]) widest = std::max(widest, extent.hi[k] - extent.lo[k]);
  if (!(widest < INFINITY)) return plan;
  plan.spread = 0.05f * widest;
  plan.eye_radius = 0.01f * widest;

  std::bitset<kCoarseDirectionCount> directions;
  std::bitset<kCoarseOriginCells * kCoarseOriginCells * kCoarseOriginCells> origins;
  // Eye and direction cell together, on the stack (no allocation per batch): with n >= 2 kSample,
  // the sample has at most n / (n / kSample - 1) + 1 <= 2 kSample + 1 rays.
  std::array<uint32_t, 2 * kSample + 1> pairs;
  size_t sampled = 0;
  bool few_eyes = true;
  const size_t step = std::max<size_t>(1, n / kSample);
  for (size_t i = 0; i < n; i += step) {
    const rp_ray& r = rays[i];
    if (!traceable_origin(r.origin) || !finite3(r.direction)) continue;
    const uint32_t direction = direction_cell(r.direction, kCoarseDirectionCells);
    directions.set(direction);
    uint32_t cell = 0;
    for (int k = 0; k < 3; ++k) {
      const float size = extent.hi[k] - extent.lo[k];
      const float at = size > 0.0f ? (r.origin[k] - extent.lo[k]) / size * float(kCoarseOriginCells) : 0.0f;
      cell = cell * kCoarseOriginCells + grid_cell(at, kCoarseOriginCells);
    }
    origins.set(cell);
    unsigned eye = plan.eye_of(r.origin);
    if (eye == plan.eye_count) {
      if (plan.eye_count == RaySortPlan::kMaxEyes) {
        few_eyes = false;
        continue;
      }
      for (int k = 0; k < 3; ++k) plan.eyes[eye][k] = r.origin[k];
      ++plan.eye_count;
    }
    pairs[sampled++] = eye * uint32_t(kCoarseDirectionCount) + direction;
  }
  std::sort(pairs.begin(), pairs.begin() + sampled);
  const size_t eye_directions = size_t(std::unique(pairs.begin(), pairs.begin() + sampled) - pairs.begin());
  const double direction_cells = double(std::max<size_t>(directions.count(), 1));
  const double origin_cells = double(std::max<size_t>(origins.count(), 1));
  if (widest <= 0.01f * scene_size || widest == 0.0f) {
    if (double(n) / direction_cells >= 1000.0) plan.key_kind = RaySortKey::direction;
  } else if (direction_cells <= 4 && double(n) / origin_cells >= 1024.0) {
    plan.key_kind = RaySortKey::origin;
    for (int k = 0; k < 3; ++k) {
      const float size = extent.hi[k] - extent.lo[k];
      plan.lo[k] = extent.lo[k];
      plan.cells_per_unit[k] = size > 0.0f ? float(kOriginCells) / size : 0.0f;
    }
  } else if (few_eyes && double(n) / double(std::max<size_t>(eye_directions, 1)) >= 1000.0) {
    plan.key_kind = RaySortKey::eye_then_direction;
  }
  return plan;
}

bool packet_coherent(const Ray* rays, const int* valid, size_t n, float spread) {
  constexpr float kCosTwoDegrees = 0.99939f;
  size_t first = 0;
  while (first < n && !valid[first]) ++first;
  for (size_t lane = first + 1; lane < n; ++lane) {
    if (!valid[lane]) continue;
    const Ray& a = rays[first];
    const Ray& b = rays[lane];
    const float cosine =
        a.direction[0] * b.direction[0] + a.direction[1] * b.direction[1] + a.direction[2] * b.direction[2];
    if (!(cosine >= kCosTwoDegrees)) return false;
    for (int k = 0; k < 3; ++k)
      if (!(std::fabs(a.origin[k] - b.origin[k]) <= spread)) return false;
  }
  return true;
}

}  // namespace rp
