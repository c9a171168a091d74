// Capsules, cylinders and the engine's own shapes against built-in spheres of the same layout:
// each shape has a sphere's centre and radius (a capsule's and a cylinder's axis as long as that
// radius, in a random direction), so that the ratio is the cost of the shape's own test.
#include "bench.hpp"

#include <cmath>
#include <random>

namespace bench {

namespace {

// A sphere answered by the engine's callback, as an engine with shapes of its own would.
struct CustomSpheres {
  const std::vector<rp_sphere>* spheres;
  static int bounds(void* user, size_t i, float lo[3], float hi[3]) {
    const rp_sphere& s = (*static_cast<const CustomSpheres*>(user)->spheres)[i];
    for (int k = 0; k < 3; ++k) lo[k] = s.center[k] - s.radius, hi[k] = s.center[k] + s.radius;
    return 1;
  }
  static int intersect(void* user, size_t i, const float o[3], const float d[3], float tmin, float tmax, float* t,
                       float normal[3]) {
    const rp_sphere& s = (*static_cast<const CustomSpheres*>(user)->spheres)[i];
    const float f[3] = {o[0] - s.center[0], o[1] - s.center[1], o[2] - s.center[2]};
    const float a = d[0] * d[0] + d[1] * d[1] + d[2] * d[2], b = f[0] * d[0] + f[1] * d[1] + f[2] * d[2];
    const float c = f[0] * f[0] + f[1] * f[1] + f[2] * f[2] - s.radius * s.radius, disc = b * b - a * c;
    if (disc < 0) return 0;
    const float root = (-b - std::sqrt(disc)) / a;
    if (root < tmin || root > tmax) return 0;
    *t = root;
    for (int k = 0; k < 3; ++k) normal[k] = f[k] + root * d[k];
    return 1;
  }
};

}  // namespace

void Bench::shape_kinds() {
  const Settings& s = settings_;
  const std::vector<float>& xy = clicks_[0];
  const size_t n = xy.size() / 2;
  auto rate = [n](double seconds) { return double(n) / seconds / 1e6; };
  const std::vector<rp_sphere> spheres = make_spheres(s.shapes, 7, 1);
  std::mt19937_64 rng(41);
  std::normal_distribution<float> gauss;
  std::vector<rp_capsule> capsules(spheres.size());
  std::vector<rp_cylinder> cylinders(spheres.size());
  std::vector<rp_id> ids(spheres.size());
  for (size_t i = 0; i < spheres.size(); ++i) {
    float u[3] = {gauss(rng), gauss(rng), gauss(rng)};
    const float length = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) + 1e-12f;
    const rp_sphere& ball = spheres[i];
    rp_capsule& c = capsules[i];
    for (int k = 0; k < 3; ++k) {
      const float half = 0.5f * ball.radius * u[k] / length;
      c.a[k] = ball.center[k] - half;
      c.b[k] = ball.center[k] + half;
    }
    c.radius = ball.radius;
    c.id = ball.id;
    cylinders[i] = rp_cylinder{{c.a[0], c.a[1], c.a[2]}, {c.b[0], c.b[1], c.b[2]}, c.radius, c.id};
    ids[i] = ball.id;
  }
  auto scene_of = [&](const std::function<rp_result(rp_scene)>& add) {
    rp_scene scene;
    check(rp_scene_create(context_, &scene), "creating a scene");
    check(add(scene), "adding the shapes");
    check(rp_scene_commit(scene), "committing");
    return scene;
  };
  rp_scene sphere_scene =
      scene_of([&](rp_scene scene) { return rp_scene_add_spheres(scene, spheres.data(), spheres.size()); });
  auto row = [&](const std::string& name, rp_scene other) {
    progress_.step(name);
    const std::vector<double> t =
        alternate(s.batches, {[&] { check(rp_pick(sphere_scene, &camera_, xy.data(), n, hits_.data(), nullptr), "rp_pick"); },
                              [&] { check(rp_pick(other, &camera_, xy.data(), n, hits_.data(), nullptr), "rp_pick"); }});
    report_.figures.push_back({name, rate(t[1]), "Mclick/s", "built-in spheres, same layout", rate(t[0])});
    rp_scene_destroy(other);
  };
  const std::string count = std::to_string(s.shapes / (options_.quick ? 1 : 1000)) + (options_.quick ? "" : "k");
  row("rp_pick, " + count + " capsules",
      scene_of([&](rp_scene scene) { return rp_scene_add_capsules(scene, capsules.data(), capsules.size()); }));
  row("rp_pick, " + count + " cylinders",
      scene_of([&](rp_scene scene) { return rp_scene_add_cylinders(scene, cylinders.data(), cylinders.size()); }));
  CustomSpheres engine{&spheres};
  const rp_custom_desc desc = {ids.size(), ids.data(), &engine, CustomSpheres::bounds, CustomSpheres::intersect,
                               nullptr};
  row("rp_pick, " + count + " custom spheres (engine callback)",
      scene_of([&](rp_scene scene) { return rp_scene_add_custom(scene, &desc); }));
  rp_scene_destroy(sphere_scene);
}

}  // namespace bench
