// Every eighth pixel of every eighth row is traced first: real centres, so what they see is in the
// set. Then the screen is cut, quadrant by quadrant, into blocks that carry the objects whose
// boxes reach into their frusta. A block whose objects are all in the set already is not traced:
// whatever its pixels see is known. A block with one object not yet in the set is traced a few
// rows at a time until a pixel sees it. Blocks with several are cut further, down to tiles that
// are traced whole.
// Exact: a pixel's object is always among its block's, as the boxes are widened past the float
// rounding of rays, instance transforms and Embree's tests, and every pixel not traced sees an
// object already in the set or nothing.
#include "query/visible_set.hpp"

#include "query/batch.hpp"
#include "query/frustum.hpp"
#include "query/select_rect.hpp"
#include "scene/object_bounds.hpp"

#include <glm/geometric.hpp>
#include <glm/vec4.hpp>
#include <tbb/blocked_range.h>

#include <algorithm>
#include <cmath>

namespace rp {

namespace {

// Blocks with several new objects are cut down to tiles of this side before they are traced whole.
constexpr size_t kTile = 32;
// A block with one new object is traced this many pixels first, then twice as many, until a pixel sees it.
constexpr size_t kProbePixels = 4096;
// With more objects than this per pixel the boxes would cost more than they save: every pixel is traced.
constexpr double kMaxObjectsPerPixel = 1.0 / 64;
// Boxes grow by this much of their coordinates' magnitude (and the eye's): far beyond float rounding.
constexpr double kSlack = 1e-5;
constexpr size_t kChunk = size_t(1) << 20;  // pixels traced at a time where nothing is culled
// The seeds' spacing: most of what is visible for a sixty-fourth of the rays.
constexpr size_t kSeedStep = 8;
// Tiles traced together, on the context's threads.
constexpr size_t kTilesPerFlush = 64;

struct Candidate {
  rp_id id;
  double lo[3], hi[3];
  double slack;  // how much wider the box is taken to be on every side
};

bool wanted(const QueryOptions& options, rp_id id, uint32_t mask) {
  if (options.mask != 0 && (mask & options.mask) == 0) return false;
  return options.ignore.empty() || !options.ignore.contains(id);
}

AabbPrim box_of(const float lo[3], const float hi[3]) {
  AabbPrim box;
  for (int k = 0; k < 3; ++k) box.min[k] = lo[k], box.max[k] = hi[k];
  return box;
}

// Every object a pick could report, with its box in traced (world) space, widened by kSlack of the
// largest coordinate magnitude of the box and the eye's.
std::vector<Candidate> candidates(const Snapshot& snapshot, const QueryOptions& options, double eye_magnitude) {
  std::vector<Candidate> out;
  const auto add = [&out, eye_magnitude](rp_id id, const Bounds& b) {
    if (!(b.lo[0] <= b.hi[0])) return;  // nothing traced
    Candidate c{id, {}, {}, 0.0};
    double magnitude = eye_magnitude;
    for (int k = 0; k < 3; ++k) {
      c.lo[k] = b.lo[k], c.hi[k] = b.hi[k];
      magnitude = std::max({magnitude, std::fabs(b.lo[k]), std::fabs(b.hi[k])});
    }
    c.slack = kSlack * magnitude;
    out.push_back(c);
  };
  const glm::dmat4 identity(1.0);
  if (snapshot.world) {
    const BlasContents& c = snapshot.world->contents;
    auto each = [&](const auto& set) {
      for (size_t i = 0; i < set.prims.size(); ++i) {
        if (!wanted(options, set.ids[i], set.masks.empty() ? kAllLayers : set.masks[i])) continue;
        Bounds b;
        add_bounds(b, set.prims[i], identity);
        add(set.ids[i], b);
      }
    };
    each(c.spheres), each(c.aabbs), each(c.obbs), each(c.capsules), each(c.cylinders), each(c.tapered_capsules),
        each(c.tapered_cylinders), each(c.custom);
    for (const MeshEntry& m : c.meshes) {
      if (!wanted(options, m.id, m.mask)) continue;
      Bounds b;  // the mesh's own box, kept as its vertices change
      add_bounds(b, box_of(m.data->lo, m.data->hi), identity);
      add(m.id, b);
    }
  }
  for (const Placement& p : snapshot.placements) {
    if (p.world_geometry || !wanted(options, p.id, p.mask)) continue;
    float lo[3], hi[3];
    p.blas->bounds(lo, hi);
    if (!(lo[0] <= hi[0])) continue;
    Bounds b;
    add_bounds(b, box_of(lo, hi), p.traced);
    add(p.id, b);
  }
  return out;
}

// Adds ids, in any order, to an ascending set of them.
void add_to_set(std::vector<rp_id>& set, std::vector<rp_id>& ids) {
  // Neighbouring pixels mostly see the same object: runs go first, before the sort.
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  std::vector<rp_id> merged;
  merged.reserve(set.size() + ids.size());
  std::set_union(set.begin(), set.end(), ids.begin(), ids.end(), std::back_inserter(merged));
  set.swap(merged);
}

// The set of what pixels saw, misses left out.
std::vector<rp_id> without_miss(std::vector<rp_id> set) {
  if (!set.empty() && set.back() == RP_INVALID_ID) set.pop_back();
  return set;
}

// Whether the widened box may reach into the frustum: outside only when wholly behind one plane.
bool may_touch(const glm::dvec4 planes[6], const Candidate& c) {
  for (int f = 0; f < 6; ++f) {
    const glm::dvec4& p = planes[f];
    double far_side = p.w;
    for (int k = 0; k < 3; ++k) far_side += p[k] * (p[k] >= 0.0 ? c.hi[k] + c.slack : c.lo[k] - c.slack);
    if (far_side < 0.0) return false;
  }
  return true;
}

// The search runs its quadrants on the calling thread (the engine's scheduler may not take tasks
// from within its own tasks); its tracing is shared out: a probe through trace_grid, and tiles a
// batch at a time, one task each.
class Search {
 public:
  Search(Context& context, const Snapshot& snapshot, const Camera& camera, const QueryOptions& options,
         std::vector<Candidate> objects)
      : context_(context), snapshot_(snapshot), camera_(camera), options_(options), objects_(std::move(objects)) {}

  std::vector<rp_id> run(const PixelGrid& grid) {
    // The seeds first, so that most blocks are skipped from the start.
    probe(PixelGrid{grid.first_column, grid.first_row, (grid.columns + kSeedStep - 1) / kSeedStep,
                    (grid.rows + kSeedStep - 1) / kSeedStep, double(kSeedStep)},
          false, RP_INVALID_ID);
    std::vector<uint32_t> all(objects_.size());
    for (uint32_t i = 0; i < all.size(); ++i) all[i] = i;
    block(grid, all);
    flush();
    return without_miss(std::move(seen_));
  }

 private:
  struct Tile {
    PixelGrid grid;
    std::vector<uint32_t> objects;
    std::vector<rp_id> ids;  // what its pixels see, once traced
  };

  bool is_seen(rp_id id) const { return std::binary_search(seen_.begin(), seen_.end(), id); }

  // The objects of `parent` whose boxes may reach into the frustum of the grid's pixels (half a
  // pixel beyond its outer centres on every side).
  std::vector<uint32_t> filter(const PixelGrid& grid, const std::vector<uint32_t>& parent, bool& ok) const {
    glm::dvec3 corners[8];
    ok = rect_frustum(camera_, snapshot_, grid.first_column, grid.first_row, grid.first_column + double(grid.columns),
                      grid.first_row + double(grid.rows), corners);
    std::vector<uint32_t> out;
    if (!ok) return out;
    const Polytope frustum(corners);
    for (uint32_t i : parent)
      if (may_touch(frustum.planes(), objects_[i])) out.push_back(i);
    return out;
  }

  // Traces the grid whole, or a part at a time (each twice the last) until a part's pixels see `one`.
  void probe(const PixelGrid& grid, bool until_one, rp_id one) {
    std::vector<rp_id> ids;
    size_t step = until_one ? std::max<size_t>(1, kProbePixels / grid.columns) : grid.rows;
    for (size_t row = 0; row < grid.rows; row += step, step *= 2) {
      const PixelGrid part = grid.rows_from(row, std::min(step, grid.rows - row));
      ids.resize(part.size());
      trace_grid(context_, snapshot_, camera_, part, ids.data(), options_);
      const bool found = until_one && std::find(ids.begin(), ids.end(), one) != ids.end();
      add_to_set(seen_, ids);
      if (found) return;
    }
  }

  // How many of the objects are not in the set yet (0, 1 or 2 for more), and the first of them.
  size_t unseen(const std::vector<uint32_t>& objects, rp_id& first) const {
    size_t count = 0;
    for (uint32_t i : objects) {
      const rp_id id = objects_[i].id;
      if (is_seen(id) || (count == 1 && id == first)) continue;
      if (++count == 1) first = id;
      if (count > 1) break;
    }
    return count;
  }

  void block(const PixelGrid& grid, const std::vector<uint32_t>& parent) {
    bool ok = true;
    std::vector<uint32_t> mine = filter(grid, parent, ok);
    if (!ok) return probe(grid, false, RP_INVALID_ID);
    rp_id first = RP_INVALID_ID;
    const size_t count = unseen(mine, first);
    if (count == 0) return;  // whatever its pixels see is in the set already
    if (count == 1) return probe(grid, true, first);
    if (grid.columns <= kTile && grid.rows <= kTile) {
      tiles_.push_back(Tile{grid, std::move(mine), {}});
      if (tiles_.size() == kTilesPerFlush) flush();
      return;
    }
    const size_t left = grid.columns > kTile ? grid.columns / 2 : grid.columns;
    const size_t top = grid.rows > kTile ? grid.rows / 2 : grid.rows;
    for (int q = 0; q < 4; ++q) {
      const size_t c0 = q & 1 ? left : 0, r0 = q & 2 ? top : 0;
      const size_t columns = q & 1 ? grid.columns - left : left, rows = q & 2 ? grid.rows - top : top;
      if (columns == 0 || rows == 0) continue;
      block(PixelGrid{grid.first_column + double(c0), grid.first_row + double(r0), columns, rows}, mine);
    }
  }

  // The waiting tiles that may still show something new, one task each; then their ids join the set.
  void flush() {
    std::vector<Tile*> left;
    for (Tile& t : tiles_) {
      rp_id first = RP_INVALID_ID;
      if (unseen(t.objects, first) > 0) left.push_back(&t);
    }
    context_.parallel_for(tbb::blocked_range<size_t>(0, left.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
      std::vector<rp_id> ids;
      for (size_t k = r.begin(); k < r.end(); ++k) {
        Tile& t = *left[k];
        ids.resize(t.grid.size());
        trace_grid_here(snapshot_, camera_, t.grid, ids.data(), options_);
        t.ids.assign(ids.begin(), std::unique(ids.begin(), ids.end()));
      }
    });
    std::vector<rp_id> ids;
    for (Tile* t : left) ids.insert(ids.end(), t->ids.begin(), t->ids.end());
    add_to_set(seen_, ids);
    tiles_.clear();
  }

  Context& context_;
  const Snapshot& snapshot_;
  const Camera& camera_;
  const QueryOptions& options_;
  std::vector<Candidate> objects_;
  std::vector<rp_id> seen_;  // ascending
  std::vector<Tile> tiles_;
};

}  // namespace

std::vector<rp_id> visible_ids(const Scene& scene, const Camera& camera, const PixelGrid& grid,
                               const QueryOptions& options) {
  std::vector<rp_id> seen;
  auto every_pixel = [&] {
    const size_t rows_per_chunk = std::max<size_t>(1, kChunk / grid.columns);
    std::vector<rp_id> ids;
    for (size_t row = 0; row < grid.rows; row += rows_per_chunk) {
      const PixelGrid part = grid.rows_from(row, std::min(rows_per_chunk, grid.rows - row));
      ids.resize(part.size());
      pick_grid(scene, camera, part, ids.data(), options);
      add_to_set(seen, ids);
    }
    return without_miss(std::move(seen));
  };
  if (grid.size() == 0) return seen;
  {
    const QueryState state = scene.begin_query();
    const Snapshot* snapshot = state.snapshot.get();
    report_origin(options, snapshot);
    if (!snapshot || !snapshot->top) return seen;
    // Points and lines reach by pixels, not boxes; under a moved origin the boxes' space is not the rays'.
    if (!snapshot->has_wires() && snapshot->origin == glm::dvec3(0.0) && !(options.pick_radius > 0.0f)) {
      double eye[3], direction[3], tfar;
      double eye_magnitude = 0.0;
      if (camera.ray_in_double(grid.x(0), grid.y(0), eye, direction, tfar))
        for (int k = 0; k < 3; ++k) eye_magnitude = std::max(eye_magnitude, std::fabs(eye[k]));
      std::vector<Candidate> objects = candidates(*snapshot, options, eye_magnitude);
      if (double(objects.size()) <= kMaxObjectsPerPixel * double(grid.size()))
        return Search(scene.context(), *snapshot, camera, options, std::move(objects)).run(grid);
    }
  }  // the query's share of the scene is let go before the general path takes its own
  return every_pixel();
}

}  // namespace rp
