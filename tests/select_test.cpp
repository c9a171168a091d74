// rp_select_rect: hand-worked marquees (objects only their bounds would select, near and far
// planes, instances), then each mode against a brute-force reference in clip space.
#include "reference.hpp"
#include "support.hpp"

#include <glm/gtc/matrix_inverse.hpp>

#include <algorithm>
#include <random>
#include <set>

using namespace rptest;

namespace {

std::vector<rp_id> select(rp_scene scene, const rp_camera& camera, const float rect[4], rp_select_mode mode,
                          const rp_query* query = nullptr) {
  size_t count = 0;
  EXPECT_EQ(rp_select_rect(scene, &camera, rect, mode, query, nullptr, 0, &count), RP_OK) << rp_last_error();
  std::vector<rp_id> ids(count + 1, 777);
  size_t again = 0;
  EXPECT_EQ(rp_select_rect(scene, &camera, rect, mode, query, ids.data(), ids.size(), &again), RP_OK);
  EXPECT_EQ(again, count);
  EXPECT_EQ(ids[count], 777u) << "nothing written past the count";
  ids.resize(count);
  EXPECT_TRUE(std::is_sorted(ids.begin(), ids.end()));
  return ids;
}

}  // namespace

// A camera at the origin looking down -z (60 degrees over 600 px: 519.6 px per unit at distance
// 1), and the marquee from (300, 200) to (500, 400): at distance 10 it spans x and y in
// [-1.9245, 1.9245].
TEST(SelectRect, ExactShapesNotTheirBounds) {
  Context context;
  Scene scene(context);
  const double half = 100.0 / (300.0 / std::tan(glm::radians(30.0)));  // 0.19245 per unit of depth
  // Outside the corner (-x, +y) of the frustum by 1.2 radii diagonally at depth 10: the sphere
  // misses, its bounding box reaches in. An AABB of those bounds is selected.
  const double corner = 10 * half, r = 0.5, away = 1.2 * r / std::sqrt(2.0);
  const float cx = float(-corner - away), cy = float(corner + away);
  const rp_sphere spheres[] = {
      {{cx, cy, -10}, float(r), 1},        // bounds only
      {{0, 0, -10}, 0.5f, 2},              // inside
      {{float(corner), 0, -10}, 0.5f, 3},  // straddles the right side
      {{0, 0, 5}, 1, 4},                   // behind the camera
      {{0, 0, -1200}, 1, 5},               // beyond the far plane (1000)
      {{0, 0, -0.05f}, 0.01f, 6},          // before the near plane (0.1)
  };
  const rp_aabb bounds = {{cx - float(r), cy - float(r), -10.5f}, {cx + float(r), cy + float(r), -9.5f}, 7};
  // A triangle outside the corner whose edge runs round it 0.18 away: its bounds hold the corner.
  const float tx = float(-corner), ty = float(corner);
  const float tri[9] = {tx + 0.05f, ty + 0.3f, -10, tx - 0.3f, ty - 0.05f, -10, tx - 0.3f, ty + 0.3f, -10};
  const uint32_t indices[3] = {0, 1, 2};
  const rp_mesh triangle = {tri, 3, 0, indices, 1, 8, nullptr, 0};
  const rp_aabb triangle_bounds = {{tx - 0.3f, ty - 0.05f, -10}, {tx + 0.05f, ty + 0.3f, -10}, 9};
  ASSERT_EQ(rp_scene_add_spheres(scene, spheres, 6), RP_OK);
  ASSERT_EQ(rp_scene_add_aabbs(scene, &bounds, 1), RP_OK);
  ASSERT_EQ(rp_scene_add_mesh(scene, &triangle), RP_OK);
  ASSERT_EQ(rp_scene_add_aabbs(scene, &triangle_bounds, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_camera camera = look_at_camera({0, 0, 0}, {0, 0, -1});
  const float rect[4] = {500, 400, 300, 200};  // any corner order
  EXPECT_EQ(select(scene, camera, rect, RP_SELECT_TOUCHING), (std::vector<rp_id>{2, 3, 7, 9}));
  EXPECT_EQ(select(scene, camera, rect, RP_SELECT_ENCLOSED), (std::vector<rp_id>{2}));
  // Box 7 (nearer, at depth 9.5) hides the corner where box 9 is.
  EXPECT_EQ(select(scene, camera, rect, RP_SELECT_VISIBLE), (std::vector<rp_id>{2, 3, 7}));
  // One corner of the triangle moved 0.1 inside: now it touches.
  const float tri2[9] = {tx + 0.1f, ty - 0.1f, -10, tx - 0.3f, ty - 0.05f, -10, tx - 0.3f, ty + 0.3f, -10};
  const rp_mesh triangle2 = {tri2, 3, 0, indices, 1, 10, nullptr, 0};
  ASSERT_EQ(rp_scene_add_mesh(scene, &triangle2), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(select(scene, camera, rect, RP_SELECT_TOUCHING), (std::vector<rp_id>{2, 3, 7, 9, 10}));
  // Mask, ignore and enabled.
  rp_query query{};
  const rp_id ignored = 3;
  query.ignore = &ignored;
  query.ignore_count = 1;
  ASSERT_EQ(rp_scene_set_mask(scene, 9, 2), RP_OK);
  ASSERT_EQ(rp_scene_set_enabled(scene, 10, 0), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  query.mask = 1;
  EXPECT_EQ(select(scene, camera, rect, RP_SELECT_TOUCHING, &query), (std::vector<rp_id>{2, 7}));
  EXPECT_EQ(select(scene, camera, rect, RP_SELECT_VISIBLE, &query), (std::vector<rp_id>{2, 7}));
  // Only ids: a capacity smaller than the count.
  rp_id first[2] = {0, 0};
  size_t count = 0;
  ASSERT_EQ(rp_select_rect(scene, &camera, rect, RP_SELECT_TOUCHING, nullptr, first, 1, &count), RP_OK);
  EXPECT_EQ(count, 4u);
  EXPECT_EQ(first[0], 2u);
  EXPECT_EQ(first[1], 0u);
  // A rectangle of zero width selects nothing.
  const float line[4] = {400, 200, 400, 400};
  EXPECT_TRUE(select(scene, camera, line, RP_SELECT_TOUCHING).empty());
}

TEST(SelectRect, BoxesAndFrustumsInsideOneAnother) {
  Context context;
  Scene scene(context);
  const rp_aabb room = {{-50, -50, -50}, {50, 50, 50}, 1};  // the whole frustum piece is inside it
  const rp_obb tilted = {{0, 0, -20}, {3, 0.1f, 3}, {0.3826834f, 0, 0, 0.9238795f}, 2};
  ASSERT_EQ(rp_scene_add_aabbs(scene, &room, 1), RP_OK);
  ASSERT_EQ(rp_scene_add_obbs(scene, &tilted, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_camera camera = make_camera(glm::lookAt(glm::vec3(0), glm::vec3(0, 0, -1), glm::vec3(0, 1, 0)),
                                       glm::perspective(glm::radians(60.0f), 800.0f / 600, 0.1f, 30.0f), 800, 600);
  const float rect[4] = {390, 290, 410, 310};
  EXPECT_EQ(select(scene, camera, rect, RP_SELECT_TOUCHING), (std::vector<rp_id>{1, 2}));
  EXPECT_TRUE(select(scene, camera, rect, RP_SELECT_ENCLOSED).empty());
  const float wide[4] = {0, 0, 800, 600};
  EXPECT_EQ(select(scene, camera, wide, RP_SELECT_ENCLOSED), (std::vector<rp_id>{2}));
}

TEST(SelectRect, InstancesThroughTheirTransforms) {
  Context context;
  Scene scene(context);
  Prototype prototype(context);
  commit_sphere_prototype(prototype);
  // A unit ball stretched 4x along x into an ellipsoid, centred 7.5 right of the axis at depth
  // 20: it reaches x = 3.5, into the frustum (|x| <= 3.849); unstretched it would not.
  const glm::mat4 stretched = glm::scale(glm::translate(glm::mat4(1), {7.5f, 0, -20}), {4, 1, 1});
  const glm::mat4 plain = glm::translate(glm::mat4(1), {0, 5.5f, -20});
  ASSERT_EQ(rp_scene_add_instance(scene, prototype, floats(stretched).data(), 1), RP_OK);
  ASSERT_EQ(rp_scene_add_instance(scene, prototype, floats(plain).data(), 2), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_camera camera = look_at_camera({0, 0, 0}, {0, 0, -1});
  const float rect[4] = {300, 200, 500, 400};
  EXPECT_EQ(select(scene, camera, rect, RP_SELECT_TOUCHING), (std::vector<rp_id>{1}));
  const float wide[4] = {0, 0, 800, 600};
  EXPECT_EQ(select(scene, camera, wide, RP_SELECT_ENCLOSED), (std::vector<rp_id>{1, 2}));
  ASSERT_EQ(rp_scene_set_transform(scene, 1, floats(glm::translate(stretched, {0.2f, 0, 0})).data()), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_TRUE(select(scene, camera, rect, RP_SELECT_TOUCHING).empty()) << "moved out by 0.8";
}

namespace {

// The reference works in clip space, the camera's own terms: a point is inside when its clip
// coordinates satisfy the rectangle's and the depth range's half-spaces (and w > 0 for a
// perspective camera); a polygon touches when homogeneous clipping leaves some of it.
struct ClipReference {
  glm::dmat4 world_to_clip;
  std::vector<glm::dvec4> planes;  // inside: dot(plane, clip) >= 0

  ClipReference(const CameraCase& c, const double rect[4], double grow) {
    world_to_clip = glm::dmat4(glm::make_mat4(c.camera.projection)) * glm::dmat4(glm::make_mat4(c.camera.view));
    const float* vp = c.camera.viewport;
    auto ndc_x = [&](double x) { return 2 * (x - vp[0]) / vp[2] - 1; };
    auto ndc_y = [&](double y) {
      const double v = 2 * (y - vp[1]) / vp[3] - 1;
      return c.camera.flags & RP_CAMERA_Y_UP ? v : -v;
    };
    const double xa = ndc_x(std::min(rect[0], rect[2]) - grow), xb = ndc_x(std::max(rect[0], rect[2]) + grow);
    const double ya = ndc_y(std::min(rect[1], rect[3]) - grow), yb = ndc_y(std::max(rect[1], rect[3]) + grow);
    const double x0 = std::min(xa, xb), x1 = std::max(xa, xb), y0 = std::min(ya, yb), y1 = std::max(ya, yb);
    planes = {{1, 0, 0, -x0}, {-1, 0, 0, x1}, {0, 1, 0, -y0}, {0, -1, 0, y1}};
    const double lo = std::min(c.near_depth, c.far_depth), hi = std::max(c.near_depth, c.far_depth);
    planes.push_back({0, 0, 1, -lo});
    if (!c.infinite) planes.push_back({0, 0, -1, hi});
    planes.push_back({0, 0, 0, 1});  // w >= 0: in front of a perspective camera (w = 1 for ortho)
  }
  glm::dvec4 clip(const dvec3& p) const { return world_to_clip * glm::dvec4(p, 1); }
  bool inside(const dvec3& p) const {
    const glm::dvec4 h = clip(p);
    for (const glm::dvec4& plane : planes)
      if (glm::dot(plane, h) < 0) return false;
    return h.w > 0;
  }
  bool polygon_touches(const std::vector<dvec3>& points) const {
    std::vector<glm::dvec4> poly;
    for (const dvec3& p : points) poly.push_back(clip(p));
    for (const glm::dvec4& plane : planes) {
      std::vector<glm::dvec4> next;
      for (size_t k = 0; k < poly.size(); ++k) {
        const glm::dvec4 &a = poly[k], &b = poly[(k + 1) % poly.size()];
        const double ha = glm::dot(plane, a), hb = glm::dot(plane, b);
        if (ha >= 0) next.push_back(a);
        if ((ha >= 0) != (hb >= 0)) next.push_back(a + (ha / (ha - hb)) * (b - a));
      }
      poly.swap(next);
      if (poly.empty()) return false;
    }
    return true;
  }
};

// An object as the reference sees it: triangles (the polyhedron of a sphere, inscribed or
// circumscribed) and whether it is solid (then the frustum may lie wholly inside it).
struct Solid {
  std::vector<dvec3> vertices;
  std::vector<std::array<int, 3>> triangles;
  bool solid = false;
  dvec3 inner_point{0};  // for solids: a point to test whether a frustum point is inside
};

Solid ball(const glm::dmat4& m, double r, bool outer) {
  const int slices = 48, stacks = 24;
  Solid s;
  s.solid = true;
  std::vector<dvec3> unit;
  unit.push_back({0, 0, 1});
  for (int j = 1; j < stacks; ++j)
    for (int i = 0; i < slices; ++i) {
      const double th = M_PI * j / stacks, ph = 2 * M_PI * i / slices;
      unit.push_back({std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)});
    }
  unit.push_back({0, 0, -1});
  const int last = static_cast<int>(unit.size()) - 1;
  for (int i = 0; i < slices; ++i) {
    const int n = (i + 1) % slices;
    s.triangles.push_back({0, 1 + i, 1 + n});
    s.triangles.push_back({last, 1 + (stacks - 2) * slices + n, 1 + (stacks - 2) * slices + i});
    for (int j = 0; j + 1 < stacks - 1; ++j)
      s.triangles.push_back({1 + j * slices + i, 1 + (j + 1) * slices + i, 1 + (j + 1) * slices + n}),
          s.triangles.push_back({1 + j * slices + i, 1 + (j + 1) * slices + n, 1 + j * slices + n});
  }
  double scale = 1;
  if (outer) {  // every face plane pushed out to at least the radius
    double nearest = 1;
    for (const auto& t : s.triangles) {
      const dvec3 n = glm::normalize(glm::cross(unit[t[1]] - unit[t[0]], unit[t[2]] - unit[t[0]]));
      nearest = std::min(nearest, std::fabs(glm::dot(n, unit[t[0]])));
    }
    scale = 1 / nearest * (1 + 1e-9);
  }
  for (const dvec3& u : unit) s.vertices.push_back(dvec3(m * glm::dvec4(u * r * scale, 1)));
  s.inner_point = dvec3(m * glm::dvec4(0, 0, 0, 1));
  return s;
}

Solid box(const glm::dmat4& m, const dvec3& lo, const dvec3& hi) {
  Solid s;
  s.solid = true;
  for (int i = 0; i < 8; ++i)
    s.vertices.push_back(dvec3(m * glm::dvec4(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z, 1)));
  const int faces[6][4] = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};
  for (const auto& f : faces) s.triangles.push_back({f[0], f[1], f[2]}), s.triangles.push_back({f[0], f[2], f[3]});
  s.inner_point = dvec3(m * glm::dvec4((lo + hi) * 0.5, 1));
  return s;
}

// The prism of a cylinder (or cone frustum) of axis a-b: its n-gons inscribed in the discs of
// radius ra at a and rb at b, or circumscribed.
Solid prism(const dvec3& a, const dvec3& b, double ra, double rb, bool outer) {
  const int n = 48;
  const dvec3 u = glm::normalize(b - a);
  const dvec3 e1 = glm::normalize(glm::cross(u, std::fabs(u.x) < 0.6 ? dvec3(1, 0, 0) : dvec3(0, 1, 0)));
  const dvec3 e2 = glm::cross(u, e1);
  const double grow = outer ? 1 / std::cos(M_PI / n) * (1 + 1e-9) : 1;
  Solid s;
  s.solid = true;
  for (int end = 0; end < 2; ++end)
    for (int i = 0; i < n; ++i) {
      const double ph = 2 * M_PI * i / n;
      s.vertices.push_back((end ? b : a) + (end ? rb : ra) * grow * (std::cos(ph) * e1 + std::sin(ph) * e2));
    }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    s.triangles.push_back({i, j, n + j}), s.triangles.push_back({i, n + j, n + i});
    if (i >= 2) s.triangles.push_back({0, i - 1, i}), s.triangles.push_back({n, n + i, n + i - 1});
  }
  s.inner_point = 0.5 * (a + b);
  return s;
}

struct Verdict {
  bool touching, enclosed;
};

// Whether the reference's frustum touches or encloses the solid; `frustum_point` is a point of
// the frustum, for a solid that may hold it whole.
Verdict judge_solid(const ClipReference& ref, const Solid& s, const dvec3& frustum_point,
                    const std::function<bool(const dvec3&)>& in_solid) {
  Verdict v{false, true};
  for (const dvec3& p : s.vertices) v.enclosed &= ref.inside(p);
  // All of the solid is in its vertices' hull: wholly beyond one plane, it touches nothing.
  for (const glm::dvec4& plane : ref.planes) {
    bool beyond = true;
    for (size_t k = 0; k < s.vertices.size() && beyond; ++k) beyond = glm::dot(plane, ref.clip(s.vertices[k])) < 0;
    if (beyond) return Verdict{false, false};
  }
  for (const auto& t : s.triangles)
    if (ref.polygon_touches({s.vertices[t[0]], s.vertices[t[1]], s.vertices[t[2]]})) {
      v.touching = true;
      break;
    }
  if (!v.touching && s.solid && in_solid(frustum_point)) v.touching = true;
  return v;
}

}  // namespace

// Each mode against the clip-space reference, on random scenes (with instances under random
// non-uniform scales and rotations) and random cameras of every kind. An object counts only
// where the reference decides it: the same verdict for the rectangle grown and shrunk by 0.01 px,
// and for a sphere's inscribed and circumscribed polyhedra.
TEST(SelectRect, EachModeAgreesWithTheClipSpaceReference) {
  std::mt19937_64 rng(1306);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  size_t decided[2] = {0, 0}, selected[2] = {0, 0}, undecided = 0, visible_checked = 0, visible_found = 0;
  for (int s = 0; s < 2; ++s) {
    Context context;
    Scene scene(context);
    Scenery scenery = random_scenery(rng);
    add_swept_shapes(rng, scenery);
    add_tapered_shapes(rng, scenery);
    add_scenery(scenery, scene.handle);
    // Instances of a prototype made of one sphere, one box and a triangle soup.
    Prototype prototype(context);
    const rp_sphere ball_part = {{1, 0, 0}, 1.5f, 0};
    const rp_aabb box_part = {{-2, -1, -1}, {0, 1, 2}, 0};
    const float tri[9] = {0, 2, 0, 2, 3, 0, 0, 3, 1};
    const uint32_t tri_indices[3] = {0, 1, 2};
    const rp_mesh tri_part = {tri, 3, 0, tri_indices, 1, 0, nullptr, 0};
    ASSERT_EQ(rp_prototype_add_spheres(prototype, &ball_part, 1), RP_OK);
    ASSERT_EQ(rp_prototype_add_aabbs(prototype, &box_part, 1), RP_OK);
    ASSERT_EQ(rp_prototype_add_mesh(prototype, &tri_part), RP_OK);
    ASSERT_EQ(rp_prototype_commit(prototype), RP_OK);
    std::vector<glm::mat4> placed;
    for (int i = 0; i < 30; ++i) {
      glm::mat4 m =
          glm::translate(glm::mat4(1), glm::vec3(unit(rng) * 80 - 40, unit(rng) * 80 - 40, unit(rng) * 80 - 40));
      m = glm::rotate(m, float(unit(rng) * 6.28), glm::normalize(glm::vec3(unit(rng), unit(rng), unit(rng)) + 0.1f));
      m = glm::scale(
          m, glm::vec3(0.5 + 2 * unit(rng), 0.5 + 2 * unit(rng), (i % 4 == 0 ? -1 : 1) * (0.5 + 2 * unit(rng))));
      placed.push_back(m);
      ASSERT_EQ(rp_scene_add_instance(scene, prototype, floats(m).data(), 1000 + i), RP_OK);
    }
    ASSERT_EQ(rp_scene_commit(scene), RP_OK);
    const Reference reference(scenery);
    for (int kind = 0; kind < kCameraKinds; ++kind) {
      const CameraCase camera = random_camera(rng, kind);
      const float* vp = camera.camera.viewport;
      float rect[4];
      for (int k = 0; k < 4; ++k) rect[k] = float(vp[k % 2] + (0.1 + 0.8 * unit(rng)) * vp[2 + k % 2]);
      const double r[4] = {rect[0], rect[1], rect[2], rect[3]};
      const ClipReference shrunk(camera, r, -0.01), grown(camera, r, 0.01);
      // A point of the frustum: the rectangle's centre, halfway into the depth range.
      dvec3 o, d;
      double tmax;
      reference_camera_ray(camera, 0.5 * (r[0] + r[2]), 0.5 * (r[1] + r[3]), o, d, tmax);
      const dvec3 frustum_point = o + d * std::min(tmax * 0.5, 50.0);
      std::set<rp_id> expect[2], allow[2];  // allow: decided or not, the object may be selected
      auto consider = [&](rp_id id, const std::vector<Solid>& inner, const std::vector<Solid>& outer,
                          const std::function<bool(const dvec3&)>& in_solid) {
        bool touch_lo = false, touch_hi = false, enc_lo = !inner.empty(), enc_hi = !inner.empty();
        for (const Solid& part : inner) {
          const Verdict a = judge_solid(shrunk, part, frustum_point, in_solid);
          touch_lo |= a.touching;
        }
        for (const Solid& part : outer) {
          const Verdict b = judge_solid(grown, part, frustum_point, in_solid);
          touch_hi |= b.touching;
          enc_lo &= judge_solid(shrunk, part, frustum_point, in_solid).enclosed;
        }
        for (const Solid& part : inner) enc_hi &= judge_solid(grown, part, frustum_point, in_solid).enclosed;
        const bool lo[2] = {touch_lo, enc_lo}, hi[2] = {touch_hi, enc_hi};
        for (int m = 0; m < 2; ++m) {
          if (lo[m] == hi[m]) {
            ++decided[m];
            if (lo[m]) expect[m].insert(id);
          } else {
            ++undecided;
          }
          if (hi[m]) allow[m].insert(id);
        }
      };
      const glm::dmat4 identity(1.0);
      for (const rp_sphere& sp : scenery.spheres) {
        const glm::dmat4 at = glm::translate(identity, dvec3(sp.center[0], sp.center[1], sp.center[2]));
        const dvec3 c(sp.center[0], sp.center[1], sp.center[2]);
        consider(sp.id, {ball(at, sp.radius, false)}, {ball(at, sp.radius, true)},
                 [&](const dvec3& p) { return glm::length(p - c) <= sp.radius; });
      }
      for (const rp_aabb& b : scenery.aabbs) {
        const dvec3 lo(b.min[0], b.min[1], b.min[2]), hi(b.max[0], b.max[1], b.max[2]);
        const Solid solid = box(identity, lo, hi);
        consider(b.id, {solid}, {solid}, [&](const dvec3& p) {
          return glm::all(glm::greaterThanEqual(p, lo)) && glm::all(glm::lessThanEqual(p, hi));
        });
      }
      for (size_t i = 0; i < scenery.obbs.size(); ++i) {
        const rp_obb& b = scenery.obbs[i];
        glm::dmat4 m(scenery.obb_axes[i]);
        m[3] = glm::dvec4(b.center[0], b.center[1], b.center[2], 1);
        const dvec3 h(b.half_extents[0], b.half_extents[1], b.half_extents[2]);
        const Solid solid = box(m, -h, h);
        const glm::dmat4 inverse = glm::inverse(m);
        consider(b.id, {solid}, {solid}, [&](const dvec3& p) {
          const dvec3 l(inverse * glm::dvec4(p, 1));
          return glm::all(glm::lessThanEqual(glm::abs(l), h));
        });
      }
      // Capsules: two balls and a prism; cylinders: a prism, each inscribed and circumscribed.
      for (const rp_capsule& c : scenery.capsules) {
        const dvec3 a(c.a[0], c.a[1], c.a[2]), b(c.b[0], c.b[1], c.b[2]);
        auto parts = [&](bool outer) {
          std::vector<Solid> solids = {ball(glm::translate(identity, a), c.radius, outer),
                                       ball(glm::translate(identity, b), c.radius, outer)};
          if (a != b) solids.push_back(prism(a, b, c.radius, c.radius, outer));
          return solids;
        };
        consider(c.id, parts(false), parts(true), [&](const dvec3& p) {
          const dvec3 ab = b - a;
          const double length2 = glm::dot(ab, ab);
          const double y = length2 > 0 ? std::clamp(glm::dot(p - a, ab) / length2, 0.0, 1.0) : 0.0;
          return glm::length(p - (a + y * ab)) <= c.radius;
        });
      }
      for (const rp_cylinder& c : scenery.cylinders) {
        const dvec3 a(c.a[0], c.a[1], c.a[2]), b(c.b[0], c.b[1], c.b[2]);
        consider(c.id, {prism(a, b, c.radius, c.radius, false)}, {prism(a, b, c.radius, c.radius, true)},
                 [&](const dvec3& p) {
                   const dvec3 ab = b - a;
                   const double y = glm::dot(p - a, ab) / glm::dot(ab, ab);
                   return y >= 0 && y <= 1 && glm::length(p - (a + y * ab)) <= c.radius;
                 });
      }
      // Tapered capsules: two balls and the prism between the tangent cone's circles of contact;
      // tapered cylinders: a prism; inscribed and circumscribed.
      for (const rp_tapered_capsule& c : scenery.tapered_capsules) {
        const dvec3 a(c.a[0], c.a[1], c.a[2]), b(c.b[0], c.b[1], c.b[2]);
        const double length = glm::length(b - a), sine = length > 0 ? (c.radius_a - c.radius_b) / length : 2.0;
        auto parts = [&](bool outer) {
          std::vector<Solid> solids = {ball(glm::translate(identity, a), c.radius_a, outer),
                                       ball(glm::translate(identity, b), c.radius_b, outer)};
          if (std::fabs(sine) < 1) {
            const dvec3 u = (b - a) / length;
            const double cosine = std::sqrt(1 - sine * sine);
            solids.push_back(prism(a + c.radius_a * sine * u, b + c.radius_b * sine * u, c.radius_a * cosine,
                                   c.radius_b * cosine, outer));
          }
          return solids;
        };
        consider(c.id, parts(false), parts(true),
                 [&](const dvec3& p) { return outside_tapered_capsule(p, a, b, c.radius_a, c.radius_b) <= 0; });
      }
      for (const rp_tapered_cylinder& c : scenery.tapered_cylinders) {
        const dvec3 a(c.a[0], c.a[1], c.a[2]), b(c.b[0], c.b[1], c.b[2]);
        consider(c.id, {prism(a, b, c.radius_a, c.radius_b, false)}, {prism(a, b, c.radius_a, c.radius_b, true)},
                 [&](const dvec3& p) { return outside_tapered_cylinder(p, a, b, c.radius_a, c.radius_b) <= 0; });
      }
      for (const Scenery::Mesh& mesh : scenery.meshes) {
        Solid soup;
        for (size_t v = 0; v * 3 < mesh.vertices.size(); ++v)
          soup.vertices.push_back(dvec3(mesh.vertices[3 * v], mesh.vertices[3 * v + 1], mesh.vertices[3 * v + 2]));
        for (size_t t = 0; t * 3 < mesh.indices.size(); ++t)
          soup.triangles.push_back(
              {int(mesh.indices[3 * t]), int(mesh.indices[3 * t + 1]), int(mesh.indices[3 * t + 2])});
        consider(mesh.id, {soup}, {soup}, [](const dvec3&) { return false; });
      }
      for (size_t i = 0; i < placed.size(); ++i) {
        const glm::dmat4 m(placed[i]);
        const glm::dmat4 inverse = glm::inverse(m);
        Solid soup;
        for (int k = 0; k < 3; ++k)
          soup.vertices.push_back(dvec3(m * glm::dvec4(tri[3 * k], tri[3 * k + 1], tri[3 * k + 2], 1)));
        soup.triangles.push_back({0, 1, 2});
        const glm::dmat4 ball_at = m * glm::translate(identity, dvec3(1, 0, 0));
        const Solid part_box = box(m, dvec3(-2, -1, -1), dvec3(0, 1, 2));
        auto in_parts = [&](const dvec3& p) {
          const dvec3 l(inverse * glm::dvec4(p, 1));
          return glm::length(l - dvec3(1, 0, 0)) <= 1.5 ||
                 (l.x >= -2 && l.x <= 0 && l.y >= -1 && l.y <= 1 && l.z >= -1 && l.z <= 2);
        };
        consider(1000 + i, {ball(ball_at, 1.5, false), part_box, soup}, {ball(ball_at, 1.5, true), part_box, soup},
                 in_parts);
      }
      const rp_select_mode modes[2] = {RP_SELECT_TOUCHING, RP_SELECT_ENCLOSED};
      for (int m = 0; m < 2; ++m) {
        const std::vector<rp_id> got = select(scene, camera.camera, rect, modes[m]);
        selected[m] += got.size();
        for (rp_id id : expect[m])
          EXPECT_TRUE(std::binary_search(got.begin(), got.end(), id))
              << camera.name << (m ? " ENCLOSED" : " TOUCHING") << ": id " << id << " is not selected";
        for (rp_id id : got)
          EXPECT_TRUE(allow[m].count(id)) << camera.name << (m ? " ENCLOSED" : " TOUCHING") << ": id " << id
                                          << " is selected but the reference has it outside";
      }
      // VISIBLE: the reference's nearest object at every pixel centre where it is definite and
      // not a near-tie is selected; everything selected is the nearest somewhere, or near it.
      const std::vector<rp_id> visible = select(scene, camera.camera, rect, RP_SELECT_VISIBLE);
      const std::vector<rp_id> touching = select(scene, camera.camera, rect, RP_SELECT_TOUCHING);
      for (rp_id id : visible)
        EXPECT_TRUE(std::binary_search(touching.begin(), touching.end(), id))
            << camera.name << ": visible id " << id << " does not touch the rectangle";
      std::vector<float> centres;
      const double x0 = std::min(r[0], r[2]), x1 = std::max(r[0], r[2]), y0 = std::min(r[1], r[3]),
                   y1 = std::max(r[1], r[3]);
      for (double j = std::ceil(y0 - 0.5); j + 0.5 <= y1; j += 1)
        for (double i = std::ceil(x0 - 0.5); i + 0.5 <= x1; i += 1)
          centres.insert(centres.end(), {float(i + 0.5), float(j + 0.5)});
      const std::vector<rp_hit> picks = pick_batch(scene, camera.camera, centres);
      std::set<rp_id> from_picks;
      for (const rp_hit& h : picks)
        if (h.id != RP_INVALID_ID) from_picks.insert(h.id);
      EXPECT_EQ(std::vector<rp_id>(from_picks.begin(), from_picks.end()), visible) << camera.name;
      // The world objects seen at a sample of the centres, by the reference.
      for (size_t k = 0; k < picks.size(); k += 37) {
        reference_camera_ray(camera, centres[2 * k], centres[2 * k + 1], o, d, tmax);
        const std::vector<Candidate> candidates = reference.trace(o, d, 0, tmax);
        const Candidate* nearest = nullptr;
        bool clear = true;
        for (const Candidate& cand : candidates) clear &= !cand.ambiguous;
        for (const Candidate& cand : candidates)
          if (!nearest || cand.t < nearest->t) nearest = &cand;
        // Only where no instance is in front (the reference has none) and nothing is a graze.
        if (!nearest || !clear || picks[k].id >= 1000) continue;
        ++visible_checked;
        const bool found = std::binary_search(visible.begin(), visible.end(), nearest->id);
        visible_found += found;
        EXPECT_TRUE(found) << camera.name << ": id " << nearest->id << " is nearest at a pixel centre";
      }
    }
  }
  std::printf(
      "[ select_rect ] TOUCHING: %zu objects decided by the reference, %zu selected; ENCLOSED: %zu decided, "
      "%zu selected; %zu undecided (on an edge); VISIBLE: %zu reference pixels, %zu of their objects found\n",
      decided[0], selected[0], decided[1], selected[1], undecided, visible_checked, visible_found);
  EXPECT_GT(selected[0], 100u);
  EXPECT_GT(selected[1], 20u);
}

// A rectangle far larger than the viewport: up to 1,048,576 viewports beyond it, it selects what
// it covers, as a rectangle just round the viewport does; farther, or with a corner ray out of
// range, it is refused, never answered with nothing.
TEST(SelectRect, HugeRectanglesSelectWhatTheyCoverOrAreRefused) {
  Context context;
  Scene scene(context);
  const rp_sphere spheres[] = {{{0, 0, -10}, 1, 1}, {{3, 0, -10}, 1, 2}};
  ASSERT_EQ(rp_scene_add_spheres(scene, spheres, 2), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_camera perspective = look_at_camera({0, 0, 0}, {0, 0, -1}, 64, 64);
  const rp_camera orthographic = make_camera(glm::lookAt(glm::vec3(0), glm::vec3(0, 0, -1), glm::vec3(0, 1, 0)),
                                             glm::ortho(-8.0f, 8.0f, -8.0f, 8.0f, 0.1f, 100.0f), 64, 64);
  const std::vector<rp_id> both = {1, 2};
  for (const rp_camera* camera : {&perspective, &orthographic}) {
    SCOPED_TRACE(camera == &perspective ? "perspective" : "orthographic");
    for (float reach : {100.0f, 64.0f * 1e5f, 64.0f * 1048576.0f}) {
      const float rect[4] = {-reach, -reach, 64 + reach, 64 + reach};
      for (rp_select_mode mode : {RP_SELECT_TOUCHING, RP_SELECT_ENCLOSED})
        EXPECT_EQ(select(scene, *camera, rect, mode), both) << "reach " << reach << ", mode " << mode;
    }
    for (float reach : {64.0f * 1048577.0f, 1e20f, 3e38f}) {
      const float rect[4] = {-reach, -reach, 64 + reach, 64 + reach};
      size_t count = 99;
      EXPECT_EQ(rp_select_rect(scene, camera, rect, RP_SELECT_TOUCHING, nullptr, nullptr, 0, &count),
                RP_ERROR_INVALID_ARGUMENT)
          << "reach " << reach;
      EXPECT_NE(std::string(rp_last_error()).find("viewport widths or heights beyond the viewport"), std::string::npos)
          << rp_last_error();
      EXPECT_EQ(count, 99u);
    }
  }
}

namespace {

// The set of ids rp_pick_grid_ids gives at the rectangle's pixel centres (what VISIBLE must be).
std::vector<rp_id> grid_set(rp_scene scene, const rp_camera& camera, int32_t x, int32_t y, uint32_t columns,
                            uint32_t rows, const rp_query* query) {
  std::vector<rp_id> ids(size_t(columns) * rows);
  EXPECT_EQ(rp_pick_grid_ids(scene, &camera, x, y, columns, rows, ids.data(), query), RP_OK) << rp_last_error();
  std::set<rp_id> set(ids.begin(), ids.end());
  set.erase(RP_INVALID_ID);
  return std::vector<rp_id>(set.begin(), set.end());
}

}  // namespace

// VISIBLE skips the blocks of the screen whose objects are all found already, and traces one-
// object blocks only until they show it: on scenes of few objects per pixel (a ground mesh, a few
// hundred instances of a bumpy tile, spheres and boxes, a mirrored instance) it must still be
// exactly the set of ids at the pixel centres, through every camera kind, every option that
// changes what a pixel sees, and rectangles that end mid-block or reach past the viewport.
TEST(SelectRect, VisibleSkipsWhatItHasSeenAndStaysExact) {
  std::mt19937_64 rng(2712);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  Context context;
  Scene scene(context);
  Prototype tile(context);
  std::vector<float> vertices;
  std::vector<uint32_t> indices;
  const int n = 12;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) vertices.insert(vertices.end(), {float(i) / n * 4 - 2, unit(rng) * 0.6f, float(j) / n * 4 - 2});
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const uint32_t a = uint32_t(j * (n + 1) + i), b = a + 1, c = a + uint32_t(n + 1), d = c + 1;
      indices.insert(indices.end(), {a, c, b, b, c, d});
    }
  const rp_mesh tile_mesh = {vertices.data(), vertices.size() / 3, 0, indices.data(), indices.size() / 3, 0, nullptr, 0};
  ASSERT_EQ(rp_prototype_add_mesh(tile, &tile_mesh), RP_OK);
  ASSERT_EQ(rp_prototype_commit(tile), RP_OK);
  for (int i = 0; i < 400; ++i) {
    glm::mat4 m = glm::translate(glm::mat4(1), glm::vec3(unit(rng) * 60 - 30, unit(rng) * 30 - 15, -20 - unit(rng) * 60));
    m = glm::rotate(m, unit(rng) * 6.28f, glm::normalize(glm::vec3(unit(rng), unit(rng), unit(rng)) + 0.1f));
    if (i % 7 == 0) m = glm::scale(m, glm::vec3(1, 1, -1));  // mirrored
    ASSERT_EQ(rp_scene_add_instance(scene, tile, floats(m).data(), 1000 + rp_id(i)), RP_OK);
  }
  const float ground[] = {-200, -20, 50, 200, -20, 50, -200, -20, -300, 200, -20, -300};
  const uint32_t ground_indices[] = {0, 1, 2, 1, 3, 2};
  const rp_mesh ground_mesh = {ground, 4, 0, ground_indices, 2, 5, nullptr, 0};
  ASSERT_EQ(rp_scene_add_mesh(scene, &ground_mesh), RP_OK);
  std::vector<rp_sphere> spheres;
  for (int i = 0; i < 300; ++i)
    spheres.push_back(rp_sphere{{unit(rng) * 60 - 30, unit(rng) * 30 - 15, -20 - unit(rng) * 60}, 0.05f + unit(rng), 3000 + rp_id(i)});
  ASSERT_EQ(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), RP_OK);
  ASSERT_EQ(rp_scene_set_mask(scene, 3000, 2), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);

  const glm::mat4 view = glm::lookAt(glm::vec3(3, 4, 15), glm::vec3(0, -2, -40), glm::vec3(0, 1, 0));
  const float w = 640, h = 480;
  std::vector<std::pair<const char*, rp_camera>> cameras = {
      {"perspective", make_camera(view, glm::perspective(glm::radians(60.0f), w / h, 0.5f, 500.0f), w, h)},
      {"orthographic", make_camera(view, glm::ortho(-40.0f, 40.0f, -30.0f, 30.0f, 0.5f, 500.0f), w, h)},
      {"narrow", make_camera(view, glm::perspective(glm::radians(8.0f), w / h, 1.0f, 500.0f), w, h)}};
  rp_camera reversed = make_camera(view, glm::perspectiveRH_ZO(glm::radians(70.0f), w / h, 500.0f, 0.5f), w, h);
  reversed.flags = RP_CAMERA_DEPTH_ZERO_TO_ONE | RP_CAMERA_Y_UP;
  cameras.push_back({"reversed-Z, y up", reversed});
  rp_query masked = {};
  masked.mask = ~2u;  // the one sphere on layer 2 is left out
  rp_query culled = {};
  culled.flags = RP_QUERY_CULL_BACK_FACES;
  culled.max_distance = 60.0f;
  const rp_id ignored[] = {5, 1003, 1004};
  rp_query ignoring = {};
  ignoring.ignore = ignored;
  ignoring.ignore_count = 3;
  const std::pair<const char*, const rp_query*> queries[] = {
      {"defaults", nullptr}, {"mask", &masked}, {"culling and a limit", &culled}, {"ignore list", &ignoring}};
  struct R {
    float x0, y0, x1, y1;
  };
  const R rects[] = {{0, 0, 640, 480}, {-30.2f, 13.7f, 333.3f, 470.1f}, {100, 100, 101, 400}, {600, -50, 700, 40}};
  size_t compared = 0, nonempty = 0;
  for (const auto& [camera_name, camera] : cameras)
    for (const auto& [query_name, query] : queries)
      for (const R& r : rects) {
        const float rect[4] = {r.x0, r.y0, r.x1, r.y1};
        const int32_t i0 = int32_t(std::ceil(r.x0 - 0.5f)), i1 = int32_t(std::floor(r.x1 - 0.5f));
        const int32_t j0 = int32_t(std::ceil(r.y0 - 0.5f)), j1 = int32_t(std::floor(r.y1 - 0.5f));
        const std::vector<rp_id> expected =
            grid_set(scene, camera, i0, j0, uint32_t(i1 - i0 + 1), uint32_t(j1 - j0 + 1), query);
        EXPECT_EQ(select(scene, camera, rect, RP_SELECT_VISIBLE, query), expected)
            << camera_name << ", " << query_name << ", rect " << r.x0 << " " << r.y0 << " " << r.x1 << " " << r.y1;
        ++compared;
        nonempty += expected.size() > 1;
      }
  EXPECT_EQ(compared, 64u);
  EXPECT_GT(nonempty, 40u) << "too few rectangles see anything";
  // rp_query.traced_origin is written on this path too (the scene's origin is 0).
  double traced[3] = {7, 7, 7};
  rp_query reporting = {};
  reporting.traced_origin = traced;
  const float whole[4] = {0, 0, 640, 480};
  EXPECT_FALSE(select(scene, cameras[0].second, whole, RP_SELECT_VISIBLE, &reporting).empty());
  for (int k = 0; k < 3; ++k) EXPECT_EQ(traced[k], 0.0) << k;
}
