// Points and lines (rp_points, rp_lines): validated and copied as meshes of their own kind, and
// the box tree a BLAS keeps over them. Embree's user geometry cannot hold them: its bounds are
// fixed when it is built, and a radius in pixels grows with the distance from a camera that only
// the query knows. So the query part traverses this tree with the ray's cone itself (wire_pick).
#pragma once

#include "core/context.hpp"
#include "scene/mesh.hpp"

#include <raypick/raypick.h>

#include <memory>
#include <vector>

namespace rp {

// The largest pixel_radius: a radius in pixels beyond it is a marquee, not a pick.
constexpr float kMaxPixelRadius = 64.0f;

// Throws unless the radii are finite, >= 0, not both 0, and the pixel one at most 64: "<prefix>pixel_radius is -1"
// (prefix "points." or "desc->").
void check_wire_radii(float pixel_radius, float world_radius, const char* prefix);

// Validates and copies; throws rp::Error naming the field ("points.positions[3][1] is nan").
MeshData make_points_data(const rp_points& points, const std::shared_ptr<MemoryBudget>& budget);
MeshData make_lines_data(const rp_lines& lines, const std::shared_ptr<MemoryBudget>& budget);

// The bytes a points or lines object keeps.
inline size_t wire_bytes(size_t vertex_count, size_t segment_count) {
  return (3 * vertex_count + 1) * sizeof(float) + 2 * segment_count * sizeof(uint32_t);
}

// A bounding volume hierarchy over boxes: node 0 is the root; an inner node's children are
// nodes first and first + 1; a leaf holds items[first, first + count).
struct BoxNode {
  float lo[3], hi[3];
  uint32_t first, count;  // count 0: an inner node
};
struct BoxTree {
  std::vector<BoxNode> nodes;
  std::vector<uint32_t> items;
  bool empty() const { return nodes.empty(); }
  size_t bytes() const { return nodes.size() * sizeof(BoxNode) + items.size() * sizeof(uint32_t); }
};

// The tree over `count` boxes (lo and hi xyz each, finite), items in Morton order of their
// centres, split at the middle of that order: a few items per leaf.
BoxTree build_box_tree(Context& context, const std::vector<float>& lo, const std::vector<float>& hi);

// The points and lines of a BLAS: which of its mesh entries they are, and the tree over all
// their primitives (item = first[j] + primitive index of entries[j]).
struct WireSet {
  std::vector<uint32_t> entries;  // indices into BlasContents::meshes
  std::vector<uint32_t> first;    // the first item of each entry, ascending
  BoxTree tree;  // over the bare points and segments: radii are the query's to add
  float max_pixel_radius = 0.0f, max_world_radius = 0.0f;  // over the entries
  MemoryCharge charge;  // for the tree
  // The entry position (into entries) of an item.
  size_t entry_of(uint32_t item) const;
  // An item's entry position and its primitive index within that entry's mesh.
  struct Located {
    size_t entry;
    uint32_t primitive;
  };
  Located locate(uint32_t item) const {
    const size_t e = entries.size() == 1 ? 0 : entry_of(item);
    return Located{e, item - first[e]};
  }
};

struct MeshEntry;
// The wire set of these entries; null when none is points or lines.
std::unique_ptr<WireSet> build_wire_set(Context& context, const std::vector<MeshEntry>& meshes);

}  // namespace rp
