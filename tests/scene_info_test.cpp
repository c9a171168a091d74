// What an engine asks of a scene besides picks: rp_scene_contains, rp_scene_bounds (tight world
// boxes of every kind), rp_scene_stats, and error callbacks per context.
#include "support.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <cmath>
#include <string>
#include <vector>

namespace {

using testing::HasSubstr;

struct Box {
  float min[3], max[3];
};
Box bounds_of(rp_scene scene, rp_id id) {
  Box box;
  EXPECT_EQ(rp_scene_bounds(scene, id, box.min, box.max), RP_OK) << rp_last_error();
  return box;
}
void expect_box(const Box& box, glm::dvec3 lo, glm::dvec3 hi, const char* what) {
  for (int k = 0; k < 3; ++k) {
    // Outward, and within a float's rounding of the exact box.
    EXPECT_LE(double(box.min[k]), lo[k]) << what << " axis " << k;
    EXPECT_GE(double(box.max[k]), hi[k]) << what << " axis " << k;
    EXPECT_NEAR(box.min[k], lo[k], 1e-6 * std::max(1.0, std::fabs(lo[k]))) << what << " axis " << k;
    EXPECT_NEAR(box.max[k], hi[k], 1e-6 * std::max(1.0, std::fabs(hi[k]))) << what << " axis " << k;
  }
}

}  // namespace

TEST(SceneInfo, ContainsAndBoundsOfEveryKind) {
  rptest::Context context;
  rptest::Scene scene(context);
  const rp_sphere sphere = {{0.1f, 2, -3}, 0.7f, 1};
  const rp_aabb aabb = {{-1, -2, -3}, {4, 5, 6}, 2};
  const float s = std::sqrt(0.5f);
  const rp_obb obb = {{10, 0, 0}, {1, 2, 3}, {0, 0, s, s}, 3};  // 90 degrees about z
  ASSERT_EQ(rp_scene_add_spheres(scene, &sphere, 1), RP_OK);
  ASSERT_EQ(rp_scene_add_aabbs(scene, &aabb, 1), RP_OK);
  ASSERT_EQ(rp_scene_add_obbs(scene, &obb, 1), RP_OK);
  // A mesh with an unused far vertex: bounds follow the triangles.
  const float vertices[] = {0, 0, 0, 1, 0, 0, 0, 2, 0, 100, 100, 100};
  const uint32_t triangle[] = {0, 1, 2};
  const rp_mesh mesh = {vertices, 4, 0, triangle, 1, 4, nullptr, 0};
  ASSERT_EQ(rp_scene_add_mesh(scene, &mesh), RP_OK);
  for (rp_id id : {1, 2, 3, 4}) EXPECT_EQ(rp_scene_contains(scene, id), 1) << "before any commit";
  EXPECT_EQ(rp_scene_contains(scene, 5), 0);
  EXPECT_EQ(rp_scene_contains(nullptr, 1), 0);

  expect_box(bounds_of(scene, 1), {0.1 - 0.7, 2 - 0.7, -3 - 0.7}, {0.1 + 0.7, 2 + 0.7, -3 + 0.7}, "sphere");
  expect_box(bounds_of(scene, 2), {-1, -2, -3}, {4, 5, 6}, "aabb");
  expect_box(bounds_of(scene, 3), {8, -1, -3}, {12, 1, 3}, "obb turned about z");
  expect_box(bounds_of(scene, 4), {0, 0, 0}, {1, 2, 0}, "mesh");
  const glm::mat4 placed = glm::scale(glm::translate(glm::mat4(1), glm::vec3(5, 0, 0)), glm::vec3(2, 3, 1));
  ASSERT_EQ(rp_scene_set_transform(scene, 4, glm::value_ptr(placed)), RP_OK);
  expect_box(bounds_of(scene, 4), {5, 0, 0}, {7, 6, 0}, "mesh under a transform, not yet committed");

  // An instance: a sphere under a non-uniform scale is bounded as its ellipsoid.
  rptest::Prototype prototype(context);
  const rp_sphere member = {{0, 0, 0}, 1, 0};
  ASSERT_EQ(rp_prototype_add_spheres(prototype, &member, 1), RP_OK);
  ASSERT_EQ(rp_prototype_commit(prototype), RP_OK);
  const glm::mat4 ellipsoid =
      glm::rotate(glm::scale(glm::translate(glm::mat4(1), glm::vec3(0, 0, -20)), glm::vec3(4, 1, 1)),
                  glm::radians(90.0f), glm::vec3(0, 0, 1));
  ASSERT_EQ(rp_scene_add_instance(scene, prototype, glm::value_ptr(ellipsoid), 6), RP_OK);
  expect_box(bounds_of(scene, 6), {-4, -1, -21}, {4, 1, -19}, "scaled sphere instance");

  float min[3] = {7, 7, 7}, max[3] = {7, 7, 7};
  EXPECT_EQ(rp_scene_bounds(scene, 99, min, max), RP_ERROR_INVALID_OPERATION);
  EXPECT_THAT(rp_last_error(), HasSubstr("id 99 (0x63) is not in this scene"));
  EXPECT_EQ(min[0], 7.0f);
  EXPECT_EQ(rp_scene_bounds(scene, 1, nullptr, max), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(rp_scene_bounds(nullptr, 1, min, max), RP_ERROR_INVALID_ARGUMENT);

  // Nothing to hit: an empty mesh.
  const rp_mesh empty = {nullptr, 0, 0, nullptr, 0, 8, nullptr, 0};
  ASSERT_EQ(rp_scene_add_mesh(scene, &empty), RP_OK);
  const Box none = bounds_of(scene, 8);
  EXPECT_EQ(none.min[0], INFINITY);
  EXPECT_EQ(none.max[2], -INFINITY);
  ASSERT_EQ(rp_scene_remove(scene, 2), RP_OK);
  EXPECT_EQ(rp_scene_contains(scene, 2), 0);
}

TEST(SceneInfo, StatsCountKindsAndSayWhatTheLastCommitDid) {
  rptest::Context context;
  rptest::Scene scene(context);
  rp_scene_info info = {};
  ASSERT_EQ(rp_scene_stats(scene, &info, sizeof info), RP_OK);
  EXPECT_EQ(info.commits, 0u);
  std::vector<rp_sphere> spheres;
  for (rp_id i = 0; i < 50; ++i) spheres.push_back({{float(i), 0, -10}, 0.4f, i});
  ASSERT_EQ(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), RP_OK);
  const rp_aabb aabb = {{0, 5, -10}, {1, 6, -9}, 100};
  ASSERT_EQ(rp_scene_add_aabbs(scene, &aabb, 1), RP_OK);
  const float vertices[] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const uint32_t triangle[] = {0, 1, 2};
  const rp_mesh mesh = {vertices, 3, 0, triangle, 1, 200, nullptr, 0};
  ASSERT_EQ(rp_scene_add_mesh(scene, &mesh), RP_OK);
  ASSERT_EQ(rp_scene_stats(scene, &info, sizeof info), RP_OK);
  EXPECT_EQ(info.spheres, 50u);
  EXPECT_EQ(info.aabbs, 1u);
  EXPECT_EQ(info.obbs, 0u);
  EXPECT_EQ(info.meshes, 1u);
  EXPECT_EQ(info.pending, 1u);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  ASSERT_EQ(rp_scene_stats(scene, &info, sizeof info), RP_OK);
  EXPECT_EQ(info.commits, 1u);
  EXPECT_EQ(info.pending, 0u);
  EXPECT_EQ(info.last_commit_rebuilt, 1u);
  EXPECT_EQ(info.last_commit_refitted, 0u);

  // The first move rebuilds into a refittable structure; the second refits it in place.
  for (int move = 0; move < 2; ++move) {
    spheres[3].center[1] += 1.0f;
    ASSERT_EQ(rp_scene_update_spheres(scene, &spheres[3], 1), RP_OK);
    ASSERT_EQ(rp_scene_commit(scene), RP_OK);
    ASSERT_EQ(rp_scene_stats(scene, &info, sizeof info), RP_OK);
    EXPECT_EQ(info.last_commit_rebuilt, move == 0 ? 1u : 0u) << "move " << move;
    EXPECT_EQ(info.last_commit_refitted, move == 0 ? 0u : 1u) << "move " << move;
  }
  EXPECT_EQ(info.commits, 3u);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);  // nothing to do: not counted
  ASSERT_EQ(rp_scene_stats(scene, &info, sizeof info), RP_OK);
  EXPECT_EQ(info.commits, 3u);

  rptest::Prototype prototype(context);
  const rp_sphere member = {{0, 0, 0}, 1, 0};
  ASSERT_EQ(rp_prototype_add_spheres(prototype, &member, 1), RP_OK);
  ASSERT_EQ(rp_prototype_commit(prototype), RP_OK);
  const glm::mat4 at = glm::translate(glm::mat4(1), glm::vec3(0, 0, -30));
  ASSERT_EQ(rp_scene_add_instance(scene, prototype, glm::value_ptr(at), 300), RP_OK);
  ASSERT_EQ(rp_scene_update_mesh_vertices(scene, 200, vertices, 3, 0), RP_OK);
  ASSERT_EQ(rp_scene_stats(scene, &info, sizeof info), RP_OK);
  EXPECT_EQ(info.instances, 1u);
  EXPECT_EQ(info.deforming_meshes, 1u);
  EXPECT_EQ(info.gltf_nodes, 0u);
  EXPECT_EQ(info.pending, 1u);

  // An older, shorter struct gets its prefix.
  rp_scene_info prefix;
  std::memset(&prefix, 0xEE, sizeof prefix);
  ASSERT_EQ(rp_scene_stats(scene, &prefix, offsetof(rp_scene_info, aabbs)), RP_OK);
  EXPECT_EQ(prefix.spheres, 50u);
  EXPECT_EQ(prefix.aabbs, size_t(0xEEEEEEEEEEEEEEEEull));
  EXPECT_EQ(rp_scene_stats(scene, &info, 0), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(rp_scene_stats(nullptr, &info, sizeof info), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(rp_scene_stats(scene, nullptr, sizeof info), RP_ERROR_INVALID_ARGUMENT);
}

namespace {

struct Heard {
  std::vector<std::string> messages;
};
void hear(void* user, rp_result, const char* message) { static_cast<Heard*>(user)->messages.push_back(message); }

// A callback that replaces itself (must not wait for itself) and fails a call of its own.
void replace_self(void* user, rp_result, const char*) {
  rp_context context = static_cast<rp_context>(user);
  EXPECT_EQ(rp_context_set_error_callback(context, nullptr, nullptr), RP_OK);
  EXPECT_EQ(rp_scene_remove(nullptr, 1), RP_ERROR_INVALID_ARGUMENT);
}

}  // namespace

TEST(SceneInfo, EachContextHearsItsOwnFailures) {
  rptest::Context first, second;
  rptest::Scene first_scene(first), second_scene(second);
  rptest::Prototype second_prototype(second);
  Heard a, b, everyone;
  ASSERT_EQ(rp_context_set_error_callback(first, hear, &a), RP_OK);
  ASSERT_EQ(rp_context_set_error_callback(second, hear, &b), RP_OK);
  rp_set_error_callback(hear, &everyone);

  EXPECT_EQ(rp_scene_remove(first_scene, 41), RP_ERROR_INVALID_OPERATION);
  EXPECT_EQ(rp_scene_remove(second_scene, 42), RP_ERROR_INVALID_OPERATION);
  const rp_sphere bad = {{0, 0, 0}, -1, 1};
  EXPECT_EQ(rp_prototype_add_spheres(second_prototype, &bad, 1), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(rp_context_memory_usage(first, nullptr), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(rp_scene_remove(nullptr, 43), RP_ERROR_INVALID_ARGUMENT);  // no context: process-wide only
  rp_set_error_callback(nullptr, nullptr);

  ASSERT_EQ(a.messages.size(), 2u);
  EXPECT_THAT(a.messages[0], HasSubstr("id 41 (0x29)"));
  EXPECT_THAT(a.messages[1], HasSubstr("rp_context_memory_usage: bytes is NULL"));
  ASSERT_EQ(b.messages.size(), 2u);
  EXPECT_THAT(b.messages[0], HasSubstr("id 42 (0x2a)"));
  EXPECT_THAT(b.messages[1], HasSubstr("rp_prototype_add_spheres"));
  EXPECT_EQ(everyone.messages.size(), 5u);

  // NULL removes it; a callback may replace itself from inside.
  ASSERT_EQ(rp_context_set_error_callback(second, nullptr, nullptr), RP_OK);
  EXPECT_EQ(rp_scene_remove(second_scene, 42), RP_ERROR_INVALID_OPERATION);
  EXPECT_EQ(b.messages.size(), 2u);
  ASSERT_EQ(rp_context_set_error_callback(first, replace_self, first.handle), RP_OK);
  EXPECT_EQ(rp_scene_remove(first_scene, 41), RP_ERROR_INVALID_OPERATION);
  EXPECT_EQ(rp_scene_remove(first_scene, 41), RP_ERROR_INVALID_OPERATION);  // no callback now
  EXPECT_EQ(rp_context_set_error_callback(nullptr, hear, &a), RP_ERROR_INVALID_ARGUMENT);
}
