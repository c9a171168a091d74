// Points and lines with a radius in pixels: hand-worked picks under perspective and orthographic
// cameras, an edge on a face, instances under non-uniform scale, every query feature, marquees,
// updates, bad input, and a differential test against a double-precision brute force.
#include "reference.hpp"
#include "support.hpp"

#include <glm/gtc/matrix_inverse.hpp>

#include <algorithm>
#include <random>

using namespace rptest;

namespace {

// 100 x 100 pixels, 90 degrees vertical: at depth z a pixel is z / 50 wide.
rp_camera square_camera(float near = 0.1f) {
  return make_camera(glm::lookAt(glm::vec3(0, 0, 0), glm::vec3(0, 0, -1), glm::vec3(0, 1, 0)),
                     glm::perspective(glm::radians(90.0f), 1.0f, near, 1000.0f), 100, 100);
}
// The same view, orthographic, 20 units across: a pixel is 0.2 wide at every depth.
rp_camera square_ortho() {
  return make_camera(glm::lookAt(glm::vec3(0, 0, 0), glm::vec3(0, 0, -1), glm::vec3(0, 1, 0)),
                     glm::ortho(-10.0f, 10.0f, -10.0f, 10.0f, 0.1f, 1000.0f), 100, 100);
}

rp_points points_of(const std::vector<glm::vec3>& p, float pixel_radius, float world_radius, rp_id id) {
  rp_points points = {};
  points.positions = p.empty() ? nullptr : &p[0].x;
  points.count = p.size();
  points.pixel_radius = pixel_radius;
  points.world_radius = world_radius;
  points.id = id;
  return points;
}

rp_lines strip_of(const std::vector<glm::vec3>& p, float pixel_radius, float world_radius, rp_id id) {
  rp_lines lines = {};
  lines.positions = &p[0].x;
  lines.vertex_count = p.size();
  lines.strip = 1;
  lines.pixel_radius = pixel_radius;
  lines.world_radius = world_radius;
  lines.id = id;
  return lines;
}

// Whether the click at pixel x offset `dx` from the centre of square_camera passes within
// `pixels` pixels of the point (0, 0, -z), worked in double: the closest approach of the ray and
// the pixel width at that depth.
bool perspective_reaches(double dx, double z, double pixels) {
  const double x_ndc = 2.0 * dx / 100.0;  // tan 45 = 1
  const glm::dvec3 d = glm::normalize(glm::dvec3(x_ndc, 0, -1));
  const glm::dvec3 p(0, 0, -z);
  const double t = glm::dot(p, d);
  const double gap = glm::length(p - t * d);
  const double depth = t * -d.z;
  return gap <= pixels * depth / 50.0;
}

}  // namespace

TEST(Wires, PointWithinPixelsPerspective) {
  Context context;
  Scene scene(context);
  const std::vector<glm::vec3> p = {{0, 0, -10}};
  const rp_points points = points_of(p, 4.0f, 0.0f, 7);
  ASSERT_EQ(rp_scene_add_points(scene, &points), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_camera camera = square_camera();
  const rp_hit centre = pick_one(scene, camera, 50, 50);
  EXPECT_EQ(centre.id, 7u);
  EXPECT_EQ(centre.primitive, 0u);
  EXPECT_EQ(centre.part, 0u);
  EXPECT_FLOAT_EQ(centre.distance, 9.9f);  // from the near plane at 0.1
  EXPECT_EQ(centre.position[2], -10.0f);
  EXPECT_FLOAT_EQ(centre.normal[2], 1.0f);
  // The same point at 10x the depth is just as many pixels wide.
  for (double z : {10.0, 100.0}) {
    Scene far_scene(context);
    const std::vector<glm::vec3> q = {{0, 0, float(-z)}};
    const rp_points one = points_of(q, 4.0f, 0.0f, 1);
    ASSERT_EQ(rp_scene_add_points(far_scene, &one), RP_OK);
    ASSERT_EQ(rp_scene_commit(far_scene), RP_OK);
    // Off the axis the nearest approach comes a little before the point, where pixels are a
    // little narrower: 3.99 px is just outside.
    for (double dx : {3.9, 3.99, 4.2, -3.9, -4.2}) {
      const bool expected = perspective_reaches(dx, z, 4.0);
      EXPECT_EQ(expected, std::fabs(dx) < 3.95) << "the worked case itself, dx " << dx;
      EXPECT_EQ(pick_one(far_scene, camera, float(50 + dx), 50).id == 1u, expected) << "z " << z << " dx " << dx;
    }
  }
}

TEST(Wires, PointWithinPixelsOrthographicAndWorldRadius) {
  Context context;
  Scene scene(context);
  const std::vector<glm::vec3> near_point = {{0, 0, -10}}, far_point = {{3, 0, -500}};
  const rp_points a = points_of(near_point, 2.0f, 0.0f, 1), b = points_of(far_point, 2.0f, 0.0f, 2);
  ASSERT_EQ(rp_scene_add_points(scene, &a), RP_OK);
  ASSERT_EQ(rp_scene_add_points(scene, &b), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_camera ortho = square_ortho();
  // 0.2 per pixel at any depth: 2 px is 0.4 whether 10 or 500 away.
  EXPECT_EQ(pick_one(scene, ortho, 0.5f, 0.5f).id, RP_INVALID_ID) << "a corner";
  EXPECT_EQ(pick_one(scene, ortho, 50 + 1.9f, 50).id, 1u);
  EXPECT_EQ(pick_one(scene, ortho, 50 + 2.1f, 50).id, RP_INVALID_ID);
  EXPECT_EQ(pick_one(scene, ortho, 65 + 1.9f, 50).id, 2u);
  EXPECT_EQ(pick_one(scene, ortho, 65 + 2.1f, 50).id, RP_INVALID_ID);
  const rp_hit far_hit = pick_one(scene, ortho, 65 + 1.0f, 50);
  EXPECT_FLOAT_EQ(far_hit.distance, 499.9f);
  EXPECT_FLOAT_EQ(far_hit.position[0], 3.0f);
  // World rays: the world radius only, unless the query gives a cone.
  Scene world(context);
  const rp_points c = points_of(near_point, 4.0f, 0.5f, 3);
  ASSERT_EQ(rp_scene_add_points(world, &c), RP_OK);
  ASSERT_EQ(rp_scene_commit(world), RP_OK);
  EXPECT_EQ(intersect_one(world, {0.49f, 0, 0}, {0, 0, -1}).id, 3u);
  EXPECT_EQ(intersect_one(world, {0.51f, 0, 0}, {0, 0, -1}).id, RP_INVALID_ID);
  rp_query cone = {};
  cone.pixel_width = 0.1f;   // 0.1 + 0.01 t: 0.2 at t = 10, so 4 px reach 0.8 more
  cone.pixel_spread = 0.01f;
  EXPECT_EQ(intersect_one(world, {1.29f, 0, 0}, {0, 0, -1}, 0, INFINITY, &cone).id, 3u);
  EXPECT_EQ(intersect_one(world, {1.31f, 0, 0}, {0, 0, -1}, 0, INFINITY, &cone).id, RP_INVALID_ID);
  const rp_hit hit = intersect_one(world, {1.0f, 0, 0}, {0, 0, -2}, 0, INFINITY, &cone);
  EXPECT_FLOAT_EQ(hit.distance, 10.0f);
  EXPECT_FLOAT_EQ(hit.position[0], 0.0f);
  EXPECT_NEAR(hit.normal[0], 1.0f / std::sqrt(101.0f), 1e-6f);
}

TEST(Wires, LinesAndStripsReportSegment) {
  Context context;
  Scene scene(context);
  // A strip along x at y = 0, z = -10: segments [-3,-1], [-1,1], [1,3].
  const std::vector<glm::vec3> p = {{-3, 0, -10}, {-1, 0, -10}, {1, 0, -10}, {3, 0, -10}};
  const rp_lines strip = strip_of(p, 3.0f, 0.0f, 5);
  ASSERT_EQ(rp_scene_add_lines(scene, &strip), RP_OK) << rp_last_error();
  // The same vertices as pairs through indices: (3, 2) then (1, 0).
  const std::vector<glm::vec3> q = {{-3, 1, -10}, {-1, 1, -10}, {1, 1, -10}, {3, 1, -10}};
  const uint32_t pairs[4] = {3, 2, 1, 0};
  rp_lines list = strip_of(q, 3.0f, 0.0f, 6);
  list.strip = 0;
  list.indices = pairs;
  list.index_count = 4;
  ASSERT_EQ(rp_scene_add_lines(scene, &list), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_camera camera = square_camera();  // 0.2 per pixel at depth 10: y = 1 is 5 px up
  const rp_hit middle = pick_one(scene, camera, 50.5f, 50.5f);
  EXPECT_EQ(middle.id, 5u);
  EXPECT_EQ(middle.primitive, 1u);
  EXPECT_EQ(middle.part, 1u);
  EXPECT_NEAR(middle.position[0], 0.1f, 1e-4f);  // the line's point under the click, 0.5 px right
  EXPECT_NEAR(middle.position[1], 0.0f, 1e-6f);
  EXPECT_EQ(pick_one(scene, camera, 50 - 10, 51).primitive, 0u) << "x = -2";
  EXPECT_EQ(pick_one(scene, camera, 50 + 10, 49).primitive, 2u) << "x = 2";
  const rp_hit upper = pick_one(scene, camera, 50 + 10, 45);
  EXPECT_EQ(upper.id, 6u);
  EXPECT_EQ(upper.primitive, 0u) << "pair (3, 2): from x = 3 to 1";
  EXPECT_EQ(pick_one(scene, camera, 50 - 10, 45).primitive, 1u);
  EXPECT_EQ(pick_one(scene, camera, 50, 50 - 2.4f).id, 5u) << "2.4 px above the lower line";
  EXPECT_EQ(pick_one(scene, camera, 50, 50 + 3.3f).id, RP_INVALID_ID) << "3.3 px below it";
  // Beyond the strip's end by less than the radius: still its end.
  EXPECT_EQ(pick_one(scene, camera, 50 + 15 + 2.5f, 50).primitive, 2u);
  EXPECT_EQ(pick_one(scene, camera, 50 + 15 + 3.5f, 50).id, RP_INVALID_ID);
}

TEST(Wires, EdgeOnAFaceWinsAndBehindIsHidden) {
  Context context;
  Scene scene(context);
  // A box whose front face is z = -9, x and y within +-1; its top front edge as a line, 3 px.
  const rp_aabb box = {{-1, -1, -11}, {1, 1, -9}, 1};
  ASSERT_EQ(rp_scene_add_aabbs(scene, &box, 1), RP_OK);
  const std::vector<glm::vec3> edge = {{-1, 1, -9}, {1, 1, -9}};
  const rp_lines line = strip_of(edge, 3.0f, 0.0f, 2);
  ASSERT_EQ(rp_scene_add_lines(scene, &line), RP_OK);
  // A line 1 behind the face (more than 3 px there): hidden by it.
  const std::vector<glm::vec3> behind = {{-0.5f, -0.5f, -10}, {0.5f, -0.5f, -10}};
  const rp_lines hidden = strip_of(behind, 3.0f, 0.0f, 3);
  ASSERT_EQ(rp_scene_add_lines(scene, &hidden), RP_OK);
  // A marker point on the face.
  const std::vector<glm::vec3> marker = {{0.5f, 0.0f, -9}};
  const rp_points dot = points_of(marker, 2.0f, 0.0f, 4);
  ASSERT_EQ(rp_scene_add_points(scene, &dot), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_camera camera = square_camera();  // at depth 9 a pixel is 0.18: the edge is at y = 50 - 5.56
  const float edge_y = 50 - 1.0f / 0.18f;
  EXPECT_EQ(pick_one(scene, camera, 50, edge_y + 1).id, 2u) << "on the face, 1 px from its edge";
  EXPECT_EQ(pick_one(scene, camera, 50, edge_y - 1).id, 2u) << "off the face, 1 px from its edge";
  EXPECT_EQ(pick_one(scene, camera, 50, edge_y + 4).id, 1u) << "4 px into the face";
  EXPECT_EQ(pick_one(scene, camera, 50, 50 + 0.5f / 0.18f).id, 1u) << "the line behind the face";
  EXPECT_EQ(pick_one(scene, camera, 50 + 0.5f / 0.18f, 50).id, 4u) << "the marker on the face";
  // rp_pick_all: the edge first, then the box, by where each is met; ids alone agree.
  rp_hit all[3];
  const float xy[2] = {50, edge_y + 1};
  ASSERT_EQ(rp_pick_all(scene, &camera, xy, 1, 3, all, nullptr), RP_OK);
  EXPECT_EQ(all[0].id, 2u);
  EXPECT_EQ(all[1].id, 1u);
  EXPECT_EQ(all[2].id, RP_INVALID_ID);
  const float xy_hidden[2] = {50, 50 + 0.5f / 0.18f};
  ASSERT_EQ(rp_pick_all(scene, &camera, xy_hidden, 1, 3, all, nullptr), RP_OK);
  EXPECT_EQ(all[0].id, 1u);
  EXPECT_EQ(all[1].id, 3u) << "behind the face";
  rp_id id = 0;
  ASSERT_EQ(rp_pick_ids(scene, &camera, xy, 1, &id, nullptr), RP_OK);
  EXPECT_EQ(id, 2u);
}

TEST(Wires, QueryFeatures) {
  Context context;
  Scene scene(context);
  const std::vector<glm::vec3> p = {{0, 0, -10}}, q = {{0, 0, -20}};
  const rp_points front = points_of(p, 4.0f, 0.0f, 1), back = points_of(q, 4.0f, 0.0f, 2);
  ASSERT_EQ(rp_scene_add_points(scene, &front), RP_OK);
  ASSERT_EQ(rp_scene_add_points(scene, &back), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_camera camera = square_camera();
  EXPECT_EQ(pick_one(scene, camera, 50, 50).id, 1u);
  rp_query query = {};
  const rp_id ignored = 1;
  query.ignore = &ignored;
  query.ignore_count = 1;
  EXPECT_EQ(pick_one(scene, camera, 50, 50, &query).id, 2u) << "ignore list";
  query = {};
  query.max_distance = 15;
  EXPECT_EQ(pick_one(scene, camera, 50, 50, &query).id, 1u);
  query.max_distance = 5;
  EXPECT_EQ(pick_one(scene, camera, 50, 50, &query).id, RP_INVALID_ID) << "max_distance";
  ASSERT_EQ(rp_scene_set_mask(scene, 1, 2), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  query = {};
  query.mask = 1;
  EXPECT_EQ(pick_one(scene, camera, 50, 50, &query).id, 2u) << "mask";
  ASSERT_EQ(rp_scene_set_enabled(scene, 2, 0), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(pick_one(scene, camera, 50, 50, &query).id, RP_INVALID_ID) << "disabled";
  ASSERT_EQ(rp_scene_remove(scene, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(pick_one(scene, camera, 50, 50).id, RP_INVALID_ID) << "removed, and the other disabled";
  // Updates: new positions, counts and radii.
  ASSERT_EQ(rp_scene_set_enabled(scene, 2, 1), RP_OK);
  const std::vector<glm::vec3> moved = {{5, 5, -20}, {0, 0, -30}};
  const rp_points update = points_of(moved, 1.0f, 0.0f, 2);
  ASSERT_EQ(rp_scene_update_points(scene, &update), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_hit hit = pick_one(scene, camera, 50, 50);
  EXPECT_EQ(hit.id, 2u);
  EXPECT_EQ(hit.primitive, 1u);
  EXPECT_EQ(pick_one(scene, camera, 51.5f, 50).id, RP_INVALID_ID) << "1 px now";
  float lo[3], hi[3];
  ASSERT_EQ(rp_scene_bounds(scene, 2, lo, hi), RP_OK);
  EXPECT_EQ(lo[0], 0.0f);
  EXPECT_EQ(hi[0], 5.0f);
  EXPECT_EQ(lo[2], -30.0f);
  // A points object moves with rp_scene_set_transform, like a mesh.
  const glm::mat4 shift = glm::translate(glm::mat4(1.0f), glm::vec3(-5, -5, 0));
  ASSERT_EQ(rp_scene_set_transform(scene, 2, glm::value_ptr(shift)), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_hit placed = pick_one(scene, camera, 50, 50);
  EXPECT_EQ(placed.id, 2u);
  EXPECT_EQ(placed.primitive, 0u);
  EXPECT_FLOAT_EQ(placed.position[2], -20.0f);
  rp_scene_info info = {};
  ASSERT_EQ(rp_scene_stats(scene, &info, sizeof info), RP_OK);
  EXPECT_EQ(info.points, 1u);
  EXPECT_EQ(info.point_count, 2u);
  EXPECT_EQ(info.meshes, 0u);
}

TEST(Wires, InstancesMeasureInWorldSpace) {
  // Points and lines in a prototype under a non-uniform scale and a rotation are hit exactly as
  // the same geometry placed in world coordinates is.
  Context context;
  Prototype prototype(context);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<glm::vec3> p(200), strip(30);
  for (auto& v : p) v = {u(rng), u(rng), u(rng)};
  for (auto& v : strip) v = {u(rng), u(rng), u(rng)};
  const rp_points points = points_of(p, 3.0f, 0.01f, 0);
  const rp_lines lines = strip_of(strip, 2.0f, 0.0f, 0);
  ASSERT_EQ(rp_prototype_add_points(prototype, &points), RP_OK);
  ASSERT_EQ(rp_prototype_add_lines(prototype, &lines), RP_OK);
  ASSERT_EQ(rp_prototype_commit(prototype), RP_OK);
  const glm::mat4 m = glm::translate(glm::mat4(1.0f), glm::vec3(1, 2, -15)) *
                      glm::rotate(glm::mat4(1.0f), 0.7f, glm::normalize(glm::vec3(1, 2, 3))) *
                      glm::scale(glm::mat4(1.0f), glm::vec3(6.0f, 0.5f, 2.0f));
  Scene placed(context), world(context);
  ASSERT_EQ(rp_scene_add_instance(placed, prototype, glm::value_ptr(m), 9), RP_OK);
  std::vector<glm::vec3> pw(p.size()), sw(strip.size());
  for (size_t i = 0; i < p.size(); ++i) pw[i] = glm::vec3(m * glm::vec4(p[i], 1));
  for (size_t i = 0; i < strip.size(); ++i) sw[i] = glm::vec3(m * glm::vec4(strip[i], 1));
  const rp_points points_w = points_of(pw, 3.0f, 0.01f, 9);
  const rp_lines lines_w = strip_of(sw, 2.0f, 0.0f, 10);
  ASSERT_EQ(rp_scene_add_points(world, &points_w), RP_OK);
  ASSERT_EQ(rp_scene_add_lines(world, &lines_w), RP_OK);
  ASSERT_EQ(rp_scene_commit(placed), RP_OK);
  ASSERT_EQ(rp_scene_commit(world), RP_OK);
  const rp_camera camera = look_at_camera({3, 4, 5}, {1, 2, -15}, 400, 300);
  std::vector<float> xy;
  for (int j = 0; j < 300; j += 2)
    for (int i = 0; i < 400; i += 2) xy.insert(xy.end(), {i + 0.5f, j + 0.5f});
  const std::vector<rp_hit> a = pick_batch(placed, camera, xy), b = pick_batch(world, camera, xy);
  size_t hits = 0, agree = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    if (b[i].id == RP_INVALID_ID) {
      EXPECT_EQ(a[i].id, RP_INVALID_ID) << i;
      continue;
    }
    ++hits;
    ASSERT_EQ(a[i].id, 9u) << i;
    const bool is_point = b[i].id == 9u;
    EXPECT_EQ(a[i].part, is_point ? 0u : 1u) << "the member";
    EXPECT_EQ(a[i].primitive, b[i].primitive) << i;
    EXPECT_NEAR(a[i].distance, b[i].distance, 1e-4f * b[i].distance) << i;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[i].position[k], b[i].position[k], 1e-4f) << i;
    agree += a[i].primitive == b[i].primitive;
  }
  EXPECT_GT(hits, 500u);
  EXPECT_EQ(agree, hits);
}

TEST(Wires, Marquee) {
  Context context;
  Scene scene(context);
  const std::vector<glm::vec3> p = {{0, 0, -10}, {1, 0, -10}};
  const rp_points points = points_of(p, 4.0f, 0.0f, 1);
  const std::vector<glm::vec3> l = {{-4, -4, -10}, {4, -4, -10}};
  const rp_lines line = strip_of(l, 4.0f, 0.0f, 2);
  ASSERT_EQ(rp_scene_add_points(scene, &points), RP_OK);
  ASSERT_EQ(rp_scene_add_lines(scene, &line), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_camera camera = square_camera();  // 0.2 per pixel at depth 10: x = 1 is pixel 55
  auto select = [&](float x0, float y0, float x1, float y1, rp_select_mode mode) {
    const float rect[4] = {x0, y0, x1, y1};
    rp_id ids[4];
    size_t n = 0;
    EXPECT_EQ(rp_select_rect(scene, &camera, rect, mode, nullptr, ids, 4, &n), RP_OK) << rp_last_error();
    return std::vector<rp_id>(ids, ids + std::min<size_t>(n, 4));
  };
  EXPECT_EQ(select(49, 49, 51, 51, RP_SELECT_TOUCHING), std::vector<rp_id>{1}) << "one point inside";
  EXPECT_EQ(select(49, 49, 51, 51, RP_SELECT_ENCLOSED), std::vector<rp_id>{}) << "not both";
  EXPECT_EQ(select(49, 49, 56, 51, RP_SELECT_ENCLOSED), std::vector<rp_id>{1});
  EXPECT_EQ(select(51, 49, 54, 51, RP_SELECT_TOUCHING), std::vector<rp_id>{}) << "between them: radius not counted";
  // The line crosses x = 30..70 at y = 70: a rectangle over its middle touches it, not encloses it.
  EXPECT_EQ(select(45, 69, 55, 71, RP_SELECT_TOUCHING), std::vector<rp_id>{2});
  EXPECT_EQ(select(45, 69, 55, 71, RP_SELECT_ENCLOSED), std::vector<rp_id>{});
  EXPECT_EQ(select(29, 69, 71, 71, RP_SELECT_ENCLOSED), std::vector<rp_id>{2});
  EXPECT_EQ(select(45, 72, 55, 75, RP_SELECT_TOUCHING), std::vector<rp_id>{}) << "within its radius, not on it";
  EXPECT_EQ(select(45, 69, 55, 71, RP_SELECT_VISIBLE), std::vector<rp_id>{2}) << "visible at pixel centres";
}

TEST(Wires, BadInputChangesNothing) {
  Context context;
  Scene scene(context);
  const std::vector<glm::vec3> p = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}};
  auto expect_refused = [&](rp_result result, rp_result expected, const char* message) {
    EXPECT_EQ(result, expected) << message;
    EXPECT_NE(std::string(rp_last_error()).find(message), std::string::npos) << rp_last_error();
  };
  rp_points points = points_of(p, 4.0f, 0.0f, 1);
  points.pixel_radius = -1;
  expect_refused(rp_scene_add_points(scene, &points), RP_ERROR_INVALID_ARGUMENT, "points.pixel_radius is -1");
  points.pixel_radius = 65;
  expect_refused(rp_scene_add_points(scene, &points), RP_ERROR_INVALID_ARGUMENT, "points.pixel_radius is 65");
  points.pixel_radius = 0;
  expect_refused(rp_scene_add_points(scene, &points), RP_ERROR_INVALID_ARGUMENT, "nothing could hit it");
  points.pixel_radius = 1;
  points.world_radius = NAN;
  expect_refused(rp_scene_add_points(scene, &points), RP_ERROR_INVALID_ARGUMENT, "points.world_radius is nan");
  points.world_radius = 0;
  points.stride = 10;
  expect_refused(rp_scene_add_points(scene, &points), RP_ERROR_INVALID_ARGUMENT, "points.stride is 10");
  points.stride = 0;
  std::vector<glm::vec3> bad = p;
  bad[2].y = INFINITY;
  points.positions = &bad[0].x;
  expect_refused(rp_scene_add_points(scene, &points), RP_ERROR_INVALID_ARGUMENT, "points.positions[2][1] is inf");
  bad[2].y = 3e18f;
  expect_refused(rp_scene_add_points(scene, &points), RP_ERROR_INVALID_ARGUMENT, "reaches 3e+18 on axis 1");
  points.positions = nullptr;
  expect_refused(rp_scene_add_points(scene, &points), RP_ERROR_INVALID_ARGUMENT, "points.positions is NULL");
  expect_refused(rp_scene_add_points(scene, nullptr), RP_ERROR_INVALID_ARGUMENT, "points");
  rp_lines lines = strip_of(p, 2.0f, 0.0f, 2);
  lines.strip = 0;
  expect_refused(rp_scene_add_lines(scene, &lines), RP_ERROR_INVALID_ARGUMENT, "lines.vertex_count is 3");
  lines.strip = 2;
  expect_refused(rp_scene_add_lines(scene, &lines), RP_ERROR_INVALID_ARGUMENT, "lines.strip is 2");
  const uint32_t indices[2] = {0, 3};
  lines.strip = 0;
  lines.indices = indices;
  lines.index_count = 2;
  expect_refused(rp_scene_add_lines(scene, &lines), RP_ERROR_INVALID_ARGUMENT, "lines.indices[1] is 3");
  // Also an index no segment uses: a strip of one entry (the API fuzzer's finding).
  const uint32_t lone[1] = {3};
  lines.strip = 1;
  lines.indices = lone;
  lines.index_count = 1;
  expect_refused(rp_scene_add_lines(scene, &lines), RP_ERROR_INVALID_ARGUMENT, "lines.indices[0] is 3");
  rp_scene_info info = {};
  ASSERT_EQ(rp_scene_stats(scene, &info, sizeof info), RP_OK);
  EXPECT_EQ(info.points + info.lines, 0u) << "nothing was added";
  EXPECT_EQ(rp_scene_contains(scene, 1), 0);
  // Ids as for any add; updates of the wrong kind.
  const rp_points good = points_of(p, 4.0f, 0.0f, 1);
  ASSERT_EQ(rp_scene_add_points(scene, &good), RP_OK);
  expect_refused(rp_scene_add_points(scene, &good), RP_ERROR_INVALID_OPERATION, "already");
  const rp_lines as_lines = strip_of(p, 2.0f, 0.0f, 1);
  expect_refused(rp_scene_update_lines(scene, &as_lines), RP_ERROR_INVALID_OPERATION, "is not an object of lines");
  expect_refused(rp_scene_update_mesh_vertices(scene, 1, &p[0].x, 3, 0), RP_ERROR_INVALID_OPERATION,
                 "rp_scene_update_points");
  rp_query query = {};
  query.pixel_spread = -1;
  rp_ray ray = {{0, 0, 0}, {0, 0, -1}, 0, INFINITY};
  rp_hit hit;
  expect_refused(rp_intersect(scene, &ray, 1, &hit, &query), RP_ERROR_INVALID_ARGUMENT,
                 "query->pixel_spread is -1");
}

// ---- The differential test: random points and lines over a ground, random cameras ----

namespace {

using glm::dvec3;

struct RefWire {
  bool point;
  dvec3 a, b;
  double pixel_radius, world_radius;
  rp_id id;
  uint32_t primitive;
};

// The width of a pixel at x: where the rays through the viewport's centre and one pixel right of
// it cross the plane through x square to the view axis (the normal of the near plane).
struct RefWidth {
  dvec3 o0, d0, o1, d1, axis;
  double at(const dvec3& x) const {
    const double t0 = glm::dot(x - o0, axis) / glm::dot(d0, axis), t1 = glm::dot(x - o1, axis) / glm::dot(d1, axis);
    return glm::length((o1 + t1 * d1) - (o0 + t0 * d0));
  }
};

RefWidth ref_width(const CameraCase& c) {
  RefWidth w;
  const float* vp = c.camera.viewport;
  const double cx = vp[0] + 0.5 * vp[2], cy = vp[1] + 0.5 * vp[3];
  double tmax;
  dvec3 o2, d2;
  reference_camera_ray(c, cx, cy, w.o0, w.d0, tmax);
  reference_camera_ray(c, cx + 1, cy, w.o1, w.d1, tmax);
  reference_camera_ray(c, cx, cy + 1, o2, d2, tmax);
  w.axis = glm::normalize(glm::cross(w.o1 - w.o0, o2 - w.o0));
  if (glm::dot(w.axis, w.d0) < 0) w.axis = -w.axis;
  return w;
}

// gap - radius at s along the wire, and where (t) the ray comes nearest there.
double excess(const RefWire& w, const dvec3& o, const dvec3& d, const RefWidth& width, double s, double& t,
              dvec3& q) {
  q = w.a + s * (w.b - w.a);
  t = glm::dot(q - o, d);
  const double radius = w.world_radius + w.pixel_radius * width.at(o + t * d);
  return glm::length(q - (o + t * d)) - radius;
}

struct RefMet {
  bool met = false;
  double key = INFINITY, margin = 0, t = 0;
  dvec3 q;
};

// The brute force: golden-section search of the excess (convex in s) over the part of the wire
// whose nearest approach lies within [0, tmax] along the ray.
RefMet ref_meet(const RefWire& w, const dvec3& o, const dvec3& d, double tmax, const RefWidth& width) {
  RefMet out;
  const double ta = glm::dot(w.a - o, d), tb = glm::dot(w.b - o, d);
  double lo = 0, hi = 1;
  if (ta != tb) {
    double s0 = (0 - ta) / (tb - ta), s1 = (tmax - ta) / (tb - ta);
    if (s0 > s1) std::swap(s0, s1);
    lo = std::max(lo, s0);
    hi = std::min(hi, s1);
  } else if (ta < 0 || ta > tmax) {
    return out;
  }
  if (lo > hi) return out;
  double t;
  dvec3 q;
  double best_s = lo;
  if (!w.point) {
    double a = lo, b = hi;
    for (int k = 0; k < 90; ++k) {
      const double m1 = a + (b - a) * 0.381966, m2 = a + (b - a) * 0.618034;
      if (excess(w, o, d, width, m1, t, q) < excess(w, o, d, width, m2, t, q)) b = m2; else a = m1;
    }
    best_s = 0.5 * (a + b);
    for (double end : {lo, hi})
      if (excess(w, o, d, width, end, t, q) < excess(w, o, d, width, best_s, t, q)) best_s = end;
  }
  const double best = excess(w, o, d, width, best_s, t, q);
  if (!(best <= 0)) {
    out.margin = best;
    return out;
  }
  const double radius = w.world_radius + w.pixel_radius * width.at(o + t * d);
  out.met = true;
  out.key = t - radius;
  out.margin = -best;
  out.t = t;
  out.q = q;
  return out;
}

}  // namespace

TEST(Wires, DifferentialAgainstBruteForce) {
  struct Span {
    const char* name;
    CameraSpan span;
    std::vector<int> kinds;
  };
  const std::vector<Span> spans = {{"near (15-40)", {5, 15, 40}, {0, 5, 8}},
                                   {"middle (40-120)", {10, 40, 120}, {0, 5, 2, 8}},
                                   {"far (300-900)", {10, 300, 900}, {3}}};
  std::mt19937_64 rng(2512);
  std::uniform_real_distribution<double> unit(0, 1);
  auto uniform = [&](double a, double b) { return a + (b - a) * unit(rng); };
  size_t total_rays = 0, total_hits = 0, total_ties = 0, total_failed = 0, total_wire_hits = 0;
  for (const Span& span : spans) {
    for (int kind : span.kinds) {
      for (int round = 0; round < 2; ++round) {
        Context context;
        Scene scene(context);
        std::vector<RefWire> wires;
        // A ground quad at y = -10 (id 1) and points and lines above and on it.
        const float g = 60;
        const std::vector<glm::vec3> ground = {{-g, -10, -g}, {g, -10, -g}, {g, -10, g}, {-g, -10, g}};
        const uint32_t quad[6] = {0, 2, 1, 0, 3, 2};
        const rp_mesh mesh = {&ground[0].x, 4, 0, quad, 2, 1, nullptr, 0};
        ASSERT_EQ(rp_scene_add_mesh(scene, &mesh), RP_OK);
        rp_id next_id = 10;
        for (int object = 0; object < 6; ++object) {
          const bool point = object % 2 == 0;
          const double pixel_radius = uniform(0.5, 6), world_radius = unit(rng) < 0.5 ? 0.0 : uniform(0, 0.05);
          std::vector<glm::vec3> v(point ? 120 : 40);
          const bool on_ground = object >= 4;
          for (auto& x : v)
            x = glm::vec3(float(uniform(-12, 12)), on_ground ? -10.0f : float(uniform(-9, 12)), float(uniform(-12, 12)));
          const rp_id id = next_id++;
          if (point) {
            const rp_points p = points_of(v, float(pixel_radius), float(world_radius), id);
            ASSERT_EQ(rp_scene_add_points(scene, &p), RP_OK) << rp_last_error();
            for (size_t i = 0; i < v.size(); ++i)
              wires.push_back({true, dvec3(v[i]), dvec3(v[i]), double(float(pixel_radius)),
                               double(float(world_radius)), id, uint32_t(i)});
          } else {
            const rp_lines l = strip_of(v, float(pixel_radius), float(world_radius), id);
            ASSERT_EQ(rp_scene_add_lines(scene, &l), RP_OK) << rp_last_error();
            for (size_t i = 0; i + 1 < v.size(); ++i)
              wires.push_back({false, dvec3(v[i]), dvec3(v[i + 1]), double(float(pixel_radius)),
                               double(float(world_radius)), id, uint32_t(i)});
          }
        }
        ASSERT_EQ(rp_scene_commit(scene), RP_OK);
        const CameraCase c = random_camera(rng, kind, span.span);
        const RefWidth width = ref_width(c);
        const glm::dmat4 view_projection =
            glm::dmat4(glm::make_mat4(c.camera.projection)) * glm::dmat4(glm::make_mat4(c.camera.view));
        const float* vp = c.camera.viewport;
        // Clicks near where wires project (within 10 px), and some anywhere.
        std::vector<float> xy;
        for (int i = 0; i < 1000; ++i) {
          if (i % 5 == 0) {
            xy.insert(xy.end(), {float(uniform(vp[0], vp[0] + vp[2])), float(uniform(vp[1], vp[1] + vp[3]))});
            continue;
          }
          const RefWire& w = wires[size_t(unit(rng) * wires.size()) % wires.size()];
          const dvec3 x = w.a + unit(rng) * (w.b - w.a);
          const glm::dvec4 clip = view_projection * glm::dvec4(x, 1);
          if (!(clip.w > 0) && !(c.camera.projection[15] != 0)) continue;
          const double nx = clip.x / clip.w, ny = clip.y / clip.w;
          const double px = vp[0] + (nx + 1) / 2 * vp[2];
          const double py = (c.camera.flags & RP_CAMERA_Y_UP) ? vp[1] + (ny + 1) / 2 * vp[3] : vp[1] + (1 - ny) / 2 * vp[3];
          xy.insert(xy.end(), {float(px + uniform(-10, 10)), float(py + uniform(-10, 10))});
        }
        const std::vector<rp_hit> hits = pick_batch(scene, c.camera, xy);
        // A batch traces points and lines in packets of neighbouring clicks; a click alone, by
        // itself: the same bits.
        for (size_t i = 0; i < 200 && i < hits.size(); ++i)
          ASSERT_TRUE(same_hit_bits(pick_one(scene, c.camera, xy[2 * i], xy[2 * i + 1]), hits[i])) << "click " << i;
        size_t n_hits = 0, ties = 0, failed = 0, wire_hits = 0;
        for (size_t i = 0; i < hits.size(); ++i) {
          dvec3 o, d;
          double tmax;
          reference_camera_ray(c, xy[2 * i], xy[2 * i + 1], o, d, tmax);
          // The ground, exactly.
          double ground_t = INFINITY;
          if (d.y != 0) {
            const double t = (-10 - o.y) / d.y;
            const dvec3 p = o + t * d;
            if (t >= 0 && t <= tmax && std::fabs(p.x) <= g && std::fabs(p.z) <= g) ground_t = t;
          }
          const double scale = 1e-4 * (1 + glm::length(o) + (std::isfinite(ground_t) ? ground_t : 0));
          RefMet best, second;
          const RefWire* winner = nullptr;
          double closest_margin = INFINITY;  // of any wire, met or missed: how near the decision was
          for (const RefWire& w : wires) {
            const RefMet m = ref_meet(w, o, d, tmax, width);
            closest_margin = std::min(closest_margin, m.margin / (1 + m.t));
            if (!m.met) continue;
            if (m.key < best.key) {
              second = best;
              best = m;
              winner = &w;
            } else if (m.key < second.key) {
              second = m;
            }
          }
          const bool wire_wins = winner && best.key <= ground_t;
          const rp_id expected = wire_wins ? winner->id : std::isfinite(ground_t) ? 1 : RP_INVALID_ID;
          const bool ambiguous = closest_margin < 2e-4 || (winner && std::fabs(best.key - ground_t) < scale) ||
                                 (winner && std::fabs(best.key - second.key) < scale);
          if (expected != RP_INVALID_ID) ++n_hits;
          wire_hits += wire_wins;
          if (hits[i].id == expected && (!wire_wins || hits[i].primitive == winner->primitive || ambiguous)) {
            if (wire_wins && hits[i].primitive == winner->primitive) {
              // A point where it is; along a line the deepest point may lie on a flat minimum, so
              // what is checked is that raypick's point is as deep, on the line, at its distance.
              const dvec3 at(hits[i].position[0], hits[i].position[1], hits[i].position[2]);
              const dvec3 e = winner->b - winner->a;
              const double s = winner->point ? 0 : std::clamp(glm::dot(at - winner->a, e) / glm::dot(e, e), 0.0, 1.0);
              double t;
              dvec3 q;
              const double depth = excess(*winner, o, d, width, s, t, q);
              EXPECT_LE(glm::length(q - at), 1e-5 * (1 + glm::length(at))) << "on the wire";
              EXPECT_LE(depth, -best.margin + 1e-5 * (1 + best.t)) << span.name << " " << c.name << " as deep";
              EXPECT_NEAR(hits[i].distance, t, 1e-4 * (1 + t)) << span.name << " " << c.name;
              if (winner->point) {
                EXPECT_NEAR(hits[i].distance, best.t, 1e-4 * (1 + best.t));
              }
            }
            continue;
          }
          if (ambiguous) {
            ++ties;
            continue;
          }
          ++failed;
          for (const RefWire& w : wires)
            if (w.id == hits[i].id && w.primitive == hits[i].primitive) {
              const RefMet m = ref_meet(w, o, d, tmax, width);
              std::printf("  raypick's wire: met %d margin %g t %g; a %g %g %g b %g %g %g; o %g %g %g d %g %g %g\n", m.met,
                          m.margin, m.t, w.a.x, w.a.y, w.a.z, w.b.x, w.b.y, w.b.z, o.x, o.y, o.z, d.x, d.y, d.z);
            }
          ADD_FAILURE() << span.name << " " << c.name << " click " << xy[2 * i] << ", " << xy[2 * i + 1] << ": got id "
                        << hits[i].id << " primitive " << hits[i].primitive << " at " << hits[i].distance
                        << ", expected " << expected << " primitive " << (winner ? winner->primitive : 0)
                        << " key " << best.key << " ground " << ground_t;
        }
        total_rays += hits.size();
        total_hits += n_hits;
        total_ties += ties;
        total_failed += failed;
        total_wire_hits += wire_hits;
        if (round == 0)
          std::printf("[ wires ] %-16s %-20s %zu clicks, %zu hits (%zu on points or lines), %zu near-ties or grazes, "
                      "%zu failed\n",
                      span.name, c.name, hits.size(), n_hits, wire_hits, ties, failed);
      }
    }
  }
  std::printf("[ wires ] differential: %zu clicks, %zu hits (%zu on points or lines), %zu near-ties or grazes, %zu "
              "failed\n",
              total_rays, total_hits, total_wire_hits, total_ties, total_failed);
  EXPECT_EQ(total_failed, 0u);
}
