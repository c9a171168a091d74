// rp_pick_plane: where clicks' rays meet a plane, by hand, against a double-precision reference
// over every camera convention, and its bad inputs.
#include "reference.hpp"
#include "support.hpp"

#include <gmock/gmock.h>

#include <random>

using namespace rptest;
using testing::HasSubstr;

namespace {

struct PlaneHits {
  std::vector<float> points;
  std::vector<uint32_t> flags;
};

PlaneHits pick_plane(const rp_camera& camera, const float plane[4], const std::vector<float>& xy) {
  PlaneHits out{std::vector<float>(xy.size() / 2 * 3), std::vector<uint32_t>(xy.size() / 2, 99)};
  EXPECT_EQ(rp_pick_plane(&camera, plane, xy.data(), xy.size() / 2, out.points.data(), out.flags.data()), RP_OK)
      << rp_last_error();
  return out;
}

}  // namespace

TEST(PlanePick, HandWorked) {
  // From (0, 10, 10) towards the origin: the center click meets the ground y = 0 at the origin,
  // and the same plane scaled by 3 (the normal need not be unit) gives the same point.
  const rp_camera camera = look_at_camera({0, 10, 10}, {0, 0, 0});
  for (const float scale : {1.0f, 3.0f}) {
    const float ground[4] = {0, scale, 0, 0};
    const PlaneHits hit = pick_plane(camera, ground, {400, 300});
    EXPECT_EQ(hit.flags[0], 0u);
    EXPECT_NEAR(hit.points[0], 0.0f, 1e-5f);
    EXPECT_NEAR(hit.points[1], 0.0f, 1e-5f);
    EXPECT_NEAR(hit.points[2], 0.0f, 1e-5f);
  }
  // The plane y = 2 (d = -2) is met on the same ray, 2 units higher: at (0, 2, 2).
  const float raised[4] = {0, 1, 0, -2};
  const PlaneHits hit = pick_plane(camera, raised, {400, 300});
  EXPECT_EQ(hit.flags[0], 0u);
  EXPECT_NEAR(hit.points[1], 2.0f, 1e-5f);
  EXPECT_NEAR(hit.points[2], 2.0f, 1e-5f);
}

TEST(PlanePick, MissesAndInvalidClicks) {
  // Looking along -z from y = 5, near 0.1, far 1000: the center ray runs parallel to the ground,
  // clicks above it rise away from it, clicks below meet it; the plane z = 10 is behind the
  // near plane, z = -2000 beyond the far plane.
  const rp_camera camera = look_at_camera({0, 5, 0}, {0, 5, -1});
  const float ground[4] = {0, 1, 0, 0}, behind[4] = {0, 0, 1, -10}, beyond[4] = {0, 0, 1, 2000};
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const PlaneHits hits = pick_plane(camera, ground, {400, 300, 400, 100, 400, 500, nan, 300, 400, INFINITY});
  EXPECT_EQ(hits.flags[0], RP_PLANE_MISS);
  EXPECT_EQ(hits.flags[1], RP_PLANE_MISS);
  EXPECT_EQ(hits.flags[2], 0u);
  EXPECT_NEAR(hits.points[3 * 2 + 1], 0.0f, 1e-5f);
  EXPECT_LT(hits.points[3 * 2 + 2], 0.0f);  // ahead of the camera
  EXPECT_EQ(hits.flags[3], RP_HIT_INVALID_INPUT);
  EXPECT_EQ(hits.flags[4], RP_HIT_INVALID_INPUT);
  for (int i : {0, 1, 3, 4})
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(std::isnan(hits.points[3 * i + k])) << i;
  EXPECT_EQ(pick_plane(camera, behind, {400, 300}).flags[0], RP_PLANE_MISS);
  EXPECT_EQ(pick_plane(camera, beyond, {400, 300}).flags[0], RP_PLANE_MISS);
  const float farther[4] = {0, 0, 1, 900};  // z = -900: within the far plane
  EXPECT_EQ(pick_plane(camera, farther, {400, 300}).flags[0], 0u);
  // flags may be NULL.
  float point[3];
  const float click[2] = {400, 500};
  EXPECT_EQ(rp_pick_plane(&camera, ground, click, 1, point, nullptr), RP_OK);
  EXPECT_NEAR(point[1], 0.0f, 1e-5f);
}

// Every camera convention against the reference's double-precision ray: the point lies on the
// plane and on the ray, and a miss is one the reference misses too.
TEST(PlanePick, AgreesWithTheDoubleReference) {
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  size_t points = 0, misses = 0;
  for (int round = 0; round < 20; ++round)
    for (int kind = 0; kind < kCameraKinds; ++kind) {
      const CameraCase c = random_camera(rng, kind);
      const glm::vec3 normal = glm::normalize(glm::vec3(unit(rng) - 0.5f, unit(rng) + 0.2f, unit(rng) - 0.5f));
      const float plane[4] = {normal.x * 2, normal.y * 2, normal.z * 2, 20 * (unit(rng) - 0.5f)};
      std::vector<float> xy;
      for (int i = 0; i < 200; ++i)
        xy.insert(xy.end(), {c.camera.viewport[0] + unit(rng) * c.camera.viewport[2],
                             c.camera.viewport[1] + unit(rng) * c.camera.viewport[3]});
      const PlaneHits hits = pick_plane(c.camera, plane, xy);
      for (size_t i = 0; i < hits.flags.size(); ++i) {
        dvec3 o, d;
        double tmax;
        reference_camera_ray(c, xy[2 * i], xy[2 * i + 1], o, d, tmax);
        const dvec3 n(plane[0], plane[1], plane[2]);
        const double t = -(glm::dot(n, o) + double(plane[3])) / glm::dot(n, d);
        const double scale = glm::length(o) + std::fabs(t) + 1;
        const bool clear_hit = t > 1e-6 * scale && t < tmax * (1 - 1e-6);
        const bool clear_miss = t < -1e-6 * scale || t > tmax * (1 + 1e-6) || !std::isfinite(t);
        if (hits.flags[i] == 0) {
          ASSERT_FALSE(clear_miss) << c.name << " click " << i << " t " << t;
          const dvec3 p(hits.points[3 * i], hits.points[3 * i + 1], hits.points[3 * i + 2]);
          const dvec3 expected = o + t * d;
          ASSERT_LE(glm::length(p - expected), 1e-5 * (glm::length(expected) + 1)) << c.name << " click " << i;
          ++points;
        } else {
          ASSERT_EQ(hits.flags[i], RP_PLANE_MISS) << c.name;
          ASSERT_FALSE(clear_hit) << c.name << " click " << i << " t " << t << " tmax " << tmax;
          ++misses;
        }
      }
    }
  EXPECT_GT(points, 1000u);
  EXPECT_GT(misses, 100u);
}

TEST(PlanePick, BadInput) {
  const rp_camera camera = look_at_camera({0, 10, 10}, {0, 0, 0});
  const float ground[4] = {0, 1, 0, 0}, click[2] = {400, 300};
  float point[3] = {7, 7, 7};
  uint32_t flag = 7;
  auto expect_error = [&](rp_result result, const char* words) {
    EXPECT_EQ(result, RP_ERROR_INVALID_ARGUMENT) << rp_last_error();
    EXPECT_THAT(rp_last_error(), HasSubstr(words));
    EXPECT_EQ(point[0], 7.0f);  // nothing written
    EXPECT_EQ(flag, 7u);
  };
  expect_error(rp_pick_plane(nullptr, ground, click, 1, point, &flag), "camera is NULL");
  expect_error(rp_pick_plane(&camera, nullptr, click, 1, point, &flag), "plane is NULL");
  expect_error(rp_pick_plane(&camera, ground, nullptr, 1, point, &flag), "xy is NULL");
  expect_error(rp_pick_plane(&camera, ground, click, 1, nullptr, &flag), "points is NULL");
  const float zero[4] = {0, 0, 0, 1}, nan_plane[4] = {0, std::numeric_limits<float>::quiet_NaN(), 0, 0};
  const float inf_plane[4] = {0, 1, 0, INFINITY};
  expect_error(rp_pick_plane(&camera, zero, click, 1, point, &flag), "normal (plane[0..2]) is zero");
  expect_error(rp_pick_plane(&camera, nan_plane, click, 1, point, &flag), "plane[1] is nan");
  expect_error(rp_pick_plane(&camera, inf_plane, click, 1, point, &flag), "plane[3] is inf");
  rp_camera singular = camera;
  std::memset(singular.projection, 0, sizeof singular.projection);
  EXPECT_EQ(rp_pick_plane(&singular, ground, click, 1, point, &flag), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(point[0], 7.0f);
  EXPECT_EQ(rp_pick_plane(&camera, ground, nullptr, 0, nullptr, nullptr), RP_OK);  // count 0
}
