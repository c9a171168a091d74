// rp_scene_update_mesh_vertices: new vertices for a mesh, its triangles kept, refitted in place
// by later commits; what queries see before and after, under a transform, alongside running
// picks, and the refusals.
#include "support.hpp"

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <random>
#include <thread>

namespace {

// A square of two triangles in the plane z = depth, from -1 to 1 in x and y.
std::vector<float> square_at(float depth) { return {-1, -1, depth, 1, -1, depth, 1, 1, depth, -1, 1, depth}; }
const std::vector<uint32_t> kSquare = {0, 1, 2, 0, 2, 3};

void add_square(rp_scene scene, rp_id id, float depth) {
  const std::vector<float> v = square_at(depth);
  const rp_mesh mesh = {v.data(), 4, 0, kSquare.data(), 2, id, nullptr, 0};
  ASSERT_EQ(rp_scene_add_mesh(scene, &mesh), RP_OK) << rp_last_error();
}

rp_result move_square(rp_scene scene, rp_id id, float depth) {
  const std::vector<float> v = square_at(depth);
  return rp_scene_update_mesh_vertices(scene, id, v.data(), 4, 0);
}

// A wavy grid of (n+1)^2 vertices; phase moves the wave.
std::vector<float> wave(int n, float phase) {
  std::vector<float> v;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      v.insert(v.end(), {-10.0f + 20.0f * i / n, -10.0f + 20.0f * j / n,
                         -20.0f + 2.0f * std::sin(0.7f * i + phase) * std::cos(0.5f * j - phase)});
  return v;
}
std::vector<uint32_t> grid_triangles(int n) {
  std::vector<uint32_t> t;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const uint32_t a = uint32_t(j * (n + 1) + i), b = a + 1, c = a + uint32_t(n + 1), d = c + 1;
      t.insert(t.end(), {a, b, d, a, d, c});
    }
  return t;
}

}  // namespace

TEST(DeformingMeshes, NewVerticesShowFromTheNextCommitAndLaterCommitsRefit) {
  rptest::Context context;
  rptest::Scene scene(context);
  add_square(scene, 7, -5);
  const rp_sphere sphere = {{30, 0, -5}, 1, 8};  // world geometry beside it
  ASSERT_EQ(rp_scene_add_spheres(scene, &sphere, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_FLOAT_EQ(rptest::intersect_one(scene, {0, 0, 0}, {0, 0, -1}).distance, 5.0f);

  rptest::CountStats stats(context);
  ASSERT_EQ(move_square(scene, 7, -8), RP_OK) << rp_last_error();
  EXPECT_FLOAT_EQ(rptest::intersect_one(scene, {0, 0, 0}, {0, 0, -1}).distance, 5.0f) << "before the commit";
  ASSERT_EQ(rp_scene_commit(scene), RP_OK) << rp_last_error();
  rp_hit hit = rptest::intersect_one(scene, {0.25f, 0.5f, 0}, {0, 0, -1});
  EXPECT_EQ(hit.id, 7u);
  EXPECT_FLOAT_EQ(hit.distance, 8.0f);
  EXPECT_FLOAT_EQ(hit.position[2], -8.0f);
  EXPECT_EQ(hit.part, 0u);
  EXPECT_EQ(stats.now().rebuilds, 1u) << "the first update moves the mesh into a refittable structure";
  EXPECT_EQ(stats.now().refits, 0u);

  for (int step = 1; step <= 5; ++step) {
    const float depth = -8.0f + float(step);
    ASSERT_EQ(move_square(scene, 7, depth), RP_OK) << rp_last_error();
    ASSERT_EQ(rp_scene_commit(scene), RP_OK) << rp_last_error();
    hit = rptest::intersect_one(scene, {-0.5f, 0.25f, 0}, {0, 0, -1});
    EXPECT_EQ(hit.id, 7u);
    EXPECT_FLOAT_EQ(hit.distance, -depth) << "step " << step;
    // Bounds of the refitted structure follow: a ray that only meets the new position.
    EXPECT_FLOAT_EQ(rptest::intersect_one(scene, {0, 0, depth + 0.5f}, {0, 0, -1}).distance, 0.5f) << "step " << step;
  }
  EXPECT_EQ(stats.now().refits, 5u);
  EXPECT_EQ(stats.now().rebuilds, 1u);
  EXPECT_EQ(rptest::intersect_one(scene, {30, 0, 0}, {0, 0, -1}).id, 8u) << "the world geometry stays";
}

TEST(DeformingMeshes, AMeshUnderATransformDeformsInItsLocalSpace) {
  rptest::Context context;
  rptest::Scene scene(context);
  add_square(scene, 3, 0);
  const glm::mat4 placed = glm::translate(glm::mat4(1), glm::vec3(10, 0, -5));
  ASSERT_EQ(rp_scene_set_transform(scene, 3, &placed[0][0]), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_FLOAT_EQ(rptest::intersect_one(scene, {10, 0, 0}, {0, 0, -1}).distance, 5.0f);
  for (float local : {-1.0f, -2.0f, 1.0f}) {
    ASSERT_EQ(move_square(scene, 3, local), RP_OK) << rp_last_error();
    ASSERT_EQ(rp_scene_commit(scene), RP_OK);
    const rp_hit hit = rptest::intersect_one(scene, {10.5f, 0.5f, 0}, {0, 0, -1});
    EXPECT_EQ(hit.id, 3u);
    EXPECT_FLOAT_EQ(hit.distance, 5.0f - local);
  }
  // Moving it afterwards keeps its new vertices.
  const glm::mat4 moved = glm::translate(glm::mat4(1), glm::vec3(-10, 0, -5));
  ASSERT_EQ(rp_scene_set_transform(scene, 3, &moved[0][0]), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_FLOAT_EQ(rptest::intersect_one(scene, {-10, 0, 0}, {0, 0, -1}).distance, 4.0f);
  // Hidden, deformed, shown again: the latest vertices.
  ASSERT_EQ(rp_scene_set_enabled(scene, 3, 0), RP_OK);
  ASSERT_EQ(move_square(scene, 3, 2), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(rptest::intersect_one(scene, {-10, 0, 0}, {0, 0, -1}).id, RP_INVALID_ID);
  ASSERT_EQ(rp_scene_set_enabled(scene, 3, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_FLOAT_EQ(rptest::intersect_one(scene, {-10, 0, 0}, {0, 0, -1}).distance, 3.0f);
  ASSERT_EQ(rp_scene_remove(scene, 3), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(rptest::intersect_one(scene, {-10, 0, 0}, {0, 0, -1}).id, RP_INVALID_ID);
}

TEST(DeformingMeshes, RefittedHitsAreTheHitsOfTheSameMeshBuiltFresh) {
  const int n = 60;
  const std::vector<uint32_t> triangles = grid_triangles(n);
  rptest::Context context;
  rptest::Scene deformed(context);
  std::vector<float> v = wave(n, 0);
  const rp_mesh first = {v.data(), v.size() / 3, 0, triangles.data(), triangles.size() / 3, 1, nullptr, 0};
  ASSERT_EQ(rp_scene_add_mesh(deformed, &first), RP_OK);
  ASSERT_EQ(rp_scene_commit(deformed), RP_OK);
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-9.5f, 9.5f);
  std::vector<rp_ray> rays(20000);
  size_t compared = 0, hits = 0, other_triangle = 0;
  for (int frame = 1; frame <= 8; ++frame) {
    v = wave(n, 0.4f * float(frame));
    ASSERT_EQ(rp_scene_update_mesh_vertices(deformed, 1, v.data(), v.size() / 3, 0), RP_OK) << rp_last_error();
    ASSERT_EQ(rp_scene_commit(deformed), RP_OK);
    rptest::Scene fresh(context);
    const rp_mesh again = {v.data(), v.size() / 3, 0, triangles.data(), triangles.size() / 3, 1, nullptr, 0};
    ASSERT_EQ(rp_scene_add_mesh(fresh, &again), RP_OK);
    ASSERT_EQ(rp_scene_commit(fresh), RP_OK);
    for (rp_ray& ray : rays) ray = {{u(rng), u(rng), 0}, {u(rng) * 0.02f, u(rng) * 0.02f, -1}, 0, INFINITY};
    const std::vector<rp_hit> a = rptest::intersect_batch(deformed, rays), b = rptest::intersect_batch(fresh, rays);
    for (size_t i = 0; i < rays.size(); ++i) {
      ++compared;
      ASSERT_EQ(a[i].id, b[i].id) << "frame " << frame << " ray " << i;
      if (a[i].id == RP_INVALID_ID) continue;
      ++hits;
      ASSERT_EQ(a[i].distance, b[i].distance) << "frame " << frame << " ray " << i;
      // On a shared edge either triangle may be reported, as by any two builds.
      other_triangle += a[i].primitive != b[i].primitive;
    }
  }
  EXPECT_GT(hits, compared / 2);
  EXPECT_LE(other_triangle, hits / 1000);
}

TEST(DeformingMeshes, PicksDuringCommitsSeeOneWholeStateEach) {
  rptest::Context context(2);
  rptest::Scene scene(context);
  // A flat grid large enough that a refit takes a while, at z = -depth.
  const int n = 100;
  const std::vector<uint32_t> triangles = grid_triangles(n);
  auto flat = [&](float depth) {
    std::vector<float> v = wave(n, 0);
    for (size_t i = 2; i < v.size(); i += 3) v[i] = -depth;
    return v;
  };
  std::vector<float> v = flat(1);
  const rp_mesh mesh = {v.data(), v.size() / 3, 0, triangles.data(), triangles.size() / 3, 5, nullptr, 0};
  ASSERT_EQ(rp_scene_add_mesh(scene, &mesh), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  std::atomic<bool> stop{false};
  std::atomic<int> published{1};  // the grid stands at z = -published
  std::atomic<size_t> batches{0}, torn{0}, stale{0};
  rptest::CountStats stats(context);
  std::thread picker([&] {
    std::vector<rp_ray> rays(4900);
    for (size_t i = 0; i < rays.size(); ++i)
      rays[i] = {{-9.5f + 19.0f * float(i % 70) / 70, -9.5f + 19.0f * float(i / 70) / 70, 0}, {0, 0, -1}, 0, INFINITY};
    std::vector<rp_hit> hits(rays.size());
    while (!stop) {
      const int at_least = published.load();
      if (rp_intersect(scene, rays.data(), rays.size(), hits.data(), nullptr) != RP_OK) break;
      // Versions stand 1 apart; Embree's float arithmetic moves a distance by an ulp or so.
      for (const rp_hit& hit : hits)
        if (!(std::fabs(hit.distance - hits[0].distance) < 0.25f)) ++torn;
      if (hits[0].distance < float(at_least) - 0.25f) ++stale;
      ++batches;
    }
  });
  for (int depth = 2; depth <= 120; ++depth) {
    v = flat(float(depth));
    ASSERT_EQ(rp_scene_update_mesh_vertices(scene, 5, v.data(), v.size() / 3, 0), RP_OK);
    ASSERT_EQ(rp_scene_commit(scene), RP_OK);
    published = depth;
  }
  rptest::wait_until([&] { return batches.load() > 50; });
  stop = true;
  picker.join();
  const rp_stats counted = stats.now();
  std::printf(
      "[ deform       ] 119 commits beside running picks: %llu refitted in place, %llu rebuilt; %zu batches, "
      "0 torn or stale expected\n",
      static_cast<unsigned long long>(counted.refits), static_cast<unsigned long long>(counted.rebuilds),
      batches.load());
  EXPECT_EQ(counted.refits + counted.rebuilds, 119u);
  EXPECT_EQ(torn.load(), 0u) << "a batch saw two states";
  EXPECT_EQ(stale.load(), 0u) << "a batch saw a state older than the last commit before it";
}

TEST(DeformingMeshes, UpdatesAndCommitsKeepMemoryFlat) {
  rptest::Context context;
  rptest::Scene scene(context);
  const int n = 40;
  const std::vector<uint32_t> triangles = grid_triangles(n);
  std::vector<float> v = wave(n, 0);
  const rp_mesh mesh = {v.data(), v.size() / 3, 0, triangles.data(), triangles.size() / 3, 1, nullptr, 0};
  ASSERT_EQ(rp_scene_add_mesh(scene, &mesh), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  size_t after_first = 0, now = 0;
  for (int frame = 1; frame <= 100; ++frame) {
    v = wave(n, 0.1f * float(frame));
    ASSERT_EQ(rp_scene_update_mesh_vertices(scene, 1, v.data(), v.size() / 3, 0), RP_OK);
    ASSERT_EQ(rp_scene_commit(scene), RP_OK);
    ASSERT_EQ(rp_context_memory_usage(context, frame == 2 ? &after_first : &now), RP_OK);
  }
  EXPECT_EQ(now, after_first);
}

TEST(DeformingMeshes, BadUpdatesAreRefusedAndChangeNothing) {
  rptest::Context context;
  rptest::Scene scene(context);
  add_square(scene, 9, -5);
  const rp_sphere sphere = {{0, 5, -5}, 1, 0x10000000000ull};
  ASSERT_EQ(rp_scene_add_spheres(scene, &sphere, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  std::vector<float> good = square_at(-6);
  std::vector<float> nan = good, far = good, wide = good;
  nan[4] = NAN;
  far[0] = -3e18f;
  wide[3] = 2e9f;
  struct Bad {
    const char* name;
    rp_id id;
    const float* vertices;
    size_t count, stride;
    rp_result expected;
    const char* words;
  };
  const Bad cases[] = {
      {"unknown id", 77, good.data(), 4, 0, RP_ERROR_INVALID_OPERATION, "id 77 (0x4d) is not in this scene"},
      {"a sphere", 0x10000000000ull, good.data(), 4, 0, RP_ERROR_INVALID_OPERATION,
       "id 1099511627776 (0x10000000000) is not a mesh"},
      {"fewer vertices", 9, good.data(), 3, 0, RP_ERROR_INVALID_ARGUMENT,
       "vertex_count is 3 but mesh id 9 (0x9) has 4"},
      {"NULL vertices", 9, nullptr, 4, 0, RP_ERROR_INVALID_ARGUMENT, "vertices is NULL"},
      {"NaN", 9, nan.data(), 4, 0, RP_ERROR_INVALID_ARGUMENT, "vertices[1][1] is nan"},
      {"stride", 9, good.data(), 4, 10, RP_ERROR_INVALID_ARGUMENT, "vertex_stride is 10"},
      {"beyond Embree's range", 9, far.data(), 4, 0, RP_ERROR_INVALID_ARGUMENT, "-3e+18"},
      {"too wide a triangle", 9, wide.data(), 4, 0, RP_ERROR_INVALID_ARGUMENT, "spans"},
  };
  for (const Bad& bad : cases) {
    EXPECT_EQ(rp_scene_update_mesh_vertices(scene, bad.id, bad.vertices, bad.count, bad.stride), bad.expected)
        << bad.name;
    EXPECT_NE(std::string(rp_last_error()).find(bad.words), std::string::npos) << bad.name << ": " << rp_last_error();
    EXPECT_NE(std::string(rp_last_error()).find("rp_scene_update_mesh_vertices"), std::string::npos);
    ASSERT_EQ(rp_scene_commit(scene), RP_OK);
    EXPECT_FLOAT_EQ(rptest::intersect_one(scene, {0, 0, 0}, {0, 0, -1}).distance, 5.0f) << bad.name;
  }
  EXPECT_EQ(rp_scene_update_mesh_vertices(nullptr, 9, good.data(), 4, 0), RP_ERROR_INVALID_ARGUMENT);
  // And after all that, a good update works.
  ASSERT_EQ(rp_scene_update_mesh_vertices(scene, 9, good.data(), 4, 0), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_FLOAT_EQ(rptest::intersect_one(scene, {0, 0, 0}, {0, 0, -1}).distance, 6.0f);
}

// A disabled mesh takes new vertices and is refitted by each commit, beside picks on a top level
// of instances that it is not part of. Those picks hold no share of the refit gate (nothing they
// trace is refittable), so the refit must leave their top level untouched: every pick hits its
// instance, and ThreadSanitizer sees no race.
TEST(DeformingMeshes, ADisabledMeshRefitsWithoutTouchingTheTopLevelQueriesTrace) {
  rptest::Context context(2);
  rptest::Scene scene(context);
  rptest::Prototype prototype(context);
  rptest::commit_sphere_prototype(prototype, 0.4f);
  constexpr int kSide = 60;
  for (int i = 0; i < kSide * kSide; ++i) {
    const float at[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, float(i % kSide), float(i / kSide), -10, 1};
    ASSERT_EQ(rp_scene_add_instance(scene, prototype, at, rp_id(100 + i)), RP_OK);
  }
  const int n = 20;
  const std::vector<uint32_t> triangles = grid_triangles(n);
  std::vector<float> v = wave(n, 0);
  const rp_mesh mesh = {v.data(), v.size() / 3, 0, triangles.data(), triangles.size() / 3, 7, nullptr, 0};
  ASSERT_EQ(rp_scene_add_mesh(scene, &mesh), RP_OK);
  ASSERT_EQ(rp_scene_update_mesh_vertices(scene, 7, v.data(), v.size() / 3, 0), RP_OK);  // deforming
  ASSERT_EQ(rp_scene_set_enabled(scene, 7, 0), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  std::atomic<bool> stop{false};
  std::atomic<size_t> batches{0}, wrong{0};
  std::thread picker([&] {
    std::vector<rp_ray> rays(kSide * kSide);
    for (size_t i = 0; i < rays.size(); ++i)
      rays[i] = {{float(i % kSide), float(i / kSide), 0}, {0, 0, -1}, 0, INFINITY};
    std::vector<rp_hit> hits(rays.size());
    while (!stop) {
      if (rp_intersect(scene, rays.data(), rays.size(), hits.data(), nullptr) != RP_OK) break;
      for (size_t i = 0; i < hits.size(); ++i)
        if (hits[i].id != rp_id(100 + i) || !(std::fabs(hits[i].distance - 9.6f) < 1e-4f)) ++wrong;
      ++batches;
    }
  });
  rptest::CountStats stats(context);
  for (int frame = 1; frame <= 200; ++frame) {
    v = wave(n, 0.1f * float(frame));
    ASSERT_EQ(rp_scene_update_mesh_vertices(scene, 7, v.data(), v.size() / 3, 0), RP_OK);
    ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  }
  rptest::wait_until([&] { return batches.load() > 20; });
  stop = true;
  picker.join();
  EXPECT_EQ(stats.now().refits, 200u) << "each commit refits the disabled mesh in place";
  EXPECT_EQ(wrong.load(), 0u) << "a pick missed its instance while the mesh was refitted";
}
