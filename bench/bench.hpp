// The million-click benchmark's driver: what it measures, shared by main.cpp (the run and its
// scenes), picking.cpp (rp_pick rows, latency, allocations), world_rays.cpp (rp_intersect),
// commits.cpp (scenes in motion, instancing memory, glTF loading) and queries.cpp (ids only,
// click-through, marquees, pick radius, filters). Only raypick's public API.
#pragma once

#include "naive.hpp"
#include "report.hpp"
#include "scenes.hpp"

#include <raypick/raypick.h>

#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace bench {

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}
double median(std::vector<double> values);
double percentile(std::vector<double> values, double p);
// Median seconds of each run over `batches` alternated rounds, the order rotated each round.
std::vector<double> alternate(int batches, const std::vector<std::function<void()>>& runs);
Spread spread_of(const std::vector<double>& clicks_per_second);
// Resident memory after handing freed heap back to the system, so that a scene's growth is not
// hidden by memory an earlier scene freed.
double resident_mib();

struct Options {
  bool quick = false;
  std::string out = "bench-report";
  std::string only;  // one part of the run, or all of them
};

struct Settings {
  size_t clicks;
  int batches;
  int terrain_grid, mixed_grid;
  size_t shapes, mixed_spheres;
  std::vector<size_t> scaling;
  int latency_samples;
};

struct Progress {
  int done = 0, total = 0;
  void step(const std::string& what);
};

// A scene of the benchmark and the name its rows give it.
struct NamedScene {
  std::string name;
  SceneData data;
};

class Bench {
 public:
  explicit Bench(const Options& options);
  ~Bench();
  Bench(const Bench&) = delete;
  Bench& operator=(const Bench&) = delete;
  void run();

 private:
  // picking.cpp: builds the scene and measures it: every distribution (all_distributions) or
  // uniform only, the brute force for a sphere scene of the scaling series, latency and
  // allocations on the main scenes.
  void scene_rows(const std::string& name, const SceneData& data, bool all_distributions, bool scaling);
  Row measure(rp_scene scene, rp_scene one_thread_scene, const NaiveScene& naive, const std::string& name,
              size_t primitives, const std::vector<float>& xy, Distribution distribution);
  double brute_force(const std::vector<rp_sphere>& spheres);
  void latency(rp_scene scene, const NaiveScene& naive, const std::string& name);
  void allocations(rp_scene scene);
  // world_rays.cpp
  void world_rays();
  void world_rays_against_clicks();
  // frames.cpp: every pixel centre of a full-HD frame
  void frames();
  // queries.cpp: issue 13's calls against their naive equivalents
  void query_rows();
  // shapes.cpp: capsules, cylinders and custom shapes against spheres of the same layout
  void shape_kinds();
  void gltf_colliders();
  // wires.cpp: points and lines, a LiDAR cloud, closest points
  void wires();
  // commits.cpp
  void moving_spheres();
  void instancing_memory();
  void gltf_loading();
  void compressed_gltf_loading(const std::string& path);
  // engine.cpp
  void threading_modes();
  void mesh_updates();
  void prefab_placements(const std::string& path);
  void engine_meshes();
  // osg.cpp, built when OpenSceneGraph's package is found
  void osg_picking();
  // irrlicht.cpp, built when Irrlicht's package is found
  void irrlicht_picking();
  // bullet.cpp, built when Bullet's package is found
  void bullet_rays();
  // threejs.cpp: three.js with three-mesh-bvh under node, where bench/run installed them
  void threejs_rays();

  rp_scene build(rp_context context, const SceneData& data);
  // The scenes most rows share: the terrain (object 1), `count` spheres (seed 7), and a ~1,000-
  // triangle tile placed instance_count() times (smaller in a quick run).
  SceneData terrain_scene() const;
  SceneData sphere_scene(size_t count) const;
  SceneData instance_scene() const;
  size_t instance_count() const { return options_.quick ? 50 : 1000; }

  Options options_;
  Settings settings_;
  rp_context context_ = nullptr, one_thread_ = nullptr;
  rp_camera camera_;
  std::vector<std::vector<float>> clicks_;
  std::vector<rp_hit> hits_;
  Report report_;
  Progress progress_;
};

}  // namespace bench
