// raypick's million-click benchmark: built-in scenes, three click distributions, raypick against
// the naive loop and the tutorial's brute force measured alternately in the same run.
#include "alloc_counter.hpp"
#include "baselines.hpp"
#include "report.hpp"
#include "scenes.hpp"

#include "camera.hpp"
#include "handles.hpp"
#include "pick.hpp"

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

// Engine variants measured against each other by --experiment: tile size and sort parallelism,
// the choices left open (the others were measured and their losers removed; see the closing notes).
struct Variant {
  const char* name;
  unsigned tile, sort_blocks;
};
std::vector<Variant> variants() {
  return {{"8px tiles, serial sort", 8, 1}, {"6px tiles, serial sort", 6, 1}, {"6px tiles, parallel sort (default)", 6, 0},
          {"12px tiles", 12, 0}};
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
  return Settings{1048576, 5, 708, 354, 100000, 50000, {1000, 10000, 100000, 1000000}, 20000};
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
    rp_context_desc all = {0}, one = {1};
    check(rp_context_create(&all, &context_), "creating the context");
    check(rp_context_create(&one, &one_thread_), "creating the one-thread context");
    report_.quick = options.quick;
    report_.threads = context_->context->thread_count();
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
    };
    const rp::PickTuning defaults = rp::pick_tuning();
    std::printf("Engine variants, uniform clicks, %zu per batch, median of %d alternated batches (Mclicks/s; "
                "ratio to the first line and to the line above)\n",
                s_.clicks, 2 * s_.batches + 1);
    for (const Case& c : cases) {
      std::fprintf(stderr, "\r\033[Kexperiment: %s", c.name.c_str());
      rp_scene scene;
      check(rp_scene_create(context_, &scene), "creating a scene");
      c.add(scene);
      check(rp_scene_commit(scene), "committing");
      std::vector<std::vector<double>> rates(vs.size());
      const rp::Camera rays(camera_);
      for (int b = 0; b < 2 * s_.batches + 1; ++b)
        for (size_t v = 0; v < vs.size(); ++v) {
          rp::pick_tuning().tile = vs[v].tile;
          rp::pick_tuning().sort_blocks = vs[v].sort_blocks;
          const Clock::time_point start = Clock::now();
          rp::pick(scene->scene, rays, clicks_[0].data(), s_.clicks, hits_.data(), 0.0f);
          rates[v].push_back(double(s_.clicks) / seconds_since(start));
        }
      std::fprintf(stderr, "\r\033[K");
      std::printf("\n%s:\n", c.name.c_str());
      double first = 0, previous = 0;
      for (size_t v = 0; v < vs.size(); ++v) {
        const Spread sp = spread_of(rates[v]);
        if (v == 0) first = previous = sp.median;
        std::printf("  %-66s %6.2f  (%.2f..%.2f)  x%.2f  x%.2f\n", vs[v].name, sp.median / 1e6, sp.min / 1e6,
                    sp.max / 1e6, sp.median / first, sp.median / previous);
        previous = sp.median;
      }
      rp_scene_destroy(scene);
    }
    rp::pick_tuning() = defaults;
  }

  void run() {
    const size_t rows = 4 * 3 + s_.scaling.size() - 1;
    progress_.total = int(rows + 3);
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
    for (int b = 0; b < s_.batches; ++b) {  // alternate, so that noise falls on all three alike
      Clock::time_point start = Clock::now();
      naive_pick(naive, camera_, xy.data(), n, hits_.data());
      slow.push_back(double(n) / seconds_since(start));
      start = Clock::now();
      check(rp_pick(scene, &camera_, xy.data(), n, hits_.data(), nullptr), "rp_pick");
      fast.push_back(double(n) / seconds_since(start));
      start = Clock::now();
      rp::pick(scene->scene, rays, xy.data(), n, hits_.data(), 0.0f, one_thread_->context.get());
      one.push_back(double(n) / seconds_since(start));
    }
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

  void allocations(rp_scene scene) {
    check(rp_pick(scene, &camera_, clicks_[0].data(), s_.clicks, hits_.data(), nullptr), "warm-up");
    const int batches = 3;
    start_counting_allocations();
    for (int b = 0; b < batches; ++b) rp_pick(scene, &camera_, clicks_[b % 3].data(), s_.clicks, hits_.data(), nullptr);
    report_.allocations_per_warm_batch = double(stop_counting_allocations()) / batches;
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
