// Which threads the threading modes start, counted in /proc/self/task: a process of its own,
// since TBB's workers, once started by a pool, stay for the life of the process.
#include "engine_jobs.hpp"
#include "support.hpp"

#include <gtest/gtest.h>

#include <dirent.h>

#include <cstdio>
#include <random>

namespace {

size_t threads_of_this_process() {
  size_t count = 0;
  if (DIR* dir = opendir("/proc/self/task")) {
    while (const dirent* entry = readdir(dir))
      if (entry->d_name[0] != '.') ++count;
    closedir(dir);
  }
  return count;
}

// A commit of 200,000 spheres (a parallel build in a pool) and a million clicks on them.
void commit_and_pick(rp_context context) {
  rptest::Scene scene(context);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-50, 50);
  std::vector<rp_sphere> spheres(200000);
  for (size_t i = 0; i < spheres.size(); ++i) spheres[i] = {{u(rng), u(rng), u(rng) - 150}, 0.3f, rp_id(i)};
  ASSERT_EQ(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_commit(scene), RP_OK) << rp_last_error();
  const rp_camera camera = rptest::look_at_camera({0, 0, 0}, {0, 0, -1}, 1024, 1024);
  std::vector<float> xy(2 * 1048576);
  for (size_t i = 0; i < xy.size() / 2; ++i) {
    xy[2 * i] = float(i % 1024) + 0.5f;
    xy[2 * i + 1] = float(i / 1024) + 0.5f;
  }
  std::vector<rp_hit> hits(xy.size() / 2);
  ASSERT_EQ(rp_pick(scene, &camera, xy.data(), hits.size(), hits.data(), nullptr), RP_OK) << rp_last_error();
  size_t hit = 0;
  for (const rp_hit& h : hits) hit += h.id != RP_INVALID_ID;
  EXPECT_GT(hit, hits.size() / 10);
}

}  // namespace

TEST(ThreadsStarted, CallerAndTasksModesStartNoThreadAndThePoolDoes) {
  const size_t at_start = threads_of_this_process();
  ASSERT_GE(at_start, 1u);

  rp_context_desc caller = {};
  caller.threading = RP_THREADS_CALLER;
  rp_context context = nullptr;
  ASSERT_EQ(rp_context_create(&caller, &context), RP_OK) << rp_last_error();
  commit_and_pick(context);
  rp_context_destroy(context);
  EXPECT_EQ(threads_of_this_process(), at_start) << "RP_THREADS_CALLER started a thread";

  {
    rptest::EngineJobs jobs(2);
    const size_t with_engine = threads_of_this_process();
    EXPECT_EQ(with_engine, at_start + 2);
    rp_context_desc tasks = {};
    tasks.threading = RP_THREADS_TASKS;
    tasks.thread_count = 3;
    tasks.run_tasks = rptest::EngineJobs::run_tasks;
    tasks.run_tasks_user_data = &jobs;
    ASSERT_EQ(rp_context_create(&tasks, &context), RP_OK) << rp_last_error();
    commit_and_pick(context);
    rp_context_destroy(context);
    EXPECT_EQ(threads_of_this_process(), with_engine) << "RP_THREADS_TASKS started a thread";
    EXPECT_GE(jobs.task_threads().size(), 2u) << "the engine's threads shared the work";
    std::printf(
        "[ threads      ] caller: %zu thread(s) throughout; tasks: %zu + 2 engine threads, %llu tasks in %llu "
        "calls on %zu threads\n",
        at_start, at_start, static_cast<unsigned long long>(jobs.tasks_run()),
        static_cast<unsigned long long>(jobs.calls()), jobs.task_threads().size());
  }

  // The positive control: a pool of two starts TBB's worker, so the count above could fail.
  rp_context_desc pool = {};
  pool.thread_count = 2;
  ASSERT_EQ(rp_context_create(&pool, &context), RP_OK) << rp_last_error();
  commit_and_pick(context);
  rp_context_destroy(context);
  const size_t after_pool = threads_of_this_process();
  EXPECT_GT(after_pool, at_start) << "a pool of 2 started no thread: the counts above prove nothing";
  std::printf("[ threads      ] pool of 2: %zu threads after its batch\n", after_pool);
}
