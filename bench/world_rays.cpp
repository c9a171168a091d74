// rp_intersect against the naive loop over the same rays, alternating batch by batch: the
// uniform clicks' camera rays handed over as world rays, the same clicks shared out among four
// cameras in turn (four viewports' clicks in one batch), parallel rays straight down from random
// points above the scene, and random rays (which raypick traces one by one, unsorted). Then
// rp_intersect against rp_pick on the very rays its clicks make: one camera, four cameras (four
// rp_pick calls), and an orthographic camera straight down (parallel rays).
#include "bench.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <utility>

namespace bench {

void Bench::world_rays() {
  const size_t n = settings_.clicks;
  std::vector<rp_ray> camera_rays(n), four_cameras(n), parallel(n), random_rays(n);
  const rp_camera cameras[4] = {camera_from(0, 450, 650), camera_from(650, 450, -50), camera_from(0, 450, -750),
                                camera_from(-650, 450, -50)};
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<float> across(-500, 500), height(0, 150), unit(-1, 1);
  for (size_t i = 0; i < n; ++i) {
    check(rp_camera_ray(&camera_, clicks_[0][2 * i], clicks_[0][2 * i + 1], &camera_rays[i]), "making a world ray");
    check(rp_camera_ray(&cameras[i % 4], clicks_[0][2 * i], clicks_[0][2 * i + 1], &four_cameras[i]),
          "making a world ray");
    parallel[i] = rp_ray{{across(rng), 400, across(rng)}, {0, -1, 0}, 0, INFINITY};
    random_rays[i] = rp_ray{{across(rng), height(rng), across(rng)}, {unit(rng), unit(rng), unit(rng)}, 0, INFINITY};
  }
  struct Case {
    NamedScene scene;
    std::vector<std::pair<std::string, const std::vector<rp_ray>*>> rays;
  };
  const std::vector<Case> cases = {{{"terrain", terrain_scene()},
                                    {{"the uniform clicks as world rays", &camera_rays},
                                     {"the same clicks from four cameras", &four_cameras},
                                     {"parallel rays from above", &parallel},
                                     {"random rays", &random_rays}}},
                                   {{"spheres", sphere_scene(settings_.shapes)},
                                    {{"the uniform clicks as world rays", &camera_rays}}}};
  for (const Case& c : cases) {
    progress_.step("rp_intersect on " + c.scene.name);
    rp_scene scene = build(context_, c.scene.data);
    const NaiveScene naive(c.scene.data);
    for (const auto& [what, rays] : c.rays) {
      std::vector<double> ours, theirs;
      for (int b = 0; b < settings_.batches; ++b) {
        Clock::time_point start = Clock::now();
        check(rp_intersect(scene, rays->data(), rays->size(), hits_.data(), nullptr), "rp_intersect");
        ours.push_back(double(rays->size()) / seconds_since(start) / 1e6);
        start = Clock::now();
        naive.intersect(rays->data(), rays->size(), hits_.data());
        theirs.push_back(double(rays->size()) / seconds_since(start) / 1e6);
      }
      report_.figures.push_back({"rp_intersect on " + c.scene.name + ", " + what, median(ours), "Mray/s",
                                 "the naive loop over the same rays", median(theirs)});
    }
    rp_scene_destroy(scene);
  }
  world_rays_against_clicks();
}

void Bench::world_rays_against_clicks() {
  const size_t n = settings_.clicks;
  const std::vector<float>& xy = clicks_[0];
  struct Eyes {
    std::string what;
    std::vector<rp_camera> cameras;  // camera k takes the k-th of equal shares of the clicks
  };
  const std::vector<Eyes> eyes = {
      {"one camera", {camera_}},
      {"four cameras", {camera_from(0, 450, 650), camera_from(650, 450, -50), camera_from(0, 450, -750),
                        camera_from(-650, 450, -50)}},
      {"parallel rays (orthographic, from above)", {camera_from_above()}}};
  const NamedScene scenes[] = {{"terrain", terrain_scene()}, {"spheres", sphere_scene(settings_.shapes)}};
  std::vector<rp_ray> rays(n);
  std::vector<rp_hit> picked(n);
  for (const auto& [scene_name, data] : scenes) {
    progress_.step("rp_intersect against rp_pick on " + scene_name);
    rp_scene scene = build(context_, data);
    for (const Eyes& e : eyes) {
      const size_t share = n / e.cameras.size();
      for (size_t i = 0; i < n; ++i)
        check(rp_camera_ray(&e.cameras[std::min(i / share, e.cameras.size() - 1)], xy[2 * i], xy[2 * i + 1], &rays[i]),
              "making a world ray");
      const auto pick = [&] {
        for (size_t k = 0; k < e.cameras.size(); ++k) {
          const size_t begin = k * share, end = k + 1 == e.cameras.size() ? n : begin + share;
          check(rp_pick(scene, &e.cameras[k], xy.data() + 2 * begin, end - begin, picked.data() + begin, nullptr),
                "rp_pick");
        }
      };
      const auto intersect = [&] {
        check(rp_intersect(scene, rays.data(), n, hits_.data(), nullptr), "rp_intersect");
      };
      const std::vector<double> seconds = alternate(settings_.batches, {intersect, pick});
      size_t same = 0;
      for (size_t i = 0; i < n; ++i) same += hits_[i].id == picked[i].id;
      if (double(same) < 0.999 * double(n)) {
        std::fprintf(stderr, "bench: rp_intersect and rp_pick disagree on %s, %s: %zu of %zu ids\n",
                     scene_name.c_str(), e.what.c_str(), same, n);
        std::exit(1);
      }
      report_.figures.push_back({"rp_intersect of clicks' rays on " + scene_name + ", " + e.what,
                                 double(n) / seconds[0] / 1e6, "Mray/s", "rp_pick on those clicks",
                                 double(n) / seconds[1] / 1e6});
    }
    rp_scene_destroy(scene);
  }
}

}  // namespace bench
