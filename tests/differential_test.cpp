// Differential test: raypick against a simple double-precision brute-force reference
// (reference.hpp), over random scenes of every object kind and random cameras of every convention.
#include "reference.hpp"

#include <functional>
#include <utility>

using namespace rptest;

TEST(Differential, PicksMatchTheDoublePrecisionReference) {
  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  Context context;
  Tally tally;
  double worst_origin = 0, worst_direction = 0, worst_tmax = 0;
  const int scenes = 8, clicks_per_camera = 4000;  // 288,000 clicks
  for (int s = 0; s < scenes; ++s) {
    Scene scene(context);
    const Scenery scenery = random_scenery(rng, scene);
    const Reference reference(scenery);
    for (int kind = 0; kind < kCameraKinds; ++kind) {
      const CameraCase camera = random_camera(rng, kind);
      const float* vp = camera.camera.viewport;
      std::vector<float> xy;
      for (int i = 0; i < clicks_per_camera; ++i) {
        const bool outside = unit(rng) < 0.1f;
        const float fx = outside ? -0.5f + 2 * unit(rng) : unit(rng), fy = outside ? -0.5f + 2 * unit(rng) : unit(rng);
        xy.push_back(vp[0] + fx * vp[2]);
        xy.push_back(vp[1] + fy * vp[3]);
      }
      rp_query query{};
      if (s % 3 == 1) query.max_distance = 60 + 100 * unit(rng);
      // One big batch (sorted, parallel, packets) and the first clicks again one by one (short path).
      std::vector<rp_hit> hits(clicks_per_camera);
      const CountStats stats(context);
      ASSERT_EQ(rp_pick(scene, &camera.camera, xy.data(), clicks_per_camera, hits.data(), &query), RP_OK);
      ASSERT_EQ(stats.now().sorted_queries, uint64_t(clicks_per_camera));
      for (int i = 0; i < 50; ++i) {
        rp_hit single;
        ASSERT_EQ(rp_pick(scene, &camera.camera, &xy[2 * i], 1, &single, &query), RP_OK);
        EXPECT_EQ(single.id, hits[i].id) << camera.name;
        if (single.id != RP_INVALID_ID) {
          EXPECT_NEAR(single.distance, hits[i].distance, 1e-5 * (1 + hits[i].distance)) << camera.name;
        }
      }
      for (int i = 0; i < clicks_per_camera; ++i) {
        rp_ray ray;
        ASSERT_EQ(rp_camera_ray(&camera.camera, xy[2 * i], xy[2 * i + 1], &ray), RP_OK) << camera.name;
        dvec3 origin, direction;
        double tmax;
        reference_camera_ray(camera, xy[2 * i], xy[2 * i + 1], origin, direction, tmax);
        const double origin_error = glm::length(vec(ray.origin) - glm::vec3(origin)) / (glm::length(origin) + 1);
        const double direction_error = glm::length(dvec3(vec(ray.direction)) - direction);
        worst_origin = std::max(worst_origin, origin_error);
        worst_direction = std::max(worst_direction, direction_error);
        ASSERT_LE(origin_error, 1e-6) << camera.name;
        ASSERT_LE(direction_error, 1e-6) << camera.name;
        if (camera.infinite) {
          ASSERT_EQ(ray.tmax, INFINITY) << camera.name;
        } else {
          worst_tmax = std::max(worst_tmax, std::fabs(ray.tmax - tmax) / tmax);
          ASSERT_NEAR(ray.tmax, tmax, 1e-6 * tmax) << camera.name;
        }
        const dvec3 o(vec(ray.origin)), d(vec(ray.direction));
        const double limit = query.max_distance > 0 ? std::min<double>(ray.tmax, query.max_distance) : ray.tmax;
        judge(reference.trace(o, d, 0.0, limit), hits[i], o, d, tally, camera.name);
      }
    }
  }
  report("rp_pick", tally);
  std::printf("[ differential ] rp_camera_ray: worst origin error %.2e (relative), direction %.2e, tmax %.2e\n",
              worst_origin, worst_direction, worst_tmax);
  EXPECT_GE(tally.rays, 200000u);
  EXPECT_EQ(tally.failed, 0u);
  EXPECT_GE(double(tally.agree) / tally.rays, 0.999);
  EXPECT_GE(tally.hits, tally.rays / 3) << "the random cameras should mostly look at something";
}

TEST(Differential, WorldRaysMatchTheDoublePrecisionReference) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  auto uniform = [&](float a, float b) { return a + (b - a) * unit(rng); };
  Context context;
  Tally tally;
  const int scenes = 10, rays_per_scene = 20000;
  for (int s = 0; s < scenes; ++s) {
    Scene scene(context);
    const Scenery scenery = random_scenery(rng, scene);
    const Reference reference(scenery);
    std::vector<rp_ray> rays(rays_per_scene);
    for (rp_ray& r : rays) {
      const glm::vec3 o(uniform(-60, 60), uniform(-60, 60), uniform(-60, 60));
      // Aim roughly at the scene so that most rays hit something; scale the direction at random.
      glm::vec3 d = glm::vec3(uniform(-30, 30), uniform(-30, 30), uniform(-30, 30)) - o;
      d *= std::pow(10.0f, uniform(-2, 2)) / glm::length(d);
      r = rp_ray{{o.x, o.y, o.z},
                 {d.x, d.y, d.z},
                 unit(rng) < 0.7f ? 0.0f : uniform(0, 10),
                 unit(rng) < 0.6f ? INFINITY : uniform(10, 200)};
    }
    rp_query query{};
    query.max_distance = s % 2 ? 80.0f : 0.0f;
    std::vector<rp_hit> hits(rays_per_scene);
    ASSERT_EQ(rp_intersect(scene, rays.data(), rays.size(), hits.data(), &query), RP_OK);
    for (int i = 0; i < rays_per_scene; ++i) {
      const rp_ray& r = rays[i];
      const dvec3 o(vec(r.origin)), d(vec(r.direction));
      const double limit = query.max_distance > 0 ? std::min<double>(r.tmax, query.max_distance) : r.tmax;
      judge(reference.trace(o, d, r.tmin, limit), hits[i], o, d, tally, "world ray");
    }
  }
  report("rp_intersect", tally);
  EXPECT_EQ(tally.failed, 0u);
  EXPECT_GE(double(tally.agree) / tally.rays, 0.999);
  EXPECT_GE(tally.hits, tally.rays / 3);
}

// Batches that raypick sorts and traces in packets: rays from one eye point into a dense cone, and
// parallel rays from a plane of origins, each in random order and with directions of any length.
TEST(Differential, CoherentWorldRaysMatchTheDoublePrecisionReference) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  auto uniform = [&](float a, float b) { return a + (b - a) * unit(rng); };
  Context context;
  Tally tally;
  // Batches this large: smaller ones are traced one by one.
  const char* kinds[3] = {"eye ray", "parallel ray", "ray from one of four eyes"};
  for (int s = 0; s < 3; ++s) {
    Scene scene(context);
    const Scenery scenery = random_scenery(rng, scene);
    const Reference reference(scenery);
    std::vector<rp_ray> rays;
    // A ray from `eye` towards the ground's middle, with a random length, tmin and tmax.
    auto add_ray_from = [&](const glm::vec3& eye) {
      glm::vec3 d = glm::vec3(uniform(-25, 25), uniform(-25, 25), 0) - eye;
      d *= std::pow(10.0f, uniform(-1, 1)) / glm::length(d);
      rays.push_back(rp_ray{{eye.x, eye.y, eye.z},
                            {d.x, d.y, d.z},
                            unit(rng) < 0.8f ? 0.0f : uniform(0, 60),
                            unit(rng) < 0.7f ? INFINITY : uniform(60, 200)});
    };
    if (s == 0) {
      const glm::vec3 eye(uniform(-10, 10), uniform(-10, 10), 90);
      for (int i = 0; i < 300000; ++i) add_ray_from(eye);
    } else if (s == 2) {  // several cameras in one batch
      glm::vec3 eyes[4];
      for (glm::vec3& eye : eyes) eye = glm::vec3(uniform(-40, 40), uniform(-40, 40), uniform(60, 90));
      for (int i = 0; i < 300000; ++i) add_ray_from(eyes[i % 4]);
    } else {
      const glm::vec3 d(uniform(-0.1f, 0.1f), -uniform(0.5f, 2.0f), uniform(-0.1f, 0.1f));
      for (int i = 0; i < 300000; ++i)
        rays.push_back(rp_ray{{uniform(-50, 50), 80, uniform(-50, 50)},
                              {d.x, d.y, d.z},
                              unit(rng) < 0.8f ? 0.0f : uniform(0, 40),
                              unit(rng) < 0.7f ? INFINITY : uniform(40, 200)});
    }
    rp_query query{};
    query.max_distance = s == 1 ? 150.0f : 0.0f;
    std::vector<rp_hit> hits(rays.size());
    ASSERT_EQ(rp_intersect(scene, rays.data(), rays.size(), hits.data(), &query), RP_OK);
    for (size_t i = 0; i < rays.size(); ++i) {
      const rp_ray& r = rays[i];
      const dvec3 o(vec(r.origin)), d(vec(r.direction));
      const double limit = query.max_distance > 0 ? std::min<double>(r.tmax, query.max_distance) : r.tmax;
      judge(reference.trace(o, d, r.tmin, limit), hits[i], o, d, tally, kinds[s]);
    }
  }
  report("rp_intersect, coherent batches", tally);
  EXPECT_EQ(tally.failed, 0u);
  EXPECT_GE(double(tally.agree) / tally.rays, 0.999);
  EXPECT_GE(tally.hits, tally.rays / 4);
}

namespace {

// n clicks spread over the viewport of a random camera of every step-th kind, judged.
void judge_clicks(std::mt19937_64& rng, rp_scene scene, const Reference& reference, int step, int n, Tally& tally) {
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  for (int kind = 0; kind < kCameraKinds; kind += step) {
    const CameraCase camera = random_camera(rng, kind);
    const float* vp = camera.camera.viewport;
    std::vector<float> xy;
    for (int i = 0; i < n; ++i) {
      xy.push_back(vp[0] + unit(rng) * vp[2]);
      xy.push_back(vp[1] + unit(rng) * vp[3]);
    }
    std::vector<rp_hit> hits(n);
    ASSERT_EQ(rp_pick(scene, &camera.camera, xy.data(), n, hits.data(), nullptr), RP_OK);
    for (int i = 0; i < n; ++i) {
      rp_ray ray;
      ASSERT_EQ(rp_camera_ray(&camera.camera, xy[2 * i], xy[2 * i + 1], &ray), RP_OK);
      const dvec3 o(vec(ray.origin)), d(vec(ray.direction));
      judge(reference.trace(o, d, 0.0, ray.tmax), hits[i], o, d, tally, camera.name);
    }
  }
}

// count world rays, judged: the odd ones from within 1 of a point of the segment segment(i) gives
// (from inside its shape, often), the others from anywhere; aimed across the scene with
// directions of any length, every 7th along `axis`; tmin 0 mostly.
void judge_world_rays(std::mt19937_64& rng, rp_scene scene, const Reference& reference, size_t count,
                      const std::function<std::pair<const float*, const float*>(size_t)>& segment, glm::vec3 axis,
                      const char* what, Tally& tally) {
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  auto uniform = [&](float a, float b) { return a + (b - a) * unit(rng); };
  std::vector<rp_ray> world(count);
  for (size_t i = 0; i < world.size(); ++i) {
    glm::vec3 o(uniform(-60, 60), uniform(-60, 60), uniform(-60, 60));
    if (i % 2) {
      const auto [a, b] = segment(i);
      const float x = unit(rng);
      o = glm::vec3(a[0] + x * (b[0] - a[0]), a[1] + x * (b[1] - a[1]), a[2] + x * (b[2] - a[2])) +
          glm::vec3(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
    }
    glm::vec3 d = glm::vec3(uniform(-30, 30), uniform(-30, 30), uniform(-30, 30)) - o;
    if (i % 7 == 0) d = axis;
    d *= std::pow(10.0f, uniform(-2, 2)) / glm::length(d);
    world[i] = rp_ray{{o.x, o.y, o.z}, {d.x, d.y, d.z}, unit(rng) < 0.8f ? 0.0f : uniform(0, 10), INFINITY};
  }
  std::vector<rp_hit> hits(world.size());
  ASSERT_EQ(rp_intersect(scene, world.data(), world.size(), hits.data(), nullptr), RP_OK);
  for (size_t i = 0; i < world.size(); ++i) {
    const dvec3 o(vec(world[i].origin)), d(vec(world[i].direction));
    judge(reference.trace(o, d, world[i].tmin, world[i].tmax), hits[i], o, d, tally, what);
  }
}

}  // namespace

// Tapered capsules and cylinders alone, against a reference that finds their intervals another
// way (from "how far outside", by search): clicks and world rays, from outside and inside.
TEST(Differential, TaperedShapesMatchTheDoublePrecisionReference) {
  std::mt19937_64 rng(20261223);
  Context context;
  Tally clicks, rays;
  for (int s = 0; s < 3; ++s) {
    Scenery scenery;
    add_tapered_shapes(rng, scenery);
    add_tapered_shapes(rng, scenery);
    Scene scene(context);
    add_scenery(scenery, scene.handle);
    const Reference reference(scenery);
    judge_clicks(rng, scene, reference, 2, 1500, clicks);
    // The odd world rays from near the axis of a tapered capsule (i % 4 == 1) or cylinder.
    judge_world_rays(
        rng, scene, reference, 6000,
        [&](size_t i) {
          return i % 4 == 1
                     ? std::make_pair(scenery.tapered_capsules[i / 4 % 40].a, scenery.tapered_capsules[i / 4 % 40].b)
                     : std::make_pair(scenery.tapered_cylinders[i / 4 % 40].a, scenery.tapered_cylinders[i / 4 % 40].b);
        },
        glm::vec3(0, 1, 0), "tapered shape ray", rays);  // along the upright cones' axes
  }
  report("rp_pick, tapered capsules and cylinders", clicks);
  report("rp_intersect, tapered capsules and cylinders", rays);
  for (const Tally* t : {&clicks, &rays}) {
    EXPECT_EQ(t->failed, 0u);
    EXPECT_GE(double(t->agree) / t->rays, 0.999);
    EXPECT_GE(t->hits, t->rays / 5);
  }
}

// Capsules and cylinders alone, so that their figures are their own: camera clicks of every
// convention, then world rays with directions of any length, from outside and from inside.
TEST(Differential, CapsulesAndCylindersMatchTheDoublePrecisionReference) {
  std::mt19937_64 rng(20261222);
  Context context;
  Tally clicks, rays;
  for (int s = 0; s < 6; ++s) {
    Scenery scenery;
    add_swept_shapes(rng, scenery);
    add_swept_shapes(rng, scenery);  // 80 of each, denser
    Scene scene(context);
    add_scenery(scenery, scene.handle);
    const Reference reference(scenery);
    judge_clicks(rng, scene, reference, 1, 3000, clicks);
    // The odd world rays from near the axis of a capsule (i % 4 == 1) or cylinder.
    judge_world_rays(
        rng, scene, reference, 20000,
        [&](size_t i) {
          const rp_capsule& c = scenery.capsules[i / 2 % scenery.capsules.size()];
          const rp_cylinder& y = scenery.cylinders[i / 2 % scenery.cylinders.size()];
          return i % 4 == 1 ? std::make_pair(c.a, c.b) : std::make_pair(y.a, y.b);
        },
        glm::vec3(0, 0, 1), "capsule/cylinder ray", rays);  // along the axis-aligned cylinders' axes
  }
  report("rp_pick, capsules and cylinders", clicks);
  report("rp_intersect, capsules and cylinders", rays);
  for (const Tally* t : {&clicks, &rays}) {
    EXPECT_EQ(t->failed, 0u);
    EXPECT_GE(double(t->agree) / t->rays, 0.999);
    EXPECT_GE(t->hits, t->rays / 4);
  }
}
