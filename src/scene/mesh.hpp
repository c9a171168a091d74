// Triangle meshes: the caller's vertices and indices, validated and copied into the layout
// Embree's triangle geometry reads. Points and lines (wires.hpp) are kept as meshes of another
// kind, so that they are placed, prototyped, enabled and removed as meshes are.
#pragma once

#include "core/memory_budget.hpp"

#include <raypick/raypick.h>

#include <embree3/rtcore.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace rp {

enum class MeshKind : uint8_t { triangles, points, lines };

struct MeshData {
  std::vector<float> vertices;    // xyz per vertex, plus 4 bytes of padding Embree may read past the end
  std::vector<uint32_t> indices;  // 3 per triangle, 2 per segment, none for points
  // RP_MESH_SHARED: the caller's vertices (at shared_stride bytes) and 32-bit indices, read in
  // place; the vectors above then hold nothing, or the widened 16-bit indices.
  const float* shared_vertices = nullptr;
  size_t shared_stride = 0;
  const uint32_t* shared_indices = nullptr;
  bool shared() const { return shared_vertices != nullptr; }
  const float* vertex(size_t v) const {
    return shared_vertices ? reinterpret_cast<const float*>(reinterpret_cast<const unsigned char*>(shared_vertices) +
                                                            v * shared_stride)
                           : &vertices[3 * v];
  }
  const uint32_t* index_data() const { return shared_indices ? shared_indices : indices.data(); }
  const uint32_t* triangle(size_t t) const { return index_data() + 3 * t; }
  size_t vertex_count = 0;
  size_t triangle_count = 0;  // 0 for points and lines
  MeshKind kind = MeshKind::triangles;
  size_t wire_count = 0;  // points (one per vertex) or segments
  float pixel_radius = 0.0f, world_radius = 0.0f;
  bool is_wire() const { return kind != MeshKind::triangles; }
  // A point's position (both ends), or a segment's end 0 or 1, in local space.
  const float* wire_end(size_t primitive, int end) const {
    return &vertices[3 * size_t(kind == MeshKind::points ? primitive : indices[2 * primitive + size_t(end)])];
  }
  // Of every vertex, referenced or not (lo > hi without vertices): for checking placements.
  float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  MemoryCharge charge;  // for the vertices and indices, while anything holds this mesh
  // Every triangle's corners are one and the same point: nothing to hit, and bounds of a single
  // point, which Embree's two-level builder asserts on. Such a mesh is not given to Embree.
  bool collapsed = false;
};

// The bytes MeshData keeps for these counts (a shared mesh keeps what it copies: none, or its
// widened 16-bit indices).
inline size_t mesh_bytes(size_t vertex_count, size_t triangle_count) {
  return (3 * vertex_count + 1) * sizeof(float) + 3 * triangle_count * sizeof(uint32_t);
}
inline size_t shared_mesh_bytes(size_t triangle_count, bool widened_indices) {
  return widened_indices ? 3 * triangle_count * sizeof(uint32_t) : 0;
}

// Whether two meshes have the same triangles, index for index.
bool same_triangles(const MeshData& a, const MeshData& b);

// Sets data's bounds from its vertices; throws rp::Error (RP_ERROR_INVALID_ARGUMENT) when one
// lies beyond Embree's range, naming it "<vertices>[12]".
void find_bounds(MeshData& data, const std::string& vertices);

// Embree's triangle test multiplies an edge by an edge by the distance to the ray origin in
// float: a triangle wider than this, seen from as far as origins may be, reaches infinity.
constexpr float kMaxTriangleSpan = 1e9f;
constexpr const char* kMaxTriangleSpanText = "1e9";

// Throws rp::Error (RP_ERROR_INVALID_ARGUMENT) for the first triangle spanning more than
// kMaxTriangleSpan along an axis, naming it "<where> triangle 3"; sets data.collapsed.
void check_triangle_spans(MeshData& data, const std::string& where);

// Validates the caller's mesh (stride, finiteness of every vertex, index range) and copies it,
// charging budget first; throws rp::Error naming the field ("mesh.indices[7] is 12 but
// vertex_count is 8").
MeshData make_mesh_data(const rp_mesh& mesh, const std::shared_ptr<MemoryBudget>& budget);

// A committed two-sided triangle geometry sharing data's buffers; nullptr for a mesh with no
// triangles or a collapsed one. data must outlive the geometry.
RTCGeometry new_mesh_geometry(RTCDevice device, const MeshData& data);

}  // namespace rp
