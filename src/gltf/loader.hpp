// glTF 2.0 files through tinygltf: every mesh becomes a BLAS (built once), every node that uses
// it an instance of that BLAS placed by the node's world transform.
#pragma once

#include "scene/blas.hpp"
#include "scene/scene.hpp"

#include <raypick/raypick.h>

#include <glm/mat4x4.hpp>

#include <string>

namespace rp {

struct GltfSource {
  const void* data = nullptr;  // the file's bytes, or nullptr to read `path`
  size_t size = 0;
  std::string path;      // for messages and, when data is nullptr, the file to read
  std::string base_dir;  // where external buffers are looked up
};

// How one placement of a file enters the scene (rp_gltf_desc).
struct GltfPlacement {
  rp_id base_id = 0;
  bool children_follow = false;  // RP_GLTF_CHILDREN_FOLLOW
  bool colliders = false;        // RP_GLTF_COLLIDERS
  bool skip_points_and_lines = false;  // RP_GLTF_SKIP_POINTS_LINES
  float pixel_radius = 3.0f, world_radius = 0.0f;  // of its points and lines
  glm::dmat4 root = glm::dmat4(1.0);
  rp_gltf_node_callback on_node = nullptr;
  void* user_data = nullptr;
};

// Loads the file's default scene (scene 0 when none is named) and adds every node it reaches, with
// id base_id + node index: one instance per node with a mesh, placed by root * the node's world
// transform. Meshes another placement of the same file built are placed, not built again.
// Atomic: on any error (rp::Error naming the file and what is wrong) nothing is added. The
// callback runs for every node once all are added.
rp_gltf_info add_gltf(Scene& scene, const GltfSource& source, const GltfPlacement& placement);

}  // namespace rp
