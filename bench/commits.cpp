// Scenes that change: a commit after moving 10% of the spheres against a full rebuild; memory of
// many instances against one; a glTF file of about 1M triangles.
#include "bench.hpp"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <filesystem>
#include <fstream>
#include <random>

namespace bench {

void Bench::moving_spheres() {
  progress_.step("commit after moving 10% of the spheres");
  const size_t n = settings_.shapes;
  SceneData data = sphere_scene(n);
  std::vector<rp_sphere>& spheres = data.spheres;
  rp_scene scene = build(context_, data);
  std::vector<double> refit, rebuild;
  std::vector<rp_sphere> moved;
  double first_move = 0;
  check(rp_context_enable_stats(context_, 1), "enabling stats");
  for (int round = 0; round < 6; ++round) {
    moved.clear();
    for (size_t i = size_t(round); i < n; i += 10) {
      spheres[i].center[1] += 0.5f;
      moved.push_back(spheres[i]);
    }
    check(rp_scene_update_spheres(scene, moved.data(), moved.size()), "moving spheres");
    Clock::time_point start = Clock::now();
    check(rp_scene_commit(scene), "committing the move");
    const double ms = 1e3 * seconds_since(start);
    if (round == 0)
      first_move = ms;  // the first move rebuilds once into a refittable structure
    else
      refit.push_back(ms);
    rp_scene fresh;
    check(rp_scene_create(context_, &fresh), "creating a scene");
    add_to(data, context_, fresh);
    start = Clock::now();
    check(rp_scene_commit(fresh), "committing");
    rebuild.push_back(1e3 * seconds_since(start));
    if (round == 5) {
      // What the refittable structure costs in tracing, against the freshly built one.
      std::vector<double> moving, still;
      for (int b = 0; b < settings_.batches; ++b) {
        start = Clock::now();
        rp_pick(scene, &camera_, clicks_[0].data(), settings_.clicks, hits_.data(), nullptr);
        moving.push_back(double(settings_.clicks) / seconds_since(start) / 1e6);
        start = Clock::now();
        rp_pick(fresh, &camera_, clicks_[0].data(), settings_.clicks, hits_.data(), nullptr);
        still.push_back(double(settings_.clicks) / seconds_since(start) / 1e6);
      }
      report_.figures.push_back({"rp_pick on the moved (refittable) spheres", median(moving), "Mclk/s",
                                 "the same spheres built fresh", median(still)});
    }
    rp_scene_destroy(fresh);
  }
  rp_stats stats;
  check(rp_context_get_stats(context_, &stats, sizeof stats), "reading stats");
  check(rp_context_enable_stats(context_, 0), "disabling stats");
  report_.figures.push_back({"commit after moving 10% of " + std::to_string(n) + " spheres (refit, median)",
                             median(refit), "ms", "full rebuild of the same scene", median(rebuild)});
  report_.figures.push_back({"first commit after a move (rebuilds as refittable)", first_move, "ms",
                             "full rebuild of the same scene", median(rebuild)});
  report_.figures.push_back(
      {"of the 5 later moves' commits, refitted in place (rp_stats)", double(stats.refits), "commits", "", 0});
  rp_scene_destroy(scene);
}

void Bench::instancing_memory() {
  progress_.step("memory of instances");
  const int columns = options_.quick ? 20 : 72;  // 2 * 71^2 = 10,082 triangles
  const size_t count = options_.quick ? 100 : 10000;
  // Both scenes place one prototype: the many instances share the one copy of the mesh.
  const Grid grid = make_grid(columns, 8, 2, 5);
  InstancedMesh one, many;
  one.transforms = random_placements(1, 21);
  many.transforms = random_placements(count, 22);
  const size_t triangles = grid.indices.size() / 3;
  const double before = resident_mib();
  rp_prototype prototype = make_prototype(context_, grid);
  rp_scene one_scene;
  check(rp_scene_create(context_, &one_scene), "creating a scene");
  add_instances(one_scene, prototype, one);
  check(rp_scene_commit(one_scene), "committing");
  const double with_one = resident_mib();
  rp_scene many_scene;
  check(rp_scene_create(context_, &many_scene), "creating a scene");
  Clock::time_point start = Clock::now();
  add_instances(many_scene, prototype, many);  // one rp_scene_add_instance call each
  const double add_ms = 1e3 * seconds_since(start);
  start = Clock::now();
  check(rp_scene_commit(many_scene), "committing");
  const double commit_ms = 1e3 * seconds_since(start);
  report_.figures.push_back({"adding " + std::to_string(count) + " instances, one call each", add_ms, "ms",
                             "the commit that builds them", commit_ms});
  const double with_many = resident_mib();
  const std::string label = std::to_string(count) + " instances of a " + std::to_string(triangles) + "-triangle mesh";
  report_.figures.push_back({"memory of " + label, with_many - with_one + (with_one - before), "MiB",
                             "one copy of the mesh (prototype + 1 instance)", with_one - before});
  report_.figures.push_back({"memory per instance", (with_many - with_one) * 1024 * 1024 / double(count), "bytes",
                             "memory per triangle of one copy", (with_one - before) * 1024 * 1024 / double(triangles)});
  // Moving every instance touches only the top level.
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<float> jitter(-1, 1);
  for (size_t i = 0; i < count; ++i) {
    const glm::mat4 m =
        glm::translate(glm::mat4(1), glm::vec3(jitter(rng) * 400, jitter(rng) * 75 + 75, jitter(rng) * 400));
    check(rp_scene_set_transform(many_scene, 1 + i, glm::value_ptr(m)), "moving an instance");
  }
  start = Clock::now();
  check(rp_scene_commit(many_scene), "committing the moves");
  report_.figures.push_back({"commit after moving all " + std::to_string(count) + " instances",
                             1e3 * seconds_since(start), "ms", "first commit of those instances", commit_ms});
  // A floating origin (large worlds): rp_scene_set_origin and a commit, against what an engine
  // without it does: every instance placed anew, shifted by the step (one call each), and a commit;
  // alternated, medians of 5.
  std::vector<double> origin_ms, moving_ms;
  for (int round = 0; round < 5; ++round) {
    const double step = 100.0 * (round + 1);
    const double origin[3] = {step, 0.0, -step};
    start = Clock::now();
    check(rp_scene_set_origin(many_scene, origin), "setting the origin");
    check(rp_scene_commit(many_scene), "committing the origin");
    origin_ms.push_back(1e3 * seconds_since(start));
    const double zero[3] = {0.0, 0.0, 0.0};
    check(rp_scene_set_origin(many_scene, zero), "setting the origin back");
    check(rp_scene_commit(many_scene), "committing the origin");
    start = Clock::now();
    for (size_t i = 0; i < count; ++i) {
      glm::dmat4 m = glm::translate(glm::dmat4(1), glm::dvec3(-step, 0.0, step)) * glm::dmat4(many.transforms[i]);
      check(rp_scene_set_transform_d(many_scene, 1 + i, glm::value_ptr(m)), "moving an instance by the step");
    }
    check(rp_scene_commit(many_scene), "committing the moves");
    moving_ms.push_back(1e3 * seconds_since(start));
  }
  report_.figures.push_back({"rp_scene_set_origin + commit, " + std::to_string(count) + " instances", median(origin_ms),
                             "ms", "moving every instance by the step + commit", median(moving_ms)});
  rp_scene_destroy(many_scene);
  rp_scene_destroy(one_scene);
  rp_prototype_destroy(prototype);
}

void Bench::gltf_loading() {
  progress_.step("loading a glTF file");
  const int columns = options_.quick ? 100 : 708;
  const Grid grid = make_grid(columns, 1000, 20, 0);
  const std::string glb = make_glb(grid);
  const size_t triangles = grid.indices.size() / 3;
  std::filesystem::create_directories(options_.out);
  const std::string path = options_.out + "/terrain.glb";
  std::ofstream(path, std::ios::binary).write(glb.data(), std::streamsize(glb.size()));
  const double before = resident_mib();
  rp_scene scene;
  check(rp_scene_create(context_, &scene), "creating a scene");
  Clock::time_point start = Clock::now();
  rp_gltf_info info;
  check(rp_scene_add_gltf(scene, path.c_str(), nullptr, &info), "loading the glTF file");
  const double load_ms = 1e3 * seconds_since(start);
  start = Clock::now();
  check(rp_scene_commit(scene), "committing");
  const double commit_ms = 1e3 * seconds_since(start);
  const double after = resident_mib();
  // The same triangles added directly, for comparison.
  SceneData direct_data;
  direct_data.meshes.push_back({grid, 0});
  start = Clock::now();
  rp_scene direct = build(context_, direct_data);
  const double direct_ms = 1e3 * seconds_since(start);
  const std::string label = "glTF of " + std::to_string(info.triangle_count) + " triangles (" +
                            std::to_string(glb.size() / (1024 * 1024)) + " MiB .glb)";
  report_.figures.push_back(
      {"load + commit of a " + label, load_ms + commit_ms, "ms", "rp_scene_add_mesh + commit of the same", direct_ms});
  report_.figures.push_back({"of which rp_scene_add_gltf (read, check, build the mesh)", load_ms, "ms", "", 0});
  report_.figures.push_back({"memory of the loaded glTF scene, per triangle",
                             (after - before) * 1024 * 1024 / double(triangles), "bytes", "", 0});
  rp_scene_destroy(direct);
  rp_scene_destroy(scene);
  prefab_placements(path);
  compressed_gltf_loading(path);
  std::filesystem::remove(path);
}

// The same terrain compressed as the tools people use compress it: gltfpack -c (meshopt, with
// KHR_mesh_quantization) and glTF-Transform's draco. Loads alternate, three rounds; medians.
void Bench::compressed_gltf_loading(const std::string& path) {
  progress_.step("loading compressed copies of the glTF file");
  struct Copy {
    std::string label, path, command;
    std::vector<double> ms;
  };
  std::vector<Copy> copies = {
      {"uncompressed", path, "", {}},
      {"meshopt, gltfpack -c",
       options_.out + "/terrain-meshopt.glb",
       std::string(RAYPICK_GLTFPACK) + " -c -i " + path + " -o " + options_.out + "/terrain-meshopt.glb",
       {}},
      {"Draco, gltf-transform",
       options_.out + "/terrain-draco.glb",
       std::string(RAYPICK_GLTF_TRANSFORM) + " draco " + path + " " + options_.out + "/terrain-draco.glb",
       {}},
  };
  for (Copy& copy : copies)
    if (!copy.command.empty() && std::system((copy.command + " >/dev/null 2>&1").c_str()) != 0) {
      std::fprintf(stderr, "raypick_bench: could not write the %s copy (%s); bench/run installs the tools\n",
                   copy.label.c_str(), copy.command.c_str());
      copy.path.clear();
    }
  for (int round = 0; round < 3; ++round)
    for (Copy& copy : copies) {
      if (copy.path.empty()) continue;
      rp_scene scene;
      check(rp_scene_create(context_, &scene), "creating a scene");
      const Clock::time_point start = Clock::now();
      check(rp_scene_add_gltf(scene, copy.path.c_str(), nullptr, nullptr), "loading a compressed glTF file");
      copy.ms.push_back(1e3 * seconds_since(start));
      rp_scene_destroy(scene);
    }
  const double plain_ms = median(copies[0].ms);
  for (const Copy& copy : copies) {
    if (copy.ms.empty()) continue;
    const double mib = double(std::filesystem::file_size(copy.path)) / (1024 * 1024);
    char label[160];
    std::snprintf(label, sizeof label, "add_gltf, terrain %s, %.1f MiB", copy.label.c_str(), mib);
    report_.figures.push_back({label, median(copy.ms), "ms", "uncompressed", plain_ms});
    if (copy.path != path) std::filesystem::remove(copy.path);
  }
}

}  // namespace bench
