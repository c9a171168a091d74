#include "query/ray_sort.hpp"

#include "core/compiler.hpp"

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
// A view's cells hold about 4 rays, and all views together have at most as many cells as a screen
// has tiles (so 16 rays a cell for 1M): a smaller batch's cells stay as tight as its clicks' 6-pixel
// tiles, which do not grow when there are fewer clicks.
constexpr double kRaysPerCell = 4;
constexpr double kMaxViewKeys = 1 << 16;
// A view's sampled rays all lie within 75 degrees of its forward; a wider fan is keyed by direction.
constexpr float kViewCosine = 0.26f;
// The coarse grids that a sample of the batch is counted on to judge its coherence.
constexpr uint32_t kCoarseDirectionCells = 16;
constexpr size_t kCoarseDirectionCount = 6 * kCoarseDirectionCells * kCoarseDirectionCells;
// eye_then_direction: each eye's directions binned finer than the coarse grid and coarser than
// direction keys (one camera of several has fewer rays; 96 keeps the key space near theirs).
constexpr uint32_t kEyeDirectionCells = 96;
constexpr size_t kEyeDirectionCount = 6 * kEyeDirectionCells * kEyeDirectionCells;
constexpr size_t kSample = 4096;
// Smaller batches are not sorted by view (the sample of pairs is sized for them), nor by direction
// below kMinSortedByDirection: that key space is large (393k cells), and below it sorting did not
// pay (bench/PERFORMANCE.md). A view's keys grow with the batch, as a screen's tiles serve clicks.
constexpr size_t kMinSorted = 2 * kSample;
constexpr size_t kMinSortedByDirection = size_t(1) << 18;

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
  if (key_kind == RaySortKey::views) return size_t(view_keys) + 1;
  if (key_kind == RaySortKey::direction) return 6 * kDirectionCells * kDirectionCells;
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

uint32_t RaySortPlan::key_by_direction(const rp_ray& ray) const {
  if (key_kind == RaySortKey::direction) return direction_cell(ray.direction, kDirectionCells);
  if (key_kind == RaySortKey::eye_then_direction)
    return eye_of(ray.origin) * uint32_t(kEyeDirectionCount) + direction_cell(ray.direction, kEyeDirectionCells);
  return 0;
}

namespace {

RAYPICK_TARGET_CLONES void perspective_keys(const RayView& view, const rp_ray* rays, size_t count, uint32_t* keys) {
  const RayView w = view;  // in registers, not reloaded through the reference
  for (size_t i = 0; i < count; ++i) keys[i] = w.perspective_key(rays[i]);
}

RAYPICK_TARGET_CLONES void parallel_keys(const RayView& view, const rp_ray* rays, size_t count, uint32_t* keys) {
  const RayView w = view;
  for (size_t i = 0; i < count; ++i) keys[i] = w.parallel_key(rays[i]);
}

}  // namespace

void RaySortPlan::keys(const rp_ray* rays, size_t count, uint32_t* out) const {
  if (key_kind == RaySortKey::views && view_count == 1) {
    if (views[0].parallel)
      parallel_keys(views[0], rays, count, out);
    else
      perspective_keys(views[0], rays, count, out);
    return;
  }
  for (size_t i = 0; i < count; ++i) out[i] = key(rays[i]);
}

namespace {

// Whether a ray of the batch is one plan_ray_sort samples (the sample is every step-th ray).
bool sampled_ray(const rp_ray& r) { return traceable_origin(r.origin) && finite3(r.direction); }

// The view of the sampled rays that `belongs` accepts, with cells for their share of the batch
// numbered from first_key; false if their fan is too wide.
template <class Belongs>
bool make_view(const rp_ray* rays, size_t n, size_t step, bool parallel, const Belongs& belongs, uint32_t first_key,
               RayView& view) {
  double sum[3] = {0, 0, 0};
  size_t members = 0, sampled = 0;
  for (size_t i = 0; i < n; i += step) {
    const rp_ray& r = rays[i];
    if (!sampled_ray(r)) continue;
    ++sampled;
    if (!belongs(r)) continue;
    const double length = std::sqrt(double(r.direction[0]) * r.direction[0] + double(r.direction[1]) * r.direction[1] +
                                    double(r.direction[2]) * r.direction[2]);
    if (!(length > 0.0)) continue;
    for (int k = 0; k < 3; ++k) sum[k] += r.direction[k] / length;
    ++members;
  }
  const double sum_length = std::sqrt(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]);
  if (members == 0 || !(sum_length > 0.0)) return false;
  for (int k = 0; k < 3; ++k) view.forward[k] = float(sum[k] / sum_length);
  // right: across forward, from the axis least along it; up completes the frame.
  const float* f = view.forward;
  const int least = std::fabs(f[0]) <= std::fabs(f[1]) && std::fabs(f[0]) <= std::fabs(f[2]) ? 0
                    : std::fabs(f[1]) <= std::fabs(f[2])                                    ? 1
                                                                                            : 2;
  float axis[3] = {0, 0, 0};
  axis[least] = 1.0f;
  float right[3] = {f[1] * axis[2] - f[2] * axis[1], f[2] * axis[0] - f[0] * axis[2], f[0] * axis[1] - f[1] * axis[0]};
  const float right_length = std::sqrt(RayView::dot3(right, right));
  for (int k = 0; k < 3; ++k) view.right[k] = right[k] / right_length;
  const float* r = view.right;
  view.up[0] = r[1] * f[2] - r[2] * f[1];
  view.up[1] = r[2] * f[0] - r[0] * f[2];
  view.up[2] = r[0] * f[1] - r[1] * f[0];
  view.parallel = parallel;

  float u_lo = INFINITY, u_hi = -INFINITY, v_lo = INFINITY, v_hi = -INFINITY;
  for (size_t i = 0; i < n; i += step) {
    const rp_ray& ray = rays[i];
    if (!sampled_ray(ray) || !belongs(ray)) continue;
    const float depth = RayView::dot3(ray.direction, f);
    if (!(depth >= kViewCosine * std::sqrt(RayView::dot3(ray.direction, ray.direction)))) return false;
    const float* at = parallel ? ray.origin : ray.direction;
    const float scale = parallel ? 1.0f : 1.0f / depth;
    const float u = RayView::dot3(at, view.right) * scale, v = RayView::dot3(at, view.up) * scale;
    u_lo = std::min(u_lo, u), u_hi = std::max(u_hi, u);
    v_lo = std::min(v_lo, v), v_hi = std::max(v_hi, v);
  }
  if (!(u_hi - u_lo < INFINITY) || !(v_hi - v_lo < INFINITY)) return false;
  const double share = double(members) / double(sampled);
  const double cells = std::clamp(share * double(n) / kRaysPerCell, 1.0, std::max(1.0, share * kMaxViewKeys));
  const double width = double(u_hi) - u_lo, height = double(v_hi) - v_lo;
  double columns = 1;
  if (width > 0.0 && height > 0.0)
    columns = std::clamp(std::round(std::sqrt(cells * width / height)), 1.0, cells);
  else if (width > 0.0)
    columns = cells;
  view.columns = uint32_t(columns);
  view.rows = std::max<uint32_t>(1, uint32_t(cells / columns));
  view.u0 = u_lo;
  view.v0 = v_lo;
  view.columns_per_unit = width > 0.0 ? float(double(view.columns) / width) : 0.0f;
  view.rows_per_unit = height > 0.0 ? float(double(view.rows) / height) : 0.0f;
  view.first_key = first_key;
  return true;
}

}  // namespace

// Coherent enough to sort: rays from one eye (origins close together), nearly parallel rays (a
// sample within four coarse direction cells) or rays from at most kMaxEyes points (several
// cameras' rays in one batch: every sampled origin within 1% of the batch's extent of one of
// them), each eye's fan within 75 degrees of its mean: sorted by view. Wider fans, in large
// batches with many rays to each direction (a coarse cell spans about six degrees), by direction.
// Anything else, random rays above all, is traced in input order.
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
  // Eye and direction cell together, on the stack (no allocation per batch): with n >= 2 kSample,
  // the sample has at most n / (n / kSample - 1) + 1 <= 2 kSample + 1 rays.
  std::array<uint32_t, 2 * kSample + 1> pairs;
  size_t sampled = 0;
  bool few_eyes = true;
  const size_t step = std::max<size_t>(1, n / kSample);
  for (size_t i = 0; i < n; i += step) {
    const rp_ray& r = rays[i];
    if (!sampled_ray(r)) continue;
    const uint32_t direction = direction_cell(r.direction, kCoarseDirectionCells);
    directions.set(direction);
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
  const auto any = [](const rp_ray&) { return true; };
  const auto one_view = [&](bool parallel) {
    if (!make_view(rays, n, step, parallel, any, 0, plan.views[0])) return false;
    plan.view_count = 1;
    plan.view_keys = plan.views[0].columns * plan.views[0].rows;
    return true;
  };
  const bool by_direction = n >= kMinSortedByDirection;
  if (widest <= 0.01f * scene_size || widest == 0.0f) {
    if (one_view(false))
      plan.key_kind = RaySortKey::views;
    else if (by_direction && double(n) / direction_cells >= 1000.0)
      plan.key_kind = RaySortKey::direction;
  } else if (direction_cells <= 4) {
    if (one_view(true)) plan.key_kind = RaySortKey::views;
  } else if (few_eyes) {
    plan.key_kind = RaySortKey::views;
    for (unsigned eye = 0; eye < plan.eye_count; ++eye) {
      const auto from_eye = [&plan, eye](const rp_ray& r) { return plan.eye_of(r.origin) == eye; };
      if (!make_view(rays, n, step, false, from_eye, plan.view_keys, plan.views[eye])) {
        const bool dense = double(n) / double(std::max<size_t>(eye_directions, 1)) >= 1000.0;
        plan.key_kind = by_direction && dense ? RaySortKey::eye_then_direction : RaySortKey::none;
        break;
      }
      plan.view_keys += plan.views[eye].columns * plan.views[eye].rows;
    }
    plan.view_count = plan.key_kind == RaySortKey::views ? plan.eye_count : 0;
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
