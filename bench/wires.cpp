// Points and lines with a radius in pixels against the shapes of the same layout (a point at each
// sphere's centre, a segment along each capsule's axis), a LiDAR-sized point cloud over the terrain
// (commit time, memory per point, 4 px picks against the terrain's own mesh), and rp_closest_points
// on the terrain against rp_intersect of as many rays.
#include "bench.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

namespace bench {

namespace {

// The terrain's height field (make_grid's, seed 0) at random points of its extent, scanned with
// a little noise: a LiDAR cloud of the surface the terrain mesh triangulates.
std::vector<float> lidar_points(size_t count) {
  std::mt19937_64 rng(91);
  std::uniform_real_distribution<float> xz(-1000, 1000), noise(-0.05f, 0.05f);
  std::vector<float> p(3 * count);
  for (size_t i = 0; i < count; ++i) {
    const float x = xz(rng), z = xz(rng);
    const float y = 20 * (-1 + 0.6f * std::sin(x * 0.013f) * std::cos(z * 0.017f) + 0.2f * std::sin(x * 0.07f + z * 0.05f));
    p[3 * i] = x, p[3 * i + 1] = y + noise(rng), p[3 * i + 2] = z;
  }
  return p;
}

}  // namespace

void Bench::wires() {
  const Settings& s = settings_;
  const std::vector<float>& xy = clicks_[0];
  const size_t n = xy.size() / 2;
  auto rate = [](size_t count, double seconds) { return double(count) / seconds / 1e6; };
  auto pick = [&](rp_scene scene) { check(rp_pick(scene, &camera_, xy.data(), n, hits_.data(), nullptr), "rp_pick"); };
  const std::string count = std::to_string(s.shapes / (options_.quick ? 1 : 1000)) + (options_.quick ? "" : "k");
  {
    progress_.step("points and lines");
    const std::vector<rp_sphere> spheres = make_spheres(s.shapes, 7, 1);
    std::vector<float> centers, segments;
    std::mt19937_64 rng(41);
    std::normal_distribution<float> gauss;
    std::vector<rp_capsule> capsules;
    for (const rp_sphere& ball : spheres) {
      centers.insert(centers.end(), ball.center, ball.center + 3);
      float u[3] = {gauss(rng), gauss(rng), gauss(rng)};
      const float length = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) + 1e-12f;
      rp_capsule c;
      for (int k = 0; k < 3; ++k) {
        c.a[k] = ball.center[k] - 0.5f * ball.radius * u[k] / length;
        c.b[k] = ball.center[k] + 0.5f * ball.radius * u[k] / length;
      }
      c.radius = ball.radius;
      c.id = ball.id;
      capsules.push_back(c);
      segments.insert(segments.end(), c.a, c.a + 3);
      segments.insert(segments.end(), c.b, c.b + 3);
    }
    rp_scene sphere_scene, capsule_scene, point_scene, line_scene;
    for (rp_scene* scene : {&sphere_scene, &capsule_scene, &point_scene, &line_scene})
      check(rp_scene_create(context_, scene), "creating a scene");
    check(rp_scene_add_spheres(sphere_scene, spheres.data(), spheres.size()), "adding spheres");
    check(rp_scene_add_capsules(capsule_scene, capsules.data(), capsules.size()), "adding capsules");
    const rp_points points = {centers.data(), spheres.size(), 0, 4.0f, 0.0f, 1};
    const rp_lines lines = {segments.data(), 2 * spheres.size(), 0, nullptr, 0, 0, 3.0f, 0.0f, 1};
    check(rp_scene_add_points(point_scene, &points), "adding points");
    check(rp_scene_add_lines(line_scene, &lines), "adding lines");
    for (rp_scene scene : {sphere_scene, capsule_scene, point_scene, line_scene}) check(rp_scene_commit(scene), "committing");
    const std::vector<double> t = alternate(s.batches, {[&] { pick(sphere_scene); }, [&] { pick(capsule_scene); },
                                                        [&] { pick(point_scene); }, [&] { pick(line_scene); }});
    report_.figures.push_back({"rp_pick, " + count + " points (one object), 4 px", rate(n, t[2]), "Mclick/s",
                               "built-in spheres at their centres", rate(n, t[0])});
    report_.figures.push_back({"rp_pick, " + count + " segments (one object), 3 px", rate(n, t[3]), "Mclick/s",
                               "capsules along them", rate(n, t[1])});
    for (rp_scene scene : {sphere_scene, capsule_scene, point_scene, line_scene}) rp_scene_destroy(scene);
  }
  {
    progress_.step("a LiDAR cloud");
    const size_t cloud = options_.quick ? 100000 : 10000000;
    std::vector<float> p = lidar_points(cloud);
    rp_scene terrain, scan;
    check(rp_scene_create(context_, &terrain), "creating a scene");
    const Grid grid = make_terrain(s.terrain_grid);
    const rp_mesh mesh = {grid.vertices.data(), grid.vertices.size() / 3, 0, grid.indices.data(),
                          grid.indices.size() / 3, 1, nullptr, 0};
    check(rp_scene_add_mesh(terrain, &mesh), "adding the terrain");
    check(rp_scene_commit(terrain), "committing");
    size_t before = 0, after = 0;
    check(rp_context_memory_usage(context_, &before), "reading memory");
    const double resident_before = resident_mib();
    check(rp_scene_create(context_, &scan), "creating a scene");
    const rp_points points = {p.data(), cloud, 0, 4.0f, 0.0f, 2};
    Clock::time_point start = Clock::now();
    check(rp_scene_add_points(scan, &points), "adding the cloud");
    const double add_s = seconds_since(start);
    start = Clock::now();
    check(rp_scene_commit(scan), "committing the cloud");
    const double commit_s = seconds_since(start);
    check(rp_context_memory_usage(context_, &after), "reading memory");
    const double resident = resident_mib() - resident_before;
    std::vector<float>().swap(p);
    // Three batches, not nine: a 10M-point pick batch takes seconds.
    const std::vector<double> t = alternate(std::min(s.batches, 3), {[&] { pick(terrain); }, [&] { pick(scan); }});
    size_t hit = 0;
    pick(scan);
    for (size_t i = 0; i < n; ++i) hit += hits_[i].id != RP_INVALID_ID;
    const std::string label = std::to_string(cloud / (options_.quick ? 1000 : 1000000)) + (options_.quick ? "k" : "M");
    report_.figures.push_back({"rp_pick, " + label + " LiDAR points at 4 px (" + std::to_string(100 * hit / n) + "% hit)",
                               rate(n, t[1]), "Mclick/s", "the terrain mesh they scan", rate(n, t[0])});
    report_.figures.push_back({"add + commit, " + label + " LiDAR points", 1e3 * (add_s + commit_s), "ms",
                               "add alone", 1e3 * add_s});
    report_.figures.push_back({"memory per LiDAR point (rp_context_memory_usage)", double(after - before) / cloud,
                               "bytes", "resident growth per point", resident * 1048576.0 / cloud});
    rp_scene_destroy(scan);
    // The nearest surface: as many points as clicks, near the terrain, against rays straight down
    // from them (the same count of Embree traversals).
    progress_.step("closest points");
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<float> xz(-990, 990), up(-25, 40);
    const size_t queries = options_.quick ? 20000 : 100000;
    std::vector<float> q(3 * queries);
    std::vector<rp_ray> rays(queries);
    for (size_t i = 0; i < queries; ++i) {
      q[3 * i] = xz(rng), q[3 * i + 1] = up(rng), q[3 * i + 2] = xz(rng);
      rays[i] = rp_ray{{q[3 * i], 100, q[3 * i + 2]}, {0, -1, 0}, 0, INFINITY};
    }
    std::vector<rp_hit> out(queries);
    const std::vector<double> c = alternate(
        s.batches,
        {[&] { check(rp_intersect(terrain, rays.data(), queries, out.data(), nullptr), "rp_intersect"); },
         [&] { check(rp_closest_points(terrain, q.data(), queries, INFINITY, out.data(), nullptr), "rp_closest_points"); }});
    report_.figures.push_back({"rp_closest_points, terrain (" + std::to_string(grid.indices.size() / 3000) + "k triangles)",
                               rate(queries, c[1]), "Mpoint/s", "rp_intersect of as many rays down", rate(queries, c[0])});
    rp_scene_destroy(terrain);
  }
}

}  // namespace bench
