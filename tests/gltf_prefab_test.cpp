// glTF files as an engine's prefabs: every node reached gets an id (parents too), a callback
// tells the engine each node, RP_GLTF_CHILDREN_FOLLOW moves a node's descendants with it, and one
// file placed many times under root transforms shares its built meshes.
#include "support.hpp"
#include "test_files.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <nlohmann/json.hpp>

#include <cstring>

namespace {

using nlohmann::json;
using testing::HasSubstr;

// A prefab: node 0 "root" (no mesh) at z = -10 with children 1 "body" (x - 2) and 2 "arm" (no
// mesh, x + 2) whose child 3 "hand" is at y + 1 from it; node 4 has a mesh but no scene reaches
// it. The mesh is a grid of columns^2 squares in z = 0 over [-0.5, 0.5]^2.
std::string prefab(int columns = 1, float grid_height = 0.0f) {
  std::vector<float> xyz;
  std::vector<uint32_t> indices;
  for (int j = 0; j <= columns; ++j)
    for (int i = 0; i <= columns; ++i)
      xyz.insert(xyz.end(), {-0.5f + float(i) / float(columns), -0.5f + float(j) / float(columns), grid_height});
  for (int j = 0; j < columns; ++j)
    for (int i = 0; i < columns; ++i) {
      const uint32_t a = uint32_t(j * (columns + 1) + i), b = a + 1, c = a + uint32_t(columns + 1), d = c + 1;
      indices.insert(indices.end(), {a, b, d, a, d, c});
    }
  std::string bytes(reinterpret_cast<const char*>(xyz.data()), xyz.size() * 4);
  bytes.append(reinterpret_cast<const char*>(indices.data()), indices.size() * 4);
  const json file = {{"asset", {{"version", "2.0"}}},
                     {"scene", 0},
                     {"scenes", {{{"nodes", {0}}}}},
                     {"nodes",
                      {{{"name", "root"}, {"translation", {0, 0, -10}}, {"children", {1, 2}}},
                       {{"name", "body"}, {"mesh", 0}, {"translation", {-2, 0, 0}}},
                       {{"name", "arm"}, {"translation", {2, 0, 0}}, {"children", {3}}},
                       {{"name", "hand"}, {"mesh", 0}, {"translation", {0, 1, 0}}},
                       {{"mesh", 0}}}},
                     {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}}}}}},
                     {"accessors",
                      {{{"bufferView", 0},
                        {"componentType", 5126},
                        {"count", xyz.size() / 3},
                        {"type", "VEC3"},
                        {"min", {-0.5, -0.5, grid_height}},
                        {"max", {0.5, 0.5, grid_height}}},
                       {{"bufferView", 1}, {"componentType", 5125}, {"count", indices.size()}, {"type", "SCALAR"}}}},
                     {"bufferViews",
                      {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", xyz.size() * 4}},
                       {{"buffer", 0}, {"byteOffset", xyz.size() * 4}, {"byteLength", indices.size() * 4}}}},
                     {"buffers", {{{"byteLength", bytes.size()}, {"uri", rptest::data_uri(bytes)}}}}};
  return file.dump();
}

struct SeenNode {
  rp_gltf_node node;
  std::string name;
};
void remember(void* user, const rp_gltf_node* node) {
  static_cast<std::vector<SeenNode>*>(user)->push_back({*node, node->name});
}

rp_gltf_desc desc_of(rp_id base_id, uint32_t flags = 0, const float* root = nullptr) {
  rp_gltf_desc desc = {};
  desc.base_id = base_id;
  desc.flags = flags;
  desc.root_transform = root;
  return desc;
}

rp_result load(rp_scene scene, const std::string& file, const rp_gltf_desc& desc, rp_gltf_info* info = nullptr) {
  return rp_scene_add_gltf_memory(scene, file.data(), file.size(), nullptr, &desc, info);
}

// The distance down -z from (x, y, 0), or INFINITY.
float depth_at(rp_scene scene, float x, float y, rp_id* id = nullptr) {
  const rp_hit hit = rptest::intersect_one(scene, {x, y, 0}, {0, 0, -1});
  if (id) *id = hit.id;
  return hit.distance;
}

}  // namespace

TEST(GltfPrefabs, EveryReachedNodeGetsAnIdAndTheCallbackSeesEachOnce) {
  rptest::Context context;
  rptest::Scene scene(context);
  std::vector<SeenNode> seen;
  rp_gltf_desc desc = desc_of(100);
  desc.on_node = remember;
  desc.user_data = &seen;
  rp_gltf_info info = {};
  ASSERT_EQ(load(scene, prefab(), desc, &info), RP_OK) << rp_last_error();
  EXPECT_EQ(info.node_count, 4u);
  EXPECT_EQ(info.instance_count, 2u);
  EXPECT_EQ(info.mesh_count, 1u);
  EXPECT_EQ(info.triangle_count, 2u);
  EXPECT_EQ(info.shared_mesh_count, 0u);
  ASSERT_EQ(seen.size(), 4u);
  const char* names[] = {"root", "body", "arm", "hand"};
  const int parents[] = {-1, 0, 0, 2}, meshes[] = {-1, 0, -1, 0};
  const float x[] = {0, -2, 2, 2}, y[] = {0, 0, 0, 1};
  for (uint32_t i = 0; i < 4; ++i) {
    EXPECT_EQ(seen[i].node.index, i) << "parents first, in the file's order";
    EXPECT_EQ(seen[i].name, names[i]);
    EXPECT_EQ(seen[i].node.parent, parents[i]);
    EXPECT_EQ(seen[i].node.mesh, meshes[i]);
    EXPECT_EQ(seen[i].node.id, 100 + i);
    const float* m = seen[i].node.world;
    EXPECT_EQ(m[12], x[i]);
    EXPECT_EQ(m[13], y[i]);
    EXPECT_EQ(m[14], -10.0f);
    EXPECT_EQ(m[0], 1.0f);
    EXPECT_EQ(m[15], 1.0f);
  }
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  rp_id id = 0;
  EXPECT_FLOAT_EQ(depth_at(scene, 2, 1, &id), 10.0f);
  EXPECT_EQ(id, 103u);
  // Parents are objects: they can be hidden, masked and removed (nothing shows).
  EXPECT_EQ(rp_scene_set_enabled(scene, 100, 0), RP_OK) << rp_last_error();
  EXPECT_EQ(rp_scene_set_mask(scene, 102, 4), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_FLOAT_EQ(depth_at(scene, 2, 1), 10.0f);
  // Node 4 is reached from no scene: no id.
  EXPECT_EQ(rp_scene_remove(scene, 104), RP_ERROR_INVALID_OPERATION);
  EXPECT_EQ(rp_scene_remove(scene, 102), RP_OK) << rp_last_error();
  EXPECT_EQ(rp_scene_remove(scene, 102), RP_ERROR_INVALID_OPERATION);
}

TEST(GltfPrefabs, ChildrenFollowTheirParentOnlyWhenAsked) {
  rptest::Context context;
  rptest::Scene follow(context), alone(context);
  ASSERT_EQ(load(follow, prefab(), desc_of(0, RP_GLTF_CHILDREN_FOLLOW)), RP_OK) << rp_last_error();
  ASSERT_EQ(load(alone, prefab(), desc_of(0)), RP_OK) << rp_last_error();
  // The root moves from z = -10 to z = -20 and 5 along x.
  const glm::mat4 root = glm::translate(glm::mat4(1), glm::vec3(5, 0, -20));
  for (rp_scene scene : {follow.handle, alone.handle}) {
    ASSERT_EQ(rp_scene_set_transform(scene, 0, glm::value_ptr(root)), RP_OK) << rp_last_error();
    ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  }
  EXPECT_FLOAT_EQ(depth_at(follow, 3, 0), 20.0f) << "the body, at root + (-2, 0, 0)";
  EXPECT_FLOAT_EQ(depth_at(follow, 7, 1), 20.0f) << "the hand, two levels down";
  EXPECT_FLOAT_EQ(depth_at(follow, -2, 0), INFINITY);
  EXPECT_FLOAT_EQ(depth_at(alone, -2, 0), 10.0f) << "without the flag, children stay";
  EXPECT_FLOAT_EQ(depth_at(alone, 3, 0), INFINITY);

  // The arm moves by itself, relative to nothing but its own new world transform; the hand
  // follows, and the arm keeps its new place relative to the root when the root moves again.
  const glm::mat4 arm = glm::translate(glm::mat4(1), glm::vec3(5, 4, -30));
  ASSERT_EQ(rp_scene_set_transform(follow, 2, glm::value_ptr(arm)), RP_OK);
  ASSERT_EQ(rp_scene_commit(follow), RP_OK);
  EXPECT_FLOAT_EQ(depth_at(follow, 5, 5), 30.0f);
  EXPECT_FLOAT_EQ(depth_at(follow, 3, 0), 20.0f) << "the body stays";
  const glm::mat4 back = glm::translate(glm::mat4(1), glm::vec3(0, 0, -20));
  ASSERT_EQ(rp_scene_set_transform(follow, 0, glm::value_ptr(back)), RP_OK);
  ASSERT_EQ(rp_scene_commit(follow), RP_OK);
  EXPECT_FLOAT_EQ(depth_at(follow, 0, 5), 30.0f) << "the hand: root + (0, 4, -10) + (0, 1, 0)";
  EXPECT_FLOAT_EQ(depth_at(follow, -2, 0), 20.0f);

  // A removed arm leaves the hand where it is, following nothing.
  ASSERT_EQ(rp_scene_remove(follow, 2), RP_OK);
  ASSERT_EQ(rp_scene_set_transform(follow, 0, glm::value_ptr(root)), RP_OK);
  ASSERT_EQ(rp_scene_commit(follow), RP_OK);
  EXPECT_FLOAT_EQ(depth_at(follow, 0, 5), 30.0f);
  EXPECT_FLOAT_EQ(depth_at(follow, 3, 0), 20.0f);

  // A move that would carry a descendant out of Embree's range is refused whole.
  const glm::mat4 far = glm::translate(glm::mat4(1), glm::vec3(1.85e18f, 0, 0));
  EXPECT_EQ(rp_scene_set_transform(follow, 0, glm::value_ptr(far)), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_THAT(rp_last_error(), HasSubstr("id 1 (0x1), a descendant of id 0 (0x0), under the moved transform"));
  ASSERT_EQ(rp_scene_commit(follow), RP_OK);
  EXPECT_FLOAT_EQ(depth_at(follow, 3, 0), 20.0f);
}

TEST(GltfPrefabs, PlacementsOfOneFileShareItsMeshes) {
  rptest::Context context;
  rptest::Scene scene(context);
  const std::string file = prefab(100);  // 20,000 triangles
  size_t before = 0, after_first = 0, after_second = 0, after_third = 0;
  ASSERT_EQ(rp_context_memory_usage(context, &before), RP_OK);
  rp_gltf_info info = {};
  ASSERT_EQ(load(scene, file, desc_of(0), &info), RP_OK) << rp_last_error();
  EXPECT_EQ(info.shared_mesh_count, 0u);
  ASSERT_EQ(rp_context_memory_usage(context, &after_first), RP_OK);
  for (int placement = 1; placement <= 2; ++placement) {
    const glm::mat4 root = glm::translate(glm::mat4(1), glm::vec3(50.0f * placement, 0, 0));
    ASSERT_EQ(load(scene, file, desc_of(1000 * rp_id(placement), 0, glm::value_ptr(root)), &info), RP_OK)
        << rp_last_error();
    EXPECT_EQ(info.mesh_count, 1u);
    EXPECT_EQ(info.shared_mesh_count, 1u);
    EXPECT_EQ(info.triangle_count, 20000u);
    EXPECT_EQ(info.node_count, 4u);
    ASSERT_EQ(rp_context_memory_usage(context, placement == 1 ? &after_second : &after_third), RP_OK);
  }
  const size_t first = after_first - before, second = after_second - after_first;
  EXPECT_LT(second * 20, first) << "a second placement holds no second copy of the mesh";
  std::printf("[ prefab       ] 20,000-triangle file: first placement %zu bytes, second %zu, third %zu\n", first,
              second, after_third - after_second);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  rp_id id = 0;
  EXPECT_FLOAT_EQ(depth_at(scene, 100 + 2, 1, &id), 10.0f);
  EXPECT_EQ(id, 2003u);
  EXPECT_FLOAT_EQ(depth_at(scene, 50 - 2, 0, &id), 10.0f);
  EXPECT_EQ(id, 1001u);

  // Other bytes are another file; the same bytes from disk are the same file.
  ASSERT_EQ(load(scene, prefab(100, 0.25f), desc_of(3000), &info), RP_OK);
  EXPECT_EQ(info.shared_mesh_count, 0u);
  rptest::TempDir dir("raypick-prefab");
  rptest::write_file(dir.path() / "prefab.gltf", file);
  rp_gltf_desc from_disk = desc_of(4000);
  ASSERT_EQ(rp_scene_add_gltf(scene, (dir.path() / "prefab.gltf").c_str(), &from_disk, &info), RP_OK)
      << rp_last_error();
  EXPECT_EQ(info.shared_mesh_count, 1u);

  // Once no scene holds the meshes any more, the next load builds them again.
  rptest::Scene other(context);
  for (rp_id base : {0, 1000, 2000, 4000})
    for (rp_id node : {0, 1, 2, 3}) ASSERT_EQ(rp_scene_remove(scene, base + node), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  ASSERT_EQ(load(other, file, desc_of(0), &info), RP_OK);
  EXPECT_EQ(info.shared_mesh_count, 0u);
}

TEST(GltfPrefabs, ALoadWhoseParentIdIsTakenAddsNothing) {
  rptest::Context context;
  rptest::Scene scene(context);
  const rp_sphere taken = {{0, 0, -50}, 1, 12};  // node 2 (a parent) of base 10
  ASSERT_EQ(rp_scene_add_spheres(scene, &taken, 1), RP_OK);
  std::vector<SeenNode> seen;
  rp_gltf_desc desc = desc_of(10);
  desc.on_node = remember;
  desc.user_data = &seen;
  EXPECT_EQ(load(scene, prefab(), desc), RP_ERROR_INVALID_OPERATION);
  EXPECT_THAT(rp_last_error(), HasSubstr("node id 12 (0xc) is already used"));
  EXPECT_TRUE(seen.empty()) << "no callback for a failed load";
  for (rp_id id : {10, 11, 13}) EXPECT_EQ(rp_scene_remove(scene, id), RP_ERROR_INVALID_OPERATION);
  const float nan_root[16] = {NAN, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  desc = desc_of(20, 0, nan_root);
  EXPECT_EQ(load(scene, prefab(), desc), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_THAT(rp_last_error(), HasSubstr("desc->root_transform"));
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_FLOAT_EQ(depth_at(scene, 0, 0), 49.0f) << "only the sphere";
}

// A glTF root stretched by (1e-6, 1e6, 1), determinant 1, places the file: its body mesh is a
// strip 1e-6 wide and 1e6 tall, 10 along the view axis.
TEST(Prefab, AStretchedRootTransformIsInvertible) {
  rptest::Context context;
  rptest::Scene scene(context);
  const float root[16] = {1e-6f, 0, 0, 0, 0, 1e6f, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  ASSERT_EQ(load(scene, prefab(), desc_of(100, 0, root)), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_hit body = rptest::intersect_one(scene, {-2e-6f, 4e5f, 0}, {0, 0, -1});
  EXPECT_EQ(body.id, 101u);
  EXPECT_NEAR(body.distance, 10.0f, 1e-5f);
  EXPECT_EQ(rptest::intersect_one(scene, {-2e-6f, 6e5f, 0}, {0, 0, -1}).id, RP_INVALID_ID);
}
