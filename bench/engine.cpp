// What an engine's frame asks of raypick: its own threads (the three rp_threading modes against
// TBB's pool), its meshes where it keeps them (RP_MESH_SHARED and 16-bit indices against copies),
// deforming meshes (new vertices against remove and re-add) and glTF prefabs (a second placement
// of a file against the first).
#include "bench.hpp"

#include "../tests/engine_jobs.hpp"

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <cstring>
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
  const SceneData terrain = terrain_scene();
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
                          grid.indices.data(),  grid.indices.size() / 3,  mesh_id, nullptr, 0};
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
    const rp_mesh mesh = {moved.data(), moved.size() / 3, 0, grid.indices.data(), grid.indices.size() / 3, mesh_id, nullptr, 0};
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

// The engine's meshes read in place against copies: the terrain (packed, 32-bit), and 16 tiles
// laid out as Irrlicht holds them (36-byte S3DVertex, 16-bit indices), which an integrator used
// to widen and pack into a copy of its own before raypick copied it again. Context memory of the
// committed scene, add + commit time and picks; three rounds, medians.
void Bench::engine_meshes() {
  progress_.step("engine meshes: RP_MESH_SHARED and 16-bit indices against copies");
  struct Layout {
    std::vector<float> vertices;  // stride floats per vertex, then one float of padding
    size_t stride = 3, vertex_count = 0;
    std::vector<uint32_t> indices32;
    std::vector<uint16_t> indices16;
  };
  auto lay_out = [](const Grid& grid, size_t stride, bool narrow) {
    Layout l;
    l.stride = stride;
    l.vertex_count = grid.vertices.size() / 3;
    l.vertices.reserve(l.vertex_count * stride + 1);
    for (size_t v = 0; v < l.vertex_count; ++v) {
      l.vertices.insert(l.vertices.end(), &grid.vertices[3 * v], &grid.vertices[3 * v] + 3);
      l.vertices.resize(l.vertices.size() + stride - 3, 0.5f);  // normal, colour, uv
    }
    l.vertices.push_back(0.0f);
    if (narrow)
      l.indices16.assign(grid.indices.begin(), grid.indices.end());
    else
      l.indices32 = grid.indices;
    return l;
  };
  const Grid terrain = make_terrain(settings_.terrain_grid);
  std::vector<Layout> tiles_irrlicht, tiles_packed;
  for (int t = 0; t < 16; ++t) {
    Grid tile = make_grid(255, 60, 4, uint64_t(t));  // 65,025 vertices: the most 16 bits index
    for (size_t v = 0; v < tile.vertices.size(); v += 3) {
      tile.vertices[v] += 125.0f * float(t % 4) - 187.5f;
      tile.vertices[v + 2] += 125.0f * float(t / 4) - 187.5f;
    }
    tiles_irrlicht.push_back(lay_out(tile, 9, true));
    tiles_packed.push_back(lay_out(tile, 3, false));
  }
  struct Variant {
    const char* label;
    const std::vector<Layout>* meshes;
    uint32_t flags;
    std::vector<double> mib, commit_ms, mclicks;
  };
  std::vector<Layout> terrain_packed;
  terrain_packed.push_back(lay_out(terrain, 3, false));
  Variant variants[] = {{"terrain, copied", &terrain_packed, 0, {}, {}, {}},
                        {"terrain, RP_MESH_SHARED", &terrain_packed, RP_MESH_SHARED, {}, {}, {}},
                        {"16 tiles, packed 32-bit copy", &tiles_packed, 0, {}, {}, {}},
                        {"16 tiles, Irrlicht layout, 16-bit, RP_MESH_SHARED", &tiles_irrlicht, RP_MESH_SHARED, {}, {}, {}}};
  const rp_camera tiles_camera = [&] {
    rp_camera c = camera_;
    const glm::mat4 view = glm::lookAt(glm::vec3(0, 180, 260), glm::vec3(0), glm::vec3(0, 1, 0));
    std::memcpy(c.view, &view[0][0], sizeof c.view);
    return c;
  }();
  for (int round = 0; round < 3; ++round)
    for (Variant& variant : variants) {
      const bool tiles = variant.meshes != &terrain_packed;
      size_t before = 0, after = 0;
      check(rp_context_memory_usage(context_, &before), "reading memory");
      rp_scene scene;
      check(rp_scene_create(context_, &scene), "creating a scene");
      const Clock::time_point start = Clock::now();
      rp_id id = 1;
      for (const Layout& l : *variant.meshes) {
        const bool narrow = !l.indices16.empty();
        const rp_mesh mesh = {l.vertices.data(),
                              l.vertex_count,
                              l.stride * sizeof(float),
                              narrow ? nullptr : l.indices32.data(),
                              (narrow ? l.indices16.size() : l.indices32.size()) / 3,
                              id++,
                              narrow ? l.indices16.data() : nullptr,
                              variant.flags};
        check(rp_scene_add_mesh(scene, &mesh), "adding a mesh");
      }
      check(rp_scene_commit(scene), "committing");
      variant.commit_ms.push_back(1e3 * seconds_since(start));
      check(rp_context_memory_usage(context_, &after), "reading memory");
      variant.mib.push_back(double(after - before) / (1024 * 1024));
      const Clock::time_point picked = Clock::now();
      check(rp_pick(scene, tiles ? &tiles_camera : &camera_, clicks_[0].data(), settings_.clicks, hits_.data(), nullptr),
            "picking");
      variant.mclicks.push_back(double(settings_.clicks) / seconds_since(picked) / 1e6);
      rp_scene_destroy(scene);
    }
  for (int pair = 0; pair < 2; ++pair) {
    const Variant &copy = variants[2 * pair], &shared = variants[2 * pair + 1];
    report_.figures.push_back({std::string("context memory, ") + shared.label, median(shared.mib), "MiB", copy.label,
                               median(copy.mib)});
    report_.figures.push_back({std::string("add + commit, ") + shared.label, median(shared.commit_ms), "ms", copy.label,
                               median(copy.commit_ms)});
    report_.figures.push_back({std::string("rp_pick, uniform clicks, ") + shared.label, median(shared.mclicks),
                               "Mclk/s", copy.label, median(copy.mclicks)});
  }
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
