// rp_closest_points: hand-worked nearest points of every kind (from outside and from inside),
// instances, query options, bad input, and a differential test against a double-precision
// brute force over scenes like the benchmark's.
#include "reference.hpp"
#include "support.hpp"

#include <algorithm>
#include <random>

using namespace rptest;
using glm::dvec3;

namespace {

rp_hit closest_one(rp_scene scene, glm::vec3 p, float max_distance = INFINITY, const rp_query* query = nullptr) {
  rp_hit hit;
  EXPECT_EQ(rp_closest_points(scene, &p.x, 1, max_distance, &hit, query), RP_OK) << rp_last_error();
  return hit;
}

void expect_nearest(const rp_hit& hit, rp_id id, glm::vec3 point, float distance, glm::vec3 normal, bool inside,
                    const char* what) {
  EXPECT_EQ(hit.id, id) << what;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(hit.position[k], point[k], 2e-6f * (1 + std::fabs(point[k]))) << what << " position[" << k << "]";
    EXPECT_NEAR(hit.normal[k], normal[k], 1e-6f) << what << " normal[" << k << "]";
  }
  EXPECT_NEAR(hit.distance, distance, 2e-6f * (1 + distance)) << what;
  EXPECT_EQ((hit.flags & RP_HIT_INSIDE) != 0, inside) << what;
}

}  // namespace

TEST(ClosestPoints, HandWorkedEveryKind) {
  Context context;
  Scene scene(context);
  const rp_sphere sphere = {{0, 0, 0}, 2, 1};
  const rp_aabb box = {{10, -1, -1}, {12, 1, 3}, 2};
  const rp_capsule capsule = {{20, -1, 0}, {20, 1, 0}, 0.5f, 3};
  const rp_cylinder cylinder = {{30, -1, 0}, {30, 1, 0}, 0.5f, 4};
  const rp_tapered_capsule tapered = {{40, 0, 0}, {44, 0, 0}, 2, 1, 5};
  const rp_tapered_cylinder cone = {{50, 0, 0}, {50, 2, 0}, 1, 0, 6};
  ASSERT_EQ(rp_scene_add_spheres(scene, &sphere, 1), RP_OK);
  ASSERT_EQ(rp_scene_add_aabbs(scene, &box, 1), RP_OK);
  ASSERT_EQ(rp_scene_add_capsules(scene, &capsule, 1), RP_OK);
  ASSERT_EQ(rp_scene_add_cylinders(scene, &cylinder, 1), RP_OK);
  ASSERT_EQ(rp_scene_add_tapered_capsules(scene, &tapered, 1), RP_OK);
  ASSERT_EQ(rp_scene_add_tapered_cylinders(scene, &cone, 1), RP_OK);
  const std::vector<glm::vec3> tri = {{60, 0, 0}, {64, 0, 0}, {60, 4, 0}};
  const uint32_t corners[3] = {0, 1, 2};
  const rp_mesh mesh = {&tri[0].x, 3, 0, corners, 1, 7, nullptr, 0};
  ASSERT_EQ(rp_scene_add_mesh(scene, &mesh), RP_OK);
  const std::vector<glm::vec3> dots = {{70, 0, 0}, {72, 0, 0}};
  const rp_points points = {&dots[0].x, 2, 0, 3, 0.5f, 8};
  ASSERT_EQ(rp_scene_add_points(scene, &points), RP_OK);
  const std::vector<glm::vec3> strip = {{80, 0, 0}, {84, 0, 0}, {84, 4, 0}};
  const rp_lines lines = {&strip[0].x, 3, 0, nullptr, 0, 1, 3, 0, 9};
  ASSERT_EQ(rp_scene_add_lines(scene, &lines), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const float max = 4;  // each query point is nearer its own object than any other
  // Sphere: outside, inside, at the centre (any direction: +y).
  expect_nearest(closest_one(scene, {0, 0, 5}, max), 1, {0, 0, 2}, 3, {0, 0, 1}, false, "sphere, outside");
  expect_nearest(closest_one(scene, {0, 0, 0.5f}, max), 1, {0, 0, 2}, 1.5f, {0, 0, 1}, true, "sphere, inside");
  expect_nearest(closest_one(scene, {0, 0, 0}, max), 1, {0, 2, 0}, 2, {0, 1, 0}, true, "sphere, its centre");
  // Box: beyond a face, an edge and a corner; inside, nearest the face at x = 12.
  expect_nearest(closest_one(scene, {11, 0, 5}, max), 2, {11, 0, 3}, 2, {0, 0, 1}, false, "box, a face");
  expect_nearest(closest_one(scene, {13, 2, 1}, max), 2, {12, 1, 1}, std::sqrt(2.0f),
                 glm::normalize(glm::vec3(1, 1, 0)), false, "box, an edge");
  expect_nearest(closest_one(scene, {11.8f, 0, 1.5f}, max), 2, {12, 0, 1.5f}, 0.2f, {1, 0, 0}, true, "box, inside");
  // Capsule: beside the body, beyond a cap; inside.
  expect_nearest(closest_one(scene, {22, 0.5f, 0}, max), 3, {20.5f, 0.5f, 0}, 1.5f, {1, 0, 0}, false, "capsule body");
  expect_nearest(closest_one(scene, {20, 3, 0}, max), 3, {20, 1.5f, 0}, 1.5f, {0, 1, 0}, false, "capsule cap");
  expect_nearest(closest_one(scene, {20, 0, 0.4f}, max), 3, {20, 0, 0.5f}, 0.1f, {0, 0, 1}, true, "capsule, inside");
  // Cylinder: the side, a cap, a rim; inside near the cap.
  expect_nearest(closest_one(scene, {32, 0, 0}, max), 4, {30.5f, 0, 0}, 1.5f, {1, 0, 0}, false, "cylinder side");
  expect_nearest(closest_one(scene, {30.2f, 3, 0}, max), 4, {30.2f, 1, 0}, 2, {0, 1, 0}, false, "cylinder cap");
  expect_nearest(closest_one(scene, {31.5f, 2, 0}, max), 4, {30.5f, 1, 0}, std::sqrt(2.0f),
                 glm::normalize(glm::vec3(1, 1, 0)), false, "cylinder rim (normal: toward the point)");
  expect_nearest(closest_one(scene, {30, 0.9f, 0.1f}, max), 4, {30, 1, 0.1f}, 0.1f, {0, 1, 0}, true,
                 "cylinder, inside");
  // Tapered capsule (2 at x = 40 down to 1 at x = 44): the side's normal tilts by asin(1/4).
  {
    const double s = 0.25, c = std::sqrt(1 - s * s);  // n = (s, c) in (along, across)
    // A point above the side's middle: x = 42, 3 up. The side line passes through (40 + 2s, 2c).
    const dvec3 t0(40 + 2 * s, 2 * c, 0), n(s, c, 0), q(42, 3, 0);
    const double height = glm::dot(q - t0, n);
    const dvec3 foot = q - height * n;
    expect_nearest(closest_one(scene, glm::vec3(q), max), 5, glm::vec3(foot), float(height), glm::vec3(n), false,
                   "tapered capsule side");
    expect_nearest(closest_one(scene, {37, 0, 0}, max), 5, {38, 0, 0}, 1, {-1, 0, 0}, false, "tapered capsule, big end");
    expect_nearest(closest_one(scene, {47, 0, 0}, max), 5, {45, 0, 0}, 2, {1, 0, 0}, false, "tapered capsule, small end");
    expect_nearest(closest_one(scene, {40, 0, 1.9f}, max), 5, {40, 0, 2}, 0.1f, {0, 0, 1}, true,
                   "tapered capsule, inside its big sphere");
  }
  // A cone (radius 1 at y = 0 to a tip at y = 2): below its base, off its side, inside.
  expect_nearest(closest_one(scene, {50.5f, -1, 0}, max), 6, {50.5f, 0, 0}, 1, {0, -1, 0}, false, "cone base");
  expect_nearest(closest_one(scene, {50, 3, 0}, max), 6, {50, 2, 0}, 1, {0, 1, 0}, false, "cone tip");
  expect_nearest(closest_one(scene, {50, 0.05f, 0.1f}, max), 6, {50, 0, 0.1f}, 0.05f, {0, -1, 0}, true, "cone, inside");
  // A triangle: over its inside (barycentrics), beyond an edge and a vertex; the normal faces the point.
  const rp_hit over = closest_one(scene, {61, 1, -3}, max);
  expect_nearest(over, 7, {61, 1, 0}, 3, {0, 0, -1}, false, "triangle, from behind");
  EXPECT_FLOAT_EQ(over.uv[0], 0.25f);
  EXPECT_FLOAT_EQ(over.uv[1], 0.25f);
  EXPECT_EQ(over.primitive, 0u);
  expect_nearest(closest_one(scene, {62, -2, 0}, max), 7, {62, 0, 0}, 2, {0, 0, 1}, false, "triangle edge");
  expect_nearest(closest_one(scene, {66, -1, 0}, max), 7, {64, 0, 0}, std::sqrt(5.0f), {0, 0, 1}, false,
                 "triangle vertex");
  // Points and lines: their points and segments, radii not counted.
  const rp_hit dot = closest_one(scene, {72, 3, 0}, max);
  expect_nearest(dot, 8, {72, 0, 0}, 3, {0, 1, 0}, false, "a point");
  EXPECT_EQ(dot.primitive, 1u);
  EXPECT_EQ(dot.part, 1u);
  const rp_hit seg = closest_one(scene, {86, 2, 0}, max);
  expect_nearest(seg, 9, {84, 2, 0}, 2, {1, 0, 0}, false, "a line's second segment");
  EXPECT_EQ(seg.primitive, 1u);
  // Nothing within max_distance; a bad point.
  const rp_hit none = closest_one(scene, {0, 0, 10}, 4);
  EXPECT_EQ(none.id, RP_INVALID_ID);
  EXPECT_EQ(none.flags, 0u);
  EXPECT_EQ(none.distance, INFINITY);
  EXPECT_EQ(closest_one(scene, {NAN, 0, 0}).flags, RP_HIT_INVALID_INPUT);
  EXPECT_EQ(closest_one(scene, {3e18f, 0, 0}).flags, RP_HIT_INVALID_INPUT);
}

TEST(ClosestPoints, OptionsTiesAndBadInput) {
  Context context;
  Scene scene(context);
  const rp_sphere spheres[2] = {{{-2, 0, 0}, 1, 5}, {{2, 0, 0}, 1, 3}};
  ASSERT_EQ(rp_scene_add_spheres(scene, spheres, 2), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(closest_one(scene, {0, 0, 0}).id, 3u) << "a tie goes to the smaller id";
  EXPECT_EQ(closest_one(scene, {-0.5f, 0, 0}).id, 5u);
  const rp_id ignored = 5;
  rp_query query = {};
  query.ignore = &ignored;
  query.ignore_count = 1;
  EXPECT_EQ(closest_one(scene, {-0.5f, 0, 0}, INFINITY, &query).id, 3u) << "ignore";
  ASSERT_EQ(rp_scene_set_mask(scene, 3, 4), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  query = {};
  query.mask = 1;
  EXPECT_EQ(closest_one(scene, {1.5f, 0, 0}, INFINITY, &query).id, 5u) << "mask";
  const float p[3] = {0, 0, 0};
  rp_hit hit;
  EXPECT_EQ(rp_closest_points(scene, p, 1, 0.0f, &hit, nullptr), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(rp_last_error()).find("max_distance is 0"), std::string::npos) << rp_last_error();
  EXPECT_EQ(rp_closest_points(scene, p, 1, NAN, &hit, nullptr), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(rp_closest_points(scene, nullptr, 1, 1.0f, &hit, nullptr), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(rp_closest_points(nullptr, p, 1, 1.0f, &hit, nullptr), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(rp_closest_points(scene, nullptr, 0, 1.0f, nullptr, nullptr), RP_OK);
  Scene empty(context);
  EXPECT_EQ(closest_one(empty, {0, 0, 0}).id, RP_INVALID_ID) << "never committed";
}

// ---- The differential test ----

namespace {

struct RefNearest {
  double distance = INFINITY;
  rp_id id = RP_INVALID_ID;
};

double point_segment(const dvec3& q, const dvec3& a, const dvec3& b) {
  const dvec3 e = b - a;
  const double s = glm::dot(e, e) > 0 ? std::clamp(glm::dot(q - a, e) / glm::dot(e, e), 0.0, 1.0) : 0.0;
  return glm::length(q - (a + s * e));
}

// Distance to a triangle as the least of: the plane, when the foot is inside (by signs of the
// edge cross products), and the three edges.
double point_triangle(const dvec3& q, const dvec3& a, const dvec3& b, const dvec3& c) {
  const dvec3 n = glm::cross(b - a, c - a);
  double best = std::min({point_segment(q, a, b), point_segment(q, b, c), point_segment(q, c, a)});
  const double nn = glm::dot(n, n);
  if (nn > 0) {
    const dvec3 foot = q - glm::dot(q - a, n) / nn * n;
    const bool in = glm::dot(glm::cross(b - a, foot - a), n) >= 0 && glm::dot(glm::cross(c - b, foot - b), n) >= 0 &&
                    glm::dot(glm::cross(a - c, foot - c), n) >= 0;
    if (in) best = std::min(best, glm::length(q - foot));
  }
  return best;
}

// A 2D convex polygon's boundary distance (every edge, the axis one included: p is off the axis).
double polygon_2d(double x, double y, const std::vector<std::pair<double, double>>& v) {
  double best = INFINITY;
  for (size_t i = 0; i < v.size(); ++i) {
    const auto [ax, ay] = v[i];
    const auto [bx, by] = v[(i + 1) % v.size()];
    const double ex = bx - ax, ey = by - ay, ee = ex * ex + ey * ey;
    const double s = ee > 0 ? std::clamp(((x - ax) * ex + (y - ay) * ey) / ee, 0.0, 1.0) : 0.0;
    best = std::min(best, std::hypot(x - ax - s * ex, y - ay - s * ey));
  }
  return best;
}

}  // namespace

TEST(ClosestPoints, DifferentialAgainstBruteForce) {
  // A terrain (a height field), spheres, boxes, capsules, cylinders, tapered kinds, points,
  // lines and instances of a prototype of triangles and shapes under similarity placements.
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> unit(0, 1);
  auto uniform = [&](double a, double b) { return a + (b - a) * unit(rng); };
  size_t total = 0, failed = 0;
  double worst = 0;
  for (int round = 0; round < 4; ++round) {
    Context context;
    Scene scene(context);
    std::vector<std::function<double(const dvec3&)>> distance_of;  // by object, outside distance (0 inside)
    std::vector<rp_id> ids;
    // Terrain: 48 x 48 cells over [-30, 30]^2.
    const int n = 48;
    std::vector<glm::vec3> grid;
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        const float x = -30 + 60.0f * i / n, z = -30 + 60.0f * j / n;
        grid.push_back({x, float(2 * std::sin(x * 0.3) * std::cos(z * 0.2) + uniform(-0.3, 0.3)) - 8, z});
      }
    std::vector<uint32_t> tris;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
        tris.insert(tris.end(), {a, c, b, b, c, d});
      }
    const rp_mesh terrain = {&grid[0].x, grid.size(), 0, tris.data(), tris.size() / 3, 1, nullptr, 0};
    ASSERT_EQ(rp_scene_add_mesh(scene, &terrain), RP_OK);
    // Every triangle, each skipped only when its box is farther than the best found so far.
    std::vector<dvec3> tri_lo, tri_hi;
    for (size_t t = 0; t < tris.size(); t += 3) {
      const dvec3 a(grid[tris[t]]), b(grid[tris[t + 1]]), c(grid[tris[t + 2]]);
      tri_lo.push_back(glm::min(a, glm::min(b, c)));
      tri_hi.push_back(glm::max(a, glm::max(b, c)));
    }
    auto terrain_distance = [&](const dvec3& q, double best) {
      for (size_t t = 0; t < tris.size(); t += 3) {
        if (glm::length(q - glm::clamp(q, tri_lo[t / 3], tri_hi[t / 3])) > best) continue;
        best = std::min(best, point_triangle(q, dvec3(grid[tris[t]]), dvec3(grid[tris[t + 1]]), dvec3(grid[tris[t + 2]])));
      }
      return best;
    };
    rp_id next = 10;
    auto center = [&] { return dvec3(uniform(-25, 25), uniform(-6, 10), uniform(-25, 25)); };
    for (int i = 0; i < 60; ++i) {
      const dvec3 c = center();
      const double r = uniform(0.3, 2);
      const rp_sphere s = {{float(c.x), float(c.y), float(c.z)}, float(r), next};
      ASSERT_EQ(rp_scene_add_spheres(scene, &s, 1), RP_OK);
      const dvec3 cf(s.center[0], s.center[1], s.center[2]);
      const double rf = s.radius;
      distance_of.push_back([cf, rf](const dvec3& q) { return std::fabs(glm::length(q - cf) - rf); });
      ids.push_back(next++);
    }
    for (int i = 0; i < 40; ++i) {
      const dvec3 c = center(), h(uniform(0.2, 2), uniform(0.2, 2), uniform(0.2, 2));
      const rp_aabb b = {{float(c.x - h.x), float(c.y - h.y), float(c.z - h.z)},
                         {float(c.x + h.x), float(c.y + h.y), float(c.z + h.z)},
                         next};
      ASSERT_EQ(rp_scene_add_aabbs(scene, &b, 1), RP_OK);
      const dvec3 lo(b.min[0], b.min[1], b.min[2]), hi(b.max[0], b.max[1], b.max[2]);
      distance_of.push_back([lo, hi](const dvec3& q) {
        if (glm::clamp(q, lo, hi) != q) return glm::length(q - glm::clamp(q, lo, hi));
        double in = INFINITY;
        for (int k = 0; k < 3; ++k) in = std::min({in, q[k] - lo[k], hi[k] - q[k]});
        return in;
      });
      ids.push_back(next++);
    }
    for (int i = 0; i < 40; ++i) {
      const dvec3 a = center();
      const dvec3 b = a + dvec3(uniform(-3, 3), uniform(-3, 3), uniform(-3, 3));
      const double r = uniform(0.2, 1.2), r2 = uniform(0.2, 1.2);
      const float fa[3] = {float(a.x), float(a.y), float(a.z)}, fb[3] = {float(b.x), float(b.y), float(b.z)};
      const dvec3 da(fa[0], fa[1], fa[2]), db(fb[0], fb[1], fb[2]);
      switch (i % 4) {
        case 0: {
          const rp_capsule c = {{fa[0], fa[1], fa[2]}, {fb[0], fb[1], fb[2]}, float(r), next};
          ASSERT_EQ(rp_scene_add_capsules(scene, &c, 1), RP_OK);
          const double rf = c.radius;
          distance_of.push_back([da, db, rf](const dvec3& q) { return std::fabs(point_segment(q, da, db) - rf); });
          break;
        }
        case 1: {
          const rp_cylinder c = {{fa[0], fa[1], fa[2]}, {fb[0], fb[1], fb[2]}, float(r), next};
          ASSERT_EQ(rp_scene_add_cylinders(scene, &c, 1), RP_OK);
          const double rf = c.radius;
          distance_of.push_back([da, db, rf](const dvec3& q) {
            const double length = glm::length(db - da);
            const dvec3 u = (db - da) / length;
            const double x = glm::dot(q - da, u), y = glm::length((q - da) - x * u);
            if (x > 0 && x < length && y < rf) return std::min({x, length - x, rf - y});
            return std::hypot(std::max({-x, x - length, 0.0}), std::max(y - rf, 0.0));
          });
          break;
        }
        case 2: {
          const rp_tapered_capsule c = {{fa[0], fa[1], fa[2]}, {fb[0], fb[1], fb[2]}, float(r), float(r2), next};
          ASSERT_EQ(rp_scene_add_tapered_capsules(scene, &c, 1), RP_OK);
          const double ra = c.radius_a, rb = c.radius_b;
          distance_of.push_back(
              [da, db, ra, rb](const dvec3& q) { return std::fabs(outside_tapered_capsule(q, da, db, ra, rb)); });
          break;
        }
        default: {
          const rp_tapered_cylinder c = {{fa[0], fa[1], fa[2]}, {fb[0], fb[1], fb[2]}, float(r), float(r2), next};
          ASSERT_EQ(rp_scene_add_tapered_cylinders(scene, &c, 1), RP_OK);
          const double ra = c.radius_a, rb = c.radius_b;
          distance_of.push_back([da, db, ra, rb](const dvec3& q) {
            const double length = glm::length(db - da);
            const dvec3 u = (db - da) / length;
            const double x = glm::dot(q - da, u), y = glm::length((q - da) - x * u);
            if (outside_tapered_cylinder(q, da, db, ra, rb) <= 0)  // inside: the caps and the side, not the axis
              return std::min({polygon_2d(x, y, {{0, 0}, {0, ra}}), polygon_2d(x, y, {{0, ra}, {length, rb}}),
                               polygon_2d(x, y, {{length, rb}, {length, 0}})});
            return polygon_2d(x, y, {{0, 0}, {0, ra}, {length, rb}, {length, 0}});
          });
        }
      }
      ids.push_back(next++);
    }
    // Points and lines.
    std::vector<glm::vec3> cloud(300), path(60);
    for (auto& v : cloud) v = glm::vec3(center());
    for (auto& v : path) v = glm::vec3(center());
    const rp_points points = {&cloud[0].x, cloud.size(), 0, 2, 0, 900};
    const rp_lines lines = {&path[0].x, path.size(), 0, nullptr, 0, 1, 2, 0, 901};
    ASSERT_EQ(rp_scene_add_points(scene, &points), RP_OK);
    ASSERT_EQ(rp_scene_add_lines(scene, &lines), RP_OK);
    distance_of.push_back([&cloud](const dvec3& q) {
      double best = INFINITY;
      for (const glm::vec3& v : cloud) best = std::min(best, glm::length(q - dvec3(v)));
      return best;
    });
    ids.push_back(900);
    distance_of.push_back([&path](const dvec3& q) {
      double best = INFINITY;
      for (size_t i = 0; i + 1 < path.size(); ++i) best = std::min(best, point_segment(q, dvec3(path[i]), dvec3(path[i + 1])));
      return best;
    });
    ids.push_back(901);
    // Instances of a prototype (a tetrahedron's faces and a sphere) under similarity placements.
    Prototype prototype(context);
    const std::vector<glm::vec3> tet = {{0, 0, 0}, {1.5f, 0, 0}, {0, 1.5f, 0}, {0, 0, 1.5f}};
    static const uint32_t faces[12] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
    const rp_mesh tet_mesh = {&tet[0].x, 4, 0, faces, 4, 0, nullptr, 0};
    const rp_sphere ball = {{0, 0, -1}, 0.5f, 0};
    ASSERT_EQ(rp_prototype_add_mesh(prototype, &tet_mesh), RP_OK);
    ASSERT_EQ(rp_prototype_add_spheres(prototype, &ball, 1), RP_OK);
    ASSERT_EQ(rp_prototype_commit(prototype), RP_OK);
    for (int i = 0; i < 30; ++i) {
      const dvec3 at = center();
      const double scale = uniform(0.5, 2.5);
      const glm::dmat4 m = glm::scale(glm::rotate(glm::translate(glm::dmat4(1), at), uniform(0, 6.28),
                                                  glm::normalize(dvec3(uniform(-1, 1), uniform(-1, 1), 1))),
                                      dvec3(scale));
      ASSERT_EQ(rp_scene_add_instance_d(scene, prototype, glm::value_ptr(m), next), RP_OK);
      distance_of.push_back([m, tet, scale](const dvec3& q) {
        double best = INFINITY;
        for (int f = 0; f < 4; ++f) {
          dvec3 c[3];
          for (int k = 0; k < 3; ++k) c[k] = dvec3(m * glm::dvec4(dvec3(tet[faces[3 * f + k]]), 1));
          best = std::min(best, point_triangle(q, c[0], c[1], c[2]));
        }
        const dvec3 centre(m * glm::dvec4(0, 0, -1, 1));
        return std::min(best, std::fabs(glm::length(q - centre) - 0.5 * scale));
      });
      ids.push_back(next++);
    }
    ASSERT_EQ(rp_scene_commit(scene), RP_OK);
    // Points near the geometry and anywhere.
    const size_t count = 25000;
    std::vector<float> q(3 * count);
    for (size_t i = 0; i < count; ++i) {
      const dvec3 p(uniform(-32, 32), uniform(-12, 14), uniform(-32, 32));
      for (int k = 0; k < 3; ++k) q[3 * i + k] = float(p[k]);
    }
    std::vector<rp_hit> hits(count);
    ASSERT_EQ(rp_closest_points(scene, q.data(), count, INFINITY, hits.data(), nullptr), RP_OK) << rp_last_error();
    for (size_t i = 0; i < count; ++i) {
      const dvec3 p(q[3 * i], q[3 * i + 1], q[3 * i + 2]);
      RefNearest ref;
      for (size_t o = 0; o < distance_of.size(); ++o) {
        const double d = distance_of[o](p);
        if (d < ref.distance) ref = RefNearest{d, ids[o]};
      }
      const double ground = terrain_distance(p, ref.distance);
      if (ground < ref.distance) ref = RefNearest{ground, 1};
      ++total;
      const rp_hit& hit = hits[i];
      const bool inside = (hit.flags & RP_HIT_INSIDE) != 0;
      // Distances to surfaces, from inside a solid too.
      const double error = std::fabs(double(hit.distance) - ref.distance) / std::max(1.0, ref.distance);
      worst = std::max(worst, error);
      if (error > 1e-5) {
        if (++failed < 10)
          ADD_FAILURE() << "point " << p.x << ", " << p.y << ", " << p.z << ": raypick " << hit.id << " at "
                        << hit.distance << (inside ? " (inside)" : "") << ", reference " << ref.id << " at "
                        << ref.distance;
        continue;
      }
      // The point given is that far from the query point.
      const dvec3 at(hit.position[0], hit.position[1], hit.position[2]);
      EXPECT_NEAR(glm::length(at - p), hit.distance, 1e-5 * (1 + hit.distance));
    }
  }
  std::printf("[ closest ] %zu points against the brute force, %zu failed, worst distance error %.2g (relative)\n",
              total, failed, worst);
  EXPECT_EQ(failed, 0u);
}

// Under a non-uniform scale, triangles, points and lines are measured in world space exactly: as
// the same geometry placed in world coordinates is. A sphere's point stays on its ellipsoid.
TEST(ClosestPoints, NonUniformInstancesAreExactForTrianglesPointsAndLines) {
  Context context;
  Prototype prototype(context);
  const std::vector<glm::vec3> v = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0.5f}, {-1, 1, 0}};
  const uint32_t quad[6] = {0, 1, 2, 0, 2, 3};
  const rp_mesh mesh = {&v[0].x, 4, 0, quad, 2, 0, nullptr, 0};
  const rp_points points = {&v[0].x, 4, 0, 1, 0, 0};
  const rp_lines lines = {&v[0].x, 4, 0, nullptr, 0, 1, 1, 0, 0};
  const rp_sphere ball = {{0, 0, 3}, 1, 0};
  ASSERT_EQ(rp_prototype_add_mesh(prototype, &mesh), RP_OK);
  ASSERT_EQ(rp_prototype_add_points(prototype, &points), RP_OK);
  ASSERT_EQ(rp_prototype_add_lines(prototype, &lines), RP_OK);
  ASSERT_EQ(rp_prototype_add_spheres(prototype, &ball, 1), RP_OK);
  ASSERT_EQ(rp_prototype_commit(prototype), RP_OK);
  const glm::mat4 m = glm::translate(glm::mat4(1), glm::vec3(2, 0, -4)) *
                      glm::rotate(glm::mat4(1), 0.6f, glm::normalize(glm::vec3(1, 1, 0))) *
                      glm::scale(glm::mat4(1), glm::vec3(4, 0.5f, 2));
  Scene placed(context), flat(context);
  ASSERT_EQ(rp_scene_add_instance(placed, prototype, glm::value_ptr(m), 1), RP_OK);
  std::vector<glm::vec3> w;
  for (const glm::vec3& p : v) w.push_back(glm::vec3(m * glm::vec4(p, 1)));
  const rp_mesh flat_mesh = {&w[0].x, 4, 0, quad, 2, 10, nullptr, 0};
  const rp_points flat_points = {&w[0].x, 4, 0, 1, 0, 11};
  const rp_lines flat_lines = {&w[0].x, 4, 0, nullptr, 0, 1, 1, 0, 12};
  ASSERT_EQ(rp_scene_add_mesh(flat, &flat_mesh), RP_OK);
  ASSERT_EQ(rp_scene_add_points(flat, &flat_points), RP_OK);
  ASSERT_EQ(rp_scene_add_lines(flat, &flat_lines), RP_OK);
  ASSERT_EQ(rp_scene_commit(placed), RP_OK);
  ASSERT_EQ(rp_scene_commit(flat), RP_OK);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<float> u(-8, 8);
  size_t compared = 0;
  for (int i = 0; i < 2000; ++i) {
    const glm::vec3 p(u(rng) + 2, u(rng), u(rng) - 4);
    const rp_hit a = closest_one(placed, p), b = closest_one(flat, p);
    ASSERT_NE(a.id, RP_INVALID_ID);
    const glm::vec3 at(a.position[0], a.position[1], a.position[2]);
    EXPECT_NEAR(glm::length(at - p), a.distance, 1e-5f * (1 + a.distance));
    if (a.part == 3) {  // the sphere: on its ellipsoid, and no farther than the flat geometry's nearest
      const glm::vec3 local = glm::vec3(glm::inverse(m) * glm::vec4(at, 1)) - glm::vec3(0, 0, 3);
      EXPECT_NEAR(glm::length(local), 1.0f, 1e-5f);
      EXPECT_LE(a.distance, b.distance * (1 + 1e-6f));
      continue;
    }
    ++compared;
    EXPECT_NEAR(a.distance, b.distance, 2e-5f * (1 + b.distance)) << i;
  }
  EXPECT_GT(compared, 1000u);
}

// Triangles with no area (corners on a line, or on one point), which engines' meshes hold: the
// nearest point of their edges, finite, where the general formula divides by zero (the API
// fuzzer's finding: NaN distances that passed every limit).
TEST(ClosestPoints, TrianglesWithoutAreaGiveTheNearestPointOfTheirEdges) {
  Context context;
  Scene scene(context);
  const float vertices[] = {0, 0, 0, 1, 0, 0, 2, 0, 0, 5, 5, 5, 40, 40, 40, 41, 40, 40, 40, 41, 40};
  const uint32_t triangles[] = {0, 1, 2, 0, 2, 1, 3, 3, 3, 4, 5, 6};
  const rp_mesh mesh = {vertices, 7, 0, triangles, 4, 9, nullptr, 0};
  ASSERT_EQ(rp_scene_add_mesh(scene, &mesh), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_hit on_line = closest_one(scene, {1, 1, 0}, 3.0f);
  ASSERT_EQ(on_line.id, 9u);
  EXPECT_FLOAT_EQ(on_line.distance, 1.0f);
  EXPECT_FLOAT_EQ(on_line.position[0], 1.0f);
  EXPECT_FLOAT_EQ(on_line.position[1], 0.0f);
  const rp_hit beyond_end = closest_one(scene, {-3, 4, 0}, 10.0f);
  ASSERT_EQ(beyond_end.id, 9u);
  EXPECT_FLOAT_EQ(beyond_end.distance, 5.0f);
  const rp_hit on_point = closest_one(scene, {5, 5, 7}, 3.0f);
  ASSERT_EQ(on_point.id, 9u);
  EXPECT_FLOAT_EQ(on_point.distance, 2.0f);
  EXPECT_EQ(on_point.primitive, 2u);
  // Far away with a small limit: a miss, not a NaN hit.
  EXPECT_EQ(closest_one(scene, {20, 20, 1e6f}, 10.0f).id, RP_INVALID_ID);
  std::mt19937 random(3);
  std::uniform_real_distribution<float> near(-3.0f, 8.0f);
  for (int i = 0; i < 2000; ++i) {
    const glm::vec3 p(near(random), near(random), near(random));
    const rp_hit h = closest_one(scene, p, 100.0f);
    ASSERT_EQ(h.id, 9u);
    for (float f : {h.distance, h.position[0], h.position[1], h.position[2], h.normal[0], h.normal[1], h.normal[2]})
      ASSERT_TRUE(std::isfinite(f)) << i;
    // The nearest of the segment 0-2 on x and the point (5, 5, 5), in double.
    const double along = std::clamp(double(p.x), 0.0, 2.0);
    const double to_line = std::sqrt((p.x - along) * (p.x - along) + double(p.y) * p.y + double(p.z) * p.z);
    const double to_point = glm::length(glm::dvec3(p) - glm::dvec3(5, 5, 5));
    const double to_far = glm::length(glm::dvec3(p) - glm::dvec3(40, 40, 40));
    EXPECT_NEAR(h.distance, std::min({to_line, to_point, to_far}), 1e-5 * std::max(1.0, to_line)) << i;
  }
}
