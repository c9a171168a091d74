// How a glTF file becomes part of a scene: each mesh is built once, as a BLAS whose parts are its
// primitives, and each node with a mesh becomes an instance of it, placed by the node's world
// transform, with id base_id + node index.
#include "gltf/loader.hpp"

#include "gltf/accessors.hpp"
#include "gltf/cache.hpp"
#include "gltf/colliders.hpp"
#include "gltf/compression.hpp"
#include "gltf/file.hpp"
#include "gltf/nodes.hpp"
#include "scene/transform.hpp"

#include <glm/mat3x3.hpp>

#include <cmath>
#include <limits>

namespace rp {

namespace {

using tinygltf::Model;

// Points and lines (modes 0-3) as a mesh of their kind: each index a point, or the segments the
// mode draws between them (a loop closed from the last back to the first).
std::shared_ptr<const MeshData> wire_mesh(const GltfFile& file, int mode, const std::vector<double>& xyz,
                                          const std::vector<uint32_t>& order, const GltfPlacement& placement,
                                          const std::string& where) {
  auto data = std::make_shared<MeshData>();
  data->pixel_radius = placement.pixel_radius;
  data->world_radius = placement.world_radius;
  const size_t n = order.size();
  std::vector<uint32_t>& indices = data->indices;
  size_t vertices;
  if (mode == TINYGLTF_MODE_POINTS) {
    data->kind = MeshKind::points;
    vertices = n;  // point i is vertex order[i]: the positions in index order
  } else {
    data->kind = MeshKind::lines;
    vertices = xyz.size() / 3;
    const size_t segments = mode == TINYGLTF_MODE_LINE ? n / 2
                            : mode == TINYGLTF_MODE_LINE_STRIP ? (n > 0 ? n - 1 : 0)
                                                               : (n > 1 ? n : 0);
    file.charge(data->charge, wire_bytes(vertices, segments), "a glTF primitive's lines");
    indices.resize(2 * segments);
    for (size_t s = 0; s < segments; ++s) {
      const size_t a = mode == TINYGLTF_MODE_LINE ? 2 * s : s;
      indices[2 * s] = order[a];
      indices[2 * s + 1] = order[(a + 1) % n];
    }
    data->wire_count = segments;
  }
  if (mode == TINYGLTF_MODE_POINTS) file.charge(data->charge, wire_bytes(vertices, 0), "a glTF primitive's points");
  data->vertex_count = vertices;
  data->vertices.resize(3 * vertices + 1, 0.0f);
  for (size_t v = 0; v < vertices; ++v)
    for (int k = 0; k < 3; ++k) {
      const size_t from = mode == TINYGLTF_MODE_POINTS ? size_t(order[v]) : v;
      const float x = static_cast<float>(xyz[3 * from + k]);
      if (!std::isfinite(x))
        file.fail(RP_ERROR_PARSE, where + ": POSITION of vertex " + std::to_string(from) + " is not finite");
      data->vertices[3 * v + k] = x;
    }
  if (mode == TINYGLTF_MODE_POINTS) data->wire_count = vertices;
  file.named([&] { find_bounds(*data, where + ": POSITION"); });
  return data;
}

// The triangles of one primitive as a mesh, or its points or lines; nullptr for points and lines
// when the placement leaves them out.
std::shared_ptr<const MeshData> primitive_mesh(const Model& model, const GltfFile& file, size_t mesh_index,
                                               size_t primitive_index, const GltfPlacement& placement) {
  const tinygltf::Primitive& primitive = model.meshes[mesh_index].primitives[primitive_index];
  const std::string where = "mesh " + std::to_string(mesh_index) + " primitive " + std::to_string(primitive_index);
  const int mode = primitive.mode < 0 ? TINYGLTF_MODE_TRIANGLES : primitive.mode;
  const bool wire = mode >= TINYGLTF_MODE_POINTS && mode <= TINYGLTF_MODE_LINE_STRIP;
  if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
    if (wire && placement.skip_points_and_lines) return nullptr;
    if (!wire) file.fail(RP_ERROR_PARSE, where + ": mode " + std::to_string(mode) + " is not a glTF primitive mode");
  }
  auto position = primitive.attributes.find("POSITION");
  if (position == primitive.attributes.end()) file.fail(RP_ERROR_PARSE, where + " has no POSITION attribute");
  MemoryCharge xyz_charge, index_charge;
  const std::vector<double> xyz = read_positions(model, file, position->second, where + " POSITION", xyz_charge);
  const size_t vertices = xyz.size() / 3;

  std::vector<uint32_t> order;  // vertex of each corner, in drawing order
  if (primitive.indices >= 0) {
    order = read_indices(model, file, primitive.indices, where + ": indices", index_charge);
    for (size_t i = 0; i < order.size(); ++i)
      if (order[i] >= vertices)
        file.fail(RP_ERROR_PARSE, where + ": index " + std::to_string(i) + " is " + std::to_string(order[i]) +
                                      " but POSITION has " + std::to_string(vertices) + " vertices");
  } else {
    if (vertices > std::numeric_limits<uint32_t>::max())
      file.fail(RP_ERROR_PARSE, where + ": " + std::to_string(vertices) + " vertices overflow 32-bit indices");
    file.charge(index_charge, vertices * sizeof(uint32_t), "a glTF primitive's indices");
    order.resize(vertices);
    for (size_t i = 0; i < vertices; ++i) order[i] = static_cast<uint32_t>(i);
  }

  if (wire) return wire_mesh(file, mode, xyz, order, placement, where);

  auto data = std::make_shared<MeshData>();
  const size_t corners =
      mode == TINYGLTF_MODE_TRIANGLES ? order.size() / 3 * 3 : 3 * (order.size() > 2 ? order.size() - 2 : 0);
  file.charge(data->charge, mesh_bytes(vertices, corners / 3), "a glTF mesh");
  data->vertex_count = vertices;
  data->vertices.resize(3 * vertices + 1, 0.0f);
  for (size_t i = 0; i < 3 * vertices; ++i) {
    const float v = static_cast<float>(xyz[i]);
    if (!std::isfinite(v))
      file.fail(RP_ERROR_PARSE, where + ": POSITION of vertex " + std::to_string(i / 3) + " is not finite");
    data->vertices[i] = v;
  }
  file.named([&] { find_bounds(*data, where + ": POSITION"); });
  std::vector<uint32_t>& indices = data->indices;
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    indices.assign(order.begin(), order.begin() + (order.size() / 3) * 3);
  } else if (order.size() >= 3) {
    indices.reserve(3 * (order.size() - 2));
    // The glTF specification's vertex order (section 3.7.2.1), which decides the barycentrics.
    for (size_t i = 0; i + 2 < order.size(); ++i) {
      if (mode == TINYGLTF_MODE_TRIANGLE_FAN)
        indices.insert(indices.end(), {order[i + 1], order[i + 2], order[0]});
      else if (i % 2 == 0)
        indices.insert(indices.end(), {order[i], order[i + 1], order[i + 2]});
      else  // every other strip triangle is wound the other way
        indices.insert(indices.end(), {order[i], order[i + 2], order[i + 1]});
    }
  }
  data->triangle_count = indices.size() / 3;
  if (data->triangle_count > std::numeric_limits<uint32_t>::max())
    file.fail(RP_ERROR_PARSE, where + ": " + std::to_string(data->triangle_count) + " triangles overflow 32 bits");
  file.named([&] { check_triangle_spans(*data, where + ":"); });
  return data;
}

}  // namespace

rp_gltf_info add_gltf(Scene& scene, const GltfSource& source, const GltfPlacement& placement) {
  const GltfFile file(source.path.empty() ? std::string("glTF in memory") : source.path,
                      scene.shared_context()->budget());
  Model model;
  std::vector<unsigned char> bytes_read;
  MemoryCharge held;
  load_model(source, file, model, bytes_read, held);
  rp_gltf_info info = {};
  if (model.scenes.empty()) return info;  // nothing to place
  const size_t scene_index = model.defaultScene >= 0 ? size_t(model.defaultScene) : 0;
  if (scene_index >= model.scenes.size())
    file.fail(RP_ERROR_PARSE, "the default scene " + std::to_string(scene_index) + " is out of range (the file has " +
                                  std::to_string(model.scenes.size()) + ")");
  const std::vector<SceneNode> reached = scene_nodes(model, file, scene_index);

  // What the meshes are built from: the file and every buffer it loaded.
  GltfKey key;
  if (source.data)
    add_to_key(key, static_cast<const unsigned char*>(source.data), source.size);
  else
    add_to_key(key, bytes_read.data(), bytes_read.size());
  for (const tinygltf::Buffer& buffer : model.buffers) add_to_key(key, buffer.data.data(), buffer.data.size());
  // And how its points and lines are built.
  const float radii[3] = {placement.pixel_radius, placement.world_radius, placement.skip_points_and_lines ? 1.0f : 0.0f};
  add_to_key(key, reinterpret_cast<const unsigned char*>(radii), sizeof radii);
  GltfMeshCache& cache = scene.context().attachment<GltfMeshCache>();
  std::vector<CachedMesh> meshes = cache.find(key, model.meshes.size());
  std::vector<uint8_t> counted(model.meshes.size(), 0);

  std::vector<NewInstance> instances;
  std::vector<NewNode> parents;
  std::vector<NewLink> links;
  std::vector<MemoryCharge> decoded;  // what decompressed geometry holds until the load ends
  // Mesh `mesh`, built the first time it is placed (and counted in info), or found in the cache.
  auto built_mesh = [&](size_t mesh) -> CachedMesh& {
    CachedMesh& built = meshes[mesh];
    if (counted[mesh]) return built;
    counted[mesh] = 1;
    if (built.blas) {
      ++info.shared_mesh_count;
    } else {
      // Draco first: it points accessors at new, uncompressed views.
      decode_draco_primitives(model, file, mesh, decoded);
      decode_meshopt_views(model, file, mesh, decoded);
      BlasContents contents;
      for (size_t part = 0; part < model.meshes[mesh].primitives.size(); ++part) {
        std::shared_ptr<const MeshData> data = primitive_mesh(model, file, mesh, part, placement);
        if (!data) {
          ++built.skipped_primitives;
          continue;
        }
        built.triangles += data->triangle_count;
        (data->kind == MeshKind::points ? built.points : built.segments) += data->is_wire() ? data->wire_count : 0;
        if (data->triangle_count || data->wire_count) contents.meshes.push_back(MeshEntry{std::move(data), part});
      }
      built.blas = build_blas(scene.shared_context(), std::move(contents));
    }
    ++info.mesh_count;
    info.triangle_count += built.triangles;
    info.skipped_primitives += built.skipped_primitives;
    info.point_count += built.points;
    info.segment_count += built.segments;
    return built;
  };
  std::unique_ptr<GltfColliders> colliders;
  if (placement.colliders)
    colliders = std::make_unique<GltfColliders>(model, file, scene.shared_context(),
                                                [&](size_t mesh) { return built_mesh(mesh).blas; });
  for (const SceneNode& node : reached) {
    // Node ids must not wrap or reach RP_INVALID_ID.
    if (node.node >= RP_INVALID_ID - placement.base_id)
      file.fail(RP_ERROR_INVALID_OPERATION, "node " + std::to_string(node.node) + " would get id base_id + " +
                                                std::to_string(node.node) + ", past the last valid id");
    const rp_id id = placement.base_id + node.node;
    const glm::dmat4 world = placement.root * node.world;
    if (placement.children_follow)
      links.push_back(NewLink{id, node.parent < 0 ? RP_INVALID_ID : placement.base_id + size_t(node.parent),
                              node.parent < 0 ? world : node.local});
    if (colliders) {  // the node's collider stands in for its render mesh
      const GltfColliders::Placed collider = colliders->of(node.node);
      if (!collider.blas) {
        parents.push_back(NewNode{id, world});
        continue;
      }
      const glm::dmat4 placed = world * collider.local;
      if (!invertible(glm::dmat3(placed)))
        file.fail(RP_ERROR_PARSE, "node " + std::to_string(node.node) + " has a singular world transform");
      instances.push_back(NewInstance{collider.blas, placed, id});
      continue;
    }
    const int mesh = model.nodes[node.node].mesh;
    if (mesh < 0) {
      parents.push_back(NewNode{id, world});
      continue;
    }
    if (size_t(mesh) >= model.meshes.size())
      file.fail(RP_ERROR_PARSE, "node " + std::to_string(node.node) + " names mesh " + std::to_string(mesh) +
                                    ", which is out of range (the file has " + std::to_string(model.meshes.size()) +
                                    ")");
    CachedMesh& built = built_mesh(size_t(mesh));
    if (!invertible(glm::dmat3(world)))
      file.fail(RP_ERROR_PARSE, "node " + std::to_string(node.node) + " has a singular world transform");
    instances.push_back(NewInstance{built.blas, world, id});
  }
  file.named([&] { scene.add_nodes(instances, parents, links); });
  cache.store(key, meshes);
  info.instance_count = instances.size();
  info.node_count = reached.size();
  if (placement.on_node)
    for (const SceneNode& node : reached) {
      const tinygltf::Node& source_node = model.nodes[node.node];
      rp_gltf_node out = {};
      out.index = uint32_t(node.node);
      out.mesh = source_node.mesh;
      out.parent = node.parent;
      out.id = placement.base_id + node.node;
      out.name = source_node.name.c_str();
      const glm::dmat4 world = placement.root * node.world;
      to_floats(world, out.world);
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) out.world_d[c * 4 + r] = world[c][r];
      placement.on_node(placement.user_data, &out);
    }
  return info;
}

}  // namespace rp
