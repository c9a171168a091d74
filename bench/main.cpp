// raypick's million-click benchmark: built-in scenes, three click distributions, raypick against
// the naive loop and the tutorial's brute force measured alternately in the same run.
#include "alloc_counter.hpp"
#include "baselines.hpp"
#include "report.hpp"
#include "scenes.hpp"

#include "camera.hpp"
#include "handles.hpp"
#include "pick.hpp"

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <raypick/raypick.h>

#include <malloc.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

namespace bench {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// Resident memory after handing freed heap back to the system, so that a scene's growth is not
// hidden by memory an earlier scene freed.
double resident_mib() {
  malloc_trim(0);
  std::ifstream statm("/proc/self/statm");
  size_t pages = 0, resident = 0;
  statm >> pages >> resident;
  return double(resident) * double(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

Spread spread_of(std::vector<double> clicks_per_second) {
  std::sort(clicks_per_second.begin(), clicks_per_second.end());
  Spread s;
  s.min = clicks_per_second.front();
  s.max = clicks_per_second.back();
  s.median = clicks_per_second[clicks_per_second.size() / 2];
  return s;
}

double percentile(std::vector<double> values, double p) {
  std::sort(values.begin(), values.end());
  return values[std::min(values.size() - 1, size_t(p * double(values.size())))];
}

struct Options {
  bool quick = false;
  bool experiment = false;
  std::string out = "bench-report";
};

// Engine variants measured against each other by --experiment: tile size, chunk size and sort
// parallelism, the choices left open (the others were measured and their losers removed; see the
// closing notes).
struct Variant {
  const char* name;
  rp::PickTuning tuning;
};
std::vector<Variant> variants() {
  return {{"6px tiles, 512k-click chunks (default)", {6, 0, 1u << 19}},
          {"1M-click chunks (a whole batch at once)", {6, 0, 1u << 20}},
          {"8px tiles", {8, 0, 1u << 19}},
          {"serial sort", {6, 1, 1u << 19}}};
}

struct Settings {
  size_t clicks;
  int batches;
  int terrain_grid, mixed_grid;
  size_t shapes, mixed_spheres;
  std::vector<size_t> scaling;
  int latency_samples;
};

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

struct Progress {
  int done = 0, total = 0;
  void step(const std::string& what) {
    ++done;
    std::fprintf(stderr, "\r\033[K[%d/%d] %s", done, total, what.c_str());
    std::fflush(stderr);
  }
};

class Bench {
 public:
  explicit Bench(const Options& options) : options_(options), s_(settings_for(options.quick)) {
    rp_context_desc all = {0, nullptr, 0}, one = {1, nullptr, 0};
    check(rp_context_create(&all, &context_), "creating the context");
    check(rp_context_create(&one, &one_thread_), "creating the one-thread context");
    report_.quick = options.quick;
    report_.threads = context_->context->thread_count();
    report_.cpu = cpu_model();
    report_.isa = context_->context->isa();
    report_.clicks_per_batch = s_.clicks;
    report_.batches = s_.batches;
    camera_ = camera();
    for (Distribution d : {Distribution::uniform, Distribution::clustered, Distribution::scanline})
      clicks_.push_back(clicks(d, s_.clicks, 1234 + int(d)));
    hits_.resize(s_.clicks);
  }
  ~Bench() {
    rp_context_destroy(one_thread_);
    rp_context_destroy(context_);
  }

  // Every variant on a few scenes, alternating batch by batch so that noise falls on all alike.
  void experiment() {
    const std::vector<Variant> vs = variants();
    const int grid = s_.terrain_grid;
    const size_t shapes = s_.shapes;
    struct Case {
      std::string name;
      std::function<void(rp_scene)> add;
    };
    const std::vector<Case> cases = {
        {"terrain", [&](rp_scene scene) { add_terrain(scene, grid, 1); }},
        {"spheres", [&](rp_scene scene) {
           const auto spheres = make_spheres(shapes, 7, 1);
           check(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), "adding spheres");
         }},
        {"boxes", [&](rp_scene scene) {
           const auto aabbs = make_aabbs(shapes / 2, 8, 1);
           const auto obbs = make_obbs(shapes / 2, 9, 1 + shapes / 2);
           check(rp_scene_add_aabbs(scene, aabbs.data(), aabbs.size()), "adding AABBs");
           check(rp_scene_add_obbs(scene, obbs.data(), obbs.size()), "adding OBBs");
         }},
        {"spheres 1k", [&](rp_scene scene) {
           const auto spheres = make_spheres(1000, 7, 1);
           check(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), "adding spheres");
         }},
        {"1000 instances", [&](rp_scene scene) {
           const Grid grid = make_grid(options_.quick ? 8 : 23, 8, 2, 3);
           rp_prototype proto;
           check(rp_prototype_create(context_, &proto), "creating a prototype");
           const rp_mesh mesh = {grid.vertices.data(), grid.vertices.size() / 3, 0,
                                 grid.indices.data(), grid.indices.size() / 3, 0};
           check(rp_prototype_add_mesh(proto, &mesh), "adding the prototype's mesh");
           check(rp_prototype_commit(proto), "committing the prototype");
           add_random_instances(scene, proto, options_.quick ? 50 : 1000, 13, 1);
           rp_prototype_destroy(proto);  // the instances keep it alive
         }},
    };
    const rp::PickTuning defaults = rp::pick_tuning();
    // Many rounds, each starting with another variant: whichever runs first after the naive loop
    // was measured up to 9% slow, and the machine's noise moves medians of 11 by a few percent.
    const int rounds = options_.quick ? 5 : 21;
    std::printf("Engine variants, uniform clicks, %zu per batch, median of %d alternated batches (Mclicks/s; "
                "ratio to the first line, to the line above, and to the naive loop)\n",
                s_.clicks, rounds);
    for (const Case& c : cases) {
      std::fprintf(stderr, "\r\033[Kexperiment: %s", c.name.c_str());
      rp_scene scene;
      check(rp_scene_create(context_, &scene), "creating a scene");
      c.add(scene);
      check(rp_scene_commit(scene), "committing");
      std::vector<std::vector<double>> rates(vs.size());
      std::vector<double> naive_rates;
      const rp::Camera rays(camera_);
      const auto snapshot = scene->scene.snapshot();
      const NaiveTarget naive{snapshot->top, snapshot.get()};
      for (int b = 0; b < rounds; ++b) {
        if (b % 2 == 0) {  // the naive loop is slow: every other round is enough for its median
          const Clock::time_point start = Clock::now();
          naive_pick(naive, camera_, clicks_[0].data(), s_.clicks, hits_.data());
          naive_rates.push_back(double(s_.clicks) / seconds_since(start));
        }
        for (size_t k = 0; k < vs.size(); ++k) {
          const size_t v = (k + size_t(b)) % vs.size();  // a different variant first in each round
          rp::pick_tuning() = vs[v].tuning;
          const Clock::time_point start = Clock::now();
          rp::pick(scene->scene, rays, clicks_[0].data(), s_.clicks, hits_.data(), 0.0f);
          rates[v].push_back(double(s_.clicks) / seconds_since(start));
        }
      }
      std::fprintf(stderr, "\r\033[K");
      const double naive_median = spread_of(naive_rates).median;
      std::printf("\n%s (naive loop %.2f):\n", c.name.c_str(), naive_median / 1e6);
      double first = 0, previous = 0;
      for (size_t v = 0; v < vs.size(); ++v) {
        const Spread sp = spread_of(rates[v]);
        if (v == 0) first = previous = sp.median;
        std::printf("  %-50s %6.2f  (%.2f..%.2f)  x%.2f  x%.2f  %.2fx naive\n", vs[v].name, sp.median / 1e6,
                    sp.min / 1e6, sp.max / 1e6, sp.median / first, sp.median / previous, sp.median / naive_median);
        previous = sp.median;
      }
      rp_scene_destroy(scene);
    }
    rp::pick_tuning() = defaults;
  }

  void run() {
    // The steps of the progress line: scenes built (terrain, the sphere series, boxes, mixed,
    // instances), their rows (three distributions on five scenes, uniform only on the rest of the
    // series), two latency runs, two rp_intersect scenes, and motion_and_gltf's three parts.
    const size_t builds = 4 + s_.scaling.size(), rows = 5 * 3 + s_.scaling.size() - 1;
    progress_.total = int(builds + rows + 2 + 2 + 3);
    const int grid = s_.terrain_grid, mixed_grid = s_.mixed_grid;
    const size_t shapes = s_.shapes, mixed = s_.mixed_spheres;
    const std::string k = options_.quick ? "" : "k";
    auto label = [&](const char* kind, size_t n) {
      return std::string(kind) + " " + (options_.quick ? std::to_string(n) : std::to_string(n / 1000) + "k");
    };

    scene_rows(label("terrain", size_t(2) * (grid - 1) * (grid - 1)), [&](rp_scene scene) {
      add_terrain(scene, grid, 1);
      return size_t(2) * (grid - 1) * (grid - 1);
    }, true);
    for (size_t n : s_.scaling) {
      const bool main_size = n == shapes;
      std::vector<rp_sphere> spheres = make_spheres(n, 7, 1);
      scene_rows(label("spheres", n), [&](rp_scene scene) {
        check(rp_scene_add_spheres(scene, spheres.data(), n), "adding spheres");
        return n;
      }, main_size, &spheres);
    }
    scene_rows(label("boxes", shapes), [&](rp_scene scene) {
      const std::vector<rp_aabb> aabbs = make_aabbs(shapes / 2, 8, 1);
      const std::vector<rp_obb> obbs = make_obbs(shapes - shapes / 2, 9, 1 + shapes / 2);
      check(rp_scene_add_aabbs(scene, aabbs.data(), aabbs.size()), "adding AABBs");
      check(rp_scene_add_obbs(scene, obbs.data(), obbs.size()), "adding OBBs");
      return shapes;
    }, true);
    scene_rows("mixed", [&](rp_scene scene) {
      add_terrain(scene, mixed_grid, 0);
      const std::vector<rp_sphere> spheres = make_spheres(mixed, 10, 1);
      const std::vector<rp_aabb> aabbs = make_aabbs(mixed / 2, 11, 1 + mixed);
      const std::vector<rp_obb> obbs = make_obbs(mixed / 2, 12, 1 + mixed + mixed / 2);
      check(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), "adding spheres");
      check(rp_scene_add_aabbs(scene, aabbs.data(), aabbs.size()), "adding AABBs");
      check(rp_scene_add_obbs(scene, obbs.data(), obbs.size()), "adding OBBs");
      return size_t(2) * (mixed_grid - 1) * (mixed_grid - 1) + 2 * mixed;
    }, true);
    {
      // Instancing: one small mesh placed many times (1,000 x ~1,000 triangles in the full run).
      const int columns = options_.quick ? 8 : 23;
      const size_t count = options_.quick ? 50 : 1000;
      const Grid grid = make_grid(columns, 8, 2, 3);
      rp_prototype proto;
      check(rp_prototype_create(context_, &proto), "creating a prototype");
      const rp_mesh mesh = {grid.vertices.data(), grid.vertices.size() / 3, 0, grid.indices.data(), grid.indices.size() / 3, 0};
      check(rp_prototype_add_mesh(proto, &mesh), "adding the prototype's mesh");
      check(rp_prototype_commit(proto), "committing the prototype");
      const size_t triangles = grid.indices.size() / 3;
      scene_rows(std::to_string(count) + " instances", [&](rp_scene scene) {
        add_random_instances(scene, proto, count, 13, 1);
        return count * triangles;
      }, true);
      rp_prototype_destroy(proto);
    }
    world_rays();
    motion_and_gltf();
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

 private:
  static void add_random_instances(rp_scene scene, rp_prototype proto, size_t count, uint64_t seed, rp_id first_id) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> xz(-400, 400), y(0, 150), angle(0, 6.2831853f), scale(0.5f, 1.5f);
    for (size_t i = 0; i < count; ++i) {
      const glm::mat4 m = glm::scale(glm::rotate(glm::translate(glm::mat4(1), glm::vec3(xz(rng), y(rng), xz(rng))),
                                                 angle(rng), glm::normalize(glm::vec3(0.3f, 1, 0.2f))),
                                     glm::vec3(scale(rng)));
      check(rp_scene_add_instance(scene, proto, glm::value_ptr(m), first_id + i), "adding an instance");
    }
  }

  static double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  }

  // rp_intersect against the naive loop over the same rays, alternating batch by batch: the
  // uniform clicks' camera rays handed over as world rays, the same clicks shared out among four
  // cameras in turn (four viewports' clicks in one batch), parallel rays straight down from random
  // points above the scene, and random rays (which raypick traces one by one, unsorted).
  void world_rays() {
    std::vector<rp_ray> camera_rays(s_.clicks), four_cameras(s_.clicks), parallel(s_.clicks), random_rays(s_.clicks);
    const rp_camera cameras[4] = {camera_from(0, 450, 650), camera_from(650, 450, -50), camera_from(0, 450, -750),
                                  camera_from(-650, 450, -50)};
    std::mt19937_64 rng(31);
    std::uniform_real_distribution<float> across(-500, 500), height(0, 150), unit(-1, 1);
    for (size_t i = 0; i < s_.clicks; ++i) {
      check(rp_camera_ray(&camera_, clicks_[0][2 * i], clicks_[0][2 * i + 1], &camera_rays[i]), "making a world ray");
      check(rp_camera_ray(&cameras[i % 4], clicks_[0][2 * i], clicks_[0][2 * i + 1], &four_cameras[i]),
            "making a world ray");
      parallel[i] = rp_ray{{across(rng), 400, across(rng)}, {0, -1, 0}, 0, INFINITY};
      random_rays[i] = rp_ray{{across(rng), height(rng), across(rng)}, {unit(rng), unit(rng), unit(rng)}, 0, INFINITY};
    }
    struct Case {
      std::string name;
      std::function<void(rp_scene)> add;
      std::vector<std::pair<std::string, const std::vector<rp_ray>*>> rays;
    };
    const std::vector<Case> cases = {
        {"terrain", [&](rp_scene scene) { add_terrain(scene, s_.terrain_grid, 1); },
         {{"the uniform clicks as world rays", &camera_rays},
          {"the same clicks from four cameras", &four_cameras},
          {"parallel rays from above", &parallel},
          {"random rays", &random_rays}}},
        {"spheres",
         [&](rp_scene scene) {
           const auto spheres = make_spheres(s_.shapes, 7, 1);
           check(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), "adding spheres");
         },
         {{"the uniform clicks as world rays", &camera_rays}}},
    };
    for (const Case& c : cases) {
      progress_.step("rp_intersect on " + c.name);
      rp_scene scene;
      check(rp_scene_create(context_, &scene), "creating a scene");
      c.add(scene);
      check(rp_scene_commit(scene), "committing");
      const auto snapshot = scene->scene.snapshot();
      const NaiveTarget naive{snapshot->top, snapshot.get()};
      for (const auto& [what, rays] : c.rays) {
        std::vector<double> ours, theirs;
        for (int b = 0; b < s_.batches; ++b) {
          Clock::time_point start = Clock::now();
          check(rp_intersect(scene, rays->data(), rays->size(), hits_.data(), nullptr), "rp_intersect");
          ours.push_back(double(rays->size()) / seconds_since(start) / 1e6);
          start = Clock::now();
          naive_intersect(naive, rays->data(), rays->size(), hits_.data());
          theirs.push_back(double(rays->size()) / seconds_since(start) / 1e6);
        }
        report_.figures.push_back({"rp_intersect on " + c.name + ", " + what, median(ours), "Mray/s",
                                   "the naive loop over the same rays", median(theirs)});
      }
      rp_scene_destroy(scene);
    }
  }

  // Commit after moving 10% of the spheres against a full rebuild; memory of many instances
  // against one; a glTF file of about 1M triangles.
  void motion_and_gltf() {
    const size_t n = s_.shapes;
    std::vector<rp_sphere> spheres = make_spheres(n, 7, 1);
    {
      progress_.step("commit after moving 10% of the spheres");
      rp_scene scene;
      check(rp_scene_create(context_, &scene), "creating a scene");
      check(rp_scene_add_spheres(scene, spheres.data(), n), "adding spheres");
      check(rp_scene_commit(scene), "committing");
      std::vector<double> refit, rebuild;
      std::vector<rp_sphere> moved;
      const rp::Camera rays(camera_);
      double first_move = 0;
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
        if (round == 0) first_move = ms;  // the first move rebuilds once into a refittable structure
        else refit.push_back(ms);
        rp_scene fresh;
        check(rp_scene_create(context_, &fresh), "creating a scene");
        check(rp_scene_add_spheres(fresh, spheres.data(), n), "adding spheres");
        start = Clock::now();
        check(rp_scene_commit(fresh), "committing");
        rebuild.push_back(1e3 * seconds_since(start));
        if (round == 5) {
          // What the refittable structure costs in tracing, against the freshly built one.
          std::vector<double> moving, still;
          for (int b = 0; b < s_.batches; ++b) {
            start = Clock::now();
            rp_pick(scene, &camera_, clicks_[0].data(), s_.clicks, hits_.data(), nullptr);
            moving.push_back(double(s_.clicks) / seconds_since(start) / 1e6);
            start = Clock::now();
            rp_pick(fresh, &camera_, clicks_[0].data(), s_.clicks, hits_.data(), nullptr);
            still.push_back(double(s_.clicks) / seconds_since(start) / 1e6);
          }
          report_.figures.push_back({"rp_pick on the moved (refittable) spheres", median(moving), "Mclk/s",
                                     "the same spheres built fresh", median(still)});
        }
        rp_scene_destroy(fresh);
      }
      report_.figures.push_back({"commit after moving 10% of " + std::to_string(n) + " spheres (refit, median)",
                                 median(refit), "ms", "full rebuild of the same scene", median(rebuild)});
      report_.figures.push_back({"first commit after a move (rebuilds as refittable)", first_move, "ms",
                                 "full rebuild of the same scene", median(rebuild)});
      rp_scene_destroy(scene);
    }
    {
      progress_.step("memory of instances");
      const int columns = options_.quick ? 20 : 72;  // 2 * 71^2 = 10,082 triangles
      const size_t count = options_.quick ? 100 : 10000;
      const Grid grid = make_grid(columns, 8, 2, 5);
      const size_t triangles = grid.indices.size() / 3;
      const double before = resident_mib();
      rp_prototype proto;
      check(rp_prototype_create(context_, &proto), "creating a prototype");
      const rp_mesh mesh = {grid.vertices.data(), grid.vertices.size() / 3, 0, grid.indices.data(), triangles, 0};
      check(rp_prototype_add_mesh(proto, &mesh), "adding the prototype's mesh");
      check(rp_prototype_commit(proto), "committing the prototype");
      rp_scene one;
      check(rp_scene_create(context_, &one), "creating a scene");
      add_random_instances(one, proto, 1, 21, 1);
      check(rp_scene_commit(one), "committing");
      const double with_one = resident_mib();
      rp_scene many;
      check(rp_scene_create(context_, &many), "creating a scene");
      add_random_instances(many, proto, count, 22, 1);
      Clock::time_point start = Clock::now();
      check(rp_scene_commit(many), "committing");
      const double commit_ms = 1e3 * seconds_since(start);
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
        const glm::mat4 m = glm::translate(glm::mat4(1), glm::vec3(jitter(rng) * 400, jitter(rng) * 75 + 75, jitter(rng) * 400));
        check(rp_scene_set_transform(many, 1 + i, glm::value_ptr(m)), "moving an instance");
      }
      start = Clock::now();
      check(rp_scene_commit(many), "committing the moves");
      report_.figures.push_back({"commit after moving all " + std::to_string(count) + " instances", 1e3 * seconds_since(start),
                                 "ms", "first commit of those instances", commit_ms});
      rp_scene_destroy(many);
      rp_scene_destroy(one);
      rp_prototype_destroy(proto);
    }
    {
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
      rp_scene direct;
      check(rp_scene_create(context_, &direct), "creating a scene");
      start = Clock::now();
      const rp_mesh mesh = {grid.vertices.data(), grid.vertices.size() / 3, 0, grid.indices.data(), triangles, 0};
      check(rp_scene_add_mesh(direct, &mesh), "adding the mesh");
      check(rp_scene_commit(direct), "committing");
      const double direct_ms = 1e3 * seconds_since(start);
      const std::string label = "glTF of " + std::to_string(info.triangle_count) + " triangles (" +
                                std::to_string(glb.size() / (1024 * 1024)) + " MiB .glb)";
      report_.figures.push_back({"load + commit of a " + label, load_ms + commit_ms, "ms",
                                 "rp_scene_add_mesh + commit of the same", direct_ms});
      report_.figures.push_back({"of which rp_scene_add_gltf (read, check, build the mesh)", load_ms, "ms", "", 0});
      report_.figures.push_back({"memory of the loaded glTF scene, per triangle",
                                 (after - before) * 1024 * 1024 / double(triangles), "bytes", "", 0});
      rp_scene_destroy(direct);
      rp_scene_destroy(scene);
      std::filesystem::remove(path);
    }
  }

  // Builds one scene and measures it: every distribution (all_distributions) or uniform only, the
  // brute force when spheres are given, latency and allocations on the main scenes.
  void scene_rows(const std::string& name, const std::function<size_t(rp_scene)>& add, bool all_distributions,
                  const std::vector<rp_sphere>* spheres = nullptr) {
    progress_.step("building " + name);
    const double rss_before = resident_mib();
    rp_scene scene;
    check(rp_scene_create(context_, &scene), "creating a scene");
    SceneInfo info;
    info.name = name;
    info.primitives = add(scene);
    const Clock::time_point start = Clock::now();
    check(rp_scene_commit(scene), "committing");
    info.commit_ms = 1e3 * seconds_since(start);
    info.bytes_per_primitive = (resident_mib() - rss_before) * 1024.0 * 1024.0 / double(info.primitives);
    report_.scenes.push_back(info);

    const bool scaling = spheres != nullptr;
    for (size_t d = 0; d < (all_distributions ? clicks_.size() : 1); ++d) {
      progress_.step(name + ", " + bench::name(Distribution(d)) + " clicks");
      Row row = measure(scene, name, info.primitives, clicks_[d], Distribution(d));
      row.scaling = scaling && d == 0;
      if (row.scaling) row.brute_force = brute_force(*spheres);
      report_.rows.push_back(row);
    }
    if (all_distributions && (name.rfind("terrain", 0) == 0 || name.rfind("spheres", 0) == 0)) {
      latency(scene, name);
      if (name.rfind("spheres", 0) == 0) allocations(scene);
    }
    rp_scene_destroy(scene);
  }

  Row measure(rp_scene scene, const std::string& name, size_t primitives, const std::vector<float>& xy,
              Distribution distribution) {
    const auto snapshot = scene->scene.snapshot();
    const NaiveTarget naive{snapshot->top, snapshot.get()};
    const rp::Camera rays(camera_);
    const size_t n = xy.size() / 2;
    std::vector<double> fast, one, slow;
    // Alternate, so that noise falls on all three alike, and rotate which goes first: a batch right
    // after the naive loop was measured up to 9% slow (the worker threads had gone to sleep, we think).
    const std::function<void()> runs[3] = {
        [&] {
          const Clock::time_point start = Clock::now();
          naive_pick(naive, camera_, xy.data(), n, hits_.data());
          slow.push_back(double(n) / seconds_since(start));
        },
        [&] {
          const Clock::time_point start = Clock::now();
          check(rp_pick(scene, &camera_, xy.data(), n, hits_.data(), nullptr), "rp_pick");
          fast.push_back(double(n) / seconds_since(start));
        },
        [&] {
          const Clock::time_point start = Clock::now();
          rp::pick(scene->scene, rays, xy.data(), n, hits_.data(), 0.0f, one_thread_->context.get());
          one.push_back(double(n) / seconds_since(start));
        }};
    for (int b = 0; b < s_.batches; ++b)
      for (int k = 0; k < 3; ++k) runs[(b + k) % 3]();
    rp::PickStats stats;
    rp::pick(scene->scene, rays, xy.data(), n, hits_.data(), 0.0f, nullptr, &stats);
    const double total = stats.setup + stats.sort + stats.trace + stats.write;
    Row row;
    row.scene = name;
    row.distribution = bench::name(distribution);
    row.primitives = primitives;
    row.raypick = spread_of(fast);
    row.raypick_one_thread = spread_of(one);
    row.naive = spread_of(slow);
    if (total > 0) row.breakdown = Breakdown{stats.setup / total, stats.sort / total, stats.trace / total, stats.write / total};
    return row;
  }

  double brute_force(const std::vector<rp_sphere>& spheres) {
    const size_t sample = std::clamp<size_t>(size_t(2e8 / double(spheres.size())), 64, 20000);
    const Clock::time_point start = Clock::now();
    brute_force_spheres(spheres, camera_, clicks_[0].data(), sample, hits_.data());
    return double(sample) / seconds_since(start);
  }

  void latency(rp_scene scene, const std::string& name) {
    progress_.step(name + ", single-click latency");
    const auto snapshot = scene->scene.snapshot();
    const NaiveTarget naive{snapshot->top, snapshot.get()};
    const std::vector<float>& xy = clicks_[0];
    std::vector<double> single, batch64, hand;
    rp_hit hit[64];
    for (int i = 0; i < s_.latency_samples; ++i) {
      const float* click = &xy[2 * ((size_t(i) * 64) % (s_.clicks - 64))];
      Clock::time_point start = Clock::now();
      naive_pick(naive, camera_, click, 1, hit);
      hand.push_back(1e6 * seconds_since(start));
      start = Clock::now();
      rp_pick(scene, &camera_, click, 1, hit, nullptr);
      single.push_back(1e6 * seconds_since(start));
      if (i % 10 == 0) {
        start = Clock::now();
        rp_pick(scene, &camera_, click, 64, hit, nullptr);
        batch64.push_back(1e6 * seconds_since(start));
      }
    }
    Latency l;
    l.scene = name;
    l.single_median_us = percentile(single, 0.5);
    l.single_p99_us = percentile(single, 0.99);
    l.batch64_median_us = percentile(batch64, 0.5);
    l.batch64_p99_us = percentile(batch64, 0.99);
    l.naive_median_us = percentile(hand, 0.5);
    l.naive_p99_us = percentile(hand, 0.99);
    report_.latencies.push_back(l);
  }

  // Over warm batches of rp_pick and of rp_intersect (the clicks' camera rays, which it sorts).
  void allocations(rp_scene scene) {
    std::vector<rp_ray> rays(s_.clicks);
    for (size_t i = 0; i < s_.clicks; ++i)
      check(rp_camera_ray(&camera_, clicks_[0][2 * i], clicks_[0][2 * i + 1], &rays[i]), "making a world ray");
    check(rp_pick(scene, &camera_, clicks_[0].data(), s_.clicks, hits_.data(), nullptr), "warm-up");
    check(rp_intersect(scene, rays.data(), rays.size(), hits_.data(), nullptr), "warm-up");
    const int batches = 3;
    start_counting_allocations();
    for (int b = 0; b < batches; ++b) {
      rp_pick(scene, &camera_, clicks_[b % 3].data(), s_.clicks, hits_.data(), nullptr);
      rp_intersect(scene, rays.data(), rays.size(), hits_.data(), nullptr);
    }
    report_.allocations_per_warm_batch = double(stop_counting_allocations()) / (2 * batches);
  }

  Options options_;
  Settings s_;
  rp_context context_ = nullptr, one_thread_ = nullptr;
  rp_camera camera_;
  std::vector<std::vector<float>> clicks_;
  std::vector<rp_hit> hits_;
  Report report_;
  Progress progress_;
};

}  // namespace
}  // namespace bench

int main(int argc, char** argv) {
  bench::Options options;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) {
      options.quick = true;
    } else if (!std::strcmp(argv[i], "--experiment")) {
      options.experiment = true;
    } else if (!std::strcmp(argv[i], "--out") && i + 1 < argc) {
      options.out = argv[++i];
    } else {
      std::printf("usage: %s [--quick] [--out DIR]\n"
                  "  --quick    small scenes and batches: a smoke run that checks the benchmark still works\n"
                  "  --experiment  measure the engine's variants against each other instead\n"
                  "  --out DIR  where report.json and the charts go (default: bench-report)\n",
                  argv[0]);
      return std::strcmp(argv[i], "--help") ? 2 : 0;
    }
  }
  bench::Bench bench(options);
  if (options.experiment)
    bench.experiment();
  else
    bench.run();
  return 0;
}
