// What an engine's frame asks of raypick: its own threads (the three rp_threading modes against
// TBB's pool), deforming meshes (new vertices against remove and re-add) and glTF prefabs (a
// second placement of a file against the first).
#include "bench.hpp"

#include "../tests/engine_jobs.hpp"

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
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
  // The calling thread is also read against a pool of one thread: the same one core.
  Mode modes[4];
  modes[0].label = "RP_THREADS_POOL";
  modes[1].label = "RP_THREADS_CALLER";
  modes[2].label = "RP_THREADS_TASKS";
  modes[3].label = "RP_THREADS_POOL of 1 thread";
  modes[3].desc.thread_count = 1;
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
  auto report = [&](const Mode& mode, const Mode& baseline) {
    report_.figures.push_back({std::string("rp_pick, terrain, uniform clicks, ") + mode.label, median(mode.mclicks),
                               "Mclk/s", baseline.label, median(baseline.mclicks)});
    report_.figures.push_back({std::string("rp_scene_commit, terrain, ") + mode.label, median(mode.commit_ms), "ms",
                               baseline.label, median(baseline.commit_ms)});
  };
  report(modes[1], modes[0]);
  report(modes[2], modes[0]);
  report(modes[1], modes[3]);
  for (Mode& mode : modes) {
    rp_scene_destroy(mode.scene);
    rp_context_destroy(mode.context);
  }
}

// A 3,200-triangle mesh (a 40 x 40 grid) deforming every frame, beside 10,000 spheres and 100
// instances: new vertices and a commit, against removing, re-adding and committing the mesh, and
// against moving one instance. Alternated rounds; medians.
void Bench::mesh_updates() {
  progress_.step("deforming a mesh: new vertices against remove and re-add");
  const int columns = 40;
  Grid grid = make_grid(columns, 20, 2, 21);
  const rp_id mesh_id = 1000000, instance_id = 2000000;
  auto fill = [&](rp_scene scene, rp_prototype prototype) {
    const std::vector<rp_sphere> spheres = make_spheres(10000, 22, 1);
    check(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), "adding spheres");
    const rp_mesh mesh = {grid.vertices.data(), grid.vertices.size() / 3, 0,
                          grid.indices.data(),  grid.indices.size() / 3,  mesh_id};
    check(rp_scene_add_mesh(scene, &mesh), "adding the mesh");
    const std::vector<glm::mat4> placements = random_placements(100, 23);
    for (size_t i = 0; i < placements.size(); ++i)
      check(rp_scene_add_instance(scene, prototype, &placements[i][0][0], instance_id + i), "placing an instance");
    check(rp_scene_commit(scene), "committing");
  };
  rp_prototype prototype;
  check(rp_prototype_create(context_, &prototype), "creating a prototype");
  const rp_sphere member = {{0, 0, 0}, 1, 0};
  check(rp_prototype_add_spheres(prototype, &member, 1), "adding a member");
  check(rp_prototype_commit(prototype), "committing the prototype");
  rp_scene updated, readded;
  check(rp_scene_create(context_, &updated), "creating a scene");
  check(rp_scene_create(context_, &readded), "creating a scene");
  fill(updated, prototype);
  fill(readded, prototype);
  std::vector<double> update_ms, readd_ms, move_ms;
  std::vector<float> moved = grid.vertices;
  for (int frame = 0; frame < 60; ++frame) {
    for (size_t i = 2; i < moved.size(); i += 3) moved[i] = grid.vertices[i] + 0.5f * std::sin(0.1f * float(frame + i));
    Clock::time_point start = Clock::now();
    check(rp_scene_update_mesh_vertices(updated, mesh_id, moved.data(), moved.size() / 3, 0), "updating vertices");
    check(rp_scene_commit(updated), "committing");
    if (frame >= 2) update_ms.push_back(1e3 * seconds_since(start));  // the first frames rebuild once
    start = Clock::now();
    check(rp_scene_remove(readded, mesh_id), "removing the mesh");
    const rp_mesh mesh = {moved.data(), moved.size() / 3, 0, grid.indices.data(), grid.indices.size() / 3, mesh_id};
    check(rp_scene_add_mesh(readded, &mesh), "re-adding the mesh");
    check(rp_scene_commit(readded), "committing");
    readd_ms.push_back(1e3 * seconds_since(start));
    const glm::mat4 to = glm::translate(glm::mat4(1), glm::vec3(0.01f * float(frame), 0, 0));
    start = Clock::now();
    check(rp_scene_set_transform(updated, instance_id, &to[0][0]), "moving an instance");
    check(rp_scene_commit(updated), "committing");
    move_ms.push_back(1e3 * seconds_since(start));
  }
  report_.figures.push_back({"commit of new vertices, 3,200-triangle mesh beside 10k spheres", median(update_ms), "ms",
                             "rp_scene_remove + add_mesh + commit", median(readd_ms)});
  report_.figures.push_back({"commit of new vertices, 3,200-triangle mesh", median(update_ms), "ms",
                             "moving one instance + commit", median(move_ms)});
  rp_scene_destroy(updated);
  rp_scene_destroy(readded);
  rp_prototype_destroy(prototype);
}

// One glTF file (the terrain) placed as a prefab twice: the second load shares the first's
// mesh. Three rounds, each in a new scene so that the first load builds; medians.
void Bench::prefab_placements(const std::string& path) {
  progress_.step("placing a glTF file twice (prefabs)");
  std::vector<double> first_ms, second_ms, first_mib, second_mib, first_bytes, second_bytes;
  for (int round = 0; round < 3; ++round) {
    rp_scene scene;
    check(rp_scene_create(context_, &scene), "creating a scene");
    for (int placement = 0; placement < 2; ++placement) {
      const glm::mat4 root = glm::translate(glm::mat4(1), glm::vec3(2500.0f * float(placement), 0, 0));
      rp_gltf_desc desc = {};
      desc.base_id = rp_id(placement) << 32;
      desc.root_transform = &root[0][0];
      size_t bytes_before = 0, bytes_after = 0;
      check(rp_context_memory_usage(context_, &bytes_before), "reading memory");
      const double resident_before = resident_mib();
      const Clock::time_point start = Clock::now();
      rp_gltf_info info;
      check(rp_scene_add_gltf(scene, path.c_str(), &desc, &info), "placing the glTF file");
      (placement ? second_ms : first_ms).push_back(1e3 * seconds_since(start));
      (placement ? second_mib : first_mib).push_back(resident_mib() - resident_before);
      check(rp_context_memory_usage(context_, &bytes_after), "reading memory");
      (placement ? second_bytes : first_bytes).push_back(double(bytes_after - bytes_before));
      if (placement && info.shared_mesh_count != 1)
        std::fprintf(stderr, "raypick_bench: the second placement built its mesh again\n");
    }
    check(rp_scene_commit(scene), "committing");
    rp_scene_destroy(scene);
  }
  report_.figures.push_back({"rp_scene_add_gltf, second placement of the terrain", median(second_ms), "ms",
                             "first placement", median(first_ms)});
  report_.figures.push_back(
      {"resident memory of the second placement", median(second_mib), "MiB", "first placement", median(first_mib)});
  report_.figures.push_back({"context memory (rp_context_memory_usage) of the second placement",
                             median(second_bytes) / (1024 * 1024), "MiB", "first placement",
                             median(first_bytes) / (1024 * 1024)});
}

}  // namespace bench
