#include "scene/wires.hpp"

#include "core/validate.hpp"
#include "scene/blas.hpp"
#include "scene/spatial_order.hpp"

#include <algorithm>
#include <cstring>
#include <limits>

namespace rp {

namespace {

std::string count_text(size_t n) { return show(static_cast<unsigned long long>(n)); }

}  // namespace

void check_wire_radii(float pixel_radius, float world_radius, const char* prefix) {
  const std::string what(prefix);
  if (!std::isfinite(pixel_radius) || pixel_radius < 0.0f || pixel_radius > kMaxPixelRadius)
    fail(RP_ERROR_INVALID_ARGUMENT, what + "pixel_radius is " + show(pixel_radius) + "; it must be in [0, 64]");
  if (!std::isfinite(world_radius) || world_radius < 0.0f)
    fail(RP_ERROR_INVALID_ARGUMENT, what + "world_radius is " + show(world_radius) + "; it must be finite and >= 0");
  if (pixel_radius == 0.0f && world_radius == 0.0f)
    fail(RP_ERROR_INVALID_ARGUMENT, what + "pixel_radius and world_radius are both 0; nothing could hit it");
  if (!in_range(-double(world_radius), world_radius))
    fail(RP_ERROR_INVALID_ARGUMENT, what + "world_radius is " + show(world_radius) + "; it must be within " +
                                        kMaxCoordinateText);
}

namespace {

// Copies `count` positions at `stride` bytes, each finite and in range, into data.
void copy_positions(MeshData& data, const float* positions, size_t count, size_t stride_given, const char* name) {
  const std::string what(name);
  const size_t stride = stride_given ? stride_given : 3 * sizeof(float);
  if (stride < 3 * sizeof(float) || stride % 4 != 0)
    fail(RP_ERROR_INVALID_ARGUMENT, what + ".stride is " + count_text(stride) +
                                        "; it must be 0 (packed) or a multiple of 4 that is >= 12");
  if (count > 0 && !positions)
    fail(RP_ERROR_INVALID_ARGUMENT, what + ".positions is NULL but the count is " + count_text(count));
  if (count > std::numeric_limits<uint32_t>::max())
    fail(RP_ERROR_INVALID_ARGUMENT,
         what + " holds " + count_text(count) + " positions; at most 4294967295 fit in one object");
  if (count > 0 && (count - 1) > (std::numeric_limits<size_t>::max() - 12) / stride)
    fail(RP_ERROR_INVALID_ARGUMENT, what + ".stride is " + count_text(stride) + " with " + count_text(count) +
                                        " positions; they would span more bytes than memory has");
  data.vertex_count = count;
  data.vertices.resize(3 * count + 1, 0.0f);
  const unsigned char* source = reinterpret_cast<const unsigned char*>(positions);
  for (size_t v = 0; v < count; ++v) {
    float xyz[3];
    std::memcpy(xyz, source + v * stride, sizeof xyz);  // the caller's stride may leave them unaligned
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(xyz[k]))
        fail(RP_ERROR_INVALID_ARGUMENT, what + ".positions[" + std::to_string(v) + "][" + std::to_string(k) +
                                            "] is " + show(xyz[k]) + "; every position must be finite");
      data.vertices[3 * v + k] = xyz[k];
    }
  }
  find_bounds(data, what + ".positions");
  // With its radius, the object must still lie in range.
  for (int k = 0; k < 3; ++k)
    if (count > 0 && !in_range(double(data.lo[k]) - data.world_radius, double(data.hi[k]) + data.world_radius))
      fail_out_of_range(double(data.lo[k]) - data.world_radius, double(data.hi[k]) + data.world_radius, k,
                        what + " with its world_radius");
}

}  // namespace

MeshData make_points_data(const rp_points& points, const std::shared_ptr<MemoryBudget>& budget) {
  check_wire_radii(points.pixel_radius, points.world_radius, "points.");
  MeshData data;
  data.kind = MeshKind::points;
  data.pixel_radius = points.pixel_radius;
  data.world_radius = points.world_radius;
  if (points.count > (std::numeric_limits<size_t>::max() / 4) / sizeof(float))
    fail(RP_ERROR_INVALID_ARGUMENT, "points.count is " + count_text(points.count) + "; that is too large");
  data.charge = MemoryCharge(budget, wire_bytes(points.count, 0), "the points");
  copy_positions(data, points.positions, points.count, points.stride, "points");
  data.wire_count = points.count;
  return data;
}

MeshData make_lines_data(const rp_lines& lines, const std::shared_ptr<MemoryBudget>& budget) {
  check_wire_radii(lines.pixel_radius, lines.world_radius, "lines.");
  if (lines.strip > 1)
    fail(RP_ERROR_INVALID_ARGUMENT, "lines.strip is " + std::to_string(lines.strip) + "; it must be 0 or 1");
  if (lines.indices && lines.index_count > std::numeric_limits<uint32_t>::max())
    fail(RP_ERROR_INVALID_ARGUMENT, "lines.index_count is " + count_text(lines.index_count) + "; that is too large");
  if (lines.vertex_count > (std::numeric_limits<size_t>::max() / 4) / sizeof(float))
    fail(RP_ERROR_INVALID_ARGUMENT, "lines.vertex_count is " + count_text(lines.vertex_count) + "; that is too large");
  const size_t entries = lines.indices ? lines.index_count : lines.vertex_count;
  if (!lines.strip && entries % 2 != 0)
    fail(RP_ERROR_INVALID_ARGUMENT, std::string("lines.") + (lines.indices ? "index_count" : "vertex_count") + " is " +
                                        count_text(entries) + "; segments take 2 each (or set lines.strip)");
  const size_t segments = lines.strip ? (entries > 0 ? entries - 1 : 0) : entries / 2;
  MeshData data;
  data.kind = MeshKind::lines;
  data.pixel_radius = lines.pixel_radius;
  data.world_radius = lines.world_radius;
  data.charge = MemoryCharge(budget, wire_bytes(lines.vertex_count, segments), "the lines");
  copy_positions(data, lines.positions, lines.vertex_count, lines.stride, "lines");
  // Every index is checked, also one no segment uses (a strip of one entry has none).
  for (size_t i = 0; lines.indices && i < lines.index_count; ++i)
    if (lines.indices[i] >= lines.vertex_count)
      fail(RP_ERROR_INVALID_ARGUMENT, "lines.indices[" + std::to_string(i) + "] is " + std::to_string(lines.indices[i]) +
                                          " but vertex_count is " + count_text(lines.vertex_count));
  auto entry = [&](size_t i) -> uint32_t { return lines.indices ? lines.indices[i] : static_cast<uint32_t>(i); };
  data.indices.resize(2 * segments);
  for (size_t s = 0; s < segments; ++s) {
    const size_t a = lines.strip ? s : 2 * s;
    data.indices[2 * s] = entry(a);
    data.indices[2 * s + 1] = entry(a + 1);
  }
  data.wire_count = segments;
  return data;
}

namespace {

constexpr uint32_t kLeafItems = 6;

struct TreeBuilder {
  const std::vector<float>& lo;
  const std::vector<float>& hi;
  BoxTree& tree;

  // Fills node `at` for items[begin, end).
  void build(uint32_t at, uint32_t begin, uint32_t end) {
    BoxNode& node = tree.nodes[at];
    if (end - begin <= kLeafItems) {
      node.first = begin;
      node.count = end - begin;
      for (int k = 0; k < 3; ++k) {
        node.lo[k] = INFINITY;
        node.hi[k] = -INFINITY;
      }
      for (uint32_t i = begin; i < end; ++i) {
        const uint32_t item = tree.items[i];
        for (int k = 0; k < 3; ++k) {
          node.lo[k] = std::min(node.lo[k], lo[3 * size_t(item) + k]);
          node.hi[k] = std::max(node.hi[k], hi[3 * size_t(item) + k]);
        }
      }
      return;
    }
    const uint32_t children = static_cast<uint32_t>(tree.nodes.size());
    tree.nodes.resize(tree.nodes.size() + 2);
    const uint32_t middle = begin + (end - begin) / 2;
    build(children, begin, middle);
    build(children + 1, middle, end);
    BoxNode& inner = tree.nodes[at];  // the resize may have moved it
    const BoxNode &a = tree.nodes[children], &b = tree.nodes[children + 1];
    for (int k = 0; k < 3; ++k) {
      inner.lo[k] = std::min(a.lo[k], b.lo[k]);
      inner.hi[k] = std::max(a.hi[k], b.hi[k]);
    }
    inner.first = children;
    inner.count = 0;
  }
};

}  // namespace

BoxTree build_box_tree(Context& context, const std::vector<float>& lo, const std::vector<float>& hi) {
  BoxTree tree;
  const size_t n = lo.size() / 3;
  if (n == 0) return tree;
  std::vector<float> centers(3 * n);
  for (size_t i = 0; i < 3 * n; ++i) centers[i] = 0.5f * lo[i] + 0.5f * hi[i];  // halves first: no overflow
  tree.items = spatial_order(context, centers.data(), n);
  // A binary tree of leaves of 3 to 6 items has fewer than n / 1.5 nodes.
  tree.nodes.reserve(2 * (n / 3 + 1));
  tree.nodes.resize(1);
  TreeBuilder{lo, hi, tree}.build(0, 0, static_cast<uint32_t>(n));
  tree.nodes.shrink_to_fit();
  return tree;
}

size_t WireSet::entry_of(uint32_t item) const {
  return static_cast<size_t>(std::upper_bound(first.begin(), first.end(), item) - first.begin()) - 1;
}

std::unique_ptr<WireSet> build_wire_set(Context& context, const std::vector<MeshEntry>& meshes) {
  auto set = std::make_unique<WireSet>();
  size_t total = 0;
  for (size_t i = 0; i < meshes.size(); ++i) {
    const MeshData& m = *meshes[i].data;
    if (!m.is_wire() || m.wire_count == 0) continue;
    set->entries.push_back(static_cast<uint32_t>(i));
    set->first.push_back(static_cast<uint32_t>(total));
    total += m.wire_count;
  }
  if (set->entries.empty()) return nullptr;
  if (total > std::numeric_limits<uint32_t>::max())
    fail(RP_ERROR_INVALID_ARGUMENT, "points and lines hold " + count_text(total) +
                                        " primitives in one structure; at most 4294967295 fit");
  // The boxes and the sort's scratch are temporary; the tree stays.
  const MemoryCharge scratch(context.budget(), total * (9 * sizeof(float) + 2 * sizeof(uint32_t)),
                             "sorting points and lines");
  std::vector<float> lo(3 * total), hi(3 * total);
  size_t at = 0;
  for (uint32_t index : set->entries) {
    const MeshData& m = *meshes[index].data;
    set->max_pixel_radius = std::max(set->max_pixel_radius, m.pixel_radius);
    set->max_world_radius = std::max(set->max_world_radius, m.world_radius);
    for (size_t p = 0; p < m.wire_count; ++p, ++at) {
      const float *a = m.wire_end(p, 0), *b = m.wire_end(p, 1);
      for (int k = 0; k < 3; ++k) {
        lo[3 * at + k] = std::min(a[k], b[k]);
        hi[3 * at + k] = std::max(a[k], b[k]);
      }
    }
  }
  const size_t expected_nodes = 2 * (total / 3 + 1);
  set->charge = MemoryCharge(context.budget(), expected_nodes * sizeof(BoxNode) + total * sizeof(uint32_t),
                             "the tree of points and lines");
  set->tree = build_box_tree(context, lo, hi);
  return set;
}

}  // namespace rp
