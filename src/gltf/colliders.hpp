// RP_GLTF_COLLIDERS: what a node is hit as when a file's colliders stand in for its render meshes.
// KHR_physics_rigid_bodies colliders (their geometry a KHR_implicit_shapes shape, or a node's
// meshes, as they are or as their convex hull) and OMI_physics_body colliders (an
// OMI_physics_shape shape: the same four, a trimesh or a convex mesh). Triggers are not colliders.
#pragma once

#include "gltf/file.hpp"
#include "scene/blas.hpp"

#include <glm/mat4x4.hpp>
#include <nlohmann/json.hpp>

#include <functional>
#include <map>
#include <memory>

namespace rp {

class GltfColliders {
 public:
  // mesh_blas(i): mesh i of the file, built (or found) as the loader builds render meshes.
  GltfColliders(const tinygltf::Model& model, const GltfFile& file, std::shared_ptr<Context> context,
                std::function<std::shared_ptr<const Blas>(size_t mesh)> mesh_blas);

  // A node's collider: a BLAS in the node's own space, placed by the node's world transform times
  // `local`; a null blas when the node has none (or its collider is disabled by a zero scale).
  struct Placed {
    std::shared_ptr<const Blas> blas;
    glm::dmat4 local{1.0};
  };
  Placed of(size_t node);

 private:
  enum class Source { khr, omi };
  // The BLAS of shape `index` of the extension's top-level list (built once per load).
  std::shared_ptr<const Blas> shape(Source source, size_t index);
  // The meshes of node `index` and its descendants, in its space; their convex hull if `hull`.
  std::shared_ptr<const Blas> node_meshes(size_t index, bool hull, const std::string& where);
  // Mesh `mesh`'s triangles as one mesh, or their hull, for OMI's trimesh and convex shapes.
  std::shared_ptr<const Blas> mesh_shape(size_t mesh, bool hull, const std::string& where);
  // A JSON index of one of `count` things (`what`, for the message naming `at`), checked.
  size_t index_in(const nlohmann::json& v, size_t count, const std::string& at, const char* what) const;
  std::shared_ptr<const Blas> hull_of(const std::vector<double>& xyz, const std::string& where);
  std::shared_ptr<const Blas> triangles_of(const std::vector<double>& xyz, const std::vector<uint32_t>& indices,
                                           const std::string& where);

  const tinygltf::Model& model_;
  const GltfFile& file_;
  std::shared_ptr<Context> context_;
  std::function<std::shared_ptr<const Blas>(size_t)> mesh_blas_;
  nlohmann::json khr_shapes_, omi_shapes_;  // the top-level lists, null when absent
  std::map<std::pair<int, size_t>, std::shared_ptr<const Blas>> shapes_;
};

}  // namespace rp
