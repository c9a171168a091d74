// raypick's million-click benchmark: built-in scenes, three click distributions, raypick against
// the naive loop over an Embree scene of its own and the tutorial's brute force, measured
// alternately in the same run.
#include "bench.hpp"

#include <malloc.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace bench {

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

std::vector<double> alternate(int batches, const std::vector<std::function<void()>>& runs) {
  std::vector<std::vector<double>> times(runs.size());
  for (int b = 0; b < batches; ++b)
    for (size_t k = 0; k < runs.size(); ++k) {
      const size_t r = (size_t(b) + k) % runs.size();
      const Clock::time_point start = Clock::now();
      runs[r]();
      times[r].push_back(seconds_since(start));
    }
  std::vector<double> medians;
  for (const auto& t : times) medians.push_back(median(t));
  return medians;
}

double percentile(std::vector<double> values, double p) {
  std::sort(values.begin(), values.end());
  return values[std::min(values.size() - 1, size_t(p * double(values.size())))];
}

Spread spread_of(const std::vector<double>& clicks_per_second) {
  Spread s;
  s.min = *std::min_element(clicks_per_second.begin(), clicks_per_second.end());
  s.max = *std::max_element(clicks_per_second.begin(), clicks_per_second.end());
  s.median = median(clicks_per_second);
  return s;
}

double resident_mib() {
  malloc_trim(0);
  std::ifstream statm("/proc/self/statm");
  size_t pages = 0, resident = 0;
  statm >> pages >> resident;
  return double(resident) * double(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

void Progress::step(const std::string& what) {
  ++done;
  std::fprintf(stderr, "\r\033[K[%d/%d] %s", done, total, what.c_str());
  std::fflush(stderr);
}

namespace {

Settings settings_for(bool quick) {
  if (quick) return Settings{65536, 2, 100, 60, 2000, 1000, {1000, 2000, 10000}, 300};
  return Settings{1048576, 9, 708, 354, 100000, 50000, {1000, 10000, 100000, 1000000}, 20000};
}

// The model name the kernel reports for the first CPU.
std::string cpu_model() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpuinfo, line))
    if (line.compare(0, 10, "model name") == 0) {
      const size_t colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(" \t", colon + 1));
    }
  return "unknown";
}

}  // namespace

Bench::Bench(const Options& options) : options_(options), settings_(settings_for(options.quick)) {
  rp_context_desc all = {}, one = {};
  one.thread_count = 1;
  check(rp_context_create(&all, &context_), "creating the context");
  check(rp_context_create(&one, &one_thread_), "creating the one-thread context");
  rp_context_info info;
  check(rp_context_get_info(context_, &info), "reading the context's info");
  report_.quick = options.quick;
  report_.threads = info.thread_count;
  report_.cpu = cpu_model();
  report_.isa = info.isa;
  report_.clicks_per_batch = settings_.clicks;
  report_.batches = settings_.batches;
  camera_ = camera();
  for (Distribution d : {Distribution::uniform, Distribution::clustered, Distribution::scanline})
    clicks_.push_back(clicks(d, settings_.clicks, 1234 + int(d)));
  hits_.resize(settings_.clicks);
}

Bench::~Bench() {
  rp_context_destroy(one_thread_);
  rp_context_destroy(context_);
}

rp_scene Bench::build(rp_context context, const SceneData& data) {
  rp_scene scene;
  check(rp_scene_create(context, &scene), "creating a scene");
  add_to(data, context, scene);
  check(rp_scene_commit(scene), "committing");
  return scene;
}

SceneData Bench::terrain_scene() const {
  SceneData terrain;
  terrain.meshes.push_back({make_terrain(settings_.terrain_grid), 1});
  return terrain;
}

SceneData Bench::sphere_scene(size_t count) const {
  SceneData spheres;
  spheres.spheres = make_spheres(count, 7, 1);
  return spheres;
}

SceneData Bench::instance_scene() const {
  SceneData instanced;
  instanced.instances.grid = make_grid(options_.quick ? 8 : 23, 8, 2, 3);
  instanced.instances.transforms = random_placements(instance_count(), 13);
  return instanced;
}

void Bench::run() {
  // The steps of the progress line: scenes built (terrain, the sphere series, boxes, mixed,
  // instances), their rows (three distributions on five scenes, uniform only on the rest of the
  // series), two latency runs, two rp_intersect scenes and two against rp_pick, three whole-frame
  // scenes, the ten of queries.cpp, and the four parts of commits.cpp, engine.cpp's, shapes.cpp's
  // six and wires.cpp's three.
  const Settings& s = settings_;
  const auto wants = [this](const char* part) { return options_.only.empty() || options_.only == part; };
  int engine_steps = 0;  // the engines' rows, where their packages were found
#ifdef RAYPICK_BENCH_OSG
  ++engine_steps;
#endif
#ifdef RAYPICK_BENCH_IRRLICHT
  ++engine_steps;
#endif
#ifdef RAYPICK_BENCH_BULLET
  engine_steps += 2;
#endif
  const size_t builds = 4 + s.scaling.size(), rows = 5 * 3 + s.scaling.size() - 1;
  progress_.total = int(builds + rows + 2 + 2 + 2 + 3 + 4 + 10 + 3 + 5 + 1 + 3 + 1 + 1 + engine_steps);
  auto label = [&](const char* kind, size_t n) {
    return std::string(kind) + " " + (options_.quick ? std::to_string(n) : std::to_string(n / 1000) + "k");
  };

  if (wants("scenes")) {
    {
      const SceneData terrain = terrain_scene();
      scene_rows(label("terrain", terrain.primitives()), terrain, true, false);
    }
    for (size_t n : s.scaling) scene_rows(label("spheres", n), sphere_scene(n), n == s.shapes, true);
    {
      SceneData boxes;
      boxes.aabbs = make_aabbs(s.shapes / 2, 8, 1);
      boxes.obbs = make_obbs(s.shapes - s.shapes / 2, 9, 1 + s.shapes / 2);
      scene_rows(label("boxes", s.shapes), boxes, true, false);
    }
    {
      const size_t n = s.mixed_spheres;
      SceneData mixed;
      mixed.meshes.push_back({make_terrain(s.mixed_grid), 0});
      mixed.spheres = make_spheres(n, 10, 1);
      mixed.aabbs = make_aabbs(n / 2, 11, 1 + n);
      mixed.obbs = make_obbs(n / 2, 12, 1 + n + n / 2);
      scene_rows("mixed", mixed, true, false);
    }
    // Instancing: one small mesh placed many times (1,000 x ~1,000 triangles in the full run).
    scene_rows(std::to_string(instance_count()) + " instances", instance_scene(), true, false);
  }
  if (wants("world-rays")) world_rays();
  if (wants("frames")) frames();
  if (wants("queries")) query_rows();
  if (wants("shapes")) {
    shape_kinds();
    gltf_colliders();
  }
  if (wants("wires")) wires();
  if (wants("commits")) {
    moving_spheres();
    instancing_memory();
    gltf_loading();
  }
  if (wants("engine")) {
    threading_modes();
    engine_meshes();
    mesh_updates();
  }
#ifdef RAYPICK_BENCH_OSG
  if (wants("engines")) osg_picking();
#endif
#ifdef RAYPICK_BENCH_IRRLICHT
  if (wants("engines")) irrlicht_picking();
#endif
#ifdef RAYPICK_BENCH_BULLET
  if (wants("peers")) bullet_rays();
#endif
  if (wants("peers")) threejs_rays();
  std::fprintf(stderr, "\r\033[K");

  struct rusage usage;
  getrusage(RUSAGE_SELF, &usage);
  report_.peak_rss_mib = double(usage.ru_maxrss) / 1024.0;
  std::filesystem::create_directories(options_.out);
  print_table(report_);
  write_json(report_, options_.out + "/report.json");
  const bool charts = draw_charts(report_, options_.out);
  std::printf("\nWritten: %s/report.json%s\n", options_.out.c_str(),
              charts ? (", " + options_.out + "/throughput.png, " + options_.out + "/scaling.png").c_str() : "");
}

}  // namespace bench

int main(int argc, char** argv) {
  bench::Options options;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) {
      options.quick = true;
    } else if (!std::strcmp(argv[i], "--out") && i + 1 < argc) {
      options.out = argv[++i];
    } else if (!std::strcmp(argv[i], "--only") && i + 1 < argc) {
      options.only = argv[++i];
      const std::string parts = " scenes world-rays frames queries shapes wires commits engine engines peers ";
      if (parts.find(" " + options.only + " ") == std::string::npos) {
        std::fprintf(stderr, "%s: no part named '%s' (parts:%s)\n", argv[0], options.only.c_str(), parts.c_str());
        return 2;
      }
    } else {
      std::printf(
          "usage: %s [--quick] [--out DIR] [--only PART]\n"
          "  --quick    small scenes and batches: a smoke run that checks the benchmark still works\n"
          "  --out DIR  where report.json and the charts go (default: bench-report)\n"
          "  --only PART  one part of the run: scenes, world-rays, frames, queries, shapes, wires, commits,\n"
          "             engine, engines (OpenSceneGraph, Irrlicht) or peers (Bullet, three.js)\n",
          argv[0]);
      return std::strcmp(argv[i], "--help") ? 2 : 0;
    }
  }
  bench::Bench bench(options);
  bench.run();
  return 0;
}
