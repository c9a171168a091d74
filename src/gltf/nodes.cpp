#include "gltf/nodes.hpp"

#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <cmath>

namespace rp {

glm::dmat4 local_transform(const tinygltf::Node& node, const GltfFile& file, size_t index) {
  const std::string where = "node " + std::to_string(index);
  auto require_finite = [&](const std::vector<double>& values, const char* field) {
    for (double v : values)
      if (!std::isfinite(v)) file.fail(RP_ERROR_PARSE, where + "." + field + " has a non-finite value");
  };
  if (!node.matrix.empty()) {
    if (node.matrix.size() != 16)
      file.fail(RP_ERROR_PARSE, where + ".matrix has " + std::to_string(node.matrix.size()) + " values, not 16");
    require_finite(node.matrix, "matrix");
    const double* m = node.matrix.data();
    if (m[3] != 0.0 || m[7] != 0.0 || m[11] != 0.0 || m[15] != 1.0)
      file.fail(RP_ERROR_PARSE, where + ".matrix has last row " + show(m[3]) + " " + show(m[7]) + " " + show(m[11]) +
                                    " " + show(m[15]) + "; glTF node matrices are affine (0 0 0 1)");
    return glm::make_mat4(m);
  }
  glm::dmat4 m(1.0);
  if (!node.translation.empty()) {
    if (node.translation.size() != 3) file.fail(RP_ERROR_PARSE, where + ".translation does not have 3 values");
    require_finite(node.translation, "translation");
    m = glm::translate(m, glm::dvec3(node.translation[0], node.translation[1], node.translation[2]));
  }
  if (!node.rotation.empty()) {
    if (node.rotation.size() != 4) file.fail(RP_ERROR_PARSE, where + ".rotation does not have 4 values");
    require_finite(node.rotation, "rotation");
    const glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
    const double length = glm::length(q);
    if (!(length > 0)) file.fail(RP_ERROR_PARSE, where + ".rotation is a zero quaternion");
    m = m * glm::mat4_cast(q / length);
  }
  if (!node.scale.empty()) {
    if (node.scale.size() != 3) file.fail(RP_ERROR_PARSE, where + ".scale does not have 3 values");
    require_finite(node.scale, "scale");
    m = glm::scale(m, glm::dvec3(node.scale[0], node.scale[1], node.scale[2]));
  }
  return m;
}

namespace {

// Each node's parent (-1 for a root) after checking that the nodes form trees: children in
// range, one parent at most, no cycle, anywhere in the file.
std::vector<int> parents(const tinygltf::Model& model, const GltfFile& file) {
  const size_t n = model.nodes.size();
  std::vector<int> parent(n, -1);
  for (size_t i = 0; i < n; ++i)
    for (int child : model.nodes[i].children) {
      if (child < 0 || size_t(child) >= n)
        file.fail(RP_ERROR_PARSE, "node " + std::to_string(i) + " has child " + std::to_string(child) +
                                      ", which is out of range (the file has " + std::to_string(n) + " nodes)");
      if (parent[size_t(child)] >= 0)
        file.fail(RP_ERROR_PARSE, "node " + std::to_string(child) + " has two parents (nodes " +
                                      std::to_string(parent[size_t(child)]) + " and " + std::to_string(i) + ")");
      parent[size_t(child)] = int(i);
    }
  // With one parent each, a cycle is a loop of parent links: walk up from every node, marking the
  // walk, until a root or a node already known to reach one.
  enum : uint8_t { unseen, on_walk, reaches_root };
  std::vector<uint8_t> state(n, unseen);
  std::vector<size_t> walk;
  for (size_t start = 0; start < n; ++start) {
    walk.clear();
    size_t at = start;
    while (state[at] == unseen) {
      state[at] = on_walk;
      walk.push_back(at);
      if (parent[at] < 0) break;
      at = size_t(parent[at]);
    }
    if (state[at] == on_walk && parent[at] >= 0)
      file.fail(RP_ERROR_PARSE, "node " + std::to_string(at) + " is its own ancestor (a cycle in the node graph)");
    for (size_t w : walk) state[w] = reaches_root;
  }
  return parent;
}

}  // namespace

std::vector<SceneNode> scene_nodes(const tinygltf::Model& model, const GltfFile& file, size_t scene_index) {
  const std::vector<int> parent = parents(model, file);
  const std::vector<int>& roots = model.scenes[scene_index].nodes;
  // The graph is trees, so a walk from distinct roots that have no parent reaches each node once.
  std::vector<uint8_t> is_root(model.nodes.size(), 0);
  for (int root : roots) {
    if (root < 0 || size_t(root) >= model.nodes.size())
      file.fail(RP_ERROR_PARSE, "scene " + std::to_string(scene_index) + " names node " + std::to_string(root) +
                                    ", which is out of range");
    if (is_root[size_t(root)] || parent[size_t(root)] >= 0)
      file.fail(RP_ERROR_PARSE, "node " + std::to_string(root) + " is reached twice from the scene's roots");
    is_root[size_t(root)] = 1;
  }
  std::vector<SceneNode> reached;
  struct Pending {
    size_t index;
    int parent;
    glm::dmat4 parent_world;
  };
  std::vector<Pending> stack;
  for (auto root = roots.rbegin(); root != roots.rend(); ++root) stack.push_back({size_t(*root), -1, glm::dmat4(1.0)});
  while (!stack.empty()) {
    const Pending at = stack.back();
    stack.pop_back();
    const tinygltf::Node& node = model.nodes[at.index];
    const glm::dmat4 local = local_transform(node, file, at.index);
    const glm::dmat4 world = at.parent_world * local;
    reached.push_back(SceneNode{at.index, at.parent, local, world});
    for (auto child = node.children.rbegin(); child != node.children.rend(); ++child)
      stack.push_back({size_t(*child), int(at.index), world});
  }
  return reached;
}

}  // namespace rp
