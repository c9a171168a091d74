#include "scene/mesh.hpp"

#include "core/context.hpp"
#include "core/validate.hpp"

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <limits>

namespace rp {

void find_bounds(MeshData& data, const std::string& vertices) {
  for (int k = 0; k < 3; ++k) {
    data.lo[k] = INFINITY;
    data.hi[k] = -INFINITY;
  }
  for (size_t v = 0; v < data.vertex_count; ++v)
    for (int k = 0; k < 3; ++k) {
      const float x = data.vertex(v)[k];
      if (!in_range(x, x)) fail_out_of_range(x, x, k, vertices + "[" + std::to_string(v) + "]");
      data.lo[k] = std::min(data.lo[k], x);
      data.hi[k] = std::max(data.hi[k], x);
    }
}

void check_triangle_spans(MeshData& data, const std::string& where) {
  bool collapsed = true;
  for (size_t t = 0; t < data.triangle_count; ++t) {
    const uint32_t* corner = data.triangle(t);
    for (int k = 0; k < 3; ++k) {
      const float a = data.vertex(corner[0])[k], b = data.vertex(corner[1])[k], c = data.vertex(corner[2])[k];
      collapsed = collapsed && a == b && b == c && a == data.vertex(data.triangle(0)[0])[k];
      const double span = double(std::max({a, b, c})) - double(std::min({a, b, c}));
      if (span > kMaxTriangleSpan)
        fail(RP_ERROR_INVALID_ARGUMENT, where + " triangle " + std::to_string(t) + " spans " + show(span) + " along " +
                                            "xyz"[k] + "; a triangle may span at most " + kMaxTriangleSpanText +
                                            " (Embree's float arithmetic overflows beyond)");
    }
  }
  data.collapsed = collapsed && data.triangle_count > 0;
}

bool same_triangles(const MeshData& a, const MeshData& b) {
  return a.triangle_count == b.triangle_count &&
         std::equal(a.index_data(), a.index_data() + 3 * a.triangle_count, b.index_data());
}

MeshData make_mesh_data(const rp_mesh& mesh, const std::shared_ptr<MemoryBudget>& budget) {
  const size_t stride = mesh.vertex_stride ? mesh.vertex_stride : 3 * sizeof(float);
  if (stride < 3 * sizeof(float) || stride % 4 != 0)
    fail(RP_ERROR_INVALID_ARGUMENT, "mesh.vertex_stride is " + show(static_cast<unsigned long long>(stride)) +
                                        "; it must be 0 (packed) or a multiple of 4 that is >= 12");
  if (mesh.flags & ~RP_MESH_SHARED)
    fail(RP_ERROR_INVALID_ARGUMENT, "mesh.flags has unknown bits 0x" + [&] {
      char text[16];
      std::snprintf(text, sizeof text, "%x", mesh.flags & ~RP_MESH_SHARED);
      return std::string(text);
    }() + "; only RP_MESH_SHARED is defined");
  const bool shared = (mesh.flags & RP_MESH_SHARED) != 0;
  if (mesh.vertex_count > 0 && !mesh.vertices)
    fail(RP_ERROR_INVALID_ARGUMENT,
         "mesh.vertices is NULL but vertex_count is " + show(static_cast<unsigned long long>(mesh.vertex_count)));
  if (mesh.indices && mesh.indices16)
    fail(RP_ERROR_INVALID_ARGUMENT, "mesh.indices and mesh.indices16 are both set; give one of them");
  if (mesh.triangle_count > 0 && !mesh.indices && !mesh.indices16)
    fail(RP_ERROR_INVALID_ARGUMENT, "mesh.indices is NULL but triangle_count is " +
                                        show(static_cast<unsigned long long>(mesh.triangle_count)) +
                                        " (and mesh.indices16 is NULL too)");
  if (shared && mesh.vertex_count > 0 && reinterpret_cast<uintptr_t>(mesh.vertices) % 4 != 0)
    fail(RP_ERROR_INVALID_ARGUMENT,
         "mesh.vertices is not 4-byte aligned; Embree reads an RP_MESH_SHARED mesh's vertices in place and needs it");
  if (shared && mesh.indices && reinterpret_cast<uintptr_t>(mesh.indices) % 4 != 0)
    fail(RP_ERROR_INVALID_ARGUMENT,
         "mesh.indices is not 4-byte aligned; Embree reads an RP_MESH_SHARED mesh's indices in place and needs it");
  // Embree numbers triangles and indexes vertices with 32 bits.
  if (mesh.triangle_count > std::numeric_limits<uint32_t>::max())
    fail(RP_ERROR_INVALID_ARGUMENT, "mesh.triangle_count is " +
                                        show(static_cast<unsigned long long>(mesh.triangle_count)) +
                                        "; at most 4294967295 triangles fit in one mesh");
  if (mesh.vertex_count > (std::numeric_limits<size_t>::max() / 4) / sizeof(float))
    fail(RP_ERROR_INVALID_ARGUMENT,
         "mesh.vertex_count is " + show(static_cast<unsigned long long>(mesh.vertex_count)) + "; that is too large");
  if (mesh.vertex_count > 0 && (mesh.vertex_count - 1) > (std::numeric_limits<size_t>::max() - 12) / stride)
    fail(RP_ERROR_INVALID_ARGUMENT, "mesh.vertex_stride is " + show(static_cast<unsigned long long>(stride)) +
                                        " with vertex_count " +
                                        show(static_cast<unsigned long long>(mesh.vertex_count)) +
                                        "; the vertices would span more bytes than memory has");
  if (mesh.triangle_count > std::numeric_limits<size_t>::max() / (3 * sizeof(uint32_t)))
    fail(
        RP_ERROR_INVALID_ARGUMENT,
        "mesh.triangle_count is " + show(static_cast<unsigned long long>(mesh.triangle_count)) + "; that is too large");

  MeshData data;
  const bool widen = mesh.indices16 != nullptr;
  data.charge = MemoryCharge(budget,
                             shared ? shared_mesh_bytes(mesh.triangle_count, widen)
                                    : mesh_bytes(mesh.vertex_count, mesh.triangle_count),
                             "the mesh");
  data.vertex_count = mesh.vertex_count;
  data.triangle_count = mesh.triangle_count;
  const unsigned char* source = reinterpret_cast<const unsigned char*>(mesh.vertices);
  if (shared && mesh.vertex_count > 0) {
    data.shared_vertices = mesh.vertices;
    data.shared_stride = stride;
  } else {
    data.vertices.resize(3 * mesh.vertex_count + 1, 0.0f);
  }
  for (size_t v = 0; v < mesh.vertex_count; ++v) {
    float xyz[3];
    std::memcpy(xyz, source + v * stride, sizeof xyz);  // the caller's stride may leave vertices unaligned
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(xyz[k]))
        fail(RP_ERROR_INVALID_ARGUMENT, "mesh.vertices[" + std::to_string(v) + "][" + std::to_string(k) + "] is " +
                                            show(xyz[k]) + "; every vertex must be finite");
      if (!data.shared()) data.vertices[3 * v + k] = xyz[k];
    }
  }
  find_bounds(data, "mesh.vertices");
  const char* field = widen ? "mesh.indices16[" : "mesh.indices[";
  if (widen)
    data.indices.assign(mesh.indices16, mesh.indices16 + 3 * mesh.triangle_count);
  else if (shared)
    data.shared_indices = mesh.triangle_count > 0 ? mesh.indices : nullptr;
  else
    data.indices.assign(mesh.indices, mesh.indices + 3 * mesh.triangle_count);
  const uint32_t* indices = data.index_data();
  for (size_t i = 0; i < 3 * mesh.triangle_count; ++i) {
    if (indices[i] < mesh.vertex_count) continue;
    fail(RP_ERROR_INVALID_ARGUMENT, field + std::to_string(i) + "] (triangle " + std::to_string(i / 3) + ") is " +
                                        std::to_string(indices[i]) + " but vertex_count is " +
                                        std::to_string(mesh.vertex_count));
  }
  check_triangle_spans(data, "mesh");
  return data;
}

RTCGeometry new_mesh_geometry(RTCDevice device, const MeshData& data) {
  if (data.triangle_count == 0 || data.collapsed) return nullptr;
  RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  check_embree("creating a triangle geometry");
  rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, data.vertex(0), 0,
                             data.shared() ? data.shared_stride : 3 * sizeof(float), data.vertex_count);
  rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, data.index_data(), 0,
                             3 * sizeof(uint32_t), data.triangle_count);
  rtcCommitGeometry(geometry);
  try {
    check_embree("setting up a triangle geometry");
  } catch (...) {
    rtcReleaseGeometry(geometry);
    throw;
  }
  return geometry;
}

}  // namespace rp
