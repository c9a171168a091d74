// Batches: input order, bit-identical results whatever the threads do, concurrent picks on one
// scene (also while it is being changed and committed), batches beyond one internal chunk, every
// field of every answer written, and coherent world rays traced in packets.
#include "support.hpp"

#include <atomic>
#include <cstring>
#include <random>
#include <thread>

using namespace rptest;

namespace {

void fill_scene(rp_scene scene, uint64_t seed, rp_id first_id, size_t count) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-30.0f, 30.0f), r(0.2f, 2.0f);
  std::vector<rp_sphere> spheres;
  std::vector<rp_aabb> boxes;
  std::vector<rp_obb> obbs;
  for (size_t i = 0; i < count; ++i) {
    const float x = u(rng), y = u(rng), z = u(rng) - 60, s = r(rng);
    spheres.push_back(rp_sphere{{x, y, z}, s, first_id + 3 * i});
    boxes.push_back(rp_aabb{{y, z + 60, x - 60}, {y + s, z + 60 + s, x - 60 + s}, first_id + 3 * i + 1});
    obbs.push_back(rp_obb{{z + 60, x, y - 60}, {s, s / 2, s / 3}, {u(rng), u(rng), u(rng), 10}, first_id + 3 * i + 2});
  }
  ASSERT_EQ(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), RP_OK);
  ASSERT_EQ(rp_scene_add_aabbs(scene, boxes.data(), boxes.size()), RP_OK);
  ASSERT_EQ(rp_scene_add_obbs(scene, obbs.data(), obbs.size()), RP_OK);
  // A ground mesh so that every kind is traced.
  const float vertices[] = {-100, -40, 0, 100, -40, 0, -100, -40, -200, 100, -40, -200};
  const uint32_t indices[] = {0, 1, 2, 1, 3, 2};
  const rp_mesh ground = {vertices, 4, 0, indices, 2, first_id + 3 * count, nullptr, 0};
  ASSERT_EQ(rp_scene_add_mesh(scene, &ground), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
}

std::vector<float> random_clicks(size_t n, uint64_t seed, float width, float height) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> x(0, width), y(0, height);
  std::vector<float> xy(2 * n);
  for (size_t i = 0; i < n; ++i) {
    xy[2 * i] = x(rng);
    xy[2 * i + 1] = y(rng);
  }
  return xy;
}

size_t count_differences(const std::vector<rp_hit>& a, const std::vector<rp_hit>& b) {
  size_t differences = 0;
  for (size_t i = 0; i < a.size(); ++i) differences += !same_hit_bits(a[i], b[i]);
  return differences;
}

const rp_camera kCamera = look_at_camera({0, 0, 40}, {0, 0, -60}, 1920, 1080);

}  // namespace

TEST(Batch, ResultsAreInInputOrderAndMatchSingleClicks) {
  Context context;
  Scene scene(context);
  fill_scene(scene, 1, 0, 2000);
  const std::vector<float> xy = random_clicks(20000, 2, 1920, 1080);
  const std::vector<rp_hit> batch = pick_batch(scene, kCamera, xy);
  size_t hits = 0;
  for (size_t i = 0; i < batch.size(); i += 37) {
    const rp_hit single = pick_one(scene, kCamera, xy[2 * i], xy[2 * i + 1]);
    ASSERT_EQ(single.id, batch[i].id) << "click " << i;
    if (single.id == RP_INVALID_ID) continue;
    ++hits;
    EXPECT_NEAR(single.distance, batch[i].distance, 1e-5f * single.distance);
  }
  EXPECT_GT(hits, batch.size() / 37 / 4);
}

TEST(Batch, BitIdenticalOnEveryRunAndThreadCount) {
  Context two(2), one(1);
  Scene scene_two(two), scene_one(one);
  fill_scene(scene_two, 3, 0, 5000);
  fill_scene(scene_one, 3, 0, 5000);
  const std::vector<float> xy = random_clicks(200000, 4, 1920, 1080);
  const std::vector<rp_hit> first = pick_batch(scene_two, kCamera, xy);
  for (int run = 0; run < 3; ++run) EXPECT_EQ(count_differences(first, pick_batch(scene_two, kCamera, xy)), 0u);
  EXPECT_EQ(count_differences(first, pick_batch(scene_one, kCamera, xy)), 0u) << "1 thread and 2 threads differ";
}

TEST(Batch, ConcurrentPicksOnOneScene) {
  Context context;
  Scene scene(context);
  fill_scene(scene, 5, 0, 3000);
  const std::vector<float> xy = random_clicks(30000, 6, 1920, 1080);
  const std::vector<rp_hit> expected = pick_batch(scene, kCamera, xy);
  std::atomic<size_t> differences{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int run = 0; run < 5; ++run) {
        // Alternate big batches and single clicks.
        if ((run + t) % 2 == 0) {
          differences += count_differences(expected, pick_batch(scene, kCamera, xy));
        } else {
          for (size_t i = t; i < 3000; i += 4)
            differences += !same_hit_bits(expected[i], pick_one(scene, kCamera, xy[2 * i], xy[2 * i + 1]));
        }
      }
    });
  for (std::thread& thread : threads) thread.join();
  EXPECT_EQ(differences.load(), 0u);
}

TEST(Batch, EveryFieldOfEveryAnswerIsWritten) {
  // An output array full of garbage gets the same answers as a zeroed one, hits and misses alike:
  // nothing is left as it was.
  Context context;
  Scene scene(context);
  fill_scene(scene, 7, 0, 2000);
  const std::vector<float> xy = random_clicks(30000, 8, 1920, 1080);
  const std::vector<rp_hit> expected = pick_batch(scene, kCamera, xy);
  std::vector<rp_hit> garbage(expected.size());
  std::memset(static_cast<void*>(garbage.data()), 0xAB, garbage.size() * sizeof(rp_hit));
  ASSERT_EQ(rp_pick(scene, &kCamera, xy.data(), garbage.size(), garbage.data(), nullptr), RP_OK) << rp_last_error();
  EXPECT_EQ(count_differences(expected, garbage), 0u);
  size_t misses = 0;
  for (const rp_hit& hit : expected) misses += hit.id == RP_INVALID_ID;
  EXPECT_GT(misses, expected.size() / 10);
  EXPECT_LT(misses, expected.size() * 9 / 10);
}

TEST(Batch, CoherentWorldRaysBitIdenticalToSingleRaysAndAcrossThreadCounts) {
  // Rays from one eye (the clicks' camera rays), parallel rays from a plane and rays from two
  // eyes: large batches of each are sorted and traced in packets, which must not change a bit.
  Context two(2), one(1);
  Scene scene_two(two), scene_one(one);
  fill_scene(scene_two, 9, 0, 3000);
  fill_scene(scene_one, 9, 0, 3000);
  // Batches this large: smaller ones are traced one by one.
  const std::vector<float> xy = random_clicks(300000, 10, 1920, 1080);
  std::vector<rp_ray> eye(xy.size() / 2);
  for (size_t i = 0; i < eye.size(); ++i) ASSERT_EQ(rp_camera_ray(&kCamera, xy[2 * i], xy[2 * i + 1], &eye[i]), RP_OK);
  // Bad rays among them are answered as such, wherever the sort puts them.
  eye[5].direction[0] = eye[5].direction[1] = eye[5].direction[2] = 0.0f;
  eye[6].origin[1] = NAN;
  eye[7].tmin = 5.0f, eye[7].tmax = 1.0f;
  eye[8].origin[0] = 3e18f;  // finite, but beyond where Embree traces from
  // Parallel rays are sorted only when there are many to each region of their plane.
  const std::vector<float> plane = random_clicks(300000, 11, 120, 68);
  std::vector<rp_ray> parallel(plane.size() / 2);
  for (size_t i = 0; i < parallel.size(); ++i)
    parallel[i] = rp_ray{{plane[2 * i] - 60, plane[2 * i + 1] - 34, 40}, {0.01f, 0.02f, -1}, 0, INFINITY};
  // Several cameras' rays in one batch are sorted by camera, then direction (narrow cameras: 300k
  // rays over wide ones are too few to each camera and direction to be sorted).
  auto narrow = [](glm::vec3 eye) {
    return make_camera(glm::lookAt(eye, glm::vec3(0, 0, -60), glm::vec3(0, 1, 0)),
                       glm::perspective(glm::radians(25.0f), 1920.0f / 1080.0f, 0.1f, 1000.0f), 1920, 1080);
  };
  const rp_camera cameras[2] = {narrow({30, 0, 40}), narrow({-30, 10, 40})};
  std::vector<rp_ray> two_eyes(xy.size() / 2);
  for (size_t i = 0; i < two_eyes.size(); ++i)
    ASSERT_EQ(rp_camera_ray(&cameras[i % 2], xy[2 * i], xy[2 * i + 1], &two_eyes[i]), RP_OK);
  for (const std::vector<rp_ray>* rays : {&eye, &parallel, &two_eyes}) {
    const char* kind = rays == &eye ? "eye rays" : rays == &parallel ? "parallel rays" : "two cameras' rays";
    std::vector<rp_hit> batch(rays->size()), again(rays->size());
    const CountStats stats(two);
    ASSERT_EQ(rp_intersect(scene_two, rays->data(), rays->size(), batch.data(), nullptr), RP_OK);
    EXPECT_EQ(stats.now().sorted_queries, rays->size()) << kind << " were not sorted";
    ASSERT_EQ(rp_intersect(scene_one, rays->data(), rays->size(), again.data(), nullptr), RP_OK);
    EXPECT_EQ(count_differences(batch, again), 0u) << kind << ": 1 thread and 2 threads differ";
    if (rays == &eye) {
      EXPECT_EQ(batch[5].flags, RP_HIT_INVALID_INPUT);
      EXPECT_EQ(batch[6].flags, RP_HIT_INVALID_INPUT);
      EXPECT_EQ(batch[7].flags, 0u);
      EXPECT_EQ(batch[8].flags, RP_HIT_INVALID_INPUT);
      for (int i = 5; i <= 8; ++i) EXPECT_EQ(batch[i].id, RP_INVALID_ID) << "ray " << i;
    }
    size_t differences = 0, hits = 0;
    for (size_t i = 0; i < rays->size(); i += 97) {
      rp_hit single;
      ASSERT_EQ(rp_intersect(scene_two, &(*rays)[i], 1, &single, nullptr), RP_OK);
      differences += !same_hit_bits(single, batch[i]);
      hits += single.id != RP_INVALID_ID;
    }
    EXPECT_EQ(differences, 0u) << kind << ": a batch and the same rays one by one differ";
    EXPECT_GT(hits, rays->size() / 97 / 4) << kind;
  }
}

// Picks running while the scene is changed and committed each see one whole commit: the state
// before it or the state after it, never a mixture or a torn state.
TEST(Batch, PicksDuringCommitsSeeOneWholeState) {
  Context context;
  Scene scene(context);
  fill_scene(scene, 7, 0, 2000);
  const std::vector<float> xy = random_clicks(20000, 8, 1920, 1080);
  // The states after each future commit, built in reference scenes.
  std::vector<std::vector<rp_hit>> states;
  states.push_back(pick_batch(scene, kCamera, xy));
  const int commits = 4;
  for (int c = 1; c <= commits; ++c) {
    Scene reference(context);
    fill_scene(reference, 7, 0, 2000);
    for (int k = 1; k <= c; ++k) {
      const rp_sphere wall = {{float(k * 7 - 20), 0, -10.0f - k}, 4.0f, 100000u + k};
      ASSERT_EQ(rp_scene_add_spheres(reference, &wall, 1), RP_OK);
    }
    ASSERT_EQ(rp_scene_commit(reference), RP_OK);
    states.push_back(pick_batch(reference, kCamera, xy));
  }
  std::atomic<bool> done{false};
  std::atomic<size_t> torn{0}, batches{0};
  std::thread picker([&] {
    while (!done.load()) {
      const std::vector<rp_hit> hits = pick_batch(scene, kCamera, xy);
      bool whole = false;
      for (const std::vector<rp_hit>& state : states) whole = whole || count_differences(state, hits) == 0;
      torn += !whole;
      ++batches;
    }
  });
  const JoinOnExit join(picker, &done);
  for (int k = 1; k <= commits; ++k) {
    const rp_sphere wall = {{float(k * 7 - 20), 0, -10.0f - k}, 4.0f, 100000u + k};
    ASSERT_EQ(rp_scene_add_spheres(scene, &wall, 1), RP_OK);
    ASSERT_EQ(rp_scene_commit(scene), RP_OK);
    // A whole batch of the picker's starts after this commit before the next one.
    const size_t committed_at = batches.load();
    wait_until([&] { return batches.load() >= committed_at + 2; });
  }
  done = true;
  picker.join();
  EXPECT_GT(batches.load(), 0u);
  EXPECT_EQ(torn.load(), 0u);
  EXPECT_EQ(count_differences(states.back(), pick_batch(scene, kCamera, xy)), 0u);
}

TEST(Batch, BeyondOneInternalChunk) {
  // More clicks than the engine sorts at once (512 Ki by default, never more than 4 Mi): the split
  // must be invisible.
  Context context;
  Scene scene(context);
  const rp_aabb wall = {{-1000, -1000, -50}, {1000, 0, -50}, 42};  // lower half of the screen
  ASSERT_EQ(rp_scene_add_aabbs(scene, &wall, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const size_t n = (size_t(1) << 22) + 1000;
  std::vector<float> xy(2 * n);
  for (size_t i = 0; i < n; ++i) {
    xy[2 * i] = float(i % 1920) + 0.5f;
    xy[2 * i + 1] = float((i / 1920) % 1080) + 0.5f;
  }
  std::vector<rp_hit> hits(n);
  const CountStats stats(context);
  ASSERT_EQ(rp_pick(scene, &kCamera, xy.data(), n, hits.data(), nullptr), RP_OK);
  EXPECT_EQ(stats.now().sorted_queries, n);
  EXPECT_EQ(stats.now().chunks, 9u);  // 8 full chunks of 512 Ki and the rest
  size_t wrong = 0;
  for (size_t i = 0; i < n; ++i) {
    const bool lower = xy[2 * i + 1] > 540.0f + 1.0f, upper = xy[2 * i + 1] < 540.0f - 1.0f;
    if (lower) wrong += hits[i].id != 42;
    if (upper) wrong += hits[i].id != RP_INVALID_ID;
  }
  EXPECT_EQ(wrong, 0u);
}
