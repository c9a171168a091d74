// Four threads pick while one thread adds, updates, removes, moves, enables and commits, for a
// bounded time (RAYPICK_STRESS_SECONDS, default 4). The scene's state at generation g is a pure
// function of g: a grid of cells seen from above, each holding one object whose depth and id
// (and whether it is there at all) say g. Every batch must be exactly the answer of one committed
// generation, from the one committed before the batch began to the one committed after it ended:
// a torn batch (cells of two generations) or a stale one is caught.
#include "support.hpp"

#include <glm/ext/matrix_clip_space.hpp>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>

using namespace rptest;

namespace {

constexpr int kSide = 8, kCells = kSide * kSide;  // 16 spheres, 16 boxes, 16 instances, 16 re-added
constexpr float kNear = 1.0f;

// The answer the grid gives at generation g for cell c: an id and a hit distance, or a miss.
struct Expected {
  rp_id id;
  float distance;
};

float depth_of(int g, int c) { return 10.0f + float((g * 7 + c) % 13); }
bool enabled_in(int g, int c) { return (g + c) % 5 != 0; }
rp_id readded_id(int g, int c) { return (rp_id(g) << 16) | rp_id(c); }
bool readded_present(int g, int c) { return (g + c) % 3 != 0; }
glm::vec2 cell_center(int c) { return glm::vec2(float(c % kSide) * 2.0f - 7.0f, float(c / kSide) * 2.0f - 7.0f); }

Expected expected(int g, int c) {
  const float depth = depth_of(g, c);
  if (c < 16) {  // spheres of radius 0.5, moved by update
    if (!enabled_in(g, c)) return {RP_INVALID_ID, INFINITY};
    return {rp_id(1000 + c), depth - 0.5f - kNear};
  }
  if (c < 32) {  // boxes 0.5 tall, moved by update
    if (!enabled_in(g, c)) return {RP_INVALID_ID, INFINITY};
    return {rp_id(2000 + c), depth - 0.5f - kNear};
  }
  if (c < 48) {  // instances of a flat square, moved by set_transform
    if (!enabled_in(g, c)) return {RP_INVALID_ID, INFINITY};
    return {rp_id(3000 + c), depth - kNear};
  }
  if (!readded_present(g, c)) return {RP_INVALID_ID, INFINITY};  // removed and added again with a new id
  return {readded_id(g, c), depth - 0.5f - kNear};
}

rp_sphere sphere_at(int g, int c, rp_id id) {
  const glm::vec2 p = cell_center(c);
  return rp_sphere{{p.x, p.y, -depth_of(g, c)}, 0.5f, id};
}
rp_aabb box_at(int g, int c) {
  const glm::vec2 p = cell_center(c);
  const float z = -depth_of(g, c);
  return rp_aabb{{p.x - 0.5f, p.y - 0.5f, z - 0.5f}, {p.x + 0.5f, p.y + 0.5f, z + 0.5f}, rp_id(2000 + c)};
}
glm::mat4 instance_at(int g, int c) {
  const glm::vec2 p = cell_center(c);
  return glm::translate(glm::mat4(1), glm::vec3(p.x, p.y, -depth_of(g, c)));
}

// Brings the scene from generation g - 1 (or nothing, for g = 0) to g, through every kind of change.
void advance(rp_scene scene, rp_prototype square, int g) {
  std::vector<rp_sphere> spheres;
  std::vector<rp_aabb> boxes;
  for (int c = 0; c < 16; ++c) spheres.push_back(sphere_at(g, c, rp_id(1000 + c)));
  for (int c = 16; c < 32; ++c) boxes.push_back(box_at(g, c));
  if (g == 0) {
    ASSERT_EQ(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), RP_OK);
    ASSERT_EQ(rp_scene_add_aabbs(scene, boxes.data(), boxes.size()), RP_OK);
    for (int c = 32; c < 48; ++c)
      ASSERT_EQ(rp_scene_add_instance(scene, square, glm::value_ptr(instance_at(g, c)), rp_id(3000 + c)), RP_OK);
  } else {
    ASSERT_EQ(rp_scene_update_spheres(scene, spheres.data(), spheres.size()), RP_OK);
    ASSERT_EQ(rp_scene_update_aabbs(scene, boxes.data(), boxes.size()), RP_OK);
    for (int c = 32; c < 48; ++c)
      ASSERT_EQ(rp_scene_set_transform(scene, rp_id(3000 + c), glm::value_ptr(instance_at(g, c))), RP_OK);
  }
  for (int c = 0; c < 48; ++c) {
    const rp_id id = rp_id(c < 16 ? 1000 + c : c < 32 ? 2000 + c : 3000 + c);
    ASSERT_EQ(rp_scene_set_enabled(scene, id, enabled_in(g, c)), RP_OK);
  }
  for (int c = 48; c < kCells; ++c) {
    if (g > 0 && readded_present(g - 1, c)) {
      ASSERT_EQ(rp_scene_remove(scene, readded_id(g - 1, c)), RP_OK);
    }
    if (!readded_present(g, c)) continue;
    const rp_sphere sphere = sphere_at(g, c, readded_id(g, c));
    ASSERT_EQ(rp_scene_add_spheres(scene, &sphere, 1), RP_OK);
  }
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
}

// Which generation in [low, high] the answers are, or -1 when they are no single one.
int generation_of(const std::vector<rp_hit>& hits, int low, int high) {
  for (int g = low; g <= high; ++g) {
    bool all = true;
    for (size_t i = 0; i < hits.size() && all; ++i) {
      const Expected e = expected(g, int(i % kCells));
      all = hits[i].id == e.id && (e.id == RP_INVALID_ID || std::fabs(hits[i].distance - e.distance) < 1e-3f);
    }
    if (all) return g;
  }
  return -1;
}

}  // namespace

TEST(Stress, PicksWhileEverythingChangesSeeOneCommittedState) {
  const char* seconds_text = std::getenv("RAYPICK_STRESS_SECONDS");
  const double seconds = seconds_text ? std::atof(seconds_text) : 4.0;
  Context context;
  Scene scene(context);
  rp_prototype square = nullptr;
  ASSERT_EQ(rp_prototype_create(context, &square), RP_OK);
  const float vertices[] = {-0.5f, -0.5f, 0, 0.5f, -0.5f, 0, 0.5f, 0.5f, 0, -0.5f, 0.5f, 0};
  const uint32_t indices[] = {0, 1, 2, 0, 2, 3};
  const rp_mesh mesh = {vertices, 4, 0, indices, 2, 0, nullptr, 0};
  ASSERT_EQ(rp_prototype_add_mesh(square, &mesh), RP_OK);
  ASSERT_EQ(rp_prototype_commit(square), RP_OK);
  advance(scene, square, 0);

  // Looking straight down -z from the origin, orthographic: one pixel per cell center.
  const rp_camera camera =
      make_camera(glm::mat4(1), glm::ortho(-8.0f, 8.0f, -8.0f, 8.0f, kNear, 100.0f), 800, 800, RP_CAMERA_Y_UP);
  std::vector<float> cell_xy;
  std::vector<rp_ray> cell_rays;
  for (int c = 0; c < kCells; ++c) {
    const glm::vec2 p = cell_center(c);
    cell_xy.push_back((p.x + 8.0f) * 50.0f);
    cell_xy.push_back((p.y + 8.0f) * 50.0f);
    cell_rays.push_back(rp_ray{{p.x, p.y, -kNear}, {0, 0, -1}, 0, INFINITY});
  }
  std::atomic<int> committed{0};  // the last generation whose commit returned
  std::atomic<bool> stop{false};
  std::atomic<long> batches{0}, answers{0}, torn{0};
  auto picker = [&](int t) {
    std::vector<float> xy;
    std::vector<rp_ray> rays;
    const int repeats = t % 2 ? 1 : 40;  // 64 clicks on the short path, 2,560 on the sorted one
    for (int r = 0; r < repeats; ++r) {
      xy.insert(xy.end(), cell_xy.begin(), cell_xy.end());
      rays.insert(rays.end(), cell_rays.begin(), cell_rays.end());
    }
    std::vector<rp_hit> hits(xy.size() / 2);
    for (long round = 0; !stop; ++round) {
      const int low = committed.load();
      const bool picks = (round + t) % 3 != 0;
      const rp_result result = picks ? rp_pick(scene, &camera, xy.data(), hits.size(), hits.data(), nullptr)
                                     : rp_intersect(scene, rays.data(), rays.size(), hits.data(), nullptr);
      const int high = committed.load() + 1;  // a commit may have published before returning
      EXPECT_EQ(result, RP_OK);
      const int g = generation_of(hits, low, high);
      if (g < 0) {
        if (torn++ < 3) ADD_FAILURE() << "a batch matched no generation in [" << low << ", " << high << "]";
      }
      ++batches;
      answers += long(hits.size());
    }
  };
  std::vector<std::thread> pickers;
  for (int t = 0; t < 4; ++t) pickers.emplace_back(picker, t);
  struct StopAll {
    std::atomic<bool>& stop;
    std::vector<std::thread>& threads;
    ~StopAll() {
      stop = true;
      for (std::thread& thread : threads)
        if (thread.joinable()) thread.join();
    }
  } stop_all{stop, pickers};

  const auto start = std::chrono::steady_clock::now();
  int g = 0;
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < seconds) {
    ++g;
    advance(scene, square, g);
    if (::testing::Test::HasFatalFailure()) break;
    committed = g;
  }
  stop = true;
  for (std::thread& thread : pickers) thread.join();
  std::printf("[ stress       ] %.1f s: %d commits, %ld batches, %ld answers checked, %ld torn or stale\n", seconds, g,
              batches.load(), answers.load(), torn.load());
  EXPECT_GT(g, 10);
  EXPECT_GT(batches.load(), 100);
  EXPECT_EQ(torn.load(), 0);
  rp_prototype_destroy(square);
}
