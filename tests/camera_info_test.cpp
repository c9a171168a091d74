// The camera mistakes raypick catches (a view that is not affine, a transposed one) and what it
// lets an engine check: rp_camera_get_info's derived planes and conventions, and a hit's
// distance from the eye rather than from the near plane.
#include "support.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>

namespace {

using testing::HasSubstr;

const glm::vec3 kEye(1, 2, 3), kTarget(1, 2, -7);

rp_camera_info info_of(const rp_camera& camera) {
  rp_camera_info info;
  std::memset(&info, 0xAB, sizeof info);
  EXPECT_EQ(rp_camera_get_info(&camera, &info), RP_OK) << rp_last_error();
  return info;
}

void expect_near(double value, double expected, const char* what) {
  EXPECT_NEAR(value, expected, 1e-6 * std::max(1.0, std::fabs(expected))) << what;
}

}  // namespace

TEST(CameraChecks, AViewThatIsNotAffineIsRefusedNamingTheElement) {
  rptest::Context context;
  rptest::Scene scene(context);
  const rp_sphere sphere = {{1, 2, -7}, 1, 1};
  ASSERT_EQ(rp_scene_add_spheres(scene, &sphere, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const glm::mat4 view = glm::lookAt(kEye, kTarget, glm::vec3(0, 1, 0));
  const glm::mat4 projection = glm::perspective(glm::radians(60.0f), 1.0f, 0.1f, 100.0f);
  EXPECT_EQ(rptest::pick_one(scene, rptest::make_camera(view, projection, 100, 100), 50, 50).id, 1u);

  struct Bad {
    const char* name;
    glm::mat4 view;
    const char* words;
  };
  glm::mat4 scaled_w = view;
  scaled_w[3][3] = 2.0f;
  glm::mat4 projective = view;
  projective[2][3] = 0.5f;
  const Bad cases[] = {
      {"transposed (row-major)", glm::transpose(view), "camera.view[3] (row 3, column 0) is -1"},
      {"w of 2", scaled_w, "camera.view[15] (row 3, column 3) is 2"},
      {"projective", projective, "camera.view[11] (row 3, column 2) is 0.5"},
  };
  for (const Bad& bad : cases) {
    const rp_camera camera = rptest::make_camera(bad.view, projection, 100, 100);
    rp_hit hit;
    std::memset(&hit, 0x5A, sizeof hit);
    const rp_hit untouched = hit;
    const float xy[2] = {50, 50};
    EXPECT_EQ(rp_pick(scene, &camera, xy, 1, &hit, nullptr), RP_ERROR_INVALID_ARGUMENT) << bad.name;
    EXPECT_THAT(rp_last_error(), HasSubstr(bad.words)) << bad.name;
    EXPECT_THAT(rp_last_error(), HasSubstr("is it transposed (row-major)?"));
    EXPECT_EQ(std::memcmp(&hit, &untouched, sizeof hit), 0) << bad.name;
    rp_ray ray;
    EXPECT_EQ(rp_camera_ray(&camera, 50, 50, &ray), RP_ERROR_INVALID_ARGUMENT) << bad.name;
    rp_camera_info info;
    EXPECT_EQ(rp_camera_get_info(&camera, &info), RP_ERROR_INVALID_ARGUMENT) << bad.name;
  }
}

TEST(CameraChecks, InfoGivesThePlanesAndConventionsRaypickDerived) {
  const glm::mat4 view = glm::lookAt(kEye, kTarget, glm::vec3(0, 1, 0));
  const float n = 0.1f, f = 100.0f;
  struct Case {
    const char* name;
    glm::mat4 projection;
    uint32_t flags;
    double near_distance, far_distance;
    uint32_t orthographic, reversed_z, infinite_far;
  };
  const float t = 1.0f / std::tan(glm::radians(30.0f));
  glm::mat4 reversed_infinite(0.0f);  // D3D-style reversed-Z, infinite far, depth [0, 1]
  reversed_infinite[0][0] = t;
  reversed_infinite[1][1] = t;
  reversed_infinite[2][3] = -1.0f;
  reversed_infinite[3][2] = n;
  const Case cases[] = {
      {"perspective", glm::perspective(glm::radians(60.0f), 1.0f, n, f), 0, n, f, 0, 0, 0},
      {"perspectiveZO", glm::perspectiveZO(glm::radians(60.0f), 1.0f, n, f), RP_CAMERA_DEPTH_ZERO_TO_ONE, n, f, 0, 0,
       0},
      {"infinite far", glm::infinitePerspective(glm::radians(60.0f), 1.0f, n), 0, n, INFINITY, 0, 0, 1},
      {"reversed-Z, infinite far", reversed_infinite, RP_CAMERA_DEPTH_ZERO_TO_ONE, n, INFINITY, 0, 1, 1},
      {"orthographic", glm::ortho(-10.0f, 10.0f, -10.0f, 10.0f, 1.0f, 50.0f), 0, 1, 50, 1, 0, 0},
      {"orthographic, near behind the eye", glm::ortho(-10.0f, 10.0f, -10.0f, 10.0f, -5.0f, 50.0f), 0, -5, 50, 1, 0, 0},
  };
  for (const Case& c : cases) {
    const rp_camera_info info = info_of(rptest::make_camera(view, c.projection, 640, 480, c.flags));
    expect_near(info.near_distance, c.near_distance, c.name);
    if (std::isinf(c.far_distance))
      EXPECT_EQ(info.far_distance, INFINITY) << c.name;
    else
      expect_near(info.far_distance, c.far_distance, c.name);
    EXPECT_EQ(info.orthographic, c.orthographic) << c.name;
    EXPECT_EQ(info.reversed_z, c.reversed_z) << c.name;
    EXPECT_EQ(info.infinite_far, c.infinite_far) << c.name;
    for (int k = 0; k < 3; ++k) {
      expect_near(info.eye[k], kEye[k], c.name);
      expect_near(info.forward[k], k == 2 ? -1.0 : 0.0, c.name);
    }
  }
  // The engine's mistake: a [0, 1] projection passed as [-1, 1] shows as another near plane.
  const rp_camera_info wrong =
      info_of(rptest::make_camera(view, glm::perspectiveZO(glm::radians(60.0f), 1.0f, n, f), 640, 480));
  EXPECT_LT(wrong.near_distance, 0.6 * n);
  // A view with a scale: distances in world units.
  const glm::mat4 scaled = glm::scale(glm::mat4(1), glm::vec3(2.0f)) * view;
  const rp_camera_info world =
      info_of(rptest::make_camera(scaled, glm::perspective(glm::radians(60.0f), 1.0f, n, f), 640, 480));
  expect_near(world.near_distance, 0.5 * n, "scaled view");
  expect_near(world.far_distance, 0.5 * f, "scaled view");

  rp_camera_info info;
  const rp_camera camera = rptest::make_camera(view, glm::perspective(1.0f, 1.0f, n, f), 10, 10);
  EXPECT_EQ(rp_camera_get_info(nullptr, &info), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(rp_camera_get_info(&camera, nullptr), RP_ERROR_INVALID_ARGUMENT);
}

TEST(CameraChecks, EyeDistanceIsTheHitsDistancePlusTheNearPlanes) {
  rptest::Context context;
  rptest::Scene scene(context);
  // A sphere whose front is 13.35 from the eye, seen with the near plane at 0.5.
  const rp_sphere sphere = {{kEye.x, kEye.y, kEye.z - 14.35f}, 1, 1};
  ASSERT_EQ(rp_scene_add_spheres(scene, &sphere, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const glm::mat4 view = glm::lookAt(kEye, kTarget, glm::vec3(0, 1, 0));
  const rp_camera perspective =
      rptest::make_camera(view, glm::perspective(glm::radians(60.0f), 1.0f, 0.5f, 100.0f), 100, 100);
  const rp_hit hit = rptest::pick_one(scene, perspective, 50, 50);
  ASSERT_EQ(hit.id, 1u);
  EXPECT_NEAR(hit.distance, 12.85f, 2e-5f);
  float from_eye = 0;
  ASSERT_EQ(rp_camera_eye_distance(&perspective, &hit, &from_eye), RP_OK) << rp_last_error();
  EXPECT_NEAR(from_eye, 13.35f, 2e-5f);
  // Off the axis too: the eye, the near-plane origin and the hit are on one line.
  const rp_hit side = rptest::pick_one(scene, perspective, 52, 47);
  ASSERT_EQ(side.id, 1u);
  rp_ray ray;
  ASSERT_EQ(rp_camera_ray(&perspective, 52, 47, &ray), RP_OK);
  const float to_origin = glm::length(glm::vec3(ray.origin[0], ray.origin[1], ray.origin[2]) - kEye);
  ASSERT_EQ(rp_camera_eye_distance(&perspective, &side, &from_eye), RP_OK);
  EXPECT_NEAR(from_eye, side.distance + to_origin, 2e-5f);

  // Orthographic: along the view axis from the plane of the eye.
  const rp_camera ortho = rptest::make_camera(view, glm::ortho(-4.0f, 4.0f, -4.0f, 4.0f, 2.0f, 50.0f), 100, 100);
  const rp_hit flat = rptest::pick_one(scene, ortho, 50, 50);
  ASSERT_EQ(flat.id, 1u);
  EXPECT_NEAR(flat.distance, 11.35f, 2e-5f);
  ASSERT_EQ(rp_camera_eye_distance(&ortho, &flat, &from_eye), RP_OK);
  EXPECT_NEAR(from_eye, 13.35f, 2e-5f);

  const rp_hit miss = rptest::pick_one(scene, perspective, 1, 1);
  ASSERT_EQ(miss.id, RP_INVALID_ID);
  ASSERT_EQ(rp_camera_eye_distance(&perspective, &miss, &from_eye), RP_OK);
  EXPECT_EQ(from_eye, INFINITY);
  float untouched = 7;
  EXPECT_EQ(rp_camera_eye_distance(nullptr, &hit, &untouched), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(rp_camera_eye_distance(&perspective, nullptr, &untouched), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(rp_camera_eye_distance(&perspective, &hit, nullptr), RP_ERROR_INVALID_ARGUMENT);
  rp_camera transposed = perspective;
  const glm::mat4 t = glm::transpose(view);
  std::memcpy(transposed.view, &t[0][0], sizeof transposed.view);
  EXPECT_EQ(rp_camera_eye_distance(&transposed, &hit, &untouched), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(untouched, 7.0f);
}

// A projection scaling x and y by 1e-18 or less: the pixel maps' huge terms cancelled and turned
// the centre ray 45 degrees off the view axis, while rp_camera_get_info reported the axis. Such a
// projection is refused by every camera call; one scaling by 1e-6 (a 179.9998-degree view) still
// gives the centre ray along the axis.
TEST(CameraChecks, AProjectionTooWideToUnprojectPreciselyIsRefused) {
  const glm::mat4 view = glm::lookAt(kEye, kTarget, glm::vec3(0, 1, 0));
  for (float scale : {1e-18f, 1e-20f, 1e-30f}) {
    glm::mat4 projection = glm::perspective(glm::radians(60.0f), 1.0f, 0.1f, 100.0f);
    projection[0][0] = projection[1][1] = scale;
    const rp_camera camera = rptest::make_camera(view, projection, 64, 64);
    rp_ray ray = {{7, 7, 7}, {7, 7, 7}, 7, 7};
    EXPECT_EQ(rp_camera_ray(&camera, 32, 32, &ray), RP_ERROR_INVALID_ARGUMENT) << scale;
    EXPECT_THAT(rp_last_error(), HasSubstr("camera.projection cannot be unprojected precisely"));
    EXPECT_EQ(ray.origin[0], 7.0f) << "untouched";
    rp_camera_info info;
    EXPECT_EQ(rp_camera_get_info(&camera, &info), RP_ERROR_INVALID_ARGUMENT);
  }
  glm::mat4 wide = glm::perspective(glm::radians(60.0f), 1.0f, 0.1f, 100.0f);
  wide[0][0] = wide[1][1] = 1e-6f;
  const rp_camera camera = rptest::make_camera(view, wide, 64, 64);
  rp_ray ray;
  ASSERT_EQ(rp_camera_ray(&camera, 32, 32, &ray), RP_OK) << rp_last_error();
  EXPECT_NEAR(ray.direction[0], 0.0f, 1e-6f);
  EXPECT_NEAR(ray.direction[1], 0.0f, 1e-6f);
  EXPECT_NEAR(ray.direction[2], -1.0f, 1e-6f);
  EXPECT_NEAR(ray.origin[0], 1.0f, 1e-5f);
  EXPECT_NEAR(ray.origin[1], 2.0f, 1e-5f);
}

// Left-handed engines (Direct3D, Irrlicht, Unity) look along +z of their eye space: the info of a
// left-handed camera is its right-handed mirror's, and both pick the same object at the same
// distance. Irrlicht's own camera: near 0.5, far 4000, depth [0, 1].
TEST(CameraChecks, LeftHandedCamerasReportWhatTheyWereMadeWith) {
  rptest::Context context;
  rptest::Scene scene(context);
  const rp_sphere sphere = {{1.5f, 2.5f, -9}, 1, 7};
  ASSERT_EQ(rp_scene_add_spheres(scene, &sphere, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const float n = 0.5f, f = 4000.0f, fov = glm::radians(60.0f);
  const float t = 1.0f / std::tan(fov * 0.5f);
  glm::mat4 reversed_infinite_rh(0.0f), reversed_infinite_lh(0.0f);  // depth [0, 1], near at 1
  reversed_infinite_rh[0][0] = reversed_infinite_lh[0][0] = t;
  reversed_infinite_rh[1][1] = reversed_infinite_lh[1][1] = t;
  reversed_infinite_rh[2][3] = -1.0f;
  reversed_infinite_lh[2][3] = 1.0f;
  reversed_infinite_rh[3][2] = reversed_infinite_lh[3][2] = n;
  struct Case {
    const char* name;
    glm::mat4 right, left;
    uint32_t flags;
    double near_distance, far_distance;
    uint32_t orthographic, reversed_z;
  };
  const Case cases[] = {
      {"perspective", glm::perspectiveRH_NO(fov, 1.0f, n, f), glm::perspectiveLH_NO(fov, 1.0f, n, f), 0, n, f, 0, 0},
      {"perspective, depth [0, 1] (Irrlicht, D3D)", glm::perspectiveRH_ZO(fov, 1.0f, n, f),
       glm::perspectiveLH_ZO(fov, 1.0f, n, f), RP_CAMERA_DEPTH_ZERO_TO_ONE, n, f, 0, 0},
      {"reversed-Z", glm::perspectiveRH_ZO(fov, 1.0f, f, n), glm::perspectiveLH_ZO(fov, 1.0f, f, n),
       RP_CAMERA_DEPTH_ZERO_TO_ONE, n, f, 0, 1},
      {"infinite far", glm::infinitePerspectiveRH(fov, 1.0f, n), glm::infinitePerspectiveLH(fov, 1.0f, n), 0, n,
       INFINITY, 0, 0},
      {"reversed-Z, infinite far", reversed_infinite_rh, reversed_infinite_lh, RP_CAMERA_DEPTH_ZERO_TO_ONE, n,
       INFINITY, 0, 1},
      {"orthographic", glm::orthoRH_NO(-4.0f, 4.0f, -4.0f, 4.0f, 2.0f, 50.0f),
       glm::orthoLH_NO(-4.0f, 4.0f, -4.0f, 4.0f, 2.0f, 50.0f), 0, 2, 50, 1, 0},
      {"orthographic, depth [0, 1]", glm::orthoRH_ZO(-4.0f, 4.0f, -4.0f, 4.0f, 2.0f, 50.0f),
       glm::orthoLH_ZO(-4.0f, 4.0f, -4.0f, 4.0f, 2.0f, 50.0f), RP_CAMERA_DEPTH_ZERO_TO_ONE, 2, 50, 1, 0},
      {"orthographic, near behind the eye", glm::orthoRH_NO(-4.0f, 4.0f, -4.0f, 4.0f, -5.0f, 50.0f),
       glm::orthoLH_NO(-4.0f, 4.0f, -4.0f, 4.0f, -5.0f, 50.0f), 0, -5, 50, 1, 0},
  };
  const glm::vec3 target = kTarget + glm::vec3(0.5f, 0.5f, 0);
  const glm::vec3 toward = glm::normalize(target - kEye);
  for (const Case& c : cases) {
    for (int handed = 0; handed < 2; ++handed) {
      const glm::mat4 view = handed ? glm::lookAtLH(kEye, target, glm::vec3(0, 1, 0))
                                    : glm::lookAtRH(kEye, target, glm::vec3(0, 1, 0));
      const rp_camera camera = rptest::make_camera(view, handed ? c.left : c.right, 100, 100, c.flags);
      const std::string name = std::string(c.name) + (handed ? ", left-handed" : ", right-handed");
      const rp_camera_info info = info_of(camera);
      expect_near(info.near_distance, c.near_distance, name.c_str());
      if (std::isinf(c.far_distance))
        EXPECT_EQ(info.far_distance, INFINITY) << name;
      else
        // A float matrix holds the far plane to within about far^2 / near float epsilons.
        EXPECT_NEAR(info.far_distance, c.far_distance, 2.4e-7 * c.far_distance * c.far_distance / n) << name;
      EXPECT_EQ(info.orthographic, c.orthographic) << name;
      EXPECT_EQ(info.reversed_z, c.reversed_z) << name;
      EXPECT_EQ(info.infinite_far, std::isinf(c.far_distance) ? 1u : 0u) << name;
      for (int k = 0; k < 3; ++k) {
        expect_near(info.eye[k], kEye[k], name.c_str());
        expect_near(info.forward[k], toward[k], name.c_str());
      }
      // The centre click hits the sphere in front, and its distance from the eye is positive.
      const rp_hit hit = rptest::pick_one(scene, camera, 50, 50);
      ASSERT_EQ(hit.id, 7u) << name;
      float from_eye = 0;
      ASSERT_EQ(rp_camera_eye_distance(&camera, &hit, &from_eye), RP_OK);
      const glm::vec3 at(hit.position[0], hit.position[1], hit.position[2]);
      const float expected = c.orthographic ? glm::dot(at - kEye, toward) : glm::length(at - kEye);
      EXPECT_NEAR(from_eye, expected, 2e-5f * expected) << name;
      EXPECT_GT(from_eye, 0.0f) << name;
    }
  }
}

// A [0, 1] reversed-Z projection passed without its flag maps clip depth -1 behind the eye: no
// engine means that, and the message names the flag. Its plain [0, 1] kin cannot be told from a
// [-1, 1] projection with a nearer plane, and is accepted (its info shows the halved near plane).
TEST(CameraChecks, APerspectiveDepthRangeBehindTheEyeIsRefusedNamingTheFlag) {
  rptest::Context context;
  rptest::Scene scene(context);
  const rp_sphere sphere = {{1, 2, -7}, 1, 1};
  ASSERT_EQ(rp_scene_add_spheres(scene, &sphere, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const float fov = glm::radians(60.0f), t = 1.0f / std::tan(fov * 0.5f);
  glm::mat4 reversed_infinite(0.0f);
  reversed_infinite[0][0] = reversed_infinite[1][1] = t;
  reversed_infinite[2][3] = 1.0f;  // left-handed, as Irrlicht's
  reversed_infinite[3][2] = 0.5f;
  const struct {
    const char* name;
    glm::mat4 view, projection;
  } cases[] = {
      {"reversed-Z, right-handed", glm::lookAtRH(kEye, kTarget, glm::vec3(0, 1, 0)),
       glm::perspectiveRH_ZO(fov, 1.0f, 100.0f, 0.1f)},
      {"reversed-Z, left-handed", glm::lookAtLH(kEye, kTarget, glm::vec3(0, 1, 0)),
       glm::perspectiveLH_ZO(fov, 1.0f, 100.0f, 0.1f)},
      {"reversed-Z, infinite far, left-handed", glm::lookAtLH(kEye, kTarget, glm::vec3(0, 1, 0)), reversed_infinite},
  };
  for (const auto& c : cases) {
    const rp_camera wrong = rptest::make_camera(c.view, c.projection, 100, 100);
    rp_hit hit;
    std::memset(&hit, 0x5A, sizeof hit);
    const rp_hit untouched = hit;
    const float xy[2] = {50, 50};
    EXPECT_EQ(rp_pick(scene, &wrong, xy, 1, &hit, nullptr), RP_ERROR_INVALID_ARGUMENT) << c.name;
    EXPECT_THAT(rp_last_error(), HasSubstr("behind the eye")) << c.name;
    EXPECT_THAT(rp_last_error(), HasSubstr("needs RP_CAMERA_DEPTH_ZERO_TO_ONE in camera.flags")) << c.name;
    EXPECT_EQ(std::memcmp(&hit, &untouched, sizeof hit), 0) << c.name;
    rp_camera_info info;
    EXPECT_EQ(rp_camera_get_info(&wrong, &info), RP_ERROR_INVALID_ARGUMENT) << c.name;
    rp_ray ray;
    EXPECT_EQ(rp_camera_ray(&wrong, 50, 50, &ray), RP_ERROR_INVALID_ARGUMENT) << c.name;
    // With the flag: the sphere.
    const rp_camera right = rptest::make_camera(c.view, c.projection, 100, 100, RP_CAMERA_DEPTH_ZERO_TO_ONE);
    EXPECT_EQ(rptest::pick_one(scene, right, 50, 50).id, 1u) << c.name << ": " << rp_last_error();
  }
  // Irrlicht's projection without the flag: accepted, its near plane at about half of 0.5.
  const rp_camera_info halved = info_of(rptest::make_camera(
      glm::lookAtLH(kEye, kTarget, glm::vec3(0, 1, 0)), glm::perspectiveLH_ZO(fov, 1.0f, 0.5f, 4000.0f), 100, 100));
  EXPECT_NEAR(halved.near_distance, 0.5 * 4000.0 / (2 * 4000.0 - 0.5), 1e-5);
}

TEST(CameraChecks, EyeDistancesOfABatchAreTheSingleCallsBitForBit) {
  rptest::Context context;
  rptest::Scene scene(context);
  const rp_sphere spheres[2] = {{{kEye.x, kEye.y, kEye.z - 14.35f}, 1, 1}, {{kEye.x + 3, kEye.y, kEye.z - 20}, 2, 2}};
  ASSERT_EQ(rp_scene_add_spheres(scene, spheres, 2), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const glm::mat4 view = glm::lookAt(kEye, kTarget, glm::vec3(0, 1, 0));
  const rp_camera cameras[2] = {
      rptest::make_camera(view, glm::perspective(glm::radians(60.0f), 1.0f, 0.5f, 100.0f), 100, 100),
      rptest::make_camera(view, glm::ortho(-6.0f, 6.0f, -6.0f, 6.0f, 2.0f, 50.0f), 100, 100)};
  for (const rp_camera& camera : cameras) {
    std::vector<float> xy;
    for (int j = 0; j < 100; j += 3)
      for (int i = 0; i < 100; i += 3) xy.insert(xy.end(), {i + 0.5f, j + 0.5f});
    const size_t count = xy.size() / 2;
    std::vector<rp_hit> hits(count);
    ASSERT_EQ(rp_pick(scene, &camera, xy.data(), count, hits.data(), nullptr), RP_OK);
    std::vector<float> distances(count, -1.0f);
    ASSERT_EQ(rp_camera_eye_distances(&camera, hits.data(), count, distances.data()), RP_OK) << rp_last_error();
    size_t hit_count = 0;
    for (size_t i = 0; i < count; ++i) {
      float single = -1;
      ASSERT_EQ(rp_camera_eye_distance(&camera, &hits[i], &single), RP_OK);
      EXPECT_EQ(std::memcmp(&single, &distances[i], sizeof single), 0) << i;
      hit_count += hits[i].id != RP_INVALID_ID;
    }
    EXPECT_GT(hit_count, 10u);
    EXPECT_LT(hit_count, count);
    // Bad input: nothing written.
    std::vector<float> before = distances;
    EXPECT_EQ(rp_camera_eye_distances(nullptr, hits.data(), count, distances.data()), RP_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(rp_camera_eye_distances(&camera, nullptr, count, distances.data()), RP_ERROR_INVALID_ARGUMENT);
    EXPECT_THAT(rp_last_error(), HasSubstr("hits"));
    EXPECT_EQ(rp_camera_eye_distances(&camera, hits.data(), count, nullptr), RP_ERROR_INVALID_ARGUMENT);
    EXPECT_THAT(rp_last_error(), HasSubstr("distances"));
    rp_camera transposed = camera;
    const glm::mat4 t = glm::transpose(view);
    std::memcpy(transposed.view, &t[0][0], sizeof transposed.view);
    EXPECT_EQ(rp_camera_eye_distances(&transposed, hits.data(), count, distances.data()), RP_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(distances, before);
    EXPECT_EQ(rp_camera_eye_distances(&camera, nullptr, 0, nullptr), RP_OK);
  }
}
