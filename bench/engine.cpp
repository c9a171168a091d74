// What an engine's frame asks of raypick: its own threads (the three rp_threading modes against
// TBB's pool), deforming meshes (new vertices against remove and re-add) and glTF prefabs (a
// second placement of a file against the first).
#include "bench.hpp"

#include "../tests/engine_jobs.hpp"

#include <thread>

namespace bench {

void Bench::threading_modes() {
  progress_.step("threading modes: TBB pool, calling thread, engine tasks");
  const unsigned hardware = std::max(1u, std::thread::hardware_concurrency());
  // The engine's pool has as many threads as TBB's: its workers and the submitting thread.
  rptest::EngineJobs jobs(hardware - 1);
  struct Mode {
    const char* label = "";
    rp_context_desc desc = {};
    rp_context context = nullptr;
    rp_scene scene = nullptr;
    std::vector<double> commit_ms, mclicks;
  };
  Mode modes[3];
  modes[0].label = "RP_THREADS_POOL";
  modes[1].label = "RP_THREADS_CALLER";
  modes[2].label = "RP_THREADS_TASKS";
  modes[1].desc.threading = RP_THREADS_CALLER;
  modes[2].desc.threading = RP_THREADS_TASKS;
  modes[2].desc.run_tasks = rptest::EngineJobs::run_tasks;
  modes[2].desc.run_tasks_user_data = &jobs;
  SceneData terrain;
  terrain.meshes.push_back({make_terrain(settings_.terrain_grid), 1});
  for (Mode& mode : modes) check(rp_context_create(&mode.desc, &mode.context), "creating a context");
  for (int round = 0; round < 3; ++round)
    for (Mode& mode : modes) {
      rp_scene scene;
      check(rp_scene_create(mode.context, &scene), "creating a scene");
      add_to(terrain, mode.context, scene);
      const Clock::time_point start = Clock::now();
      check(rp_scene_commit(scene), "committing");
      mode.commit_ms.push_back(1e3 * seconds_since(start));
      if (mode.scene) rp_scene_destroy(mode.scene);
      mode.scene = scene;
    }
  for (int batch = 0; batch < settings_.batches; ++batch)
    for (Mode& mode : modes) {
      const Clock::time_point start = Clock::now();
      check(rp_pick(mode.scene, &camera_, clicks_[0].data(), settings_.clicks, hits_.data(), nullptr), "picking");
      mode.mclicks.push_back(double(settings_.clicks) / seconds_since(start) / 1e6);
    }
  for (const Mode& mode : modes) {
    report_.figures.push_back({std::string("rp_pick, terrain, uniform clicks, ") + mode.label, median(mode.mclicks),
                               "Mclk/s", "RP_THREADS_POOL", median(modes[0].mclicks)});
    report_.figures.push_back({std::string("rp_scene_commit, terrain, ") + mode.label, median(mode.commit_ms), "ms",
                               "RP_THREADS_POOL", median(modes[0].commit_ms)});
  }
  for (Mode& mode : modes) {
    rp_scene_destroy(mode.scene);
    rp_context_destroy(mode.context);
  }
}

}  // namespace bench
