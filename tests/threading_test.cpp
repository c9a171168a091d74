// The three threading modes (rp_threading): the same hits, bit for bit, from TBB's pool, the
// calling thread alone and an engine's job system, whatever order the engine runs tasks in; and
// the refusals of descs that cannot work.
#include "engine_jobs.hpp"
#include "support.hpp"

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <cstring>
#include <functional>
#include <random>
#include <string>

namespace {

using rptest::EngineJobs;

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr size_t kScale = 8;  // the same paths, fewer queries
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
constexpr size_t kScale = 8;
#else
constexpr size_t kScale = 1;
#endif
#else
constexpr size_t kScale = 1;
#endif

// Spheres, boxes, a terrain mesh and instances of a prototype, the same for every seed.
void fill_scene(rp_context context, rp_scene scene, rp_prototype prototype) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-40.0f, 40.0f), r(0.2f, 2.0f);
  std::vector<rp_sphere> spheres;
  std::vector<rp_aabb> aabbs;
  std::vector<rp_obb> obbs;
  for (rp_id i = 0; i < 3000; ++i) {
    const float x = u(rng), y = u(rng) * 0.25f, z = u(rng), s = r(rng);
    if (i % 3 == 0) spheres.push_back({{x, y, z}, s, i});
    if (i % 3 == 1) aabbs.push_back({{x, y, z}, {x + s, y + s, z + s}, i});
    if (i % 3 == 2) obbs.push_back({{x, y, z}, {s, s * 0.5f, s}, {0.2f, 0.3f, 0.1f, 0.9f}, i});
  }
  ASSERT_EQ(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_add_aabbs(scene, aabbs.data(), aabbs.size()), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_add_obbs(scene, obbs.data(), obbs.size()), RP_OK) << rp_last_error();
  const int n = 120;
  std::vector<float> vertices;
  std::vector<uint32_t> indices;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      vertices.insert(vertices.end(), {-60.0f + i, -4.0f + 0.5f * std::sin(i * 0.3f) * std::cos(j * 0.2f), -60.0f + j});
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const uint32_t a = uint32_t(j * (n + 1) + i), b = a + 1, c = a + uint32_t(n + 1), d = c + 1;
      indices.insert(indices.end(), {a, c, b, b, c, d});
    }
  const rp_mesh mesh = {vertices.data(), vertices.size() / 3, 0, indices.data(), indices.size() / 3, 10000, nullptr, 0};
  ASSERT_EQ(rp_scene_add_mesh(scene, &mesh), RP_OK) << rp_last_error();
  const rp_sphere member = {{0, 0, 0}, 1.5f, 0};
  ASSERT_EQ(rp_prototype_add_spheres(prototype, &member, 1), RP_OK);
  ASSERT_EQ(rp_prototype_commit(prototype), RP_OK) << rp_last_error();
  for (rp_id i = 0; i < 50; ++i) {
    const glm::mat4 m = glm::scale(glm::translate(glm::mat4(1), glm::vec3(u(rng), 6.0f, u(rng))), glm::vec3(1, 2, 1));
    ASSERT_EQ(rp_scene_add_instance(scene, prototype, &m[0][0], 20000 + i), RP_OK) << rp_last_error();
  }
  ASSERT_EQ(rp_scene_commit(scene), RP_OK) << rp_last_error();
  (void)context;
}

// Every kind of batch, its answers as bytes.
std::string answers(rp_scene scene) {
  const rp_camera camera = rptest::look_at_camera({0, 30, 70}, {0, 0, 0}, 640, 480);
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> px(0, 640), py(0, 480), d(-1, 1);
  std::vector<float> xy(2 * 600000 / kScale);  // two sorted chunks (in release)
  for (size_t i = 0; i < xy.size(); i += 2) {
    xy[i] = px(rng);
    xy[i + 1] = py(rng);
  }
  std::string out;
  auto append = [&out](const void* data, size_t bytes) { out.append(static_cast<const char*>(data), bytes); };
  std::vector<rp_hit> hits(xy.size() / 2);
  EXPECT_EQ(rp_pick(scene, &camera, xy.data(), hits.size(), hits.data(), nullptr), RP_OK) << rp_last_error();
  append(hits.data(), hits.size() * sizeof(rp_hit));
  std::vector<rp_id> ids(hits.size());
  EXPECT_EQ(rp_pick_ids(scene, &camera, xy.data(), ids.size(), ids.data(), nullptr), RP_OK) << rp_last_error();
  append(ids.data(), ids.size() * sizeof(rp_id));

  std::vector<rp_ray> rays(300000 / kScale);  // incoherent: traced one by one in blocks
  for (rp_ray& ray : rays) ray = {{d(rng) * 50, d(rng) * 50, d(rng) * 50}, {d(rng), d(rng), d(rng)}, 0, INFINITY};
  hits.resize(rays.size());
  EXPECT_EQ(rp_intersect(scene, rays.data(), rays.size(), hits.data(), nullptr), RP_OK) << rp_last_error();
  append(hits.data(), hits.size() * sizeof(rp_hit));

  rp_query near = {};
  near.pick_radius = 6.0f;
  hits.resize(20000);
  EXPECT_EQ(rp_pick(scene, &camera, xy.data(), hits.size(), hits.data(), &near), RP_OK) << rp_last_error();
  append(hits.data(), hits.size() * sizeof(rp_hit));
  hits.resize(4 * 3000);
  EXPECT_EQ(rp_pick_all(scene, &camera, xy.data(), 3000, 4, hits.data(), nullptr), RP_OK) << rp_last_error();
  append(hits.data(), hits.size() * sizeof(rp_hit));
  return out;
}

std::string answers_of(const rp_context_desc& desc) {
  rp_context context = nullptr;
  EXPECT_EQ(rp_context_create(&desc, &context), RP_OK) << rp_last_error();
  if (!context) return {};
  std::string result;
  {
    rptest::Scene scene(context);
    rptest::Prototype prototype(context);
    fill_scene(context, scene, prototype);
    result = answers(scene);
  }
  rp_context_destroy(context);
  return result;
}

}  // namespace

TEST(Threading, EveryModeGivesTheSameHitsBitForBit) {
  rp_context_desc pool = {};
  const std::string reference = answers_of(pool);
  ASSERT_FALSE(reference.empty());

  rp_context_desc one = {};
  one.thread_count = 1;
  EXPECT_TRUE(answers_of(one) == reference) << "a pool of one thread";

  rp_context_desc caller = {};
  caller.threading = RP_THREADS_CALLER;
  EXPECT_TRUE(answers_of(caller) == reference) << "the calling thread";

  EngineJobs jobs(3);
  rp_context_desc tasks = {};
  tasks.threading = RP_THREADS_TASKS;
  tasks.thread_count = 4;
  tasks.run_tasks = EngineJobs::run_tasks;
  tasks.run_tasks_user_data = &jobs;
  EXPECT_TRUE(answers_of(tasks) == reference) << "an engine's job system of 3 workers";
  EXPECT_GT(jobs.calls(), 0u);
  EXPECT_GT(jobs.tasks_run(), jobs.calls());
  // Every task ran on the engine's workers or on the thread that submitted it (this one).
  const std::vector<std::thread::id> workers = jobs.worker_ids();
  std::set<std::thread::id> allowed(workers.begin(), workers.end());
  allowed.insert(std::this_thread::get_id());
  for (const std::thread::id& id : jobs.task_threads()) EXPECT_TRUE(allowed.count(id));

  rp_context_desc reversed = {};
  reversed.threading = RP_THREADS_TASKS;
  reversed.run_tasks = rptest::run_tasks_reversed;
  EXPECT_TRUE(answers_of(reversed) == reference) << "tasks run last first on the calling thread";
}

TEST(Threading, ConcurrentBatchesShareTheEnginesScheduler) {
  EngineJobs jobs(2);
  rp_context_desc desc = {};
  desc.threading = RP_THREADS_TASKS;
  desc.run_tasks = EngineJobs::run_tasks;
  desc.run_tasks_user_data = &jobs;
  rp_context context = nullptr;
  ASSERT_EQ(rp_context_create(&desc, &context), RP_OK) << rp_last_error();
  {
    rptest::Scene scene(context);
    rptest::Prototype prototype(context);
    fill_scene(context, scene, prototype);
    const std::string alone = answers(scene);
    std::string seen[3];
    std::vector<std::thread> threads;
    for (std::string& s : seen) threads.emplace_back([&] { s = answers(scene); });
    for (std::thread& thread : threads) thread.join();
    for (const std::string& s : seen) EXPECT_TRUE(s == alone);
  }
  rp_context_destroy(context);
}

TEST(Threading, TheMostThreadsAllowedCommitAndPick) {
  rp_context_desc desc = {};
  desc.thread_count = RP_MAX_THREAD_COUNT;
  rp_context context = nullptr;
  ASSERT_EQ(rp_context_create(&desc, &context), RP_OK) << rp_last_error();
  rp_context_info info = {};
  ASSERT_EQ(rp_context_get_info(context, &info), RP_OK);
  EXPECT_EQ(info.thread_count, RP_MAX_THREAD_COUNT);
  {
    rptest::Scene scene(context);
    std::vector<rp_sphere> spheres;
    for (uint32_t i = 0; i < 100000; ++i) spheres.push_back({{float(i % 100), float(i / 100 % 100), -5.0f - float(i / 10000)}, 0.3f, i});
    ASSERT_EQ(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), RP_OK);
    ASSERT_EQ(rp_scene_commit(scene), RP_OK) << rp_last_error();  // a parallel build
    const rp_camera camera = rptest::look_at_camera({0, 0, 0}, {0, 0, -1}, 64, 64);
    std::vector<float> xy(2 * 100000, 32.0f);
    std::vector<rp_hit> hits(xy.size() / 2);
    ASSERT_EQ(rp_pick(scene, &camera, xy.data(), hits.size(), hits.data(), nullptr), RP_OK) << rp_last_error();
    for (const rp_hit& hit : hits) ASSERT_EQ(hit.id, 0u);
  }
  rp_context_destroy(context);
}

TEST(Threading, ContextInfoReportsTheThreads) {
  rp_context_desc caller = {};
  caller.threading = RP_THREADS_CALLER;
  caller.thread_count = 8;  // ignored
  rp_context context = nullptr;
  ASSERT_EQ(rp_context_create(&caller, &context), RP_OK) << rp_last_error();
  rp_context_info info = {};
  ASSERT_EQ(rp_context_get_info(context, &info), RP_OK);
  EXPECT_EQ(info.thread_count, 1u);
  rp_context_destroy(context);
}

namespace {

// An engine that forgets half of the tasks, and one that runs the first twice and not the last.
void run_half(void*, rp_task_function task, void* task_data, uint32_t count) {
  for (uint32_t i = 0; i < count / 2; ++i) task(task_data, i);
}
void run_first_twice(void*, rp_task_function task, void* task_data, uint32_t count) {
  task(task_data, 0);
  for (uint32_t i = 0; i + 1 < count; ++i) task(task_data, i);
}

}  // namespace

TEST(Threading, BadDescsAndAForgetfulEngineAreReported) {
  struct Bad {
    const char* name;
    int mode;  // stored as a C caller may, into the enum's bytes
    rp_run_tasks run;
    uint32_t threads;
    const char* words;
  };
  const Bad cases[] = {
      {"unknown mode", 7, nullptr, 0, "desc.threading is 7"},
      {"tasks without run_tasks", RP_THREADS_TASKS, nullptr, 0, "desc.run_tasks is NULL"},
      {"run_tasks for the pool", RP_THREADS_POOL, rptest::run_tasks_reversed, 0, "not RP_THREADS_TASKS"},
      {"run_tasks for the caller", RP_THREADS_CALLER, rptest::run_tasks_reversed, 0, "not RP_THREADS_TASKS"},
      // TBB's arena initialisation crashed on the first commit of 0x7FFFFFFF threads.
      {"2^31 - 1 threads", RP_THREADS_POOL, nullptr, 0x7FFFFFFFu,
       "desc.thread_count is 2147483647; it must be at most RP_MAX_THREAD_COUNT (1024)"},
      {"2^32 - 1 threads", RP_THREADS_POOL, nullptr, 0xFFFFFFFFu, "desc.thread_count is 4294967295"},
      {"an engine of 1025 threads", RP_THREADS_TASKS, rptest::run_tasks_reversed, RP_MAX_THREAD_COUNT + 1,
       "desc.thread_count is 1025"},
  };
  for (const Bad& bad : cases) {
    rp_context_desc desc = {};
    static_assert(sizeof desc.threading == sizeof bad.mode, "rp_threading is an int");
    std::memcpy(&desc.threading, &bad.mode, sizeof bad.mode);
    desc.run_tasks = bad.run;
    desc.thread_count = bad.threads;
    rp_context context = reinterpret_cast<rp_context>(&desc);  // must stay untouched
    EXPECT_EQ(rp_context_create(&desc, &context), RP_ERROR_INVALID_ARGUMENT) << bad.name;
    EXPECT_EQ(context, reinterpret_cast<rp_context>(&desc)) << bad.name;
    EXPECT_NE(std::string(rp_last_error()).find(bad.words), std::string::npos) << bad.name << ": " << rp_last_error();
  }

  rp_context_desc desc = {};
  desc.threading = RP_THREADS_TASKS;
  desc.run_tasks = run_half;
  rp_context context = nullptr;
  ASSERT_EQ(rp_context_create(&desc, &context), RP_OK) << rp_last_error();
  {
    rptest::Scene scene(context);
    const rp_sphere sphere = {{0, 0, -5}, 1, 1};
    ASSERT_EQ(rp_scene_add_spheres(scene, &sphere, 1), RP_OK);
    ASSERT_EQ(rp_scene_commit(scene), RP_OK) << rp_last_error();  // one shape: no parallel step
    const rp_camera camera = rptest::look_at_camera({0, 0, 0}, {0, 0, -1}, 64, 64);
    std::vector<float> xy(2 * 100000, 32.0f);
    std::vector<rp_hit> hits(xy.size() / 2);
    EXPECT_EQ(rp_pick(scene, &camera, xy.data(), hits.size(), hits.data(), nullptr), RP_ERROR_INTERNAL);
    EXPECT_NE(std::string(rp_last_error()).find("run_tasks returned after"), std::string::npos) << rp_last_error();
    rp_context twice = nullptr;
    desc.run_tasks = run_first_twice;
    ASSERT_EQ(rp_context_create(&desc, &twice), RP_OK);
    {
      rptest::Scene other(twice);
      ASSERT_EQ(rp_scene_add_spheres(other, &sphere, 1), RP_OK);
      ASSERT_EQ(rp_scene_commit(other), RP_OK);
      EXPECT_EQ(rp_pick(other, &camera, xy.data(), hits.size(), hits.data(), nullptr), RP_ERROR_INTERNAL);
      EXPECT_NE(std::string(rp_last_error()).find("or twice"), std::string::npos) << rp_last_error();
    }
    rp_context_destroy(twice);
    // Few clicks are traced on the calling thread, without the engine.
    EXPECT_EQ(rptest::pick_one(scene, camera, 32, 32).id, 1u);
  }
  rp_context_destroy(context);
}
