// The glTF node graph: each node's local transform, the graph's shape (trees: children in range,
// one parent each, no cycle), and the world transform of every node reached from a scene.
#pragma once

#include "gltf_file.hpp"

#include <glm/mat4x4.hpp>

#include <vector>

namespace rp {

struct PlacedNode {
  size_t node;       // index in the file
  glm::dmat4 world;  // world from the node's local space
};

// The nodes with a mesh that scene `scene_index` reaches from its roots, parents first.
std::vector<PlacedNode> placed_mesh_nodes(const tinygltf::Model& model, const GltfFile& file, size_t scene_index);

}  // namespace rp
