// Cases worked out by hand: the ray-picking tutorial's examples and one per camera convention,
// shape kind and edge case, each with its exact expected values.
#include "c_callers.h"
#include "support.hpp"

#include <glm/ext/matrix_clip_space.hpp>

#include <random>

using namespace rptest;

namespace {

constexpr float kTol = 1e-5f;

void expect_vec(const float* actual, glm::vec3 expected, float tolerance = kTol) {
  EXPECT_NEAR(actual[0], expected.x, tolerance);
  EXPECT_NEAR(actual[1], expected.y, tolerance);
  EXPECT_NEAR(actual[2], expected.z, tolerance);
}

rp_ray camera_ray(const rp_camera& camera, float x, float y) {
  rp_ray ray;
  EXPECT_EQ(rp_camera_ray(&camera, x, y, &ray), RP_OK) << rp_last_error();
  return ray;
}

// 90 degrees, square 100 x 100 viewport, near 0.1, far 100, camera at the origin looking down -Z.
rp_camera tutorial_camera(uint32_t flags = 0) {
  return make_camera(glm::mat4(1.0f), glm::perspective(glm::radians(90.0f), 1.0f, 0.1f, 100.0f), 100, 100, flags);
}

}  // namespace

TEST(Camera, CentreClickLooksDownMinusZ) {
  const rp_ray ray = camera_ray(tutorial_camera(), 50, 50);
  expect_vec(ray.direction, {0, 0, -1});
  expect_vec(ray.origin, {0, 0, -0.1f});
  EXPECT_EQ(ray.tmin, 0.0f);
  EXPECT_NEAR(ray.tmax, 99.9f, 1e-4f);
}

TEST(Camera, TopLeftCornerWithYDown) {
  const rp_ray ray = camera_ray(tutorial_camera(), 0, 0);
  const float s = 1.0f / std::sqrt(3.0f);
  expect_vec(ray.direction, {-s, s, -s});
  expect_vec(ray.origin, {-0.1f, 0.1f, -0.1f});
  EXPECT_NEAR(ray.tmax, 99.9f * std::sqrt(3.0f), 1e-3f);
}

TEST(Camera, YUpPutsPixelZeroAtTheBottom) {
  const rp_ray ray = camera_ray(tutorial_camera(RP_CAMERA_Y_UP), 0, 0);
  const float s = 1.0f / std::sqrt(3.0f);
  expect_vec(ray.direction, {-s, -s, -s});
  expect_vec(ray.origin, {-0.1f, -0.1f, -0.1f});
}

TEST(Camera, ViewportOffsetIsHonoured) {
  rp_camera camera = tutorial_camera();
  camera.viewport[0] = 100;
  camera.viewport[1] = 50;
  const rp_ray ray = camera_ray(camera, 150, 100);
  expect_vec(ray.direction, {0, 0, -1});
  expect_vec(ray.origin, {0, 0, -0.1f});
}

TEST(Camera, PositionsOutsideTheViewportStillGiveRays) {
  const rp_ray ray = camera_ray(tutorial_camera(), 150, 50);  // one viewport width right of centre
  const float s = 1.0f / std::sqrt(5.0f);
  expect_vec(ray.direction, {2 * s, 0, -s});
  expect_vec(ray.origin, {0.2f, 0, -0.1f});
}

TEST(Camera, DepthZeroToOneGivesTheSameRay) {
  rp_camera camera = make_camera(glm::mat4(1.0f), glm::perspectiveZO(glm::radians(90.0f), 1.0f, 0.1f, 100.0f), 100, 100,
                                 RP_CAMERA_DEPTH_ZERO_TO_ONE);
  const rp_ray ray = camera_ray(camera, 50, 50);
  expect_vec(ray.direction, {0, 0, -1});
  expect_vec(ray.origin, {0, 0, -0.1f});
  EXPECT_NEAR(ray.tmax, 99.9f, 1e-4f);
}

TEST(Camera, ReversedZNeedsNoFlag) {
  // Near and far swapped: depth 1 at the near plane, 0 at the far plane.
  rp_camera camera = make_camera(glm::mat4(1.0f), glm::perspectiveZO(glm::radians(90.0f), 1.0f, 100.0f, 0.1f), 100, 100,
                                 RP_CAMERA_DEPTH_ZERO_TO_ONE);
  const rp_ray ray = camera_ray(camera, 50, 50);
  expect_vec(ray.direction, {0, 0, -1});
  expect_vec(ray.origin, {0, 0, -0.1f});
  EXPECT_NEAR(ray.tmax, 99.9f, 1e-3f);
}

TEST(Camera, InfiniteFarPlane) {
  rp_camera camera = make_camera(glm::mat4(1.0f), glm::infinitePerspective(glm::radians(90.0f), 1.0f, 0.1f), 100, 100);
  const rp_ray ray = camera_ray(camera, 50, 50);
  expect_vec(ray.direction, {0, 0, -1});
  expect_vec(ray.origin, {0, 0, -0.1f});
  EXPECT_EQ(ray.tmax, INFINITY);
}

TEST(Camera, ReversedZInfiniteFarPlane) {
  // The usual reversed-Z infinite projection: clip z = near, clip w = -z_eye.
  glm::mat4 projection(0.0f);
  projection[0][0] = 1.0f;
  projection[1][1] = 1.0f;
  projection[2][3] = -1.0f;
  projection[3][2] = 0.1f;
  rp_camera camera = make_camera(glm::mat4(1.0f), projection, 100, 100, RP_CAMERA_DEPTH_ZERO_TO_ONE);
  const rp_ray ray = camera_ray(camera, 0, 0);
  const float s = 1.0f / std::sqrt(3.0f);
  expect_vec(ray.direction, {-s, s, -s});
  expect_vec(ray.origin, {-0.1f, 0.1f, -0.1f});
  EXPECT_EQ(ray.tmax, INFINITY);
}

TEST(Camera, OrthographicOriginMovesWithThePixel) {
  rp_camera camera = make_camera(glm::mat4(1.0f), glm::ortho(-10.0f, 10.0f, -10.0f, 10.0f, 1.0f, 100.0f), 100, 100);
  const rp_ray a = camera_ray(camera, 25, 75);
  expect_vec(a.direction, {0, 0, -1});
  expect_vec(a.origin, {-5, -5, -1});
  EXPECT_NEAR(a.tmax, 99.0f, 1e-4f);
  const rp_ray b = camera_ray(camera, 100, 0);
  expect_vec(b.direction, {0, 0, -1});
  expect_vec(b.origin, {10, 10, -1});
}

TEST(Camera, OrthographicReversedZ) {
  rp_camera camera = make_camera(glm::mat4(1.0f), glm::orthoZO(-10.0f, 10.0f, -10.0f, 10.0f, 100.0f, 1.0f), 100, 100,
                                 RP_CAMERA_DEPTH_ZERO_TO_ONE);
  const rp_ray ray = camera_ray(camera, 75, 25);
  expect_vec(ray.direction, {0, 0, -1});
  expect_vec(ray.origin, {5, 5, -1});
  EXPECT_NEAR(ray.tmax, 99.0f, 1e-4f);
}

TEST(Camera, OrthographicSymmetricDepthRangeStartsBehindTheEye) {
  rp_camera camera = make_camera(glm::mat4(1.0f), glm::ortho(-10.0f, 10.0f, -10.0f, 10.0f, -50.0f, 50.0f), 100, 100);
  const rp_ray ray = camera_ray(camera, 50, 50);
  expect_vec(ray.direction, {0, 0, -1});
  expect_vec(ray.origin, {0, 0, 50});
  EXPECT_NEAR(ray.tmax, 100.0f, 1e-4f);
}

TEST(Camera, OffAxisFrustum) {
  rp_camera camera = make_camera(glm::mat4(1.0f), glm::frustum(-0.1f, 0.3f, -0.1f, 0.1f, 0.1f, 100.0f), 100, 100);
  const rp_ray ray = camera_ray(camera, 50, 50);
  const float s = 1.0f / std::sqrt(2.0f);
  expect_vec(ray.direction, {s, 0, -s});
  expect_vec(ray.origin, {0.1f, 0, -0.1f});
}

TEST(Camera, ViewMatrixMovesTheRayIntoTheWorld) {
  rp_camera camera = make_camera(glm::lookAt(glm::vec3(0, 0, 5), glm::vec3(0), glm::vec3(0, 1, 0)),
                                 glm::perspective(glm::radians(90.0f), 1.0f, 0.1f, 100.0f), 100, 100);
  const rp_ray ray = camera_ray(camera, 50, 50);
  expect_vec(ray.direction, {0, 0, -1});
  expect_vec(ray.origin, {0, 0, 4.9f});
  // Looking along +X from (1, 2, 3).
  camera = make_camera(glm::lookAt(glm::vec3(1, 2, 3), glm::vec3(2, 2, 3), glm::vec3(0, 1, 0)),
                       glm::perspective(glm::radians(90.0f), 1.0f, 0.5f, 100.0f), 100, 100);
  const rp_ray side = camera_ray(camera, 50, 50);
  expect_vec(side.direction, {1, 0, 0});
  expect_vec(side.origin, {1.5f, 2, 3});
}

TEST(Camera, LeftHandedDirect3DCamera) {
  rp_camera camera = make_camera(glm::lookAtLH(glm::vec3(0, 0, -5), glm::vec3(0), glm::vec3(0, 1, 0)),
                                 glm::perspectiveLH_ZO(glm::radians(90.0f), 1.0f, 0.1f, 100.0f), 100, 100,
                                 RP_CAMERA_DEPTH_ZERO_TO_ONE);
  const rp_ray ray = camera_ray(camera, 50, 50);
  expect_vec(ray.direction, {0, 0, 1});
  expect_vec(ray.origin, {0, 0, -4.9f});
  // Left of the screen is -X in a left-handed camera looking down +Z.
  const rp_ray left = camera_ray(camera, 0, 50);
  EXPECT_LT(left.direction[0], -0.5f);
}

TEST(Camera, PickDistanceIsMeasuredFromTheNearPlane) {
  Context context;
  Scene scene(context);
  const rp_sphere sphere = {{0, 0, -5}, 1, 7};
  ASSERT_EQ(rp_scene_add_spheres(scene, &sphere, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_hit hit = pick_one(scene, tutorial_camera(), 50, 50);
  EXPECT_EQ(hit.id, 7u);
  EXPECT_NEAR(hit.distance, 3.9f, kTol);
  expect_vec(hit.position, {0, 0, -4});
  expect_vec(hit.normal, {0, 0, 1});
}

TEST(Camera, WhatIsClippedIsNotPicked) {
  Context context;
  Scene scene(context);
  const rp_sphere spheres[2] = {{{0, 0, -0.05f}, 0.01f, 1}, {{0, 0, -150}, 1, 2}};  // before near, beyond far
  ASSERT_EQ(rp_scene_add_spheres(scene, spheres, 2), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_hit hit = pick_one(scene, tutorial_camera(), 50, 50);
  EXPECT_EQ(hit.id, RP_INVALID_ID);
  EXPECT_EQ(hit.distance, INFINITY);
  EXPECT_EQ(hit.flags, 0u);
}

TEST(Sphere, NearestOfTwoRoots) {
  Context context;
  Scene scene(context);
  const rp_sphere sphere = {{0, 0, -5}, 1, 3};
  ASSERT_EQ(rp_scene_add_spheres(scene, &sphere, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_hit hit = intersect_one(scene, {0, 0, 0}, {0, 0, -1});
  EXPECT_EQ(hit.id, 3u);
  EXPECT_EQ(hit.primitive, 0u);
  EXPECT_EQ(hit.part, 0u);
  EXPECT_FLOAT_EQ(hit.distance, 4.0f);
  expect_vec(hit.position, {0, 0, -4});
  expect_vec(hit.normal, {0, 0, 1});
  EXPECT_EQ(hit.uv[0], 0.0f);
  EXPECT_EQ(hit.uv[1], 0.0f);
}

TEST(Sphere, MissTangentInsideBehind) {
  Context context;
  Scene scene(context);
  const rp_sphere sphere = {{0, 0, -5}, 1, 3};
  ASSERT_EQ(rp_scene_add_spheres(scene, &sphere, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);

  EXPECT_EQ(intersect_one(scene, {1.5f, 0, 0}, {0, 0, -1}).id, RP_INVALID_ID);  // b^2 - c < 0

  const rp_hit tangent = intersect_one(scene, {1, 0, 0}, {0, 0, -1});
  EXPECT_EQ(tangent.id, 3u);
  EXPECT_FLOAT_EQ(tangent.distance, 5.0f);
  expect_vec(tangent.position, {1, 0, -5});
  expect_vec(tangent.normal, {1, 0, 0});

  const rp_hit inside = intersect_one(scene, {0, 0, -5}, {0, 0, -1});  // from inside: the far side
  EXPECT_EQ(inside.id, 3u);
  EXPECT_FLOAT_EQ(inside.distance, 1.0f);
  expect_vec(inside.position, {0, 0, -6});
  expect_vec(inside.normal, {0, 0, 1});  // faces the origin, so it points inward

  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, 1}).id, RP_INVALID_ID);  // sphere behind the ray

  const rp_hit unnormalised = intersect_one(scene, {0, 0, 0}, {0, 0, -8});  // direction need not be unit
  EXPECT_FLOAT_EQ(unnormalised.distance, 4.0f);
}

TEST(Sphere, SeveralInARowNearestWins) {
  Context context;
  Scene scene(context);
  const rp_sphere spheres[3] = {{{0, 0, -15}, 1, 30}, {{0, 0, -5}, 1, 10}, {{0, 0, -10}, 1, 20}};
  ASSERT_EQ(rp_scene_add_spheres(scene, spheres, 3), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}).id, 10u);
  EXPECT_EQ(intersect_one(scene, {0, 0, -20}, {0, 0, 1}).id, 30u);
  const rp_hit past_first = intersect_one(scene, {0, 0, 0}, {0, 0, -1}, 7.0f);  // tmin skips the first
  EXPECT_EQ(past_first.id, 20u);
  EXPECT_FLOAT_EQ(past_first.distance, 9.0f);
}

TEST(Sphere, MaxDistanceAndTmax) {
  Context context;
  Scene scene(context);
  const rp_sphere sphere = {{0, 0, -5}, 1, 3};
  ASSERT_EQ(rp_scene_add_spheres(scene, &sphere, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  rp_query query{};
  query.max_distance = 3.0f;
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}, 0, INFINITY, &query).id, RP_INVALID_ID);
  query.max_distance = 4.5f;
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}, 0, INFINITY, &query).id, 3u);
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}, 0, 3.5f).id, RP_INVALID_ID);
  const rp_hit empty = intersect_one(scene, {0, 0, 0}, {0, 0, -1}, 5.0f, 4.0f);  // tmin > tmax: plain miss
  EXPECT_EQ(empty.id, RP_INVALID_ID);
  EXPECT_EQ(empty.flags, 0u);
}

TEST(Sphere, SmallAndFarAway) {
  // The textbook b^2 - c in float gives false hits here; the stable form must not.
  Context context;
  Scene scene(context);
  const rp_sphere sphere = {{0, 0, -10000}, 0.01f, 1};
  ASSERT_EQ(rp_scene_add_spheres(scene, &sphere, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0.02f, 0, 0}, {0, 0, -1}).id, RP_INVALID_ID);
  EXPECT_EQ(intersect_one(scene, {0.0115f, 0, 0}, {0, 0, -1}).id, RP_INVALID_ID);
  const rp_hit hit = intersect_one(scene, {0.005f, 0, 0}, {0, 0, -1});
  EXPECT_EQ(hit.id, 1u);
  EXPECT_NEAR(hit.distance, 10000.0f - std::sqrt(0.01f * 0.01f - 0.005f * 0.005f), 2e-3f);
}

TEST(Sphere, AsLargeAndFarAsEmbreeAllows) {
  // Geometry may reach +-1.844e18; the squares in the sphere test must not overflow there.
  Context context;
  Scene scene(context);
  const rp_sphere spheres[2] = {{{0, 0, 0}, 1.8e18f, 1},       // a sky sphere around everything
                                {{1.7e18f, 0, 0}, 1e17f, 2}};  // large and far
  ASSERT_EQ(rp_scene_add_spheres(scene, spheres, 2), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_hit sky = intersect_one(scene, {0, 0, 0}, {0, 1, 0});  // from inside: the far side
  EXPECT_EQ(sky.id, 1u);
  EXPECT_FLOAT_EQ(sky.distance, 1.8e18f);
  expect_vec(sky.normal, {0, -1, 0});
  const rp_hit far = intersect_one(scene, {0, 0, 0}, {1, 0, 0});
  EXPECT_EQ(far.id, 2u);
  EXPECT_FLOAT_EQ(far.distance, 1.6e18f);
  expect_vec(far.normal, {-1, 0, 0});
}

TEST(Aabb, FacesAndNormals) {
  Context context;
  Scene scene(context);
  const rp_aabb box = {{-1, -1, -6}, {1, 1, -4}, 5};
  ASSERT_EQ(rp_scene_add_aabbs(scene, &box, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_hit front = intersect_one(scene, {0, 0, 0}, {0, 0, -1});
  EXPECT_EQ(front.id, 5u);
  EXPECT_FLOAT_EQ(front.distance, 4.0f);
  expect_vec(front.normal, {0, 0, 1});
  const rp_hit side = intersect_one(scene, {5, 0.5f, -5}, {-1, 0, 0});
  EXPECT_FLOAT_EQ(side.distance, 4.0f);
  expect_vec(side.position, {1, 0.5f, -5});
  expect_vec(side.normal, {1, 0, 0});
  const rp_hit below = intersect_one(scene, {0.5f, -3, -4.5f}, {0, 1, 0});
  EXPECT_FLOAT_EQ(below.distance, 2.0f);
  expect_vec(below.normal, {0, -1, 0});
  const rp_hit inside = intersect_one(scene, {0, 0, -5}, {0, 1, 0});
  EXPECT_FLOAT_EQ(inside.distance, 1.0f);
  expect_vec(inside.normal, {0, -1, 0});
  const rp_hit diagonal = intersect_one(scene, {3, 0, -3}, {-1, 0, -1});  // enters through x = 1 at z = -5
  EXPECT_NEAR(diagonal.distance, 2.0f * std::sqrt(2.0f), kTol);
  expect_vec(diagonal.position, {1, 0, -5});
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, 1}).id, RP_INVALID_ID);
  EXPECT_EQ(intersect_one(scene, {1.5f, 0, 0}, {0, 0, -1}).id, RP_INVALID_ID);
}

TEST(Aabb, FlatBoxIsAPickableRectangle) {
  Context context;
  Scene scene(context);
  const rp_aabb floor = {{-10, 0, -10}, {10, 0, 10}, 8};
  ASSERT_EQ(rp_scene_add_aabbs(scene, &floor, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_hit hit = intersect_one(scene, {1, 5, 2}, {0, -1, 0});
  EXPECT_EQ(hit.id, 8u);
  EXPECT_FLOAT_EQ(hit.distance, 5.0f);
  expect_vec(hit.normal, {0, 1, 0});
  const rp_hit from_below = intersect_one(scene, {1, -2, 2}, {0, 1, 0});
  EXPECT_FLOAT_EQ(from_below.distance, 2.0f);
  expect_vec(from_below.normal, {0, -1, 0});
}

TEST(Obb, RotatedFacesAndNormals) {
  Context context;
  Scene scene(context);
  // 90 degrees about +Y: local x -> world -z, local z -> world x. Half extents (1, 2, 3) become
  // world extents x +-3, y +-2, z +-1. The quaternion is deliberately not unit length.
  const float s = 2.0f * std::sqrt(0.5f);
  const rp_obb box = {{0, 0, -5}, {1, 2, 3}, {0, s, 0, s}, 9};
  ASSERT_EQ(rp_scene_add_obbs(scene, &box, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_hit front = intersect_one(scene, {0, 0, 0}, {0, 0, -1});
  EXPECT_EQ(front.id, 9u);
  EXPECT_NEAR(front.distance, 4.0f, kTol);
  expect_vec(front.normal, {0, 0, 1});
  const rp_hit side = intersect_one(scene, {10, 1, -5}, {-1, 0, 0});
  EXPECT_NEAR(side.distance, 7.0f, kTol);
  expect_vec(side.normal, {1, 0, 0});
  const rp_hit top = intersect_one(scene, {2.5f, 10, -5.5f}, {0, -1, 0});
  EXPECT_NEAR(top.distance, 8.0f, kTol);
  expect_vec(top.normal, {0, 1, 0});
  EXPECT_EQ(intersect_one(scene, {3.5f, 0, 0}, {0, 0, -1}).id, RP_INVALID_ID);  // outside x +-3
  const rp_hit inside = intersect_one(scene, {0, 0, -5}, {1, 0, 0});
  EXPECT_NEAR(inside.distance, 3.0f, kTol);
  expect_vec(inside.normal, {-1, 0, 0});
}

TEST(Obb, FortyFiveDegreesAboutZ) {
  Context context;
  Scene scene(context);
  // A unit cube (half extent 1) turned 45 degrees about Z: its faces have normals (+-1, +-1, 0)/sqrt2.
  const float c = std::cos(glm::radians(22.5f)), s = std::sin(glm::radians(22.5f));
  const rp_obb box = {{0, 0, 0}, {1, 1, 1}, {0, 0, s, c}, 4};
  ASSERT_EQ(rp_scene_add_obbs(scene, &box, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  // Along -X at height y = 0.5: hits the face x + y = sqrt2 at x = sqrt2 - 0.5.
  const rp_hit hit = intersect_one(scene, {5, 0.5f, 0}, {-1, 0, 0});
  EXPECT_EQ(hit.id, 4u);
  EXPECT_NEAR(hit.distance, 5.0f - (std::sqrt(2.0f) - 0.5f), kTol);
  const float r = std::sqrt(0.5f);
  expect_vec(hit.normal, {r, r, 0});
}

TEST(Mesh, BarycentricsPrimitiveAndBothSides) {
  Context context;
  Scene scene(context);
  const float vertices[] = {0, 0, -5, 2, 0, -5, 0, 2, -5, 10, 0, -5, 12, 0, -5, 10, 2, -5};
  const uint32_t indices[] = {0, 1, 2, 3, 4, 5};
  const rp_mesh mesh = {vertices, 6, 0, indices, 2, 77, nullptr, 0};
  ASSERT_EQ(rp_scene_add_mesh(scene, &mesh), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_hit hit = intersect_one(scene, {0.5f, 0.25f, 0}, {0, 0, -1});
  EXPECT_EQ(hit.id, 77u);
  EXPECT_EQ(hit.primitive, 0u);
  EXPECT_FLOAT_EQ(hit.distance, 5.0f);
  expect_vec(hit.position, {0.5f, 0.25f, -5});
  expect_vec(hit.normal, {0, 0, 1});
  EXPECT_NEAR(hit.uv[0], 0.25f, kTol);
  EXPECT_NEAR(hit.uv[1], 0.125f, kTol);
  const rp_hit back = intersect_one(scene, {10.5f, 1.0f, -10}, {0, 0, 1});  // two-sided, second triangle
  EXPECT_EQ(back.id, 77u);
  EXPECT_EQ(back.primitive, 1u);
  EXPECT_FLOAT_EQ(back.distance, 5.0f);
  expect_vec(back.normal, {0, 0, -1});
  EXPECT_NEAR(back.uv[0], 0.25f, kTol);
  EXPECT_NEAR(back.uv[1], 0.5f, kTol);
  EXPECT_EQ(intersect_one(scene, {1.5f, 1.5f, 0}, {0, 0, -1}).id, RP_INVALID_ID);  // beyond the hypotenuse
}

TEST(Mesh, StrideAndEmptyMesh) {
  Context context;
  Scene scene(context);
  // xyz plus a colour per vertex: stride 24 bytes.
  const float vertices[] = {-1, -1, -3, 9, 9, 9, 1, -1, -3, 9, 9, 9, 0, 1, -3, 9, 9, 9};
  const uint32_t indices[] = {0, 1, 2};
  const rp_mesh mesh = {vertices, 3, 24, indices, 1, 1, nullptr, 0};
  ASSERT_EQ(rp_scene_add_mesh(scene, &mesh), RP_OK);
  const rp_mesh empty = {nullptr, 0, 0, nullptr, 0, 2, nullptr, 0};
  ASSERT_EQ(rp_scene_add_mesh(scene, &empty), RP_OK);
  EXPECT_EQ(rp_scene_add_mesh(scene, &empty), RP_ERROR_INVALID_OPERATION);  // the empty mesh took id 2
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_hit hit = intersect_one(scene, {0, 0, 0}, {0, 0, -1});
  EXPECT_EQ(hit.id, 1u);
  EXPECT_FLOAT_EQ(hit.distance, 3.0f);
}

TEST(Scene, QueriesSeeTheLastCommit) {
  Context context;
  Scene scene(context);
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}).id, RP_INVALID_ID);  // never committed
  const rp_sphere first = {{0, 0, -10}, 1, 1};
  ASSERT_EQ(rp_scene_add_spheres(scene, &first, 1), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}).id, RP_INVALID_ID);  // added, not committed
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}).id, 1u);
  const rp_aabb nearer = {{-1, -1, -6}, {1, 1, -4}, 2};
  ASSERT_EQ(rp_scene_add_aabbs(scene, &nearer, 1), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}).id, 1u);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}).id, 2u);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);  // nothing changed: still fine
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}).id, 2u);
}

TEST(Scene, MissLayout) {
  Context context;
  Scene scene(context);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_hit miss = intersect_one(scene, {0, 0, 0}, {0, 0, -1});
  EXPECT_EQ(miss.id, RP_INVALID_ID);
  EXPECT_EQ(miss.distance, INFINITY);
  EXPECT_EQ(miss.primitive, 0u);
  EXPECT_EQ(miss.flags, 0u);
  EXPECT_EQ(miss.part, 0u);
  static_assert(sizeof(rp_hit) == 56, "rp_hit is 56 bytes");
}

TEST(Api, VersionAndResultStrings) {
  EXPECT_EQ(rp_version(), RAYPICK_VERSION_MAJOR * 10000u + RAYPICK_VERSION_MINOR * 100u + RAYPICK_VERSION_PATCH);
  EXPECT_STREQ(rp_result_string(RP_OK), "ok");
  EXPECT_STREQ(rp_result_string(RP_ERROR_INVALID_ARGUMENT), "invalid argument");
  EXPECT_STREQ(c_result_string(1234), "unknown result");  // as a C caller may pass it
  EXPECT_NE(rp_last_error(), nullptr);
}

// Ordinary lookAt cameras far from the origin (up to 1,000 km) pick what they look at: the
// invertibility check once used an absolute tolerance on projection * view and refused about half
// of those within 1e5 of the origin.
TEST(FarCameras, PickTheObjectTheyLookAt) {
  rptest::Context context;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int cameras = 0;
  for (double reach : {1e3, 1e4, 1e5, 1e6}) {
    for (int i = 0; i < 50; ++i) {
      const glm::dvec3 eye(reach * unit(rng), reach * unit(rng), reach * unit(rng));
      const glm::dvec3 ahead = glm::normalize(glm::dvec3(unit(rng), unit(rng), unit(rng)));
      const glm::dvec3 target = eye + 20.0 * ahead;
      rptest::Scene scene(context);
      const rp_sphere ball = {{float(target.x), float(target.y), float(target.z)}, 2.0f, 77};
      ASSERT_EQ(rp_scene_add_spheres(scene, &ball, 1), RP_OK);
      ASSERT_EQ(rp_scene_commit(scene), RP_OK);
      const glm::mat4 view = glm::lookAt(glm::vec3(eye), glm::vec3(target), glm::vec3(0, 1, 0));
      const glm::mat4 projection = glm::perspective(glm::radians(60.0f), 1920.0f / 1080.0f, 0.1f, 5000.0f);
      const rp_camera camera = rptest::make_camera(view, projection, 1920, 1080);
      const rp_hit hit = rptest::pick_one(scene, camera, 960, 540);
      EXPECT_EQ(hit.id, 77u) << "eye " << eye.x << ", " << eye.y << ", " << eye.z << ": " << rp_last_error();
      if (hit.id == 77u) {
        EXPECT_NEAR(hit.distance, 18.0, 0.5) << "eye at reach " << reach;
      }
      ++cameras;
    }
  }
  EXPECT_EQ(cameras, 200);
}
