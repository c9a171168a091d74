// Every kind of bad input gets the contract's error and a message naming what was wrong, and
// changes nothing: the scene answers exactly as before, and the ids of a failed add stay free.
#include "c_callers.h"
#include "support.hpp"

#include <gmock/gmock.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>
#include <cstdlib>
#include <limits>
#include <string>

using namespace rptest;
using ::testing::HasSubstr;

namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();
const float kInf = std::numeric_limits<float>::infinity();

// A scene with one object of every kind, and a fixed fan of rays over it.
class BadInput : public ::testing::Test {
 protected:
  Context context;
  Scene scene{context};
  std::vector<rp_ray> probes;

  void SetUp() override {
    const rp_sphere sphere = {{-3, 0, -10}, 1, 1};
    const rp_aabb aabb = {{-1, -1, -11}, {1, 1, -9}, 2};
    const rp_obb obb = {{3, 0, -10}, {1, 1, 1}, {0, 0, 0.38268343f, 0.92387953f}, 3};
    const float vertices[] = {-5, -3, -12, 5, -3, -12, 0, 3, -12};
    const uint32_t indices[] = {0, 1, 2};
    const rp_mesh mesh = {vertices, 3, 0, indices, 1, 4, nullptr, 0};
    ASSERT_EQ(rp_scene_add_spheres(scene, &sphere, 1), RP_OK);
    ASSERT_EQ(rp_scene_add_aabbs(scene, &aabb, 1), RP_OK);
    ASSERT_EQ(rp_scene_add_obbs(scene, &obb, 1), RP_OK);
    ASSERT_EQ(rp_scene_add_mesh(scene, &mesh), RP_OK);
    ASSERT_EQ(rp_scene_commit(scene), RP_OK);
    for (int i = 0; i <= 40; ++i)
      for (int j = 0; j <= 10; ++j)
        probes.push_back(rp_ray{{0, 0, 0}, {-0.6f + 0.03f * i, -0.3f + 0.06f * j, -1}, 0, kInf});
    before_ = intersect_batch(scene, probes);
  }

  // The failed call changed nothing: after a commit the scene answers bit for bit as before.
  void expect_unchanged() {
    ASSERT_EQ(rp_scene_commit(scene), RP_OK);
    const std::vector<rp_hit> after = intersect_batch(scene, probes);
    size_t hits = 0;
    for (size_t i = 0; i < probes.size(); ++i) {
      EXPECT_TRUE(same_hit_bits(before_[i], after[i])) << "probe " << i;
      hits += before_[i].id != RP_INVALID_ID;
    }
    EXPECT_GT(hits, probes.size() / 4);  // the probes do see the objects
  }

  void expect_error(rp_result actual, rp_result expected, const std::string& words) {
    EXPECT_EQ(actual, expected) << rp_last_error();
    EXPECT_THAT(rp_last_error(), HasSubstr(words));
  }

  std::vector<rp_hit> before_;
};

std::vector<rp_sphere> good_spheres(size_t n, rp_id first_id) {
  std::vector<rp_sphere> spheres(n);
  for (size_t i = 0; i < n; ++i)
    spheres[i] = rp_sphere{{float(i % 100), 50.0f + float(i / 100), -20}, 0.4f, first_id + i};
  return spheres;
}

}  // namespace

TEST_F(BadInput, NullHandlesAndArrays) {
  const rp_sphere sphere = {{0, 0, 0}, 1, 100};
  expect_error(rp_scene_add_spheres(nullptr, &sphere, 1), RP_ERROR_INVALID_ARGUMENT, "scene is NULL");
  expect_error(rp_scene_add_spheres(scene, nullptr, 3), RP_ERROR_INVALID_ARGUMENT, "spheres is NULL but count is 3");
  expect_error(rp_scene_add_aabbs(scene, nullptr, 1), RP_ERROR_INVALID_ARGUMENT, "aabbs is NULL");
  expect_error(rp_scene_add_obbs(scene, nullptr, 1), RP_ERROR_INVALID_ARGUMENT, "obbs is NULL");
  expect_error(rp_scene_add_mesh(scene, nullptr), RP_ERROR_INVALID_ARGUMENT, "mesh is NULL");
  expect_error(rp_scene_commit(nullptr), RP_ERROR_INVALID_ARGUMENT, "scene is NULL");
  rp_scene out = nullptr;
  expect_error(rp_scene_create(nullptr, &out), RP_ERROR_INVALID_ARGUMENT, "context is NULL");
  EXPECT_EQ(out, nullptr);
  expect_error(rp_scene_create(context, nullptr), RP_ERROR_INVALID_ARGUMENT, "out is NULL");
  expect_error(rp_context_create(nullptr, nullptr), RP_ERROR_INVALID_ARGUMENT, "out is NULL");
  rp_hit hit;
  rp_camera camera = look_at_camera({0, 0, 0}, {0, 0, -1});
  const float xy[2] = {1, 1};
  expect_error(rp_pick(nullptr, &camera, xy, 1, &hit, nullptr), RP_ERROR_INVALID_ARGUMENT, "scene is NULL");
  expect_error(rp_pick(scene, nullptr, xy, 1, &hit, nullptr), RP_ERROR_INVALID_ARGUMENT, "camera is NULL");
  expect_error(rp_pick(scene, &camera, nullptr, 1, &hit, nullptr), RP_ERROR_INVALID_ARGUMENT, "xy is NULL");
  expect_error(rp_pick(scene, &camera, xy, 1, nullptr, nullptr), RP_ERROR_INVALID_ARGUMENT, "hits is NULL");
  expect_error(rp_intersect(scene, nullptr, 2, &hit, nullptr), RP_ERROR_INVALID_ARGUMENT, "rays is NULL");
  rp_ray ray;
  expect_error(rp_camera_ray(nullptr, 0, 0, &ray), RP_ERROR_INVALID_ARGUMENT, "camera is NULL");
  expect_error(rp_camera_ray(&camera, 0, 0, nullptr), RP_ERROR_INVALID_ARGUMENT, "out is NULL");
  // Empty arrays may be NULL.
  EXPECT_EQ(rp_scene_add_spheres(scene, nullptr, 0), RP_OK);
  EXPECT_EQ(rp_scene_add_aabbs(scene, nullptr, 0), RP_OK);
  EXPECT_EQ(rp_scene_add_obbs(scene, nullptr, 0), RP_OK);
  EXPECT_EQ(rp_pick(scene, &camera, nullptr, 0, nullptr, nullptr), RP_OK);
  EXPECT_EQ(rp_intersect(scene, nullptr, 0, nullptr, nullptr), RP_OK);
  rp_scene_destroy(nullptr);
  rp_context_destroy(nullptr);
  expect_unchanged();
}

TEST_F(BadInput, SphereValues) {
  std::vector<rp_sphere> spheres = good_spheres(20, 100);
  spheres[17].radius = -1;
  expect_error(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), RP_ERROR_INVALID_ARGUMENT,
               "rp_scene_add_spheres: spheres[17].radius is -1");
  spheres[17].radius = 0;
  expect_error(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), RP_ERROR_INVALID_ARGUMENT,
               "spheres[17].radius is 0");
  spheres[17].radius = kInf;
  expect_error(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), RP_ERROR_INVALID_ARGUMENT,
               "spheres[17].radius is inf");
  spheres[17].radius = 1;
  spheres[3].center[1] = kNaN;
  expect_error(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), RP_ERROR_INVALID_ARGUMENT,
               "spheres[3].center[1] is nan");
  expect_unchanged();
}

TEST_F(BadInput, FailureOnTheLastOfTenThousandAddsNothing) {
  std::vector<rp_sphere> spheres = good_spheres(10000, 1000);
  spheres[9999].center[2] = -kInf;
  expect_error(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), RP_ERROR_INVALID_ARGUMENT,
               "spheres[9999].center[2] is -inf");
  expect_unchanged();
  // Every id of the failed call is still free.
  spheres[9999].center[2] = -20;
  EXPECT_EQ(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), RP_OK) << rp_last_error();
}

TEST_F(BadInput, BoxValues) {
  rp_aabb aabbs[2] = {{{0, 0, 0}, {1, 1, 1}, 100}, {{0, 2, 0}, {1, 1, 1}, 101}};
  expect_error(rp_scene_add_aabbs(scene, aabbs, 2), RP_ERROR_INVALID_ARGUMENT,
               "aabbs[1].min[1] is 2, greater than max[1] 1");
  aabbs[1].min[1] = 0;
  aabbs[1].max[0] = kNaN;
  expect_error(rp_scene_add_aabbs(scene, aabbs, 2), RP_ERROR_INVALID_ARGUMENT, "aabbs[1].max[0] is nan");

  rp_obb obbs[2] = {{{0, 0, 0}, {1, 1, 1}, {0, 0, 0, 1}, 100}, {{0, 0, 0}, {1, 1, 1}, {0, 0, 0, 0}, 101}};
  expect_error(rp_scene_add_obbs(scene, obbs, 2), RP_ERROR_INVALID_ARGUMENT, "obbs[1].rotation is a zero quaternion");
  obbs[1].rotation[3] = 1;
  obbs[0].half_extents[2] = -0.5f;
  expect_error(rp_scene_add_obbs(scene, obbs, 2), RP_ERROR_INVALID_ARGUMENT, "obbs[0].half_extents[2] is -0.5");
  obbs[0].half_extents[2] = 1;
  obbs[1].rotation[0] = kInf;
  expect_error(rp_scene_add_obbs(scene, obbs, 2), RP_ERROR_INVALID_ARGUMENT, "obbs[1].rotation[0] is inf");
  obbs[1].rotation[0] = 0;
  obbs[1].center[0] = kNaN;
  expect_error(rp_scene_add_obbs(scene, obbs, 2), RP_ERROR_INVALID_ARGUMENT, "obbs[1].center[0] is nan");
  expect_unchanged();
}

TEST_F(BadInput, MeshValues) {
  float vertices[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 5, 5};
  uint32_t indices[] = {0, 1, 2, 0, 2, 4};
  rp_mesh mesh = {vertices, 4, 0, indices, 2, 100, nullptr, 0};
  expect_error(rp_scene_add_mesh(scene, &mesh), RP_ERROR_INVALID_ARGUMENT,
               "mesh.indices[5] (triangle 1) is 4 but vertex_count is 4");
  indices[5] = 1;  // vertex 3 is now unreferenced, but it must still be finite
  vertices[10] = kNaN;
  expect_error(rp_scene_add_mesh(scene, &mesh), RP_ERROR_INVALID_ARGUMENT, "mesh.vertices[3][1] is nan");
  vertices[10] = 5;
  mesh.vertex_stride = 10;
  expect_error(rp_scene_add_mesh(scene, &mesh), RP_ERROR_INVALID_ARGUMENT, "mesh.vertex_stride is 10");
  mesh.vertex_stride = 14;
  expect_error(rp_scene_add_mesh(scene, &mesh), RP_ERROR_INVALID_ARGUMENT, "mesh.vertex_stride is 14");
  mesh.vertex_stride = 0;
  mesh.vertices = nullptr;
  expect_error(rp_scene_add_mesh(scene, &mesh), RP_ERROR_INVALID_ARGUMENT,
               "mesh.vertices is NULL but vertex_count is 4");
  mesh.vertices = vertices;
  mesh.indices = nullptr;
  expect_error(rp_scene_add_mesh(scene, &mesh), RP_ERROR_INVALID_ARGUMENT,
               "mesh.indices is NULL but triangle_count is 2");
  mesh.indices = indices;
  mesh.vertex_count = 0;
  expect_error(rp_scene_add_mesh(scene, &mesh), RP_ERROR_INVALID_ARGUMENT, "but vertex_count is 0");
  expect_unchanged();
  mesh.vertex_count = 4;
  EXPECT_EQ(rp_scene_add_mesh(scene, &mesh), RP_OK) << rp_last_error();  // id 100 stayed free
}

TEST_F(BadInput, Ids) {
  std::vector<rp_sphere> spheres = good_spheres(5, 100);
  spheres[2].id = 3;  // the OBB's id
  expect_error(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), RP_ERROR_INVALID_OPERATION,
               "spheres[2].id 3 (0x3) is already used in this scene");
  spheres[2].id = 101;  // repeats spheres[1]
  expect_error(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), RP_ERROR_INVALID_OPERATION,
               "spheres[2].id 101 (0x65) repeats spheres[1].id");
  spheres[2].id = RP_INVALID_ID;
  expect_error(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), RP_ERROR_INVALID_OPERATION,
               "spheres[2].id is RP_INVALID_ID");
  const rp_aabb aabb = {{0, 0, 0}, {1, 1, 1}, 1};  // the sphere's id, on another kind
  expect_error(rp_scene_add_aabbs(scene, &aabb, 1), RP_ERROR_INVALID_OPERATION, "aabbs[0].id 1 (0x1) is already used");
  const float vertices[] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const uint32_t indices[] = {0, 1, 2};
  const rp_mesh mesh = {vertices, 3, 0, indices, 1, 2, nullptr, 0};
  expect_error(rp_scene_add_mesh(scene, &mesh), RP_ERROR_INVALID_OPERATION, "mesh.id 2 (0x2) is already used");
  // Ids added but not yet committed count too.
  const rp_sphere pending = {{0, 0, 50}, 1, 500};
  ASSERT_EQ(rp_scene_add_spheres(scene, &pending, 1), RP_OK);
  const rp_obb clash = {{0, 0, 0}, {1, 1, 1}, {0, 0, 0, 1}, 500};
  expect_error(rp_scene_add_obbs(scene, &clash, 1), RP_ERROR_INVALID_OPERATION,
               "obbs[0].id 500 (0x1f4) is already used");
  expect_unchanged();  // the pending sphere is behind the probes
}

TEST_F(BadInput, Cameras) {
  const rp_camera good = look_at_camera({0, 0, 0}, {0, 0, -1});
  const float xy[4] = {400, 300, 10, 10};
  rp_hit hits[2];
  std::memset(hits, 0xAB, sizeof hits);
  rp_hit untouched[2];
  std::memcpy(untouched, hits, sizeof hits);
  auto expect_rejected = [&](const rp_camera& camera, const std::string& words) {
    expect_error(rp_pick(scene, &camera, xy, 2, hits, nullptr), RP_ERROR_INVALID_ARGUMENT, words);
    EXPECT_EQ(std::memcmp(hits, untouched, sizeof hits), 0) << "hits must be left untouched";
    rp_ray ray;
    expect_error(rp_camera_ray(&camera, 400, 300, &ray), RP_ERROR_INVALID_ARGUMENT, words);
  };
  rp_camera camera = good;
  camera.view[13] = kNaN;
  expect_rejected(camera, "camera.view[13] is nan");
  camera = good;
  camera.projection[0] = kInf;
  expect_rejected(camera, "camera.projection[0] is inf");
  camera = good;
  std::memset(camera.projection, 0, sizeof camera.projection);
  expect_rejected(camera, "camera.projection is not invertible");
  camera = good;
  for (int c = 0; c < 4; ++c) camera.view[c * 4 + 1] = camera.view[c * 4 + 0];  // two equal rows
  expect_rejected(camera, "camera.view is not invertible");
  camera = good;
  camera.viewport[2] = 0;
  expect_rejected(camera, "width and height must be > 0");
  camera = good;
  camera.viewport[3] = -600;
  expect_rejected(camera, "width and height must be > 0");
  camera = good;
  camera.viewport[0] = kNaN;
  expect_rejected(camera, "camera.viewport[0] is nan");
  camera = good;
  camera.flags = 8;
  expect_rejected(camera, "camera.flags has unknown bits 0x8");
  rp_ray ray;
  expect_error(rp_camera_ray(&good, kNaN, 3, &ray), RP_ERROR_INVALID_ARGUMENT, "(nan, 3) is not finite");
  expect_unchanged();
}

TEST_F(BadInput, Queries) {
  const rp_camera camera = look_at_camera({0, 0, 0}, {0, 0, -1});
  const float xy[2] = {400, 300};
  rp_hit hit;
  rp_query query{};
  query.max_distance = -1;
  expect_error(rp_pick(scene, &camera, xy, 1, &hit, &query), RP_ERROR_INVALID_ARGUMENT, "query->max_distance is -1");
  query.max_distance = kNaN;
  expect_error(rp_intersect(scene, probes.data(), 1, &hit, &query), RP_ERROR_INVALID_ARGUMENT,
               "query->max_distance is nan");
  query = rp_query{};
  query.flags = 4;
  expect_error(rp_pick(scene, &camera, xy, 1, &hit, &query), RP_ERROR_INVALID_ARGUMENT, "query->flags is 4");
  expect_unchanged();
}

// A count whose byte size overflows is invalid in every call, before anything is read.
TEST_F(BadInput, CountsWhoseByteSizeOverflows) {
  const rp_camera camera = look_at_camera({0, 0, 0}, {0, 0, -1});
  const float xy[2] = {400, 300};
  rp_hit hit;
  const rp_sphere sphere = {{0, 0, -3}, 1, 90};
  const rp_aabb aabb = {{0, 0, 0}, {1, 1, 1}, 91};
  const rp_obb obb = {{0, 0, 0}, {1, 1, 1}, {0, 0, 0, 1}, 92};
  expect_error(rp_scene_add_spheres(scene, &sphere, SIZE_MAX), RP_ERROR_INVALID_ARGUMENT,
               "spheres: count 18446744073709551615 of 24-byte elements overflows the address space");
  expect_error(rp_scene_add_aabbs(scene, &aabb, SIZE_MAX / 8), RP_ERROR_INVALID_ARGUMENT, "32-byte elements overflows");
  expect_error(rp_scene_update_obbs(scene, &obb, SIZE_MAX / 4), RP_ERROR_INVALID_ARGUMENT,
               "48-byte elements overflows");
  expect_error(rp_pick(scene, &camera, xy, SIZE_MAX / 8 + 1, &hit, nullptr), RP_ERROR_INVALID_ARGUMENT,
               "xy: count 2305843009213693952 of 8-byte elements overflows");
  expect_error(rp_pick(scene, &camera, xy, SIZE_MAX / 56 + 1, &hit, nullptr), RP_ERROR_INVALID_ARGUMENT,
               "hits: count 329406144173384851 of 56-byte elements overflows");
  expect_error(rp_intersect(scene, probes.data(), SIZE_MAX / 32 + 1, &hit, nullptr), RP_ERROR_INVALID_ARGUMENT,
               "rays: count 576460752303423488 of 32-byte elements overflows");
  // Within size_t but beyond any memory: out of memory, not an internal error.
  EXPECT_EQ(rp_scene_add_spheres(scene, &sphere, SIZE_MAX / 24), RP_ERROR_OUT_OF_MEMORY) << rp_last_error();
  expect_unchanged();
}

// A non-finite click is a flagged miss; the rest of the batch is answered, on both the short
// path (small batches) and the sorted parallel path.
TEST_F(BadInput, NonFiniteClicksAreFlaggedMisses) {
  const rp_camera camera = look_at_camera({0, 0, 0}, {0, 0, -1});
  for (size_t count : {size_t(3), size_t(5000)}) {
    std::vector<float> xy;
    for (size_t i = 0; i < count; ++i) {
      xy.push_back(400);
      xy.push_back(300);
    }
    xy[0] = kNaN;
    xy[2 * (count - 1) + 1] = kInf;
    std::vector<rp_hit> hits(count);
    const CountStats stats(context);
    ASSERT_EQ(rp_pick(scene, &camera, xy.data(), count, hits.data(), nullptr), RP_OK);
    EXPECT_EQ(stats.now().sorted_queries, count > 3 ? count : 0u);
    EXPECT_EQ(hits[0].id, RP_INVALID_ID);
    EXPECT_EQ(hits[0].flags, RP_HIT_INVALID_INPUT);
    EXPECT_EQ(hits[0].distance, INFINITY);
    EXPECT_EQ(hits[count - 1].flags, RP_HIT_INVALID_INPUT);
    for (size_t i = 1; i + 1 < count; ++i) {
      ASSERT_EQ(hits[i].id, 2u) << "click " << i;  // the AABB in the middle
      ASSERT_EQ(hits[i].flags, 0u);
    }
  }
}

TEST_F(BadInput, InvalidRaysAreFlaggedMisses) {
  const rp_ray good = {{0, 0, 0}, {0, 0, -1}, 0, kInf};
  std::vector<rp_ray> rays;
  auto with = [&](auto change) {
    rp_ray ray = good;
    change(ray);
    rays.push_back(ray);
  };
  with([](rp_ray& r) { r.origin[0] = kNaN; });
  with([](rp_ray& r) { r.origin[2] = kInf; });
  with([](rp_ray& r) { r.direction[1] = -kInf; });
  with([](rp_ray& r) { r.direction[2] = 0; });  // zero direction
  with([](rp_ray& r) { r.tmin = -1; });
  with([](rp_ray& r) { r.tmin = kNaN; });
  with([](rp_ray& r) { r.tmax = kNaN; });
  // Finite, but farther out than Embree traces from (about 1.8e18; beyond, it aborts the process).
  with([](rp_ray& r) { r.origin[0] = 2e18f; });
  with([](rp_ray& r) { r.origin[2] = -1e30f; });
  const size_t invalid = rays.size();
  with([](rp_ray& r) {
    r.tmin = 5;
    r.tmax = 4;
  });                                                 // empty interval: a plain miss
  with([](rp_ray& r) { r.direction[2] = -1e-30f; });  // tiny but not zero: a hit
  for (size_t copies : {size_t(1), size_t(100)}) {    // short path and parallel path
    std::vector<rp_ray> batch;
    for (size_t c = 0; c < copies; ++c) batch.insert(batch.end(), rays.begin(), rays.end());
    std::vector<rp_hit> hits(batch.size());
    ASSERT_EQ(rp_intersect(scene, batch.data(), batch.size(), hits.data(), nullptr), RP_OK);
    for (size_t i = 0; i < batch.size(); ++i) {
      const size_t k = i % rays.size();
      if (k < invalid) {
        EXPECT_EQ(hits[i].id, RP_INVALID_ID) << k;
        EXPECT_EQ(hits[i].flags, RP_HIT_INVALID_INPUT) << k;
      } else if (k == invalid) {
        EXPECT_EQ(hits[i].id, RP_INVALID_ID);
        EXPECT_EQ(hits[i].flags, 0u);
      } else {
        EXPECT_EQ(hits[i].id, 2u);
        EXPECT_FLOAT_EQ(hits[i].distance, 9.0f);
      }
    }
  }
}

// Embree works within +-1.844e18 in every coordinate; beyond, geometry is missed or hit wrongly
// (a triangle at 5e18 was never hit), so every way of putting geometry there is refused.
TEST_F(BadInput, GeometryBeyondEmbreesRangeIsRefused) {
  const std::string beyond = "; geometry must lie within +-1.844e18, the range Embree traces in";
  const rp_sphere far_sphere = {{1.8e18f, 0, 0}, 1e17f, 50};  // reaches 1.9e18
  expect_error(rp_scene_add_spheres(scene, &far_sphere, 1), RP_ERROR_INVALID_ARGUMENT, "spheres[0] reaches 1.9e+18");
  expect_error(rp_scene_add_spheres(scene, &far_sphere, 1), RP_ERROR_INVALID_ARGUMENT, "on axis 0" + beyond);
  const rp_aabb far_box = {{0, 0, 0}, {1, 3e18f, 1}, 51};
  expect_error(rp_scene_add_aabbs(scene, &far_box, 1), RP_ERROR_INVALID_ARGUMENT, "aabbs[0] reaches 3e+18");
  expect_error(rp_scene_add_aabbs(scene, &far_box, 1), RP_ERROR_INVALID_ARGUMENT, "on axis 1" + beyond);
  // Its center is in range, its turned corners are not.
  const rp_obb far_obb = {{0, 0, -1.74e18f}, {1e17f, 1e17f, 1e17f}, {0.38268343f, 0, 0, 0.92387953f}, 52};
  expect_error(rp_scene_add_obbs(scene, &far_obb, 1), RP_ERROR_INVALID_ARGUMENT,
               "obbs[0] reaches -1.881e+18 on axis 2");
  const float vertices[] = {0, 0, -1, 1, 0, -1, 0, 1, -5e18f};
  const uint32_t indices[] = {0, 1, 2};
  const rp_mesh far_mesh = {vertices, 3, 0, indices, 1, 53, nullptr, 0};
  expect_error(rp_scene_add_mesh(scene, &far_mesh), RP_ERROR_INVALID_ARGUMENT, "mesh.vertices[2] reaches -5e+18");
  expect_error(rp_scene_add_mesh(scene, &far_mesh), RP_ERROR_INVALID_ARGUMENT, "on axis 2" + beyond);
  const rp_sphere moved = {{-3, 0, -2e18f}, 1, 1};  // sphere 1 of the scene
  expect_error(rp_scene_update_spheres(scene, &moved, 1), RP_ERROR_INVALID_ARGUMENT, "spheres[0] reaches -2e+18");

  // Placements: an instance, and a transform for an instance or a mesh.
  rp_prototype proto;
  ASSERT_EQ(rp_prototype_create(context, &proto), RP_OK);
  expect_error(rp_prototype_add_spheres(proto, &far_sphere, 1), RP_ERROR_INVALID_ARGUMENT,
               "spheres[0] reaches 1.9e+18");
  const rp_sphere unit = {{0, 0, 0}, 1, 0};
  ASSERT_EQ(rp_prototype_add_spheres(proto, &unit, 1), RP_OK);
  ASSERT_EQ(rp_prototype_commit(proto), RP_OK);
  const glm::mat4 out_there = glm::translate(glm::mat4(1), glm::vec3(1.85e18f, 0, 0));
  expect_error(rp_scene_add_instance(scene, proto, glm::value_ptr(out_there), 60), RP_ERROR_INVALID_ARGUMENT,
               "instance id 60 (0x3c) under its transform reaches 1.85e+18");
  const glm::mat4 aside = glm::translate(glm::mat4(1), glm::vec3(0, 100, 0));
  ASSERT_EQ(rp_scene_add_instance(scene, proto, glm::value_ptr(aside), 60), RP_OK);  // id 60 stayed free
  const glm::mat4 sent_away = glm::translate(glm::mat4(1), glm::vec3(0, 0, -1.9e18f));
  expect_error(rp_scene_set_transform(scene, 60, glm::value_ptr(sent_away)), RP_ERROR_INVALID_ARGUMENT,
               "id 60 (0x3c) under this transform reaches -1.9e+18");
  expect_error(rp_scene_set_transform(scene, 60, glm::value_ptr(sent_away)), RP_ERROR_INVALID_ARGUMENT,
               "on axis 2" + beyond);
  expect_error(rp_scene_set_transform(scene, 4, glm::value_ptr(sent_away)), RP_ERROR_INVALID_ARGUMENT,
               "id 4 (0x4) under this transform reaches -1.9e+18");  // the mesh
  rp_prototype_destroy(proto);
  ASSERT_EQ(rp_scene_remove(scene, 60), RP_OK);
  expect_unchanged();

  // Just inside: accepted.
  const rp_sphere edge = {{1.8e18f, 0, 0}, 1e16f, 54};
  EXPECT_EQ(rp_scene_add_spheres(scene, &edge, 1), RP_OK) << rp_last_error();
}

// Just inside the range Embree traces from, a ray is answered; a camera whose near plane lies
// beyond it has no ray for any pixel, and its clicks are flagged misses.
TEST_F(BadInput, FarOriginsAtTheEdgeOfTheTraceableRange) {
  rp_hit hit;
  const rp_ray far = {{0, 0, 1.8e18f}, {0, 0, -1}, 0, kInf};
  ASSERT_EQ(rp_intersect(scene, &far, 1, &hit, nullptr), RP_OK);
  EXPECT_NE(hit.id, RP_INVALID_ID);  // which of the shapes 10 apart is a matter of rounding out there
  EXPECT_EQ(hit.flags, 0u);
  EXPECT_FLOAT_EQ(hit.distance, 1.8e18f);

  // An orthographic camera this far out still has well-conditioned matrices.
  const rp_camera camera = make_camera(glm::lookAt(glm::vec3(0, 0, 2e18f), glm::vec3(0), glm::vec3(0, 1, 0)),
                                       glm::ortho(-10.0f, 10.0f, -10.0f, 10.0f, 0.1f, 100.0f), 800, 600);
  rp_ray ray;
  expect_error(rp_camera_ray(&camera, 400, 300, &ray), RP_ERROR_INVALID_ARGUMENT,
               "the camera maps pixel position (400, 300) to a point on the near plane farther out than rays can "
               "start (a coordinate beyond +-1.844");
  for (size_t count : {size_t(2), size_t(5000)}) {  // short path and sorted path
    const std::vector<float> xy(2 * count, 300.0f);
    std::vector<rp_hit> hits(count);
    const CountStats stats(context);
    ASSERT_EQ(rp_pick(scene, &camera, xy.data(), count, hits.data(), nullptr), RP_OK);
    EXPECT_EQ(stats.now().sorted_queries, count > 2 ? count : 0u);
    for (size_t i = 0; i < count; ++i) {
      ASSERT_EQ(hits[i].id, RP_INVALID_ID) << i;
      ASSERT_EQ(hits[i].flags, RP_HIT_INVALID_INPUT) << i;
    }
  }
}

namespace {
struct CallbackLog {
  int calls = 0;
  rp_result last = RP_OK;
  std::string message;
};
void log_error(void* user, rp_result result, const char* message) {
  auto* log = static_cast<CallbackLog*>(user);
  ++log->calls;
  log->last = result;
  log->message = message;
}
}  // namespace

TEST_F(BadInput, ErrorCallbackSeesEveryFailure) {
  CallbackLog log;
  rp_set_error_callback(log_error, &log);
  const rp_sphere sphere = {{0, 0, 0}, -2, 100};
  EXPECT_EQ(rp_scene_add_spheres(scene, &sphere, 1), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(rp_scene_add_spheres(scene, nullptr, 0), RP_OK);
  rp_set_error_callback(nullptr, nullptr);
  EXPECT_EQ(log.calls, 1);
  EXPECT_EQ(log.last, RP_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(log.message, "rp_scene_add_spheres: spheres[0].radius is -2; a radius must be > 0");
  EXPECT_STREQ(rp_last_error(), log.message.c_str());  // success left the message alone
  expect_unchanged();
}

// A callback that itself makes a failing call still reads its own message intact afterwards
// (a message pointing into the thread's last error would be replaced by the inner failure).
TEST_F(BadInput, ErrorCallbackMessageOutlivesFailuresInsideIt) {
  struct Log {
    int depth = 0;
    std::vector<std::string> messages;
  } log;
  rp_set_error_callback(
      [](void* user, rp_result, const char* message) {
        Log& log = *static_cast<Log*>(user);
        if (log.depth++ == 0) {
          EXPECT_EQ(rp_scene_add_spheres(nullptr, nullptr, 0), RP_ERROR_INVALID_ARGUMENT);
        }
        log.messages.push_back(message);  // read after the inner failure
        --log.depth;
      },
      &log);
  const rp_sphere sphere = {{0, 0, 0}, -2, 100};
  EXPECT_EQ(rp_scene_add_spheres(scene, &sphere, 1), RP_ERROR_INVALID_ARGUMENT);
  rp_set_error_callback(nullptr, nullptr);
  ASSERT_EQ(log.messages.size(), 2u);
  EXPECT_EQ(log.messages[0], "rp_scene_add_spheres: scene is NULL");
  EXPECT_EQ(log.messages[1], "rp_scene_add_spheres: spheres[0].radius is -2; a radius must be > 0");
}

// Once rp_set_error_callback(NULL) has returned, the old callback never runs again, even while
// another thread keeps failing: its user data may be freed at once.
TEST(ErrorCallback, RemovedCallbackIsNeverCalledAfterwards) {
  struct Watch {
    std::atomic<int> inside{0};
    std::atomic<long> calls{0};
    std::atomic<bool> removing{false};
  };
  auto watch = std::make_unique<Watch>();
  std::atomic<bool> stop{false};
  std::atomic<long> calls_at_removal{-1};
  // The callback holds on until the removal has begun, and a little longer: a removal that did
  // not wait for it would return while it runs.
  auto slow = [](void* user, rp_result, const char*) {
    Watch& w = *static_cast<Watch*>(user);
    ++w.inside;
    wait_until([&] { return w.removing.load(); });
    for (int i = 0; i < 1000; ++i) std::this_thread::yield();
    ++w.calls;
    --w.inside;
  };
  std::atomic<long> failures{0};
  for (int round = 0; round < 20; ++round) {
    watch->removing = false;
    stop = false;  // the last round's JoinOnExit raised it
    rp_set_error_callback(slow, watch.get());
    std::thread failing([&] {
      while (!stop) {
        EXPECT_EQ(rp_scene_commit(nullptr), RP_ERROR_INVALID_ARGUMENT);
        ++failures;
      }
    });
    const JoinOnExit join(failing, &stop);
    wait_until([&] { return watch->inside.load() > 0; });  // a callback is running
    watch->removing = true;
    rp_set_error_callback(nullptr, nullptr);
    EXPECT_EQ(watch->inside.load(), 0) << "a callback was still running after its removal returned";
    calls_at_removal = watch->calls.load();
    const long failed_at_removal = failures.load();
    wait_until([&] { return failures.load() >= failed_at_removal + 100; });  // 100 more failures, no callback
    EXPECT_EQ(watch->calls.load(), calls_at_removal.load());
  }
  EXPECT_GT(watch->calls.load(), 0);
}

TEST(Lifetime, SceneOutlivesItsContext) {
  rp_context context;
  ASSERT_EQ(rp_context_create(nullptr, &context), RP_OK);
  rp_scene scene;
  ASSERT_EQ(rp_scene_create(context, &scene), RP_OK);
  rp_context_destroy(context);  // out of order: the scene keeps what it needs alive
  const rp_sphere sphere = {{0, 0, -5}, 1, 1};
  ASSERT_EQ(rp_scene_add_spheres(scene, &sphere, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}).id, 1u);
  rp_scene_destroy(scene);
}

// An Embree config naming an instruction set the CPU lacks fails the create with a message that
// quotes it, through the desc and through RAYPICK_EMBREE_CONFIG alike.
TEST(Lifetime, EmbreeConfigForAMissingInstructionSetIsUnsupported) {
  __builtin_cpu_init();
  const bool has_avx512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
                          __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl") &&
                          __builtin_cpu_supports("avx512cd");
  const WithoutConfigVariable without;
  rp_context_desc desc = {};
  desc.thread_count = 1;
  desc.embree_config = "isa=avx512";
  rp_context context = reinterpret_cast<rp_context>(&desc);  // must stay untouched on failure
  const rp_result through_desc = rp_context_create(&desc, &context);
  if (has_avx512) {
    EXPECT_EQ(through_desc, RP_OK) << rp_last_error();
    rp_context_destroy(context);
  } else {
    EXPECT_EQ(through_desc, RP_ERROR_UNSUPPORTED);
    EXPECT_THAT(rp_last_error(), HasSubstr("\"isa=avx512\""));
    EXPECT_EQ(context, reinterpret_cast<rp_context>(&desc));
  }
  desc.embree_config = "isa=sse4.2";
  setenv("RAYPICK_EMBREE_CONFIG", "isa=avx512", 1);  // appended after the desc's, so it wins
  const rp_result through_environment = rp_context_create(&desc, &context);
  if (has_avx512) {
    EXPECT_EQ(through_environment, RP_OK) << rp_last_error();
    rp_context_destroy(context);
  } else {
    EXPECT_EQ(through_environment, RP_ERROR_UNSUPPORTED);
    EXPECT_THAT(rp_last_error(), HasSubstr("\"isa=sse4.2,isa=avx512\""));
  }
}

// Every field of every hit is finite, with a unit normal, across sizes and distances that float
// arithmetic makes hard: small spheres far away, tiny and huge triangles seen from far. A triangle
// wider than Embree can trace from every origin is refused when added.
TEST_F(BadInput, HitFieldsAreFiniteAtEveryScale) {
  auto expect_sane = [](const rp_hit& hit, rp_id id, double distance, const std::string& what) {
    ASSERT_EQ(hit.id, id) << what;
    EXPECT_NEAR(hit.distance, distance, 1e-6 * distance) << what;
    const float fields[] = {hit.distance,  hit.position[0], hit.position[1], hit.position[2], hit.normal[0],
                            hit.normal[1], hit.normal[2],   hit.uv[0],       hit.uv[1]};
    for (float field : fields) EXPECT_TRUE(std::isfinite(field)) << what;
    const double length = std::sqrt(double(hit.normal[0]) * hit.normal[0] + double(hit.normal[1]) * hit.normal[1] +
                                    double(hit.normal[2]) * hit.normal[2]);
    EXPECT_NEAR(length, 1.0, 1e-5) << what;
    EXPECT_GT(hit.normal[2], 0.0f) << what << ": the normal must face the ray origin";
  };
  for (double distance : {1.0, 1e3, 1e6, 1e12, 1e18}) {
    for (double width : {1e-12, 1e-6, 1.0, 1e6, 5e8}) {  // half-widths
      Scene far(context);
      const float w = float(width), d = float(-distance);
      const float vertices[] = {-w, -w, d, w, -w, d, 0, w, d};
      const uint32_t indices[] = {0, 1, 2};
      const rp_mesh mesh = {vertices, 3, 0, indices, 1, 7, nullptr, 0};
      ASSERT_EQ(rp_scene_add_mesh(far, &mesh), RP_OK) << rp_last_error();
      ASSERT_EQ(rp_scene_commit(far), RP_OK);
      EXPECT_EQ(intersect_one(far, {0, 0, 0}, {0, 0, 1}).id, RP_INVALID_ID);
      const std::string what = "triangle " + std::to_string(width) + " wide at " + std::to_string(distance);
      expect_sane(intersect_one(far, {0, 0, 0}, {0, 0, -1}), 7, distance, what);
    }
    for (double radius : {1e-9, 1e-6, 1e-3, 1e-2, 1.0}) {
      if (distance > 1e12) continue;
      Scene far(context);
      const rp_sphere sphere = {{0, 0, float(-distance)}, float(radius), 5};
      ASSERT_EQ(rp_scene_add_spheres(far, &sphere, 1), RP_OK);
      ASSERT_EQ(rp_scene_commit(far), RP_OK);
      const std::string what = "sphere of radius " + std::to_string(radius) + " at " + std::to_string(distance);
      expect_sane(intersect_one(far, {0, 0, 0}, {0, 0, -1}), 5, float(-distance) * -1.0 - radius, what);
    }
  }
  const float vertices[] = {-1e10f, 0, -5, 1e10f, 0, -5, 0, 1, -5};
  const uint32_t indices[] = {0, 1, 2};
  const rp_mesh wide = {vertices, 3, 0, indices, 1, 70, nullptr, 0};
  expect_error(rp_scene_add_mesh(scene, &wide), RP_ERROR_INVALID_ARGUMENT,
               "mesh triangle 0 spans 2e+10 along x; a triangle may span at most 1e9");
  expect_unchanged();
}

// Embree traces an instance in its own space, where a far-out ray under a small scale leaves its
// range and aborts Debian's build: such placements are refused, and rays from beyond what the
// committed placements allow are flagged misses on every path instead of reaching Embree.
TEST(Placements, ShrinkingInstancesNeverAbortTheTrace) {
  Context context;
  Scene scene(context);
  rp_prototype proto = nullptr;
  ASSERT_EQ(rp_prototype_create(context, &proto), RP_OK);
  const rp_sphere ball = {{0, 0, 0}, 1, 0};
  ASSERT_EQ(rp_prototype_add_spheres(proto, &ball, 1), RP_OK);
  ASSERT_EQ(rp_prototype_commit(proto), RP_OK);
  const glm::mat4 tiny = glm::scale(glm::mat4(1), glm::vec3(1e-12f));
  EXPECT_EQ(rp_scene_add_instance(scene, proto, glm::value_ptr(tiny), 1), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_THAT(rp_last_error(), HasSubstr("instance id 1 (0x1) under its transform shrinks space so much"));
  // Scaled 1e-6 at 20 units ahead: rays may start within about 1.8e12 of the origin.
  const glm::mat4 small = glm::scale(glm::translate(glm::mat4(1), glm::vec3(0, 0, -20)), glm::vec3(1e-6f));
  ASSERT_EQ(rp_scene_add_instance(scene, proto, glm::value_ptr(small), 2), RP_OK) << rp_last_error();
  const glm::mat4 shrink = glm::scale(glm::mat4(1), glm::vec3(1e-12f));
  EXPECT_EQ(rp_scene_set_transform(scene, 2, glm::value_ptr(shrink)), RP_ERROR_INVALID_ARGUMENT);
  const rp_sphere near_ball = {{0, 0, -10}, 1, 3};
  ASSERT_EQ(rp_scene_add_spheres(scene, &near_ball, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}).id, 3u);
  EXPECT_EQ(intersect_one(scene, {0, 0, -15}, {0, 0, -1}).id, 2u);
  // One ray on the calling thread, 4096 one by one on the context's threads, 300,000 sorted (two
  // origins, one direction) and traced in packets.
  for (size_t count : {size_t(1), size_t(4096), size_t(300000)}) {
    std::vector<rp_ray> rays(count);
    for (size_t i = 0; i < count; ++i) {
      const float far = i % 2 ? 1e15f : 0.0f;  // half of them from 1e15 out, beyond what the instance allows
      rays[i] = rp_ray{{far, 0, 0}, {0, 0, -1}, 0, INFINITY};
    }
    std::vector<rp_hit> hits(count);
    const CountStats stats(context);
    ASSERT_EQ(rp_intersect(scene, rays.data(), count, hits.data(), nullptr), RP_OK);
    EXPECT_EQ(stats.now().sorted_queries, count == 300000 ? count : 0u);
    for (size_t i = 0; i < count; ++i) {
      if (i % 2) {
        EXPECT_EQ(hits[i].id, RP_INVALID_ID);
        EXPECT_EQ(hits[i].flags, RP_HIT_INVALID_INPUT);
      } else {
        EXPECT_EQ(hits[i].id, 3u);
      }
    }
  }
  // Camera rays from far out: the same, through rp_pick's paths.
  const rp_camera far_camera = look_at_camera({1e15f, 0, 0}, {1e15f, 0, -1});
  std::vector<float> xy;
  for (int i = 0; i < 3000; ++i) xy.insert(xy.end(), {400.0f + i % 7, 300.0f});
  std::vector<rp_hit> hits(xy.size() / 2);
  ASSERT_EQ(rp_pick(scene, &far_camera, xy.data(), hits.size(), hits.data(), nullptr), RP_OK);
  for (const rp_hit& hit : hits) EXPECT_EQ(hit.flags, RP_HIT_INVALID_INPUT);
  ASSERT_EQ(rp_pick(scene, &far_camera, xy.data(), 1, hits.data(), nullptr), RP_OK);
  EXPECT_EQ(hits[0].flags, RP_HIT_INVALID_INPUT);
  rp_prototype_destroy(proto);
}

// Each thread has its own last error, and failures on other threads at the same time never
// change it.
TEST(ErrorCallback, LastErrorIsPerThread) {
  std::atomic<int> wrong{0};
  auto fail_repeatedly = [&](float radius) {
    const rp_sphere sphere = {{0, 0, 0}, radius, 1};
    const std::string expected =
        "rp_scene_add_spheres: spheres[0].radius is " + std::to_string(int(radius)) + "; a radius must be > 0";
    Context context;
    Scene scene(context);
    for (int i = 0; i < 2000; ++i) {
      if (rp_scene_add_spheres(scene, &sphere, 1) != RP_ERROR_INVALID_ARGUMENT) ++wrong;
      if (expected != rp_last_error()) ++wrong;
    }
  };
  std::thread first(fail_repeatedly, -1.0f), second(fail_repeatedly, -2.0f);
  const JoinOnExit join_first(first), join_second(second);
  first.join();
  second.join();
  EXPECT_EQ(wrong.load(), 0);
}

// Found by the API fuzzer: a BLAS of moved shapes whose objects all lie at one point (a point
// AABB and a sphere of denormal radius; a mesh whose triangles are all one point) aborted the
// commit inside Embree's two-level builder. Such BLASes build, and what can be hit is hit.
TEST(Placements, BlasesWhoseShapesAllLieAtOnePointBuild) {
  Context context;
  Scene scene(context);
  const rp_sphere tiny = {{0, 0, -5}, 1e-40f, 1};
  const rp_aabb point = {{0, 0, -5}, {0, 0, -5}, 2};
  const float vertices[] = {0, 0, -5, 0, 0, -5, 0, 0, -5};
  const uint32_t indices[] = {0, 1, 2};
  const rp_mesh collapsed = {vertices, 3, 0, indices, 1, 3, nullptr, 0};
  ASSERT_EQ(rp_scene_add_spheres(scene, &tiny, 1), RP_OK);
  ASSERT_EQ(rp_scene_add_aabbs(scene, &point, 1), RP_OK);
  ASSERT_EQ(rp_scene_add_mesh(scene, &collapsed), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const CountStats stats(context);
  for (int move = 0; move < 3; ++move) {  // moved shapes: the BLAS becomes dynamic, then is refitted
    ASSERT_EQ(rp_scene_update_spheres(scene, &tiny, 1), RP_OK);
    ASSERT_EQ(rp_scene_update_aabbs(scene, &point, 1), RP_OK);
    ASSERT_EQ(rp_scene_commit(scene), RP_OK) << rp_last_error();
  }
  EXPECT_EQ(stats.now().rebuilds, 1u);
  EXPECT_EQ(stats.now().refits, 2u);
  const rp_hit hit = intersect_one(scene, {0, 0, 0}, {0, 0, -1});
  EXPECT_TRUE(hit.id == RP_INVALID_ID || hit.id == 1u || hit.id == 2u) << hit.id;
  // A sphere of size beside them, moved with them: the dynamic BLAS traces it.
  const rp_sphere ball = {{3, 0, -5}, 1, 4};
  ASSERT_EQ(rp_scene_add_spheres(scene, &ball, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  ASSERT_EQ(rp_scene_update_spheres(scene, &ball, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(intersect_one(scene, {3, 0, 0}, {0, 0, -1}).id, 4u);
  EXPECT_FLOAT_EQ(intersect_one(scene, {3, 0, 0}, {0, 0, -1}).distance, 4.0f);
  // The collapsed mesh alone, placed by a transform.
  const glm::mat4 moved = glm::translate(glm::mat4(1), glm::vec3(1, 0, 0));
  ASSERT_EQ(rp_scene_set_transform(scene, 3, glm::value_ptr(moved)), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(intersect_one(scene, {1, 0, 0}, {0, 0, -1}).id, RP_INVALID_ID);
}

// The context's info and stats calls: what they report, and their bad inputs.
TEST(ContextQueries, InfoAndStats) {
  Context context(1);
  rp_context_info info;
  ASSERT_EQ(rp_context_get_info(context, &info), RP_OK);
  EXPECT_EQ(info.thread_count, 1u);
  EXPECT_EQ(info.memory_limit, 0u);
  const std::string isa = info.isa;
#ifdef RAYPICK_PORTABLE
  EXPECT_EQ(isa, "unknown");  // a portable build cannot ask the CPU
#else
  EXPECT_TRUE(isa == "sse2" || isa == "sse4.2" || isa == "avx" || isa == "avx2" || isa == "avx512") << isa;
#endif
  EXPECT_EQ(rp_context_get_info(nullptr, &info), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(rp_context_get_info(context, nullptr), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_THAT(rp_last_error(), HasSubstr("info is NULL"));

  Scene scene(context);
  const rp_sphere sphere = {{0, 0, -5}, 1, 7};
  ASSERT_EQ(rp_scene_add_spheres(scene, &sphere, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  rp_stats stats;
  ASSERT_EQ(rp_context_get_stats(context, &stats, sizeof stats), RP_OK);
  EXPECT_EQ(stats.enabled, 0u);  // off by default: nothing counted
  EXPECT_EQ(stats.commits, 0u);
  ASSERT_EQ(rp_context_enable_stats(context, 1), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}).id, 7u);
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, 1}).id, RP_INVALID_ID);
  ASSERT_EQ(rp_scene_add_spheres(scene, &sphere, 0), RP_OK);
  ASSERT_EQ(rp_context_get_stats(context, &stats, sizeof stats), RP_OK);
  EXPECT_EQ(stats.enabled, 1u);
  EXPECT_EQ(stats.batches, 2u);
  EXPECT_EQ(stats.queries, 2u);
  EXPECT_EQ(stats.sorted_queries, 0u);  // one ray each: traced on the calling thread
  // A caller built against a shorter rp_stats gets its prefix and nothing beyond.
  unsigned char prefix[16];
  std::memset(prefix, 0xAB, sizeof prefix);
  ASSERT_EQ(rp_context_get_stats(context, reinterpret_cast<rp_stats*>(prefix), 12), RP_OK);
  EXPECT_EQ(std::memcmp(prefix, &stats, 12), 0);
  for (size_t i = 12; i < sizeof prefix; ++i) EXPECT_EQ(prefix[i], 0xAB) << i;
  EXPECT_EQ(rp_context_get_stats(context, &stats, 0), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_THAT(rp_last_error(), HasSubstr("stats_size is 0"));
  EXPECT_EQ(rp_context_get_stats(context, nullptr, sizeof stats), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(rp_context_get_stats(nullptr, &stats, sizeof stats), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(rp_context_enable_stats(nullptr, 1), RP_ERROR_INVALID_ARGUMENT);
  // Turning stats off (or on again) restarts the counters.
  ASSERT_EQ(rp_context_enable_stats(context, 0), RP_OK);
  ASSERT_EQ(rp_context_get_stats(context, &stats, sizeof stats), RP_OK);
  EXPECT_EQ(stats.enabled, 0u);
  EXPECT_EQ(stats.batches, 0u);
}

// Issue 13's arguments, a row each: the error, a message naming the argument, outputs untouched.
TEST_F(BadInput, QueryFieldsAndTheNewCalls) {
  const rp_camera camera = look_at_camera({0, 0, 0}, {0, 0, -1});
  const float xy[2] = {400, 300};
  rp_hit hits[4];
  std::memset(hits, 0xAB, sizeof hits);
  rp_hit untouched;
  std::memcpy(&untouched, hits, sizeof untouched);
  auto query_with = [](auto change) {
    rp_query q{};
    change(q);
    return q;
  };
  const rp_query flags = query_with([](rp_query& q) { q.flags = 2; });
  expect_error(rp_pick(scene, &camera, xy, 1, hits, &flags), RP_ERROR_INVALID_ARGUMENT,
               "query->flags is 2; only RP_QUERY_CULL_BACK_FACES (1) is defined");
  for (float radius : {-1.0f, kNaN, 64.5f, kInf}) {
    const rp_query q = query_with([radius](rp_query& r) { r.pick_radius = radius; });
    expect_error(rp_pick(scene, &camera, xy, 1, hits, &q), RP_ERROR_INVALID_ARGUMENT,
                 "query->pick_radius is " + std::string(std::isnan(radius)   ? "nan"
                                                        : std::isinf(radius) ? "inf"
                                                        : radius < 0         ? "-1"
                                                                             : "64.5"));
  }
  const rp_query ignore = query_with([](rp_query& q) { q.ignore_count = 3; });
  expect_error(rp_intersect(scene, probes.data(), 1, hits, &ignore), RP_ERROR_INVALID_ARGUMENT,
               "query->ignore is NULL but ignore_count is 3");
  expect_error(rp_select_rect(scene, &camera, xy, RP_SELECT_TOUCHING, &ignore, nullptr, 0, nullptr),
               RP_ERROR_INVALID_ARGUMENT, "count is NULL");
  // rp_pick_ids
  rp_id ids[2] = {5, 5};
  expect_error(rp_pick_ids(nullptr, &camera, xy, 1, ids, nullptr), RP_ERROR_INVALID_ARGUMENT, "scene is NULL");
  expect_error(rp_pick_ids(scene, nullptr, xy, 1, ids, nullptr), RP_ERROR_INVALID_ARGUMENT, "camera is NULL");
  expect_error(rp_pick_ids(scene, &camera, nullptr, 1, ids, nullptr), RP_ERROR_INVALID_ARGUMENT,
               "xy is NULL but count is 1");
  expect_error(rp_pick_ids(scene, &camera, xy, 1, nullptr, nullptr), RP_ERROR_INVALID_ARGUMENT,
               "ids is NULL but count is 1");
  expect_error(rp_pick_ids(scene, &camera, xy, 1, ids, &flags), RP_ERROR_INVALID_ARGUMENT, "query->flags is 2");
  rp_camera bad_camera = camera;
  bad_camera.viewport[2] = 0;
  expect_error(rp_pick_ids(scene, &bad_camera, xy, 1, ids, nullptr), RP_ERROR_INVALID_ARGUMENT, "viewport");
  EXPECT_EQ(ids[0], 5u);
  EXPECT_EQ(rp_pick_ids(scene, &camera, xy, 0, nullptr, nullptr), RP_OK);
  // rp_pick_all and rp_intersect_all
  expect_error(rp_pick_all(scene, &camera, xy, 1, 0, hits, nullptr), RP_ERROR_INVALID_ARGUMENT,
               "max_hits is 0; it must be at least 1");
  expect_error(rp_pick_all(nullptr, &camera, xy, 1, 2, hits, nullptr), RP_ERROR_INVALID_ARGUMENT, "scene is NULL");
  expect_error(rp_pick_all(scene, nullptr, xy, 1, 2, hits, nullptr), RP_ERROR_INVALID_ARGUMENT, "camera is NULL");
  expect_error(rp_pick_all(scene, &camera, nullptr, 1, 2, hits, nullptr), RP_ERROR_INVALID_ARGUMENT,
               "xy is NULL but count is 1");
  expect_error(rp_pick_all(scene, &camera, xy, 1, 2, nullptr, nullptr), RP_ERROR_INVALID_ARGUMENT,
               "hits is NULL but count is 2");
  expect_error(rp_pick_all(scene, &camera, xy, SIZE_MAX / 16, 32, hits, nullptr), RP_ERROR_INVALID_ARGUMENT,
               "times max_hits 32 overflows the address space");
  expect_error(rp_pick_all(scene, &bad_camera, xy, 1, 2, hits, nullptr), RP_ERROR_INVALID_ARGUMENT, "viewport");
  expect_error(rp_intersect_all(scene, probes.data(), 1, 0, hits, nullptr), RP_ERROR_INVALID_ARGUMENT, "max_hits is 0");
  expect_error(rp_intersect_all(nullptr, probes.data(), 1, 2, hits, nullptr), RP_ERROR_INVALID_ARGUMENT,
               "scene is NULL");
  expect_error(rp_intersect_all(scene, nullptr, 1, 2, hits, nullptr), RP_ERROR_INVALID_ARGUMENT,
               "rays is NULL but count is 1");
  expect_error(rp_intersect_all(scene, probes.data(), 1, 2, hits, &ignore), RP_ERROR_INVALID_ARGUMENT,
               "query->ignore is NULL");
  EXPECT_EQ(rp_intersect_all(scene, nullptr, 0, 2, nullptr, nullptr), RP_OK);
  for (const rp_hit& hit : hits) EXPECT_EQ(std::memcmp(&hit, &untouched, sizeof hit), 0) << "hits written on error";
  // rp_select_rect
  const float rect[4] = {300, 200, 500, 400};
  size_t count = 99;
  expect_error(rp_select_rect(nullptr, &camera, rect, RP_SELECT_TOUCHING, nullptr, ids, 2, &count),
               RP_ERROR_INVALID_ARGUMENT, "scene is NULL");
  expect_error(rp_select_rect(scene, nullptr, rect, RP_SELECT_TOUCHING, nullptr, ids, 2, &count),
               RP_ERROR_INVALID_ARGUMENT, "camera is NULL");
  expect_error(rp_select_rect(scene, &camera, nullptr, RP_SELECT_TOUCHING, nullptr, ids, 2, &count),
               RP_ERROR_INVALID_ARGUMENT, "rect is NULL");
  expect_error(rp_select_rect(scene, &camera, rect, RP_SELECT_TOUCHING, nullptr, nullptr, 2, &count),
               RP_ERROR_INVALID_ARGUMENT, "ids is NULL but count is 2");
  const float nan_rect[4] = {300, kNaN, 500, 400};
  expect_error(rp_select_rect(scene, &camera, nan_rect, RP_SELECT_TOUCHING, nullptr, ids, 2, &count),
               RP_ERROR_INVALID_ARGUMENT, "rect[1] is nan");
  // A mode of 7 as a C caller passes it: in C++, an rp_select_mode holding 7 is undefined.
  expect_error(c_select_rect(scene, &camera, rect, 7, nullptr, ids, 2, &count), RP_ERROR_INVALID_ARGUMENT,
               "mode is 7");
  expect_error(rp_select_rect(scene, &bad_camera, rect, RP_SELECT_TOUCHING, nullptr, ids, 2, &count),
               RP_ERROR_INVALID_ARGUMENT, "viewport");
  expect_error(rp_select_rect(scene, &camera, rect, RP_SELECT_ENCLOSED, &flags, ids, 2, &count),
               RP_ERROR_INVALID_ARGUMENT, "query->flags is 2");
  const float huge[4] = {-1e6f, -1e6f, 1e6f, 1e6f};
  expect_error(rp_select_rect(scene, &camera, huge, RP_SELECT_VISIBLE, nullptr, ids, 2, &count),
               RP_ERROR_INVALID_ARGUMENT, "RP_SELECT_VISIBLE takes at most 67108864");
  EXPECT_EQ(count, 99u);
  EXPECT_EQ(ids[0], 5u);
  EXPECT_EQ(rp_select_rect(scene, &camera, huge, RP_SELECT_TOUCHING, nullptr, nullptr, 0, &count), RP_OK);
  EXPECT_EQ(count, 4u) << "a huge TOUCHING rectangle is fine";
  // rp_scene_set_mask
  expect_error(rp_scene_set_mask(nullptr, 1, 1), RP_ERROR_INVALID_ARGUMENT, "scene is NULL");
  expect_error(rp_scene_set_mask(scene, 77, 1), RP_ERROR_INVALID_OPERATION, "id 77 (0x4d) is not in this scene");
  expect_unchanged();
}
