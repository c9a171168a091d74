// The glTF node graph: each node's local transform, the graph's shape (trees: children in range,
// one parent each, no cycle), and the world transform of every node reached from a scene.
#pragma once

#include "gltf/file.hpp"

#include <glm/mat4x4.hpp>

#include <vector>

namespace rp {

struct SceneNode {
  size_t node;       // index in the file
  int parent;        // its parent's index, or -1 for a root of the scene
  glm::dmat4 local;  // parent from node (the node's own transform)
  glm::dmat4 world;  // the file's scene from the node's local space
};

// A node's own transform (parent from node), checked (finite, affine, a non-zero quaternion).
glm::dmat4 local_transform(const tinygltf::Node& node, const GltfFile& file, size_t index);

// Every node that scene `scene_index` reaches from its roots, parents first.
std::vector<SceneNode> scene_nodes(const tinygltf::Model& model, const GltfFile& file, size_t scene_index);

}  // namespace rp
