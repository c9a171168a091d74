// rp_pick_grid and rp_pick_grid_ids: every pixel centre of a rectangle, bit for bit what rp_pick
// gives at those centres, on every path (4 x 4 packets; rp_pick's own for points and lines, the
// pick radius and small grids), whatever the threads; and their bad inputs.
#include "support.hpp"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <cmath>
#include <cstring>
#include <random>
#include <string>

using namespace rptest;

namespace {

const rp_camera kCamera = look_at_camera({0, 5, 40}, {0, 0, -60}, 1920, 1080);

// Spheres, boxes, a ground mesh and instances of a sphere prototype, some far out of view.
void fill(rp_scene scene, rp_prototype ball, bool with_points) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<float> u(-30.0f, 30.0f), r(0.2f, 2.0f);
  std::vector<rp_sphere> spheres;
  std::vector<rp_aabb> boxes;
  for (uint64_t i = 0; i < 3000; ++i) {
    const float x = u(rng), y = u(rng), z = u(rng) - 60, s = r(rng);
    spheres.push_back(rp_sphere{{x, y, z}, s, 1 + 2 * i});
    boxes.push_back(rp_aabb{{y, z + 60, x - 60}, {y + s, z + 60 + s, x - 60 + s}, 2 + 2 * i});
  }
  ASSERT_EQ(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), RP_OK);
  ASSERT_EQ(rp_scene_add_aabbs(scene, boxes.data(), boxes.size()), RP_OK);
  const float vertices[] = {-100, -40, 0, 100, -40, 0, -100, -40, -200, 100, -40, -200};
  const uint32_t indices[] = {0, 1, 2, 1, 3, 2};
  const rp_mesh ground = {vertices, 4, 0, indices, 2, 100000, nullptr, 0};
  ASSERT_EQ(rp_scene_add_mesh(scene, &ground), RP_OK);
  for (int i = 0; i < 50; ++i) {
    const glm::mat4 m = glm::translate(glm::mat4(1.0f), glm::vec3(u(rng), u(rng), u(rng) - 60));
    ASSERT_EQ(rp_scene_add_instance(scene, ball, glm::value_ptr(m), 200000 + rp_id(i)), RP_OK);
  }
  if (with_points) {
    std::vector<float> positions;
    for (int i = 0; i < 300; ++i) positions.insert(positions.end(), {u(rng), u(rng), u(rng) - 50});
    const rp_points points = {positions.data(), 300, 0, 4.0f, 0.0f, 300000};
    ASSERT_EQ(rp_scene_add_points(scene, &points), RP_OK);
  }
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
}

std::vector<float> centres(int32_t x, int32_t y, uint32_t columns, uint32_t rows) {
  std::vector<float> xy;
  for (uint32_t r = 0; r < rows; ++r)
    for (uint32_t c = 0; c < columns; ++c)
      xy.insert(xy.end(), {float(double(x) + c + 0.5), float(double(y) + r + 0.5)});
  return xy;
}

struct Rect {
  int32_t x, y;
  uint32_t columns, rows;
};

// Grids that end mid-block, cross the viewport's edges, are one row or column, or are small.
const Rect kRects[] = {{0, 0, 643, 365}, {-5, 1001, 203, 117}, {1700, -3, 250, 90},
                       {7, 400, 1, 700}, {300, 300, 900, 1},   {10, 20, 13, 11}};

// rp_pick's own path is slow with a pick radius: there, the first (largest) grid is left out.
void expect_same_as_rp_pick(rp_scene scene, const rp_query* query, const char* what, bool largest = true) {
  size_t hit_count = 0, total = 0;
  for (const Rect& r : kRects) {
    if (!largest && &r == &kRects[0]) continue;
    const std::vector<float> xy = centres(r.x, r.y, r.columns, r.rows);
    const size_t n = xy.size() / 2;
    const std::vector<rp_hit> expected = pick_batch(scene, kCamera, xy, query);
    std::vector<rp_hit> hits(n);
    std::vector<rp_id> ids(n), expected_ids(n);
    ASSERT_EQ(rp_pick_grid(scene, &kCamera, r.x, r.y, r.columns, r.rows, hits.data(), query), RP_OK) << rp_last_error();
    ASSERT_EQ(rp_pick_grid_ids(scene, &kCamera, r.x, r.y, r.columns, r.rows, ids.data(), query), RP_OK);
    ASSERT_EQ(rp_pick_ids(scene, &kCamera, xy.data(), n, expected_ids.data(), query), RP_OK);
    size_t differences = 0, id_differences = 0;
    total += n;
    for (size_t i = 0; i < n; ++i) {
      differences += !same_hit_bits(hits[i], expected[i]);
      id_differences += ids[i] != expected_ids[i];
      hit_count += expected[i].id != RP_INVALID_ID;
    }
    EXPECT_EQ(differences, 0u) << what << ", " << r.columns << " x " << r.rows << " at " << r.x << ", " << r.y;
    EXPECT_EQ(id_differences, 0u) << what << ", " << r.columns << " x " << r.rows;
  }
  EXPECT_GT(hit_count, total / 50) << what << ": too few hits to tell anything";
  EXPECT_LT(hit_count, total * 9 / 10) << what << ": too few misses";
}

}  // namespace

TEST(PixelGrid, EveryCentreAsRpPickGivesItBitForBit) {
  Context context;
  Prototype ball(context);
  commit_sphere_prototype(ball, 1.5f);
  Scene scene(context);
  fill(scene, ball, false);
  expect_same_as_rp_pick(scene, nullptr, "packets");
  rp_query query = {};
  query.max_distance = 90.0f;
  query.flags = RP_QUERY_CULL_BACK_FACES;
  expect_same_as_rp_pick(scene, &query, "a distance limit and culling");
}

TEST(PixelGrid, PointsAndThePickRadiusTakeRpPicksPath) {
  Context context;
  Prototype ball(context);
  commit_sphere_prototype(ball);
  Scene with_points(context), plain(context);
  fill(with_points, ball, true);
  fill(plain, ball, false);
  expect_same_as_rp_pick(with_points, nullptr, "points");
  rp_query radius = {};
  radius.pick_radius = 3.0f;
  expect_same_as_rp_pick(plain, &radius, "pick radius", false);
}

TEST(PixelGrid, TheSameBitsOnOneThreadAndTwo) {
  Context one(1), two(2);
  Prototype ball_one(one), ball_two(two);
  commit_sphere_prototype(ball_one);
  commit_sphere_prototype(ball_two);
  Scene a(one), b(two);
  fill(a, ball_one, false);
  fill(b, ball_two, false);
  std::vector<rp_hit> ha(1920 * 300), hb(ha.size());
  ASSERT_EQ(rp_pick_grid(a, &kCamera, 0, 400, 1920, 300, ha.data(), nullptr), RP_OK);
  ASSERT_EQ(rp_pick_grid(b, &kCamera, 0, 400, 1920, 300, hb.data(), nullptr), RP_OK);
  size_t differences = 0;
  for (size_t i = 0; i < ha.size(); ++i) differences += !same_hit_bits(ha[i], hb[i]);
  EXPECT_EQ(differences, 0u);
}

TEST(PixelGrid, BadInputIsRefusedAndWritesNothing) {
  Context context;
  Scene scene(context);
  const rp_sphere s = {{0, 0, -10}, 1, 7};
  ASSERT_EQ(rp_scene_add_spheres(scene, &s, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  std::vector<rp_hit> hits(4);
  std::memset(hits.data(), 0xAB, hits.size() * sizeof(rp_hit));
  const std::vector<rp_hit> untouched = hits;
  auto unchanged = [&] { return std::memcmp(hits.data(), untouched.data(), hits.size() * sizeof(rp_hit)) == 0; };
  auto expect_error = [&](rp_result result, const std::string& words) {
    EXPECT_EQ(result, RP_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::string(rp_last_error()).find(words), std::string::npos) << rp_last_error();
    EXPECT_TRUE(unchanged());
  };
  expect_error(rp_pick_grid(nullptr, &kCamera, 0, 0, 2, 2, hits.data(), nullptr), "scene");
  expect_error(rp_pick_grid(scene, nullptr, 0, 0, 2, 2, hits.data(), nullptr), "camera");
  expect_error(rp_pick_grid(scene, &kCamera, 0, 0, 2, 2, nullptr, nullptr), "hits is NULL");
  expect_error(rp_pick_grid_ids(scene, &kCamera, 0, 0, 2, 2, nullptr, nullptr), "ids is NULL");
  expect_error(rp_pick_grid(scene, &kCamera, 0, 0, 65536, 65537, hits.data(), nullptr),
               "columns 65536 x rows 65537 is more than 2^32 pixels");
  rp_camera broken = kCamera;
  broken.view[5] = NAN;
  EXPECT_EQ(rp_pick_grid(scene, &broken, 0, 0, 2, 2, hits.data(), nullptr), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_TRUE(unchanged());
  rp_query query = {};
  query.pick_radius = -1.0f;
  EXPECT_EQ(rp_pick_grid(scene, &kCamera, 0, 0, 2, 2, hits.data(), &query), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_TRUE(unchanged());
  // An empty grid is nothing to do, with or without an output.
  EXPECT_EQ(rp_pick_grid(scene, &kCamera, 0, 0, 0, 5, nullptr, nullptr), RP_OK);
  EXPECT_EQ(rp_pick_grid_ids(scene, &kCamera, 0, 0, 5, 0, nullptr, nullptr), RP_OK);
  // The sphere straight ahead is the centre pixel's, as rp_pick has it.
  ASSERT_EQ(rp_pick_grid(scene, &kCamera, 959, 539, 2, 2, hits.data(), nullptr), RP_OK);
  const rp_hit single = pick_one(scene, kCamera, 959.5f, 539.5f);
  EXPECT_TRUE(same_hit_bits(hits[0], single));
}
