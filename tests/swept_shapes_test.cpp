// Capsules and cylinders: hand-worked hits (body, caps, rims, inside, grazing, along the axis),
// sizes from 1e-4 to 1e6 at distances from 1 to 1e9, a capsule that is a sphere, non-uniformly
// scaled instances against the reference, every query feature, marquees, updates and bad input.
#include "reference.hpp"
#include "support.hpp"

#include <glm/gtc/matrix_inverse.hpp>

#include <cfloat>

using namespace rptest;

namespace {

// Along y from -1 to 1, radius 0.5.
const rp_capsule kCapsule = {{0, -1, 0}, {0, 1, 0}, 0.5f, 1};
const rp_cylinder kCylinder = {{0, -1, 0}, {0, 1, 0}, 0.5f, 2};

void expect_hit(const rp_hit& hit, rp_id id, float distance, glm::vec3 normal, const char* what) {
  EXPECT_EQ(hit.id, id) << what;
  EXPECT_NEAR(hit.distance, distance, 2e-6f * (1 + distance)) << what;
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(hit.normal[k], normal[k], 1e-5f) << what << " normal[" << k << "]";
}

struct OneShape {
  Context context;
  Scene scene{context};
  OneShape(const rp_capsule* capsule, const rp_cylinder* cylinder) {
    if (capsule) {
      EXPECT_EQ(rp_scene_add_capsules(scene, capsule, 1), RP_OK) << rp_last_error();
    }
    if (cylinder) {
      EXPECT_EQ(rp_scene_add_cylinders(scene, cylinder, 1), RP_OK) << rp_last_error();
    }
    EXPECT_EQ(rp_scene_commit(scene), RP_OK);
  }
};

}  // namespace

TEST(Capsules, HandWorkedHits) {
  OneShape s(&kCapsule, nullptr);
  expect_hit(intersect_one(s.scene, {0, 0, -5}, {0, 0, 1}), 1, 4.5f, {0, 0, -1}, "the body, head on");
  expect_hit(intersect_one(s.scene, {0, 0.3f, -5}, {0, 0, 2}), 1, 4.5f, {0, 0, -1}, "direction of length 2");
  // Along the axis: the end sphere's pole, at y = 1.5.
  expect_hit(intersect_one(s.scene, {0, 5, 0}, {0, -1, 0}), 1, 3.5f, {0, 1, 0}, "along the axis, from above");
  expect_hit(intersect_one(s.scene, {0, -5, 0}, {0, 1, 0}), 1, 3.5f, {0, -1, 0}, "along the axis, from below");
  // Into the end sphere off the pole: from (0, 5, 0.3) down, it meets y = 1 + sqrt(0.25 - 0.09) = 1.4.
  expect_hit(intersect_one(s.scene, {0, 5, 0.3f}, {0, -1, 0}), 1, 3.6f, glm::normalize(glm::vec3(0, 0.4f, 0.3f)),
             "the cap sphere, off the pole");
  // Where body and cap meet (y = 1): the normal is across the axis there.
  expect_hit(intersect_one(s.scene, {-5, 1, 0}, {1, 0, 0}), 1, 4.5f, {-1, 0, 0}, "the seam of body and cap");
  // From inside: the far side, normal facing the origin; culled with CULL_BACK_FACES.
  expect_hit(intersect_one(s.scene, {0, 0, 0}, {1, 0, 0}), 1, 0.5f, {-1, 0, 0}, "from inside the body");
  expect_hit(intersect_one(s.scene, {0, 0.9f, 0}, {0, 1, 0}), 1, 0.6f, {0, -1, 0}, "from inside, along the axis");
  rp_query cull = {};
  cull.flags = RP_QUERY_CULL_BACK_FACES;
  EXPECT_EQ(intersect_one(s.scene, {0, 0, 0}, {1, 0, 0}, 0, INFINITY, &cull).id, RP_INVALID_ID);
  EXPECT_EQ(intersect_one(s.scene, {0, 0, -5}, {0, 0, 1}, 0, INFINITY, &cull).id, 1u) << "front faces stay";
  // Grazing: just inside and just outside the silhouette, beside the body and beyond the cap.
  EXPECT_EQ(intersect_one(s.scene, {0.4999f, 0, -5}, {0, 0, 1}).id, 1u);
  EXPECT_EQ(intersect_one(s.scene, {0.5001f, 0, -5}, {0, 0, 1}).id, RP_INVALID_ID);
  EXPECT_EQ(intersect_one(s.scene, {0, 1.4999f, -5}, {0, 0, 1}).id, 1u);
  EXPECT_EQ(intersect_one(s.scene, {0, 1.5001f, -5}, {0, 0, 1}).id, RP_INVALID_ID);
  // tmin past the entry: the exit; tmax short of it: nothing.
  expect_hit(intersect_one(s.scene, {0, 0, -5}, {0, 0, 1}, 4.6f), 1, 5.5f, {0, 0, -1}, "tmin inside");
  EXPECT_EQ(intersect_one(s.scene, {0, 0, -5}, {0, 0, 1}, 0, 4.4f).id, RP_INVALID_ID);
  // A ray that passes the segment's line but not the capsule.
  EXPECT_EQ(intersect_one(s.scene, {0, 3, -5}, {0, 0, 1}).id, RP_INVALID_ID);
}

TEST(Cylinders, HandWorkedHits) {
  OneShape s(nullptr, &kCylinder);
  expect_hit(intersect_one(s.scene, {0, 0, -5}, {0, 0, 1}), 2, 4.5f, {0, 0, -1}, "the side");
  expect_hit(intersect_one(s.scene, {0, 5, 0}, {0, -1, 0}), 2, 4.0f, {0, 1, 0}, "along the axis: the top disc");
  expect_hit(intersect_one(s.scene, {0.3f, -5, 0.2f}, {0, 1, 0}), 2, 4.0f, {0, -1, 0}, "the bottom disc");
  // Down a diagonal onto the top disc at (0, 1, -0.4), inside its rim.
  const glm::vec3 down = glm::normalize(glm::vec3(0, -1, 1));
  expect_hit(intersect_one(s.scene, glm::vec3(0, 1, -0.4f) - 3.0f * down, down), 2, 3.0f, {0, 1, 0}, "disc, diagonal");
  // The same diagonal onto the side at (0, 0.9, -0.5), just below the rim.
  expect_hit(intersect_one(s.scene, glm::vec3(0, 0.9f, -0.5f) - 3.0f * down, down), 2, 3.0f, {0, 0, -1},
             "side, diagonal");
  // Beyond the rim: a capsule would be hit there, the cylinder is not.
  EXPECT_EQ(intersect_one(s.scene, {0, 1.2f, -5}, {0, 0, 1}).id, RP_INVALID_ID);
  EXPECT_EQ(intersect_one(s.scene, {0.52f, 5, 0}, {0, -1, 0}).id, RP_INVALID_ID) << "outside the rim, along the axis";
  EXPECT_EQ(intersect_one(s.scene, {0.48f, 5, 0}, {0, -1, 0}).id, 2u) << "inside the rim, along the axis";
  // From inside: out through the side, or out through a disc.
  expect_hit(intersect_one(s.scene, {0, 0, 0}, {0, 0, -1}), 2, 0.5f, {0, 0, 1}, "from inside, the side");
  expect_hit(intersect_one(s.scene, {0, 0.5f, 0}, {0, 1, 0}), 2, 0.5f, {0, -1, 0}, "from inside, a disc");
  rp_query cull = {};
  cull.flags = RP_QUERY_CULL_BACK_FACES;
  EXPECT_EQ(intersect_one(s.scene, {0, 0.5f, 0}, {0, 1, 0}, 0, INFINITY, &cull).id, RP_INVALID_ID);
}

// A capsule with a = b is the sphere: the same bits as rp_sphere on every ray.
TEST(Capsules, DegenerateIsTheSphere) {
  const rp_capsule point = {{1.5f, -2, 3}, {1.5f, -2, 3}, 0.75f, 1};
  const rp_sphere ball = {{1.5f, -2, 3}, 0.75f, 1};
  Context context;
  Scene capsules(context), spheres(context);
  ASSERT_EQ(rp_scene_add_capsules(capsules, &point, 1), RP_OK);
  ASSERT_EQ(rp_scene_add_spheres(spheres, &ball, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(capsules), RP_OK);
  ASSERT_EQ(rp_scene_commit(spheres), RP_OK);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  std::vector<rp_ray> rays;
  for (int i = 0; i < 20000; ++i) {
    const glm::vec3 o(1.5f + 3 * unit(rng), -2 + 3 * unit(rng), 3 + 3 * unit(rng));
    const glm::vec3 d = glm::vec3(1.5f + unit(rng), -2 + unit(rng), 3 + unit(rng)) - o;
    rays.push_back(rp_ray{{o.x, o.y, o.z}, {d.x, d.y, d.z}, 0, INFINITY});
  }
  const std::vector<rp_hit> a = intersect_batch(capsules, rays), b = intersect_batch(spheres, rays);
  size_t hits = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    ASSERT_EQ(a[i].id, b[i].id) << i;
    hits += a[i].id != RP_INVALID_ID;
    EXPECT_EQ(a[i].distance, b[i].distance) << i;
    for (int k = 0; k < 3; ++k) EXPECT_EQ(a[i].normal[k], b[i].normal[k]) << i;
  }
  EXPECT_GT(hits, rays.size() / 4);
}

// Lengths 1e-4 to 1e6, seen from 1 to 1e9 away: a ray straight at the shape, off its axis by
// a quarter of the radius, hits it at the distance worked out in double (to the float rounding
// of that distance); a ray aimed past it misses.
TEST(SweptShapes, EverySizeAtEveryDistance) {
  Context context;
  size_t checked = 0;
  for (double length : {1e-4, 1e-2, 1.0, 1e2, 1e4, 1e6})
    for (double distance : {1.0, 1e3, 1e6, 1e9}) {
      const float half = float(length / 2), radius = float(length / 8);
      if (distance < 4 * radius) continue;  // the eye would be inside
      const rp_capsule capsule = {{-half, 0, 0}, {half, 0, 0}, radius, 1};
      const rp_cylinder cylinder = {{-half, 0, 0}, {half, 0, 0}, radius, 2};
      for (int kind = 0; kind < 2; ++kind) {
        SCOPED_TRACE(std::string(kind ? "cylinder" : "capsule") + " of length " + std::to_string(length) + " from " +
                     std::to_string(distance));
        Scene scene(context);
        ASSERT_EQ(kind ? rp_scene_add_cylinders(scene, &cylinder, 1) : rp_scene_add_capsules(scene, &capsule, 1),
                  RP_OK);
        ASSERT_EQ(rp_scene_commit(scene), RP_OK);
        const float off = 0.25f * radius;
        const double expected = distance - std::sqrt(double(radius) * radius - double(off) * off);
        const float eye = -float(distance);
        const rp_hit side = intersect_one(scene, {0.3f * half, off, eye}, {0, 0, 1});
        ASSERT_EQ(side.id, kind ? 2u : 1u);
        EXPECT_NEAR(side.distance, expected,
                    2 * std::nextafter(float(distance), INFINITY) - 2 * float(distance) + 1e-5 * radius);
        EXPECT_NEAR(side.normal[2], -std::sqrt(1 - 1.0 / 16), 1e-4);
        EXPECT_EQ(intersect_one(scene, {0, 1.1f * radius, eye}, {0, 0, 1}).id, RP_INVALID_ID);
        // Along the axis from as far: the end, at distance - half (- radius for the capsule).
        const rp_hit end = intersect_one(scene, {eye, 0.25f * radius, 0}, {1, 0, 0});
        ASSERT_EQ(end.id, kind ? 2u : 1u);
        const double to_end = distance - half - (kind ? 0.0 : std::sqrt(double(radius) * radius - double(off) * off));
        EXPECT_NEAR(end.distance, to_end,
                    2 * std::nextafter(float(distance), INFINITY) - 2 * float(distance) + 1e-5 * radius);
        ++checked;
      }
    }
  EXPECT_EQ(checked, 38u);
}

// An instance's non-uniform scale and shear turns a capsule into an ellipsoidal sweep and a
// cylinder into an elliptic one: world rays against the reference run in the prototype's space.
TEST(SweptShapes, NonUniformlyScaledInstancesMatchTheReference) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  auto uniform = [&](float a, float b) { return a + (b - a) * unit(rng); };
  Context context;
  Scenery local;
  add_swept_shapes(rng, local);
  add_tapered_shapes(rng, local);
  Prototype prototype(context);
  add_scenery(local, prototype.handle);
  const Reference reference(local);
  Scene scene(context);
  glm::dmat4 m = glm::translate(glm::dmat4(1), glm::dvec3(5, -3, 2));
  m = glm::rotate(m, 0.7, glm::normalize(glm::dvec3(1, 2, 3)));
  m = glm::scale(m, glm::dvec3(2.5, 0.6, 1.3));
  m[1][0] += 0.4;  // a shear
  const glm::mat4 mf(m);
  ASSERT_EQ(rp_scene_add_instance(scene, prototype, glm::value_ptr(mf), 500), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const glm::dmat4 inverse = glm::inverse(glm::dmat4(mf));
  const glm::dmat3 normal_matrix = glm::transpose(glm::dmat3(inverse));
  std::vector<rp_ray> rays;
  for (int i = 0; i < 30000; ++i) {
    const glm::vec3 o(uniform(-120, 120), uniform(-120, 120), uniform(-120, 120));
    const glm::vec3 target(glm::dvec3(mf * glm::vec4(uniform(-40, 40), uniform(-40, 40), uniform(-40, 40), 1)));
    const glm::vec3 d = glm::normalize(target - o);
    rays.push_back(rp_ray{{o.x, o.y, o.z}, {d.x, d.y, d.z}, 0, INFINITY});
  }
  const std::vector<rp_hit> hits = intersect_batch(scene, rays);
  Tally tally;
  for (size_t i = 0; i < rays.size(); ++i) {
    const dvec3 o(vec(rays[i].origin)), d(vec(rays[i].direction));
    const dvec3 ol(inverse * glm::dvec4(o, 1)), dl(inverse * glm::dvec4(d, 0));
    const double stretch = glm::length(dl);  // local length of a unit world step
    std::vector<Candidate> candidates = reference.trace(ol, dl, 0, INFINITY);
    for (Candidate& c : candidates) {
      c.id = 500;
      c.t /= stretch;
      c.normal = glm::normalize(normal_matrix * c.normal);
    }
    judge(candidates, hits[i], o, d, tally, "scaled instance");
  }
  report("rp_intersect, capsules and cylinders under a non-uniform scale and shear", tally);
  EXPECT_EQ(tally.failed, 0u);
  EXPECT_GE(tally.hits, tally.rays / 4);
}

// Masks, ignore lists, click-through, updates (refitted), removal, bounds and the scene's counts.
TEST(SweptShapes, EveryQueryFeature) {
  Context context;
  Scene scene(context);
  // Along z through x = 0: a capsule, then a cylinder behind it, then a capsule.
  const rp_capsule capsules[2] = {{{0, 0, 0}, {0, 1, 0}, 0.5f, 10}, {{0, 0, 10}, {0, 1, 10}, 0.5f, 12}};
  const rp_cylinder cylinder = {{0, 0, 5}, {0, 1, 5}, 0.5f, 11};
  ASSERT_EQ(rp_scene_add_capsules(scene, capsules, 2), RP_OK);
  ASSERT_EQ(rp_scene_add_cylinders(scene, &cylinder, 1), RP_OK);
  ASSERT_EQ(rp_scene_set_mask(scene, 10, 1), RP_OK);
  ASSERT_EQ(rp_scene_set_mask(scene, 11, 2), RP_OK);
  ASSERT_EQ(rp_scene_set_mask(scene, 12, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0, 0.5f, -5}, {0, 0, 1}).id, 10u);
  rp_query masked = {};
  masked.mask = 2;
  EXPECT_EQ(intersect_one(scene, {0, 0.5f, -5}, {0, 0, 1}, 0, INFINITY, &masked).id, 11u);
  const rp_id ignore[2] = {10, 11};
  rp_query ignoring = {};
  ignoring.ignore = ignore;
  ignoring.ignore_count = 2;
  EXPECT_EQ(intersect_one(scene, {0, 0.5f, -5}, {0, 0, 1}, 0, INFINITY, &ignoring).id, 12u);
  const rp_ray ray = {{0, 0.5f, -5}, {0, 0, 1}, 0, INFINITY};
  rp_hit all[4];
  ASSERT_EQ(rp_intersect_all(scene, &ray, 1, 4, all, nullptr), RP_OK);
  EXPECT_EQ(all[0].id, 10u);
  EXPECT_EQ(all[1].id, 11u);
  EXPECT_EQ(all[2].id, 12u);
  EXPECT_EQ(all[3].id, RP_INVALID_ID);
  EXPECT_NEAR(all[1].distance, 9.5f, 1e-5f);
  // Moving shapes: updated in place, the commit refits.
  const rp_capsule moved = {{3, 0, 0}, {3, 1, 0}, 0.5f, 10};
  const rp_cylinder moved_cylinder = {{0, 0, 20}, {0, 1, 20}, 1.0f, 11};
  ASSERT_EQ(rp_scene_update_capsules(scene, &moved, 1), RP_OK);
  ASSERT_EQ(rp_scene_update_cylinders(scene, &moved_cylinder, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  ASSERT_EQ(rp_scene_update_capsules(scene, &moved, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  rp_scene_info info = {};
  ASSERT_EQ(rp_scene_stats(scene, &info, sizeof info), RP_OK);
  EXPECT_EQ(info.capsules, 2u);
  EXPECT_EQ(info.cylinders, 1u);
  EXPECT_EQ(info.last_commit_refitted, 1u) << "a second move refits the now dynamic shapes";
  EXPECT_EQ(intersect_one(scene, {0, 0.5f, -5}, {0, 0, 1}).id, 12u);
  EXPECT_EQ(intersect_one(scene, {3, 0.5f, -5}, {0, 0, 1}).id, 10u);
  ASSERT_EQ(rp_scene_remove(scene, 12), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  expect_hit(intersect_one(scene, {0, 0.5f, -5}, {0, 0, 1}), 11, 24.0f, {0, 0, -1}, "the moved cylinder");
  // Bounds: tight, the cylinder's discs included.
  const rp_cylinder tilted = {{0, 0, 0}, {3, 4, 0}, 1.0f, 20};
  ASSERT_EQ(rp_scene_add_cylinders(scene, &tilted, 1), RP_OK);
  float lo[3], hi[3];
  ASSERT_EQ(rp_scene_bounds(scene, 20, lo, hi), RP_OK);
  // Axis (0.6, 0.8, 0): the disc spans 0.8 along x, 0.6 along y, 1 along z.
  const float want_lo[3] = {-0.8f, -0.6f, -1}, want_hi[3] = {3.8f, 4.6f, 1};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(lo[k], want_lo[k], 1e-6f) << k;
    EXPECT_NEAR(hi[k], want_hi[k], 1e-6f) << k;
  }
  ASSERT_EQ(rp_scene_bounds(scene, 10, lo, hi), RP_OK);
  EXPECT_FLOAT_EQ(lo[0], 2.5f);
  EXPECT_FLOAT_EQ(hi[1], 1.5f);
  // Disabled: not hit.
  ASSERT_EQ(rp_scene_remove(scene, 20), RP_OK);
  ASSERT_EQ(rp_scene_set_enabled(scene, 11, 0), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0, 0.5f, -5}, {0, 0, 1}).id, RP_INVALID_ID);
}

// Marquees that only exact tests get right: a cylinder's disc beside a frustum corner its box
// reaches into, and the end of a capsule (round) against a cylinder's (flat) near a side plane.
TEST(SweptShapes, MarqueeIsExact) {
  Context context;
  Scene scene(context);
  // Looking down -z at x, y in [0, 1] (an orthographic 100 x 100 px view).
  const rp_camera camera = make_camera(glm::lookAt(glm::vec3(0.5f, 0.5f, 10), glm::vec3(0.5f, 0.5f, 0), {0, 1, 0}),
                                       glm::ortho(-0.5f, 0.5f, -0.5f, 0.5f, 0.1f, 100.0f), 100, 100);
  // Upright cylinders (axis z) of radius 0.5 beyond the corner (1, 1): their circle reaches it
  // from (1.3, 1.3) (0.42 away), not from (1.4, 1.4) (0.57 away), though both boxes overlap.
  const rp_cylinder upright[2] = {{{1.3f, 1.3f, -1}, {1.3f, 1.3f, 1}, 0.5f, 1},
                                  {{1.4f, 1.4f, -1}, {1.4f, 1.4f, 1}, 0.5f, 2}};
  // Lying along x from 1.2: the capsule's round end reaches x = 0.9, the cylinder's disc stays at 1.2.
  const rp_capsule lying_capsule = {{1.2f, 0.5f, 0}, {3, 0.5f, 0}, 0.3f, 3};
  const rp_cylinder lying_cylinder = {{1.2f, 0.2f, 0}, {3, 0.2f, 0}, 0.15f, 4};
  // Inside, and half inside.
  const rp_capsule inner = {{0.3f, 0.3f, 0}, {0.7f, 0.7f, 0}, 0.2f, 5};
  const rp_cylinder straddling = {{0.5f, 0.9f, 0}, {0.5f, 1.3f, 0}, 0.05f, 6};
  ASSERT_EQ(rp_scene_add_cylinders(scene, upright, 2), RP_OK);
  ASSERT_EQ(rp_scene_add_capsules(scene, &lying_capsule, 1), RP_OK);
  ASSERT_EQ(rp_scene_add_cylinders(scene, &lying_cylinder, 1), RP_OK);
  ASSERT_EQ(rp_scene_add_capsules(scene, &inner, 1), RP_OK);
  ASSERT_EQ(rp_scene_add_cylinders(scene, &straddling, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const float rect[4] = {0, 0, 100, 100};
  size_t count = 0;
  rp_id ids[8];
  ASSERT_EQ(rp_select_rect(scene, &camera, rect, RP_SELECT_TOUCHING, nullptr, ids, 8, &count), RP_OK);
  EXPECT_EQ(std::vector<rp_id>(ids, ids + count), (std::vector<rp_id>{1, 3, 5, 6}));
  ASSERT_EQ(rp_select_rect(scene, &camera, rect, RP_SELECT_ENCLOSED, nullptr, ids, 8, &count), RP_OK);
  EXPECT_EQ(std::vector<rp_id>(ids, ids + count), (std::vector<rp_id>{5}));
  // Enclosed needs both round ends inside: a capsule whose end sphere pokes out by 0.01 is not.
  const rp_capsule poking = {{0.5f, 0.2f, 0}, {0.5f, 0.81f, 0}, 0.2f, 7};
  ASSERT_EQ(rp_scene_add_capsules(scene, &poking, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  ASSERT_EQ(rp_select_rect(scene, &camera, rect, RP_SELECT_ENCLOSED, nullptr, ids, 8, &count), RP_OK);
  EXPECT_EQ(std::vector<rp_id>(ids, ids + count), (std::vector<rp_id>{5}));
  const rp_capsule fitting = {{0.5f, 0.2f, 0}, {0.5f, 0.79f, 0}, 0.2f, 7};
  ASSERT_EQ(rp_scene_update_capsules(scene, &fitting, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  ASSERT_EQ(rp_select_rect(scene, &camera, rect, RP_SELECT_ENCLOSED, nullptr, ids, 8, &count), RP_OK);
  EXPECT_EQ(std::vector<rp_id>(ids, ids + count), (std::vector<rp_id>{5, 7}));
}

TEST(SweptShapes, BadInputChangesNothing) {
  Context context;
  Scene scene(context);
  auto refused = [&](rp_result result, rp_result expected, const char* words) {
    EXPECT_EQ(result, expected) << words;
    EXPECT_NE(std::string(rp_last_error()).find(words), std::string::npos) << rp_last_error();
  };
  const rp_capsule good = {{0, 0, 0}, {0, 1, 0}, 0.5f, 1};
  rp_capsule capsules[2] = {good, good};
  capsules[1].id = 2;
  capsules[1].radius = 0;
  refused(rp_scene_add_capsules(scene, capsules, 2), RP_ERROR_INVALID_ARGUMENT, "capsules[1].radius is 0");
  capsules[1].radius = 1;
  capsules[1].b[2] = NAN;
  refused(rp_scene_add_capsules(scene, capsules, 2), RP_ERROR_INVALID_ARGUMENT, "capsules[1].b[2] is nan");
  capsules[1].b[2] = 3e18f;
  refused(rp_scene_add_capsules(scene, capsules, 2), RP_ERROR_INVALID_ARGUMENT, "capsules[1] reaches");
  capsules[1] = good;
  refused(rp_scene_add_capsules(scene, capsules, 2), RP_ERROR_INVALID_OPERATION, "capsules[1].id 1 (0x1) repeats");
  refused(rp_scene_add_capsules(scene, nullptr, 2), RP_ERROR_INVALID_ARGUMENT, "capsules is NULL");
  rp_cylinder cylinder = {{1, 2, 3}, {1, 2, 3}, 0.5f, 3};
  refused(rp_scene_add_cylinders(scene, &cylinder, 1), RP_ERROR_INVALID_ARGUMENT, "cylinders[0].a equals .b");
  cylinder.b[0] = std::nextafter(1.0f, 2.0f);
  EXPECT_EQ(rp_scene_add_cylinders(scene, &cylinder, 1), RP_OK) << "one float step is an axis: " << rp_last_error();
  const rp_cylinder tiny = {{0, 0, 0}, {1e-20f, 0, 0}, 0.5f, 4};
  refused(rp_scene_add_cylinders(scene, &tiny, 1), RP_ERROR_INVALID_ARGUMENT, "cylinders[0].a lies too close to .b");
  // Updates: of a kind the id is not, or unknown.
  rp_cylinder as_cylinder = {{0, 0, 0}, {0, 1, 0}, 0.5f, 3};
  refused(rp_scene_update_capsules(scene, &good, 1), RP_ERROR_INVALID_OPERATION, "capsules[0].id 1 (0x1) is not in");
  ASSERT_EQ(rp_scene_add_capsules(scene, &good, 1), RP_OK);
  as_cylinder.id = 1;
  refused(rp_scene_update_cylinders(scene, &as_cylinder, 1), RP_ERROR_INVALID_OPERATION, "is not a cylinder");
  float transform[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  refused(rp_scene_set_transform(scene, 1, transform), RP_ERROR_INVALID_OPERATION, "_capsules");
  rp_scene_info info = {};
  ASSERT_EQ(rp_scene_stats(scene, &info, sizeof info), RP_OK);
  EXPECT_EQ(info.capsules, 1u) << "only the good add";
  EXPECT_EQ(info.cylinders, 1u);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0, 0.5f, -5}, {0, 0, 1}).id, 1u);
}

// The hull of a sphere of radius 1 at 0 and one of 0.5 at (0, 3, 0): its tangent cone has
// sin(half angle) 1/6, and across the axis at height y it reaches (1 - y/6) / cos.
TEST(TaperedShapes, HandWorkedHits) {
  Context context;
  Scene scene(context);
  const rp_tapered_capsule capsule = {{0, 0, 0}, {0, 3, 0}, 1.0f, 0.5f, 1};
  const rp_tapered_capsule holding = {{10, 0, 0}, {10, 0.5f, 0}, 2.0f, 1.0f, 2};  // a's sphere holds b's
  const rp_tapered_capsule point = {{20, 0, 0}, {20, 0, 0}, 0.5f, 1.5f, 3};       // a = b: the larger sphere
  const rp_tapered_cylinder frustum = {{0, 0, 10}, {0, 2, 10}, 1.0f, 0.5f, 4};
  const rp_tapered_cylinder cone = {{10, 0, 10}, {10, 2, 10}, 1.0f, 0.0f, 5};
  for (const rp_tapered_capsule* c : {&capsule, &holding, &point})
    ASSERT_EQ(rp_scene_add_tapered_capsules(scene, c, 1), RP_OK) << rp_last_error();
  for (const rp_tapered_cylinder* c : {&frustum, &cone})
    ASSERT_EQ(rp_scene_add_tapered_cylinders(scene, c, 1), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const double sine = 1.0 / 6, cosine = std::sqrt(35.0) / 6;
  expect_hit(intersect_one(scene, {0, 10, 0}, {0, -1, 0}), 1, 6.5f, {0, 1, 0}, "the small end's pole");
  expect_hit(intersect_one(scene, {0, -10, 0}, {0, 1, 0}), 1, 9.0f, {0, -1, 0}, "the large end's pole");
  expect_hit(intersect_one(scene, {-5, 1.5f, 0}, {1, 0, 0}), 1, float(5 - (1 - 1.5 * sine) / cosine),
             {float(-cosine), float(sine), 0}, "the tangent cone");
  expect_hit(intersect_one(scene, {0, 1.5f, 0}, {0, 0, 1}), 1, float((1 - 1.5 * sine) / cosine),
             {0, float(-sine), float(-cosine)}, "the cone from inside");
  expect_hit(intersect_one(scene, {10, 0, -5}, {0, 0, 1}), 2, 3.0f, {0, 0, -1}, "the holding sphere");
  expect_hit(intersect_one(scene, {20, 0, -5}, {0, 0, 1}), 3, 3.5f, {0, 0, -1}, "a = b: the larger sphere");
  // The frustum: radius 1 - y / 4, discs at y = 0 and 2.
  const float slope = 0.25f, norm = std::sqrt(1 + slope * slope);
  expect_hit(intersect_one(scene, {0, 10, 10}, {0, -1, 0}), 4, 8.0f, {0, 1, 0}, "the small disc");
  expect_hit(intersect_one(scene, {0.2f, -10, 10}, {0, 1, 0}), 4, 10.0f, {0, -1, 0}, "the large disc");
  expect_hit(intersect_one(scene, {-5, 1, 10}, {1, 0, 0}), 4, 4.25f, {-1 / norm, slope / norm, 0}, "the side");
  expect_hit(intersect_one(scene, {0.8f, 10, 10}, {0, -1, 0}), 4, 9.2f, {1 / norm, slope / norm, 0},
             "past the small disc, onto the side");
  EXPECT_EQ(intersect_one(scene, {1.01f, 10, 10}, {0, -1, 0}).id, RP_INVALID_ID);
  expect_hit(intersect_one(scene, {0, 1, 10}, {0, 0, 1}), 4, 0.75f, {0, -slope / norm, -1 / norm}, "from inside");
  // The cone: radius 1 - y / 2.
  const float cone_norm = std::sqrt(1.25f);
  expect_hit(intersect_one(scene, {10.25f, 10, 10}, {0, -1, 0}), 5, 8.5f, {1 / cone_norm, 0.5f / cone_norm, 0},
             "the cone's side, from above");
  EXPECT_EQ(intersect_one(scene, {10.25f, 10, 11}, {0, -1, 0}).id, RP_INVALID_ID);
  rp_scene_info info = {};
  ASSERT_EQ(rp_scene_stats(scene, &info, sizeof info), RP_OK);
  EXPECT_EQ(info.tapered_capsules, 3u);
  EXPECT_EQ(info.tapered_cylinders, 2u);
  // Bounds: the spheres' boxes together; the discs' boxes together.
  float lo[3], hi[3];
  ASSERT_EQ(rp_scene_bounds(scene, 1, lo, hi), RP_OK);
  EXPECT_EQ(lo[1], -1.0f);
  EXPECT_EQ(hi[1], 3.5f);
  EXPECT_EQ(lo[0], -1.0f);
  ASSERT_EQ(rp_scene_bounds(scene, 4, lo, hi), RP_OK);
  EXPECT_EQ(lo[1], 0.0f);
  EXPECT_EQ(hi[1], 2.0f);
  EXPECT_EQ(hi[0], 1.0f);
  // Updated in place, refitted: the capsule moves along x.
  const rp_tapered_capsule moved = {{30, 0, 0}, {30, 3, 0}, 1.0f, 0.5f, 1};
  ASSERT_EQ(rp_scene_update_tapered_capsules(scene, &moved, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(intersect_one(scene, {30, 10, 0}, {0, -1, 0}).id, 1u);
  EXPECT_EQ(intersect_one(scene, {0, 10, 0}, {0, -1, 0}).id, RP_INVALID_ID);
}

TEST(TaperedShapes, BadInputChangesNothing) {
  Context context;
  Scene scene(context);
  auto refused = [&](rp_result result, const char* words) {
    EXPECT_EQ(result, RP_ERROR_INVALID_ARGUMENT) << words;
    EXPECT_NE(std::string(rp_last_error()).find(words), std::string::npos) << rp_last_error();
  };
  rp_tapered_capsule c = {{0, 0, 0}, {0, 1, 0}, 0, 0, 1};
  refused(rp_scene_add_tapered_capsules(scene, &c, 1), "capsules[0] has both radii 0");
  c.radius_b = -1;
  refused(rp_scene_add_tapered_capsules(scene, &c, 1), "capsules[0].radius_b is -1");
  c.radius_b = NAN;
  refused(rp_scene_add_tapered_capsules(scene, &c, 1), "capsules[0].radius_b is nan");
  rp_tapered_cylinder y = {{1, 1, 1}, {1, 1, 1}, 1, 2, 2};
  refused(rp_scene_add_tapered_cylinders(scene, &y, 1), "cylinders[0].a equals .b");
  y.b[1] = 3;
  y.radius_a = 0;
  y.radius_b = 0;
  refused(rp_scene_add_tapered_cylinders(scene, &y, 1), "cylinders[0] has both radii 0");
  rp_scene_info info = {};
  ASSERT_EQ(rp_scene_stats(scene, &info, sizeof info), RP_OK);
  EXPECT_EQ(info.tapered_capsules + info.tapered_cylinders, 0u);
}
