// rp_pick rows: throughput on all threads and on one, against the naive loop; the phase breakdown
// from rp_context_get_stats; single-click latency; heap allocations of warm batches.
#include "alloc_counter.hpp"
#include "bench.hpp"

#include <algorithm>
#include <functional>

namespace bench {

void Bench::scene_rows(const std::string& name, const SceneData& data, bool all_distributions, bool scaling) {
  progress_.step("building " + name);
  const double rss_before = resident_mib();
  rp_scene scene;
  check(rp_scene_create(context_, &scene), "creating a scene");
  add_to(data, context_, scene);
  const Clock::time_point start = Clock::now();
  check(rp_scene_commit(scene), "committing");
  SceneInfo info;
  info.name = name;
  info.primitives = data.primitives();
  info.commit_ms = 1e3 * seconds_since(start);
  info.bytes_per_primitive = (resident_mib() - rss_before) * 1024.0 * 1024.0 / double(info.primitives);
  report_.scenes.push_back(info);
  rp_scene one_thread_scene = build(one_thread_, data);
  const NaiveScene naive(data);

  for (size_t d = 0; d < (all_distributions ? clicks_.size() : 1); ++d) {
    progress_.step(name + ", " + bench::name(Distribution(d)) + " clicks");
    Row row = measure(scene, one_thread_scene, naive, name, info.primitives, clicks_[d], Distribution(d));
    row.scaling = scaling && d == 0;
    if (row.scaling) row.brute_force = brute_force(data.spheres);
    report_.rows.push_back(row);
  }
  if (all_distributions && (name.rfind("terrain", 0) == 0 || name.rfind("spheres", 0) == 0)) {
    latency(scene, naive, name);
    if (name.rfind("spheres", 0) == 0) allocations(scene);
  }
  rp_scene_destroy(one_thread_scene);
  rp_scene_destroy(scene);
}

Row Bench::measure(rp_scene scene, rp_scene one_thread_scene, const NaiveScene& naive, const std::string& name,
                   size_t primitives, const std::vector<float>& xy, Distribution distribution) {
  const size_t n = xy.size() / 2;
  std::vector<double> fast, one, slow;
  // Alternate, so that noise falls on all three alike, and rotate which goes first (a batch right
  // after the naive loop can find the worker threads asleep).
  const std::function<void()> runs[3] = {
      [&] {
        const Clock::time_point start = Clock::now();
        naive.pick(camera_, xy.data(), n, hits_.data());
        slow.push_back(double(n) / seconds_since(start));
      },
      [&] {
        const Clock::time_point start = Clock::now();
        check(rp_pick(scene, &camera_, xy.data(), n, hits_.data(), nullptr), "rp_pick");
        fast.push_back(double(n) / seconds_since(start));
      },
      [&] {
        const Clock::time_point start = Clock::now();
        check(rp_pick(one_thread_scene, &camera_, xy.data(), n, hits_.data(), nullptr), "rp_pick");
        one.push_back(double(n) / seconds_since(start));
      }};
  for (int b = 0; b < settings_.batches; ++b)
    for (int k = 0; k < 3; ++k) runs[(b + k) % 3]();
  // One more batch with the stats on, for where its time went.
  check(rp_context_enable_stats(context_, 1), "enabling stats");
  check(rp_pick(scene, &camera_, xy.data(), n, hits_.data(), nullptr), "rp_pick");
  rp_stats stats;
  check(rp_context_get_stats(context_, &stats, sizeof stats), "reading stats");
  check(rp_context_enable_stats(context_, 0), "disabling stats");
  const double total = stats.sort_seconds + stats.trace_seconds + stats.unsort_seconds;
  Row row;
  row.scene = name;
  row.distribution = bench::name(distribution);
  row.primitives = primitives;
  row.raypick = spread_of(fast);
  row.raypick_one_thread = spread_of(one);
  row.naive = spread_of(slow);
  if (total > 0)
    row.breakdown = Breakdown{stats.sort_seconds / total, stats.trace_seconds / total, stats.unsort_seconds / total};
  return row;
}

double Bench::brute_force(const std::vector<rp_sphere>& spheres) {
  const size_t sample = std::clamp<size_t>(size_t(2e8 / double(spheres.size())), 64, 20000);
  const Clock::time_point start = Clock::now();
  brute_force_spheres(spheres, camera_, clicks_[0].data(), sample, hits_.data());
  return double(sample) / seconds_since(start);
}

void Bench::latency(rp_scene scene, const NaiveScene& naive, const std::string& name) {
  progress_.step(name + ", single-click latency");
  const std::vector<float>& xy = clicks_[0];
  std::vector<double> single, batch64, hand;
  rp_hit hit[64];
  for (int i = 0; i < settings_.latency_samples; ++i) {
    const float* click = &xy[2 * ((size_t(i) * 64) % (settings_.clicks - 64))];
    Clock::time_point start = Clock::now();
    naive.pick(camera_, click, 1, hit);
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
void Bench::allocations(rp_scene scene) {
  std::vector<rp_ray> rays(settings_.clicks);
  for (size_t i = 0; i < settings_.clicks; ++i)
    check(rp_camera_ray(&camera_, clicks_[0][2 * i], clicks_[0][2 * i + 1], &rays[i]), "making a world ray");
  check(rp_pick(scene, &camera_, clicks_[0].data(), settings_.clicks, hits_.data(), nullptr), "warm-up");
  check(rp_intersect(scene, rays.data(), rays.size(), hits_.data(), nullptr), "warm-up");
  const int batches = 3;
  start_counting_allocations();
  for (int b = 0; b < batches; ++b) {
    rp_pick(scene, &camera_, clicks_[b % 3].data(), settings_.clicks, hits_.data(), nullptr);
    rp_intersect(scene, rays.data(), rays.size(), hits_.data(), nullptr);
  }
  report_.allocations_per_warm_batch = double(stop_counting_allocations()) / (2 * batches);
}

}  // namespace bench
