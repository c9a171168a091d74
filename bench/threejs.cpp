// three.js with three-mesh-bvh against rp_intersect on the terrain: the benchmark writes the mesh
// and the uniform clicks' camera rays to files, bench/threejs_bench.mjs builds a MeshBVH and casts
// them under node (one thread, as JavaScript runs), and every ray's distance is compared. Run when
// RAYPICK_THREEJS_MODULES names a node_modules folder holding three and three-mesh-bvh (bench/run
// installs both); skipped, visibly, otherwise.
#include "bench.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace bench {

namespace {

template <class T>
void write_all(const std::string& path, const std::vector<T>& values) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(values.data()), std::streamsize(values.size() * sizeof(T)));
  if (!out) {
    std::fprintf(stderr, "bench: could not write %s\n", path.c_str());
    std::exit(1);
  }
}

// The number after "key": in the script's one-line JSON.
double json_number(const std::string& line, const std::string& key) {
  const size_t at = line.find("\"" + key + "\":");
  return at == std::string::npos ? NAN : std::atof(line.c_str() + at + key.size() + 3);
}

}  // namespace

void Bench::threejs_rays() {
  const char* modules = std::getenv("RAYPICK_THREEJS_MODULES");
  if (!modules || !std::filesystem::exists(std::string(modules) + "/three-mesh-bvh")) {
    std::printf(
        "three.js with three-mesh-bvh: skipped (RAYPICK_THREEJS_MODULES names no node_modules with it; "
        "bench/run installs it)\n");
    return;
  }
  progress_.step("three.js with three-mesh-bvh on the terrain");
  const size_t n = options_.quick ? 4000 : 100000;
  const Grid terrain = make_terrain(settings_.terrain_grid);
  std::vector<rp_ray> rays(n);
  std::vector<float> packed;
  packed.reserve(7 * n);
  for (size_t i = 0; i < n; ++i) {
    check(rp_camera_ray(&camera_, clicks_[0][2 * i], clicks_[0][2 * i + 1], &rays[i]), "making a world ray");
    const float* d = rays[i].direction;
    const float length = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    packed.insert(packed.end(), {rays[i].origin[0], rays[i].origin[1], rays[i].origin[2], d[0] / length, d[1] / length,
                                 d[2] / length, rays[i].tmax});
  }
  const std::string dir = options_.out + "/threejs";
  std::filesystem::create_directories(dir);
  write_all(dir + "/vertices.f32", terrain.vertices);
  write_all(dir + "/indices.u32", terrain.indices);
  write_all(dir + "/rays.f32", packed);
  const std::string script = std::string(RAYPICK_BENCH_DIR) + "/threejs_bench.mjs";
  const int reps = options_.quick ? 1 : 3;
  const std::string command = "node '" + script + "' '" + modules + "' '" + dir + "' " + std::to_string(reps);
  FILE* pipe = popen(command.c_str(), "r");
  std::string line;
  if (pipe) {
    char buffer[512];
    while (std::fgets(buffer, sizeof buffer, pipe)) line = buffer;
    if (pclose(pipe) != 0) line.clear();
  }
  const double trace_ms = json_number(line, "trace_ms"), build_ms = json_number(line, "build_ms");
  if (!(trace_ms > 0)) {
    std::fprintf(stderr, "bench: %s failed (its last line: %s)\n", command.c_str(), line.c_str());
    std::exit(1);
  }
  std::vector<float> theirs(n);
  std::ifstream in(dir + "/distances.f32", std::ios::binary);
  in.read(reinterpret_cast<char*>(theirs.data()), std::streamsize(n * sizeof(float)));

  SceneData data;
  data.meshes.push_back({terrain, 1});
  rp_scene scene = build(context_, data), one = build(one_thread_, data);
  std::vector<rp_hit> hits(n);
  const auto alone = [&] { check(rp_intersect(one, rays.data(), n, hits.data(), nullptr), "rp_intersect"); };
  const auto all = [&] { check(rp_intersect(scene, rays.data(), n, hits.data(), nullptr), "rp_intersect"); };
  const std::vector<double> seconds = alternate(options_.quick ? 1 : 5, {alone, all});
  size_t agree = 0, both = 0, close = 0;
  for (size_t i = 0; i < n; ++i) {
    const bool ours = hits[i].id != RP_INVALID_ID, their = std::isfinite(theirs[i]);
    agree += ours == their;
    if (!ours || !their) continue;
    ++both;
    close += std::fabs(hits[i].distance - theirs[i]) <= 1e-3f * (1.0f + hits[i].distance);
  }
  std::printf(
      "three.js r%.0f with three-mesh-bvh on the terrain, %zu rays: hit or miss agree on %.3f%%, distances "
      "within 1e-3 relative on %.3f%% of the %zu both hit; its MeshBVH built in %.0f ms\n",
      json_number(line, "three"), n, 100.0 * double(agree) / double(n), 100.0 * double(close) / double(both), both,
      build_ms);
  if (double(agree) < 0.999 * double(n) || double(close) < 0.999 * double(both)) {
    std::fprintf(stderr, "bench: three-mesh-bvh and raypick disagree on the terrain\n");
    std::exit(1);
  }
  const double theirs_rate = double(n) / (trace_ms / 1e3) / 1e6;
  report_.figures.push_back({"rp_intersect, 1 thread, terrain, the uniform clicks' rays", double(n) / seconds[0] / 1e6,
                             "Mray/s", "three.js + three-mesh-bvh raycastFirst (node, 1 thread)", theirs_rate});
  report_.figures.push_back({"rp_intersect, all threads, terrain, the uniform clicks' rays",
                             double(n) / seconds[1] / 1e6, "Mray/s",
                             "three.js + three-mesh-bvh raycastFirst (node, 1 thread)", theirs_rate});
  rp_scene_destroy(scene);
  rp_scene_destroy(one);
}

}  // namespace bench
