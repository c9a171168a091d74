// The engine's own shapes (rp_scene_add_custom): a heightfield and convex hulls answered by
// callbacks, against the same geometry as triangle meshes; instancing, filters, marquees, updates;
// callbacks that throw or answer nonsense; bad descs.
#include "support.hpp"

#include <glm/gtc/matrix_inverse.hpp>

#include <algorithm>
#include <array>
#include <random>
#include <stdexcept>

using namespace rptest;

namespace {

// Ray against triangle (a, b, c) in double (Moller-Trumbore); t along the given direction.
bool triangle_hit(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& a, const glm::dvec3& b,
                  const glm::dvec3& c, double& t) {
  const glm::dvec3 e1 = b - a, e2 = c - a, p = glm::cross(d, e2);
  const double det = glm::dot(e1, p);
  if (det == 0) return false;
  const glm::dvec3 s = o - a;
  const double u = glm::dot(s, p) / det;
  if (u < 0 || u > 1) return false;
  const glm::dvec3 q = glm::cross(s, e1);
  const double v = glm::dot(d, q) / det;
  if (v < 0 || u + v > 1) return false;
  t = glm::dot(e2, q) / det;
  return true;
}

// A heightfield of n x n cells of size 1 from (0, 0): one primitive per cell, its two triangles
// the mesh's. Heights are y.
struct Heightfield {
  int n;
  std::vector<float> height;  // (n + 1)^2
  rp_id first_id;
  glm::dvec3 vertex(int i, int j) const { return glm::dvec3(i, height[j * (n + 1) + i], j); }
  std::array<glm::dvec3, 6> triangles(size_t cell) const {
    const int i = int(cell % n), j = int(cell / n);
    const glm::dvec3 a = vertex(i, j), b = vertex(i + 1, j), c = vertex(i, j + 1), d = vertex(i + 1, j + 1);
    return {a, b, d, a, d, c};
  }
  static int bounds(void* user, size_t cell, float lo[3], float hi[3]) {
    const Heightfield& h = *static_cast<const Heightfield*>(user);
    const std::array<glm::dvec3, 6> t = h.triangles(cell);
    for (int k = 0; k < 3; ++k) {
      lo[k] = INFINITY;
      hi[k] = -INFINITY;
      for (const glm::dvec3& p : t) lo[k] = std::min(lo[k], float(p[k])), hi[k] = std::max(hi[k], float(p[k]));
    }
    return 1;
  }
  static int intersect(void* user, size_t cell, const float origin[3], const float direction[3], float tmin, float tmax,
                       float* t, float normal[3]) {
    const Heightfield& h = *static_cast<const Heightfield*>(user);
    const std::array<glm::dvec3, 6> tri = h.triangles(cell);
    const glm::dvec3 o(origin[0], origin[1], origin[2]), d(direction[0], direction[1], direction[2]);
    double best = INFINITY;
    glm::dvec3 n(0);
    for (int k = 0; k < 2; ++k) {
      double tk;
      if (triangle_hit(o, d, tri[3 * k], tri[3 * k + 1], tri[3 * k + 2], tk) && tk >= tmin && tk <= tmax && tk < best) {
        best = tk;
        n = glm::cross(tri[3 * k + 1] - tri[3 * k], tri[3 * k + 2] - tri[3 * k]);
        if (glm::dot(n, d) > 0) n = -n;  // a surface, two-sided: it faces the ray
      }
    }
    if (best == INFINITY) return 0;
    *t = float(best);
    for (int k = 0; k < 3; ++k) normal[k] = float(n[k]);
    return 1;
  }
  rp_mesh mesh(std::vector<float>& vertices, std::vector<uint32_t>& indices, rp_id id) const {
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) vertices.insert(vertices.end(), {float(i), height[j * (n + 1) + i], float(j)});
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
        indices.insert(indices.end(), {a, b, d, a, d, c});
      }
    return rp_mesh{vertices.data(), vertices.size() / 3, 0, indices.data(), indices.size() / 3, id, nullptr, 0};
  }
};

// Convex hulls: octahedra |x/a| + |y/b| + |z/c| <= 1 about their centres, as 8 planes each.
struct Octahedra {
  struct One {
    glm::dvec3 center, size;
  };
  std::vector<One> shapes;
  static int bounds(void* user, size_t index, float lo[3], float hi[3]) {
    const One& s = static_cast<const Octahedra*>(user)->shapes[index];
    for (int k = 0; k < 3; ++k) lo[k] = float(s.center[k] - s.size[k]), hi[k] = float(s.center[k] + s.size[k]);
    return 1;
  }
  // The ray's interval inside every half-space; the plane it enters by (or leaves by) is the hit.
  static int intersect(void* user, size_t index, const float origin[3], const float direction[3], float tmin,
                       float tmax, float* t, float normal[3]) {
    const One& s = static_cast<const Octahedra*>(user)->shapes[index];
    const glm::dvec3 o = glm::dvec3(origin[0], origin[1], origin[2]) - s.center,
                     d(direction[0], direction[1], direction[2]);
    double enter = -INFINITY, leave = INFINITY;
    glm::dvec3 n_enter(0), n_leave(0);
    for (int sign = 0; sign < 8; ++sign) {
      const glm::dvec3 n((sign & 1 ? -1 : 1) / s.size.x, (sign & 2 ? -1 : 1) / s.size.y,
                         (sign & 4 ? -1 : 1) / s.size.z);
      const double height = glm::dot(n, o) - 1, rate = glm::dot(n, d);  // inside: height <= 0
      if (rate == 0) {
        if (height > 0) return 0;
        continue;
      }
      const double at = -height / rate;
      if (rate < 0 && at > enter) enter = at, n_enter = n;
      if (rate > 0 && at < leave) leave = at, n_leave = n;
    }
    if (enter > leave) return 0;
    const bool front = enter >= tmin && enter <= tmax, back = leave >= tmin && leave <= tmax;
    if (!front && !back) return 0;
    *t = float(front ? enter : leave);
    const glm::dvec3 n = front ? n_enter : n_leave;  // outward either way
    for (int k = 0; k < 3; ++k) normal[k] = float(n[k]);
    return 1;
  }
  // Touching or enclosed by the planes: enclosed when every vertex is inside; touching when a
  // vertex is inside, or (a sufficient test for these small shapes) the centre's distance is
  // within the smallest half size from each plane.
  static int select(void* user, size_t index, const double planes[6][4], int enclosed) {
    const One& s = static_cast<const Octahedra*>(user)->shapes[index];
    int inside = 0;
    for (int v = 0; v < 6; ++v) {
      glm::dvec3 p = s.center;
      p[v / 2] += (v % 2 ? -1 : 1) * s.size[v / 2];
      bool in = true;
      for (int f = 0; f < 6; ++f)
        in &= planes[f][0] * p.x + planes[f][1] * p.y + planes[f][2] * p.z + planes[f][3] >= 0;
      inside += in;
    }
    return enclosed ? inside == 6 : inside > 0;
  }
  void triangles(std::vector<float>& vertices, std::vector<uint32_t>& indices) const {
    for (const One& s : shapes) {
      const uint32_t base = uint32_t(vertices.size() / 3);
      for (int v = 0; v < 6; ++v) {
        glm::dvec3 p = s.center;
        p[v / 2] += (v % 2 ? -1 : 1) * s.size[v / 2];
        vertices.insert(vertices.end(), {float(p.x), float(p.y), float(p.z)});
      }
      for (int x : {0, 1})
        for (int y : {2, 3})
          for (int z : {4, 5}) indices.insert(indices.end(), {base + x, base + y, base + z});
    }
  }
};

rp_custom_desc heightfield_desc(Heightfield& h, std::vector<rp_id>& ids) {
  ids.resize(size_t(h.n) * h.n);
  for (size_t i = 0; i < ids.size(); ++i) ids[i] = h.first_id + rp_id(i);
  return rp_custom_desc{ids.size(), ids.data(), &h, Heightfield::bounds, Heightfield::intersect, nullptr};
}

std::vector<rp_ray> random_rays(std::mt19937_64& rng, glm::vec3 lo, glm::vec3 hi, glm::vec3 target_lo,
                                glm::vec3 target_hi, size_t count) {
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  auto between = [&](glm::vec3 a, glm::vec3 b) {
    return glm::vec3{a.x + (b.x - a.x) * unit(rng), a.y + (b.y - a.y) * unit(rng), a.z + (b.z - a.z) * unit(rng)};
  };
  std::vector<rp_ray> rays;
  for (size_t i = 0; i < count; ++i) {
    const glm::vec3 o = between(lo, hi), d = between(target_lo, target_hi) - o;
    rays.push_back(rp_ray{{o.x, o.y, o.z}, {d.x, d.y, d.z}, 0, INFINITY});
  }
  return rays;
}

// Custom answers against the mesh's: the same hits, distances, points and normals; `differ`
// counts the rays where they may differ, grazing an edge.
void expect_same_hits(const std::vector<rp_hit>& custom, const std::vector<rp_hit>& mesh, size_t& hits,
                      size_t& differ) {
  for (size_t i = 0; i < custom.size(); ++i) {
    const bool a = custom[i].id != RP_INVALID_ID, b = mesh[i].id != RP_INVALID_ID;
    if (a != b) {
      ++differ;
      continue;
    }
    if (!a) continue;
    ++hits;
    EXPECT_NEAR(custom[i].distance, mesh[i].distance, 1e-4 * (1 + mesh[i].distance)) << i;
    float normal_error = 0;
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(custom[i].position[k], mesh[i].position[k], 1e-3 * (1 + mesh[i].distance)) << i;
      normal_error = std::max(normal_error, std::fabs(custom[i].normal[k] - mesh[i].normal[k]));
    }
    differ += normal_error > 1e-3f;  // on an edge, either face's normal
  }
}

}  // namespace

TEST(CustomShapes, HeightfieldAgreesWithItsMesh) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  Heightfield h{64, {}, 1000};
  for (int k = 0; k < 65 * 65; ++k) h.height.push_back(4 * unit(rng));
  Context context;
  Scene custom(context), meshes(context);
  std::vector<rp_id> ids;
  const rp_custom_desc desc = heightfield_desc(h, ids);
  ASSERT_EQ(rp_scene_add_custom(custom, &desc), RP_OK) << rp_last_error();
  std::vector<float> vertices;
  std::vector<uint32_t> indices;
  const rp_mesh mesh = h.mesh(vertices, indices, 1);
  ASSERT_EQ(rp_scene_add_mesh(meshes, &mesh), RP_OK);
  ASSERT_EQ(rp_scene_commit(custom), RP_OK);
  ASSERT_EQ(rp_scene_commit(meshes), RP_OK);
  // Rays from above and from the sides, into the field; in a large batch (packets) and one by one.
  const std::vector<rp_ray> rays = random_rays(rng, {-20, 5, -20}, {84, 40, 84}, {0, 0, 0}, {64, 4, 64}, 50000);
  const std::vector<rp_hit> a = intersect_batch(custom, rays), b = intersect_batch(meshes, rays);
  size_t hits = 0, differ = 0;
  expect_same_hits(a, b, hits, differ);
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].id == RP_INVALID_ID) continue;
    // The hit cell is the one under the hit point.
    const rp_id cell = rp_id(std::min(63.0f, std::floor(a[i].position[2]))) * 64 +
                       rp_id(std::min(63.0f, std::floor(a[i].position[0])));
    const float fx = a[i].position[0] - std::floor(a[i].position[0]),
                fz = a[i].position[2] - std::floor(a[i].position[2]);
    if (fx > 1e-3f && fx < 1 - 1e-3f && fz > 1e-3f && fz < 1 - 1e-3f) {
      EXPECT_EQ(a[i].id, 1000 + cell) << i;
    }
  }
  std::printf("[ custom       ] heightfield: %zu rays, %zu hits agree with the mesh, %zu differ (edges)\n", rays.size(),
              hits, differ);
  EXPECT_GT(hits, rays.size() / 2);
  EXPECT_LE(differ, rays.size() / 10000);
  for (size_t i = 0; i < 100; ++i) {
    const rp_hit one = intersect_one(custom, vec(rays[i].origin), vec(rays[i].direction));
    EXPECT_EQ(one.id, a[i].id);
    EXPECT_EQ(one.distance, a[i].distance);
  }
}

// Octahedra as convex hulls, in the scene and in a prototype under a non-uniform instance:
// against their triangles, and from inside (the far face, culled by CULL_BACK_FACES).
TEST(CustomShapes, ConvexHullsAgreeWithTheirMeshes) {
  std::mt19937_64 rng(32);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Octahedra hulls;
  for (int i = 0; i < 200; ++i)
    hulls.shapes.push_back({{80 * unit(rng) - 40, 80 * unit(rng) - 40, 80 * unit(rng) - 40},
                            {0.5 + 3 * unit(rng), 0.5 + 3 * unit(rng), 0.5 + 3 * unit(rng)}});
  std::vector<rp_id> ids(hulls.shapes.size());
  for (size_t i = 0; i < ids.size(); ++i) ids[i] = rp_id(i + 1);
  const rp_custom_desc desc = {ids.size(), ids.data(), &hulls, Octahedra::bounds, Octahedra::intersect, nullptr};
  std::vector<float> vertices;
  std::vector<uint32_t> indices;
  hulls.triangles(vertices, indices);
  const rp_mesh mesh = {vertices.data(), vertices.size() / 3, 0, indices.data(), indices.size() / 3, 1, nullptr, 0};
  Context context;
  glm::mat4 m = glm::translate(glm::mat4(1), glm::vec3(3, 1, -2));
  m = glm::rotate(m, 0.9f, glm::normalize(glm::vec3(1, 1, 0)));
  m = glm::scale(m, glm::vec3(1.8f, 0.5f, 1.2f));
  for (bool instanced : {false, true}) {
    SCOPED_TRACE(instanced ? "in a prototype, non-uniformly scaled" : "in the scene");
    Scene custom(context), meshes(context);
    Prototype custom_prototype(context), mesh_prototype(context);
    if (instanced) {
      ASSERT_EQ(rp_prototype_add_custom(custom_prototype, &desc), RP_OK) << rp_last_error();
      ASSERT_EQ(rp_prototype_add_mesh(mesh_prototype, &mesh), RP_OK);
      ASSERT_EQ(rp_prototype_commit(custom_prototype), RP_OK);
      ASSERT_EQ(rp_prototype_commit(mesh_prototype), RP_OK);
      ASSERT_EQ(rp_scene_add_instance(custom, custom_prototype, glm::value_ptr(m), 7), RP_OK);
      ASSERT_EQ(rp_scene_add_instance(meshes, mesh_prototype, glm::value_ptr(m), 7), RP_OK);
    } else {
      ASSERT_EQ(rp_scene_add_custom(custom, &desc), RP_OK) << rp_last_error();
      ASSERT_EQ(rp_scene_add_mesh(meshes, &mesh), RP_OK);
    }
    ASSERT_EQ(rp_scene_commit(custom), RP_OK);
    ASSERT_EQ(rp_scene_commit(meshes), RP_OK);
    const std::vector<rp_ray> rays =
        random_rays(rng, {-80, -80, -80}, {80, 80, 80}, {-40, -40, -40}, {40, 40, 40}, 40000);
    const std::vector<rp_hit> a = intersect_batch(custom, rays), b = intersect_batch(meshes, rays);
    size_t hits = 0, differ = 0;
    expect_same_hits(a, b, hits, differ);
    std::printf("[ custom       ] octahedra%s: %zu rays, %zu hits agree with the mesh, %zu differ\n",
                instanced ? " (instanced)" : "", rays.size(), hits, differ);
    EXPECT_GT(hits, rays.size() / 20);
    EXPECT_LE(differ, rays.size() / 5000);
    for (size_t i = 0; instanced && i < a.size(); ++i) EXPECT_TRUE(a[i].id == RP_INVALID_ID || a[i].id == 7u) << i;
  }
  // From inside the first octahedron: its far face; none with culling.
  Scene scene(context);
  ASSERT_EQ(rp_scene_add_custom(scene, &desc), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const Octahedra::One& first = hulls.shapes[0];
  const glm::vec3 c(first.center);
  const rp_hit out = intersect_one(scene, c, {1, 0, 0});
  EXPECT_EQ(out.id, 1u);
  EXPECT_NEAR(out.distance, first.size.x, 1e-5);
  EXPECT_NEAR(
      out.normal[0],
      -1.0f / std::sqrt(1 + std::pow(first.size.x / first.size.y, 2) + std::pow(first.size.x / first.size.z, 2)), 1e-5);
  rp_query cull = {};
  cull.flags = RP_QUERY_CULL_BACK_FACES;
  const rp_hit culled = intersect_one(scene, c, {1, 0, 0}, 0, INFINITY, &cull);
  EXPECT_NE(culled.id, 1u);
}

// Masks, ignore lists, click-through, removal, disabling, bounds, stats; rp_scene_update_custom
// asks for new boxes after the engine moved its data; marquees through the select callback, and
// never without one.
TEST(CustomShapes, EveryQueryFeatureAndTheMarquee) {
  Octahedra hulls;
  for (int i = 0; i < 3; ++i) hulls.shapes.push_back({{0, 0, 5.0 * i}, {1, 1, 1}});
  const rp_id ids[3] = {10, 11, 12};
  rp_custom_desc desc = {3, ids, &hulls, Octahedra::bounds, Octahedra::intersect, Octahedra::select};
  Context context;
  Scene scene(context);
  ASSERT_EQ(rp_scene_add_custom(scene, &desc), RP_OK);
  ASSERT_EQ(rp_scene_set_mask(scene, 10, 1), RP_OK);
  ASSERT_EQ(rp_scene_set_mask(scene, 11, 2), RP_OK);
  ASSERT_EQ(rp_scene_set_mask(scene, 12, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0, 0, -5}, {0, 0, 1}).id, 10u);
  EXPECT_NEAR(intersect_one(scene, {0, 0, -5}, {0, 0, 1}).distance, 4.0f, 1e-6f);
  rp_query masked = {};
  masked.mask = 2;
  EXPECT_EQ(intersect_one(scene, {0, 0, -5}, {0, 0, 1}, 0, INFINITY, &masked).id, 11u);
  const rp_id ignore[1] = {10};
  rp_query ignoring = {};
  ignoring.ignore = ignore;
  ignoring.ignore_count = 1;
  EXPECT_EQ(intersect_one(scene, {0, 0, -5}, {0, 0, 1}, 0, INFINITY, &ignoring).id, 11u);
  const rp_ray ray = {{0, 0, -5}, {0, 0, 1}, 0, INFINITY};
  rp_hit all[4];
  ASSERT_EQ(rp_intersect_all(scene, &ray, 1, 4, all, nullptr), RP_OK);
  EXPECT_EQ(all[0].id, 10u);
  EXPECT_EQ(all[1].id, 11u);
  EXPECT_EQ(all[2].id, 12u);
  EXPECT_EQ(all[3].id, RP_INVALID_ID);
  float lo[3], hi[3];
  ASSERT_EQ(rp_scene_bounds(scene, 12, lo, hi), RP_OK);
  EXPECT_EQ(lo[2], 9.0f);
  EXPECT_EQ(hi[2], 11.0f);
  rp_scene_info info = {};
  ASSERT_EQ(rp_scene_stats(scene, &info, sizeof info), RP_OK);
  EXPECT_EQ(info.custom, 3u);
  // The engine moves its third hull aside and says so.
  hulls.shapes[2].center = {10, 0, 10};
  const rp_id moved[1] = {12};
  ASSERT_EQ(rp_scene_update_custom(scene, moved, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  ASSERT_EQ(rp_scene_bounds(scene, 12, lo, hi), RP_OK);
  EXPECT_EQ(lo[0], 9.0f);
  EXPECT_EQ(intersect_one(scene, {10, 0, -5}, {0, 0, 1}).id, 12u);
  ASSERT_EQ(rp_scene_set_enabled(scene, 10, 0), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0, 0, -5}, {0, 0, 1}).id, 11u);
  // Marquee: an orthographic view down -z of x, y in [-2, 2]: the two hulls still there.
  const rp_camera camera = make_camera(glm::lookAt(glm::vec3(0, 0, 30), glm::vec3(0), {0, 1, 0}),
                                       glm::ortho(-2.0f, 2.0f, -2.0f, 2.0f, 0.1f, 100.0f), 100, 100);
  const float rect[4] = {0, 0, 100, 100};
  size_t count = 0;
  rp_id got[4];
  ASSERT_EQ(rp_select_rect(scene, &camera, rect, RP_SELECT_TOUCHING, nullptr, got, 4, &count), RP_OK);
  EXPECT_EQ(std::vector<rp_id>(got, got + count), std::vector<rp_id>{11}) << "10 is disabled, 12 moved out";
  // Without a select callback: never in a marquee.
  Octahedra more;
  more.shapes.push_back({{0, 0, 20}, {1, 1, 1}});
  const rp_id more_id[1] = {20};
  const rp_custom_desc unselectable = {1, more_id, &more, Octahedra::bounds, Octahedra::intersect, nullptr};
  ASSERT_EQ(rp_scene_add_custom(scene, &unselectable), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  ASSERT_EQ(rp_select_rect(scene, &camera, rect, RP_SELECT_TOUCHING, nullptr, got, 4, &count), RP_OK);
  EXPECT_EQ(std::vector<rp_id>(got, got + count), std::vector<rp_id>{11});
  ASSERT_EQ(rp_select_rect(scene, &camera, rect, RP_SELECT_VISIBLE, nullptr, got, 4, &count), RP_OK);
  EXPECT_EQ(std::vector<rp_id>(got, got + count), std::vector<rp_id>{20}) << "VISIBLE picks: it hides 11";
}

namespace {

// An engine whose callback misbehaves on some rays: throws, NaN, out of range, zero normal.
struct Unruly {
  int mode = 0;
  static int bounds(void*, size_t, float lo[3], float hi[3]) {
    for (int k = 0; k < 3; ++k) lo[k] = -1, hi[k] = 1;
    return 1;
  }
  static int intersect(void* user, size_t, const float origin[3], const float*, float tmin, float, float* t,
                       float normal[3]) {
    const int mode = static_cast<Unruly*>(user)->mode;
    normal[0] = 0, normal[1] = 0, normal[2] = -1;
    *t = origin[2] < 0 ? -origin[2] - 1 : tmin;
    if (mode == 1) throw std::runtime_error("engine bug");
    if (mode == 2) *t = NAN;
    if (mode == 3) *t = tmin - 1;
    if (mode == 4) normal[2] = 0;
    if (mode == 5) normal[1] = INFINITY;
    return 1;
  }
};

}  // namespace

TEST(CustomShapes, MisbehavingCallbacksAreMissesAndCounted) {
  Unruly engine;
  const rp_id id = 5;
  const rp_custom_desc desc = {1, &id, &engine, Unruly::bounds, Unruly::intersect, nullptr};
  Context context;
  Scene scene(context);
  ASSERT_EQ(rp_scene_add_custom(scene, &desc), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const CountStats stats(context);
  const rp_hit fine = intersect_one(scene, {0, 0, -5}, {0, 0, 1});
  EXPECT_EQ(fine.id, 5u);
  EXPECT_EQ(fine.distance, 4.0f);
  EXPECT_EQ(stats.now().custom_failures, 0u);
  for (int mode = 1; mode <= 5; ++mode) {
    engine.mode = mode;
    std::vector<rp_ray> rays(1000, rp_ray{{0, 0, -5}, {0, 0, 1}, 0, INFINITY});
    for (size_t i = 0; i < rays.size(); ++i) rays[i].origin[0] = 0.001f * float(i % 900);
    const std::vector<rp_hit> hits = intersect_batch(scene, rays);
    for (const rp_hit& hit : hits) EXPECT_EQ(hit.id, RP_INVALID_ID) << "mode " << mode;
    EXPECT_EQ(stats.now().custom_failures, 1000u * mode) << "mode " << mode;
  }
}

TEST(CustomShapes, BadDescsChangeNothing) {
  Octahedra hulls;
  hulls.shapes.push_back({{0, 0, 0}, {1, 1, 1}});
  hulls.shapes.push_back({{0, 0, 5}, {1, 1, 1}});
  rp_id ids[2] = {1, 2};
  Context context;
  Scene scene(context);
  auto refused = [&](const rp_custom_desc* desc, rp_result expected, const char* words) {
    EXPECT_EQ(rp_scene_add_custom(scene, desc), expected) << words;
    EXPECT_NE(std::string(rp_last_error()).find(words), std::string::npos) << rp_last_error();
  };
  const rp_custom_desc good = {2, ids, &hulls, Octahedra::bounds, Octahedra::intersect, nullptr};
  refused(nullptr, RP_ERROR_INVALID_ARGUMENT, "desc is NULL");
  rp_custom_desc d = good;
  d.bounds = nullptr;
  refused(&d, RP_ERROR_INVALID_ARGUMENT, "desc->bounds is NULL");
  d = good;
  d.intersect = nullptr;
  refused(&d, RP_ERROR_INVALID_ARGUMENT, "desc->intersect is NULL");
  d = good;
  d.ids = nullptr;
  refused(&d, RP_ERROR_INVALID_ARGUMENT, "desc->ids is NULL");
  ids[1] = 1;
  refused(&good, RP_ERROR_INVALID_OPERATION, "desc->ids[1] 1 (0x1) repeats");
  ids[1] = RP_INVALID_ID;
  refused(&good, RP_ERROR_INVALID_OPERATION, "desc->ids[1] is RP_INVALID_ID");
  ids[1] = 2;
  // Bounds callbacks that fail, throw, or give a bad box.
  d = good;
  d.bounds = [](void*, size_t i, float*, float*) { return i == 1 ? 0 : 1; };
  refused(&d, RP_ERROR_INVALID_ARGUMENT, "the bounds callback returned 0 for custom primitive 1");
  d.bounds = [](void*, size_t i, float*, float*) -> int {
    if (i == 1) throw std::bad_alloc();
    return 1;
  };
  refused(&d, RP_ERROR_INVALID_ARGUMENT, "the bounds callback threw for custom primitive 1");
  d.bounds = [](void*, size_t, float lo[3], float hi[3]) {
    for (int k = 0; k < 3; ++k) lo[k] = 1, hi[k] = k == 2 ? NAN : 2;
    return 1;
  };
  refused(&d, RP_ERROR_INVALID_ARGUMENT, "hi[2] nan; bounds must be finite");
  d.bounds = [](void*, size_t, float lo[3], float hi[3]) {
    for (int k = 0; k < 3; ++k) lo[k] = 1, hi[k] = k == 1 ? 0 : 2;
    return 1;
  };
  refused(&d, RP_ERROR_INVALID_ARGUMENT, "lo[1] 1 > hi[1] 0");
  d.bounds = [](void*, size_t, float lo[3], float hi[3]) {
    for (int k = 0; k < 3; ++k) lo[k] = 1, hi[k] = 3e18f;
    return 1;
  };
  refused(&d, RP_ERROR_INVALID_ARGUMENT, "custom primitive 0 reaches 3e+18");
  rp_scene_info info = {};
  ASSERT_EQ(rp_scene_stats(scene, &info, sizeof info), RP_OK);
  EXPECT_EQ(info.custom, 0u);
  EXPECT_EQ(rp_scene_contains(scene, 1), 0);
  ASSERT_EQ(rp_scene_add_custom(scene, &good), RP_OK) << "the ids stayed free";
  // Updates of ids that are not custom primitives, or unknown.
  const rp_sphere ball = {{0, 10, 0}, 1, 3};
  ASSERT_EQ(rp_scene_add_spheres(scene, &ball, 1), RP_OK);
  const rp_id sphere_id[1] = {3}, unknown[1] = {99};
  EXPECT_EQ(rp_scene_update_custom(scene, sphere_id, 1), RP_ERROR_INVALID_OPERATION);
  EXPECT_NE(std::string(rp_last_error()).find("ids[0] 3 (0x3) is not a custom primitive"), std::string::npos)
      << rp_last_error();
  EXPECT_EQ(rp_scene_update_custom(scene, unknown, 1), RP_ERROR_INVALID_OPERATION);
  EXPECT_EQ(rp_scene_update_custom(scene, nullptr, 1), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0, 0, -5}, {0, 0, 1}).id, 1u);
}
