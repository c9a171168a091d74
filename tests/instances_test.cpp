// Prototypes placed by instances, and objects that move, hide and go away: hand-worked cases,
// instances against the same geometry flattened to world space, and changed scenes against
// scenes rebuilt from scratch in the new state.
#include "support.hpp"

#include <glm/gtc/quaternion.hpp>

#include <gmock/gmock.h>

#include <atomic>
#include <chrono>
#include <map>
#include <random>
#include <thread>

using namespace rptest;
using ::testing::HasSubstr;

TEST(Instances, HandWorkedBoxScaledAndMoved) {
  Context context;
  Scene scene(context);
  Prototype proto(context);
  const rp_sphere marker = {{0, 5, 0}, 0.5f, 99};     // member 0
  const rp_aabb box = {{-1, -1, -1}, {1, 1, 1}, 77};  // member 1
  ASSERT_EQ(rp_prototype_add_spheres(proto, &marker, 1), RP_OK);
  ASSERT_EQ(rp_prototype_add_aabbs(proto, &box, 1), RP_OK);
  ASSERT_EQ(rp_prototype_commit(proto), RP_OK);
  const glm::mat4 transform = glm::scale(glm::translate(glm::mat4(1), glm::vec3(0, 0, -10)), glm::vec3(2, 1, 1));
  ASSERT_EQ(rp_scene_add_instance(scene, proto, floats(transform).data(), 500), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);

  const rp_hit front = intersect_one(scene, {0, 0, 0}, {0, 0, -1});
  EXPECT_EQ(front.id, 500u);
  EXPECT_EQ(front.part, 1u);
  EXPECT_FLOAT_EQ(front.distance, 9.0f);
  EXPECT_NEAR(front.normal[2], 1.0f, 1e-6f);
  const rp_hit side = intersect_one(scene, {10, 0.5f, -10}, {-1, 0, 0});
  EXPECT_EQ(side.part, 1u);
  EXPECT_FLOAT_EQ(side.distance, 8.0f);  // the box reaches x = 2 after scaling
  EXPECT_NEAR(side.normal[0], 1.0f, 1e-6f);
  EXPECT_NEAR(side.position[0], 2.0f, 1e-5f);
  const rp_hit top = intersect_one(scene, {0, 10, -10}, {0, -1, 0});
  EXPECT_EQ(top.part, 0u);  // the marker sphere, member 0, at y = 5 +- 0.5
  EXPECT_FLOAT_EQ(top.distance, 4.5f);

  // Moving the instance touches only it; the old pose no longer answers.
  const glm::mat4 moved = glm::translate(glm::mat4(1), glm::vec3(100, 0, 0)) * transform;
  ASSERT_EQ(rp_scene_set_transform(scene, 500, floats(moved).data()), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}).id, 500u);  // not committed yet
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}).id, RP_INVALID_ID);
  EXPECT_EQ(intersect_one(scene, {100, 0, 0}, {0, 0, -1}).id, 500u);
}

TEST(Instances, MeshPartsAndPrimitivesUnderShear) {
  Context context;
  Scene scene(context);
  Prototype proto(context);
  const rp_sphere unused = {{0, 0, 50}, 1, 0};  // member 0
  const float vertices[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  const uint32_t indices[] = {0, 1, 2, 0, 1, 3};         // triangle 0 in z = 0, triangle 1 in y = 0
  const rp_mesh mesh = {vertices, 4, 0, indices, 2, 1, nullptr, 0};  // member 1
  ASSERT_EQ(rp_prototype_add_spheres(proto, &unused, 1), RP_OK);
  ASSERT_EQ(rp_prototype_add_mesh(proto, &mesh), RP_OK);
  ASSERT_EQ(rp_prototype_commit(proto), RP_OK);
  // A shear x += y: triangle 0 stays in z = 0; triangle 1 (y = 0) is unchanged.
  glm::mat4 shear(1.0f);
  shear[1][0] = 1.0f;
  shear = glm::translate(glm::mat4(1), glm::vec3(0, 0, -5)) * shear;
  ASSERT_EQ(rp_scene_add_instance(scene, proto, floats(shear).data(), 8), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_hit hit = intersect_one(scene, {0.6f, 0.2f, 0}, {0, 0, -1});  // local (0.4, 0.2): inside triangle 0
  EXPECT_EQ(hit.id, 8u);
  EXPECT_EQ(hit.part, 1u);
  EXPECT_EQ(hit.primitive, 0u);
  EXPECT_FLOAT_EQ(hit.distance, 5.0f);
  EXPECT_NEAR(hit.uv[0], 0.4f, 1e-5f);
  EXPECT_NEAR(hit.uv[1], 0.2f, 1e-5f);
  EXPECT_NEAR(hit.normal[2], 1.0f, 1e-6f);
  const rp_hit other = intersect_one(scene, {0.3f, 5, -4.7f}, {0, -1, 0});  // triangle 1, in y = 0
  EXPECT_EQ(other.primitive, 1u);
  EXPECT_FLOAT_EQ(other.distance, 5.0f);
  EXPECT_NEAR(other.normal[1], 1.0f, 1e-6f);
}

TEST(Instances, NonUniformScaleNormals) {
  Context context;
  Scene scene(context);
  Prototype proto(context);
  commit_sphere_prototype(proto);
  // An ellipsoid x^2/4 + y^2 = 1: at (sqrt2, sqrt(1/2)) its normal is along (x/4, y) = (sqrt2/4, sqrt(1/2)).
  const glm::mat4 scale = glm::scale(glm::mat4(1), glm::vec3(2, 1, 1));
  ASSERT_EQ(rp_scene_add_instance(scene, proto, floats(scale).data(), 3), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const float x = std::sqrt(2.0f), y = std::sqrt(0.5f);
  const rp_hit hit = intersect_one(scene, {x, y, 10}, {0, 0, -1});
  EXPECT_EQ(hit.id, 3u);
  EXPECT_NEAR(hit.distance, 10.0f, 2e-3f);  // grazing-ish: z = 0 exactly on the rim
  const glm::vec3 expected = glm::normalize(glm::vec3(x / 4, y, 0));
  const rp_hit side = intersect_one(scene, {x + 5, y, 0}, {-1, 0, 0});
  EXPECT_NEAR(side.distance, 5.0f, 1e-4f);
  EXPECT_NEAR(side.normal[0], expected.x, 1e-4f);
  EXPECT_NEAR(side.normal[1], expected.y, 1e-4f);
  EXPECT_NEAR(side.normal[2], 0.0f, 1e-4f);
}

TEST(Instances, BadInstancesAreRejectedAndChangeNothing) {
  Context context, other_context;
  Scene scene(context);
  Prototype proto(context), stranger(other_context), never_committed(context);
  const rp_sphere ball = {{0, 0, -5}, 1, 0};
  ASSERT_EQ(rp_prototype_add_spheres(proto, &ball, 1), RP_OK);
  ASSERT_EQ(rp_prototype_commit(proto), RP_OK);
  ASSERT_EQ(rp_prototype_add_spheres(stranger, &ball, 1), RP_OK);
  ASSERT_EQ(rp_prototype_commit(stranger), RP_OK);
  const std::vector<float> identity = floats(glm::mat4(1));
  ASSERT_EQ(rp_scene_add_instance(scene, proto, identity.data(), 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  auto expect = [&](rp_result actual, rp_result expected, const char* words) {
    EXPECT_EQ(actual, expected) << rp_last_error();
    EXPECT_THAT(rp_last_error(), HasSubstr(words));
  };
  expect(rp_scene_add_instance(scene, never_committed, identity.data(), 2), RP_ERROR_INVALID_OPERATION,
         "never committed");
  expect(rp_scene_add_instance(scene, stranger, identity.data(), 2), RP_ERROR_INVALID_OPERATION, "another context");
  expect(rp_scene_add_instance(scene, proto, identity.data(), 1), RP_ERROR_INVALID_OPERATION,
         "instance id 1 (0x1) is already used");
  expect(rp_scene_add_instance(scene, proto, identity.data(), RP_INVALID_ID), RP_ERROR_INVALID_OPERATION,
         "RP_INVALID_ID");
  expect(rp_scene_add_instance(scene, nullptr, identity.data(), 2), RP_ERROR_INVALID_ARGUMENT, "prototype is NULL");
  expect(rp_scene_add_instance(scene, proto, nullptr, 2), RP_ERROR_INVALID_ARGUMENT, "transform is NULL");
  std::vector<float> bad = identity;
  bad[12] = NAN;
  expect(rp_scene_add_instance(scene, proto, bad.data(), 2), RP_ERROR_INVALID_ARGUMENT, "transform[12] is nan");
  bad = identity;
  bad[3] = 0.5f;  // projective
  expect(rp_scene_add_instance(scene, proto, bad.data(), 2), RP_ERROR_INVALID_ARGUMENT,
         "transform[3] is 0.5; the last row");
  bad = identity;
  bad[10] = 0;  // flattens z: singular
  expect(rp_scene_add_instance(scene, proto, bad.data(), 2), RP_ERROR_INVALID_ARGUMENT, "not invertible");
  expect(rp_scene_set_transform(scene, 2, identity.data()), RP_ERROR_INVALID_OPERATION,
         "id 2 (0x2) is not in this scene");
  expect(rp_scene_set_transform(scene, 1, bad.data()), RP_ERROR_INVALID_ARGUMENT, "not invertible");
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_hit hit = intersect_one(scene, {0, 0, 0}, {0, 0, -1});
  EXPECT_EQ(hit.id, 1u);
  EXPECT_FLOAT_EQ(hit.distance, 4.0f);
  // The prototype may go; the instance keeps what it needs.
  rp_prototype_destroy(proto.handle);
  proto.handle = nullptr;
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}).id, 1u);
}

TEST(Changes, EnableDisableRemoveAndBadUpdates) {
  Context context;
  Scene scene(context);
  const rp_sphere spheres[2] = {{{0, 0, -5}, 1, 1}, {{0, 0, -10}, 1, 2}};
  ASSERT_EQ(rp_scene_add_spheres(scene, spheres, 2), RP_OK);
  const float vertices[] = {-5, -5, -20, 5, -5, -20, 0, 5, -20};
  const uint32_t indices[] = {0, 1, 2};
  const rp_mesh wall = {vertices, 3, 0, indices, 1, 3, nullptr, 0};
  ASSERT_EQ(rp_scene_add_mesh(scene, &wall), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}).id, 1u);

  ASSERT_EQ(rp_scene_set_enabled(scene, 1, 0), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}).id, 2u);
  ASSERT_EQ(rp_scene_set_enabled(scene, 2, 0), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}).id, 3u);
  ASSERT_EQ(rp_scene_set_enabled(scene, 3, 0), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}).id, RP_INVALID_ID);
  ASSERT_EQ(rp_scene_set_enabled(scene, 1, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}).id, 1u);

  // A batch update with one bad element changes nothing.
  rp_sphere moved[2] = {{{0, 0, -3}, 1, 1}, {{0, 0, -4}, 1, 3}};  // id 3 is the mesh
  EXPECT_EQ(rp_scene_update_spheres(scene, moved, 2), RP_ERROR_INVALID_OPERATION);
  EXPECT_THAT(rp_last_error(), HasSubstr("spheres[1].id 3 (0x3) is not a sphere"));
  moved[1] = rp_sphere{{0, 0, -4}, 1, 1};
  EXPECT_EQ(rp_scene_update_spheres(scene, moved, 2), RP_ERROR_INVALID_OPERATION);
  EXPECT_THAT(rp_last_error(), HasSubstr("repeats spheres[0].id"));
  moved[1] = rp_sphere{{0, 0, -4}, -1, 2};
  EXPECT_EQ(rp_scene_update_spheres(scene, moved, 2), RP_ERROR_INVALID_ARGUMENT);
  moved[1].id = 42;
  moved[1].radius = 1;
  EXPECT_EQ(rp_scene_update_spheres(scene, moved, 2), RP_ERROR_INVALID_OPERATION);
  EXPECT_THAT(rp_last_error(), HasSubstr("spheres[1].id 42 (0x2a) is not in this scene"));
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_FLOAT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}).distance, 4.0f);  // sphere 1 unmoved
  moved[1].id = 2;
  ASSERT_EQ(rp_scene_update_spheres(scene, moved, 2), RP_OK);
  ASSERT_EQ(rp_scene_set_enabled(scene, 2, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_FLOAT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}).distance, 2.0f);  // sphere 1 now at z = -3

  EXPECT_EQ(rp_scene_set_transform(scene, 1, floats(glm::mat4(1)).data()), RP_ERROR_INVALID_OPERATION);
  EXPECT_THAT(rp_last_error(), HasSubstr("move it with rp_scene_update_spheres"));
  EXPECT_EQ(rp_scene_remove(scene, 77), RP_ERROR_INVALID_OPERATION);
  EXPECT_EQ(rp_scene_set_enabled(scene, 77, 1), RP_ERROR_INVALID_OPERATION);
  ASSERT_EQ(rp_scene_remove(scene, 1), RP_OK);
  EXPECT_EQ(rp_scene_remove(scene, 1), RP_ERROR_INVALID_OPERATION);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_hit second = intersect_one(scene, {0, 0, 0}, {0, 0, -1});
  EXPECT_EQ(second.id, 2u);
  EXPECT_FLOAT_EQ(second.distance, 3.0f);               // sphere 2, moved to z = -4
  const rp_aabb reuse = {{-1, -1, -2}, {1, 1, -1}, 1};  // the removed id is free again
  ASSERT_EQ(rp_scene_add_aabbs(scene, &reuse, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}).id, 1u);

  // A mesh given a transform moves; its vertices count as local.
  ASSERT_EQ(rp_scene_set_enabled(scene, 3, 1), RP_OK);
  ASSERT_EQ(rp_scene_remove(scene, 1), RP_OK);
  ASSERT_EQ(rp_scene_remove(scene, 2), RP_OK);
  ASSERT_EQ(rp_scene_set_transform(scene, 3, floats(glm::translate(glm::mat4(1), glm::vec3(0, 0, 15))).data()), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_hit mesh_hit = intersect_one(scene, {0, 0, 0}, {0, 0, -1});
  EXPECT_EQ(mesh_hit.id, 3u);
  EXPECT_EQ(mesh_hit.part, 0u);
  EXPECT_FLOAT_EQ(mesh_hit.distance, 5.0f);
}

namespace {

// A similarity transform: instances of spheres and boxes flatten to spheres and OBBs.
struct Pose {
  glm::quat rotation;
  float scale;
  glm::vec3 offset;
  glm::mat4 matrix() const {
    return glm::translate(glm::mat4(1), offset) * glm::mat4_cast(rotation) * glm::scale(glm::mat4(1), glm::vec3(scale));
  }
  glm::vec3 apply(glm::vec3 p) const { return offset + rotation * (scale * p); }
};

struct Members {
  std::vector<rp_sphere> spheres;
  std::vector<rp_aabb> aabbs;
  std::vector<rp_obb> obbs;
  std::vector<float> vertices;
  std::vector<uint32_t> indices;
};

Members random_members(std::mt19937_64& rng) {
  std::uniform_real_distribution<float> u(-4, 4), s(0.2f, 1.5f), q(-1, 1);
  Members m;
  for (int i = 0; i < 6; ++i) m.spheres.push_back(rp_sphere{{u(rng), u(rng), u(rng)}, s(rng), 0});
  for (int i = 0; i < 6; ++i) {
    const float x = u(rng), y = u(rng), z = u(rng);
    m.aabbs.push_back(rp_aabb{{x, y, z}, {x + s(rng), y + s(rng), z + s(rng)}, 0});
  }
  for (int i = 0; i < 6; ++i)
    m.obbs.push_back(rp_obb{{u(rng), u(rng), u(rng)}, {s(rng), s(rng), s(rng)}, {q(rng), q(rng), q(rng), 1.5f}, 0});
  for (int t = 0; t < 20; ++t) {
    const glm::vec3 c(u(rng), u(rng), u(rng));
    for (int k = 0; k < 3; ++k) {
      m.vertices.insert(m.vertices.end(), {c.x + s(rng), c.y - s(rng), c.z + q(rng)});
      m.indices.push_back(uint32_t(3 * t + k));
    }
  }
  return m;
}

}  // namespace

// Instances of a prototype pick like the same geometry flattened into world space by the test.
TEST(Instances, MatchTheFlattenedScene) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<float> u(-30, 30), q(-1, 1), sc(0.5f, 2.0f);
  Context context;
  Scene instanced(context), flat(context);
  Prototype proto(context);
  const Members m = random_members(rng);
  // Members in this order: spheres 0-5, aabbs 6-11, obbs 12-17, the mesh 18.
  ASSERT_EQ(rp_prototype_add_spheres(proto, m.spheres.data(), m.spheres.size()), RP_OK);
  ASSERT_EQ(rp_prototype_add_aabbs(proto, m.aabbs.data(), m.aabbs.size()), RP_OK);
  ASSERT_EQ(rp_prototype_add_obbs(proto, m.obbs.data(), m.obbs.size()), RP_OK);
  const rp_mesh mesh = {m.vertices.data(), m.vertices.size() / 3, 0, m.indices.data(), m.indices.size() / 3, 0, nullptr, 0};
  ASSERT_EQ(rp_prototype_add_mesh(proto, &mesh), RP_OK);
  ASSERT_EQ(rp_prototype_commit(proto), RP_OK);
  const int instances = 120;
  // Flattened ids: instance * 100 + part.
  for (int i = 0; i < instances; ++i) {
    glm::quat rotation = glm::normalize(glm::quat(q(rng) + 1.5f, q(rng), q(rng), q(rng)));
    const Pose pose{rotation, sc(rng), glm::vec3(u(rng), u(rng), u(rng) - 60)};
    ASSERT_EQ(rp_scene_add_instance(instanced, proto, floats(pose.matrix()).data(), 1000 + i), RP_OK);
    const rp_id base = rp_id(i) * 100;
    std::vector<rp_sphere> spheres;
    for (size_t k = 0; k < m.spheres.size(); ++k) {
      const glm::vec3 c = pose.apply(vec(m.spheres[k].center));
      spheres.push_back(rp_sphere{{c.x, c.y, c.z}, m.spheres[k].radius * pose.scale, base + k});
    }
    std::vector<rp_obb> obbs;
    for (size_t k = 0; k < m.aabbs.size(); ++k) {
      const glm::vec3 lo = vec(m.aabbs[k].min), hi = vec(m.aabbs[k].max), c = pose.apply(0.5f * (lo + hi));
      const glm::vec3 h = 0.5f * pose.scale * (hi - lo);
      obbs.push_back(
          rp_obb{{c.x, c.y, c.z}, {h.x, h.y, h.z}, {rotation.x, rotation.y, rotation.z, rotation.w}, base + 6 + k});
    }
    for (size_t k = 0; k < m.obbs.size(); ++k) {
      const rp_obb& b = m.obbs[k];
      const glm::vec3 c = pose.apply(vec(b.center));
      const glm::quat local = glm::normalize(glm::quat(b.rotation[3], b.rotation[0], b.rotation[1], b.rotation[2]));
      const glm::quat r = rotation * local;
      obbs.push_back(
          rp_obb{{c.x, c.y, c.z},
                 {b.half_extents[0] * pose.scale, b.half_extents[1] * pose.scale, b.half_extents[2] * pose.scale},
                 {r.x, r.y, r.z, r.w},
                 base + 12 + k});
    }
    std::vector<float> vertices;
    for (size_t v = 0; v < m.vertices.size(); v += 3) {
      const glm::vec3 p = pose.apply(vec(&m.vertices[v]));
      vertices.insert(vertices.end(), {p.x, p.y, p.z});
    }
    const rp_mesh world = {vertices.data(), vertices.size() / 3, 0, m.indices.data(), m.indices.size() / 3, base + 18, nullptr, 0};
    ASSERT_EQ(rp_scene_add_spheres(flat, spheres.data(), spheres.size()), RP_OK);
    ASSERT_EQ(rp_scene_add_obbs(flat, obbs.data(), obbs.size()), RP_OK);
    ASSERT_EQ(rp_scene_add_mesh(flat, &world), RP_OK);
  }
  ASSERT_EQ(rp_scene_commit(instanced), RP_OK);
  ASSERT_EQ(rp_scene_commit(flat), RP_OK);

  const rp_camera camera = look_at_camera({0, 0, 30}, {0, 0, -60}, 1280, 720);
  std::vector<float> xy;
  std::uniform_real_distribution<float> px(0, 1280), py(0, 720);
  for (int i = 0; i < 60000; ++i) xy.insert(xy.end(), {px(rng), py(rng)});
  std::vector<rp_hit> a(30000), b(30000);
  ASSERT_EQ(rp_pick(instanced, &camera, xy.data(), a.size(), a.data(), nullptr), RP_OK);
  ASSERT_EQ(rp_pick(flat, &camera, xy.data(), b.size(), b.data(), nullptr), RP_OK);
  size_t hits = 0, agree = 0, ties = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const bool both_miss = a[i].id == RP_INVALID_ID && b[i].id == RP_INVALID_ID;
    const bool same = a[i].id != RP_INVALID_ID && b[i].id != RP_INVALID_ID &&
                      (a[i].id - 1000) * 100 + a[i].part == b[i].id && a[i].primitive == b[i].primitive;
    hits += b[i].id != RP_INVALID_ID;
    if (both_miss) {
      ++agree;
      continue;
    }
    if (same) {
      ++agree;
      EXPECT_NEAR(a[i].distance, b[i].distance, 1e-4f * (1 + b[i].distance));
      EXPECT_NEAR(glm::dot(vec(a[i].normal), vec(b[i].normal)), 1.0f, 2e-3f) << "click " << i << " id " << b[i].id;
      continue;
    }
    // Otherwise only a near-tie or a graze, where float rounding differs between the two forms.
    const float da = a[i].distance, db = b[i].distance;
    if (std::isfinite(da) && std::isfinite(db) && std::fabs(da - db) <= 1e-3f * (1 + db)) {
      ++ties;
      continue;
    }
    ++ties;
    EXPECT_LE(ties, a.size() / 1000) << "too many disagreements; click " << i << ": instanced " << a[i].id << "/"
                                     << a[i].part << " at " << da << ", flattened " << b[i].id << " at " << db;
  }
  std::printf("[ instances  ] %zu clicks, %zu hits: %zu agree, %zu near-ties or grazes\n", a.size(), hits, agree, ties);
  EXPECT_GT(hits, a.size() / 5);
  EXPECT_LE(ties, a.size() / 1000);
}

// A scene changed step by step picks exactly like one built from scratch in the final state.
TEST(Changes, MatchASceneRebuiltFromScratch) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<float> u(-30, 30), r(0.5f, 2.0f);
  Context context;
  Prototype proto(context);
  const Members m = random_members(rng);
  ASSERT_EQ(rp_prototype_add_spheres(proto, m.spheres.data(), m.spheres.size()), RP_OK);
  const rp_mesh mesh = {m.vertices.data(), m.vertices.size() / 3, 0, m.indices.data(), m.indices.size() / 3, 0, nullptr, 0};
  ASSERT_EQ(rp_prototype_add_mesh(proto, &mesh), RP_OK);
  ASSERT_EQ(rp_prototype_commit(proto), RP_OK);

  // The state: spheres 0..999, boxes 1000..1199, meshes 2000..2004, instances 3000..3019.
  std::map<rp_id, rp_sphere> spheres;
  std::map<rp_id, rp_aabb> boxes;
  std::map<rp_id, glm::mat4> instance_pose, mesh_pose;
  std::map<rp_id, bool> enabled;
  for (rp_id i = 0; i < 1000; ++i) spheres[i] = rp_sphere{{u(rng), u(rng), u(rng) - 50}, r(rng), i};
  for (rp_id i = 1000; i < 1200; ++i) {
    const float x = u(rng), y = u(rng), z = u(rng) - 50;
    boxes[i] = rp_aabb{{x, y, z}, {x + r(rng), y + r(rng), z + r(rng)}, i};
  }
  for (rp_id i = 3000; i < 3020; ++i)
    instance_pose[i] = glm::translate(glm::mat4(1), glm::vec3(u(rng), u(rng), u(rng) - 50));
  for (rp_id i = 2000; i < 2005; ++i) mesh_pose[i] = glm::mat4(1);

  auto build = [&](rp_scene scene) {
    std::vector<rp_sphere> s;
    for (auto& kv : spheres) s.push_back(kv.second);
    std::vector<rp_aabb> b;
    for (auto& kv : boxes) b.push_back(kv.second);
    ASSERT_EQ(rp_scene_add_spheres(scene, s.data(), s.size()), RP_OK);
    ASSERT_EQ(rp_scene_add_aabbs(scene, b.data(), b.size()), RP_OK);
    for (auto& kv : mesh_pose) {
      const rp_mesh w = {m.vertices.data(), m.vertices.size() / 3, 0, m.indices.data(), m.indices.size() / 3, kv.first, nullptr, 0};
      ASSERT_EQ(rp_scene_add_mesh(scene, &w), RP_OK);
      if (kv.second != glm::mat4(1)) {
        ASSERT_EQ(rp_scene_set_transform(scene, kv.first, floats(kv.second).data()), RP_OK);
      }
    }
    for (auto& kv : instance_pose)
      ASSERT_EQ(rp_scene_add_instance(scene, proto, floats(kv.second).data(), kv.first), RP_OK);
    for (auto& kv : enabled) ASSERT_EQ(rp_scene_set_enabled(scene, kv.first, kv.second), RP_OK);
  };
  Scene live(context);
  build(live);
  ASSERT_EQ(rp_scene_commit(live), RP_OK);

  const rp_camera camera = look_at_camera({0, 0, 30}, {0, 0, -50}, 1280, 720);
  std::vector<float> xy;
  std::uniform_real_distribution<float> px(0, 1280), py(0, 720);
  for (int i = 0; i < 20000; ++i) xy.insert(xy.end(), {px(rng), py(rng)});
  std::uniform_int_distribution<rp_id> any_sphere(0, 999), any_box(1000, 1199), any_instance(3000, 3019),
      any_mesh(2000, 2004);
  for (int step = 0; step < 4; ++step) {
    // Move 10% of the spheres, some boxes, instances and meshes; hide and remove a few.
    std::vector<rp_sphere> moved;
    for (int k = 0; k < 100; ++k) {
      const rp_id id = any_sphere(rng);
      if (!spheres.count(id)) continue;
      bool repeated = false;
      for (const rp_sphere& s : moved) repeated = repeated || s.id == id;
      if (repeated) continue;
      spheres[id].center[0] += 1.0f;
      moved.push_back(spheres[id]);
    }
    ASSERT_EQ(rp_scene_update_spheres(live, moved.data(), moved.size()), RP_OK) << rp_last_error();
    const rp_id box = any_box(rng);
    if (boxes.count(box)) {
      boxes[box].max[1] += 3.0f;
      ASSERT_EQ(rp_scene_update_aabbs(live, &boxes[box], 1), RP_OK);
    }
    const rp_id instance = any_instance(rng);
    instance_pose[instance] = glm::rotate(instance_pose[instance], 0.7f, glm::vec3(0, 1, 0));
    ASSERT_EQ(rp_scene_set_transform(live, instance, floats(instance_pose[instance]).data()), RP_OK);
    const rp_id mesh_id = any_mesh(rng);
    mesh_pose[mesh_id] = glm::translate(mesh_pose[mesh_id], glm::vec3(2, 0, 0));
    ASSERT_EQ(rp_scene_set_transform(live, mesh_id, floats(mesh_pose[mesh_id]).data()), RP_OK);
    for (rp_id id : {any_sphere(rng), any_box(rng), any_instance(rng)}) {
      if (!spheres.count(id) && !boxes.count(id) && !instance_pose.count(id)) continue;
      enabled[id] = !(enabled.count(id) ? enabled[id] : true);
      ASSERT_EQ(rp_scene_set_enabled(live, id, enabled[id]), RP_OK);
    }
    const rp_id gone = any_sphere(rng);
    if (spheres.count(gone)) {
      spheres.erase(gone);
      enabled.erase(gone);
      ASSERT_EQ(rp_scene_remove(live, gone), RP_OK);
    }
    ASSERT_EQ(rp_scene_commit(live), RP_OK);

    Scene fresh(context);
    build(fresh);
    ASSERT_EQ(rp_scene_commit(fresh), RP_OK);
    std::vector<rp_hit> a(xy.size() / 2), b(xy.size() / 2);
    ASSERT_EQ(rp_pick(live, &camera, xy.data(), a.size(), a.data(), nullptr), RP_OK);
    ASSERT_EQ(rp_pick(fresh, &camera, xy.data(), b.size(), b.data(), nullptr), RP_OK);
    size_t differences = 0, hits = 0;
    for (size_t i = 0; i < a.size(); ++i) {
      differences += !same_hit_bits(a[i], b[i]);
      hits += a[i].id != RP_INVALID_ID;
    }
    EXPECT_EQ(differences, 0u) << "step " << step;
    EXPECT_GT(hits, a.size() / 4);
  }
}

namespace {

struct MovingWorld {
  std::vector<rp_sphere> spheres;
  std::vector<rp_obb> obbs;
  glm::mat4 instance_pose = glm::translate(glm::mat4(1), glm::vec3(0, 0, -40));

  explicit MovingWorld(uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> u(-30, 30), r(0.3f, 1.5f);
    for (rp_id i = 0; i < 3000; ++i) spheres.push_back(rp_sphere{{u(rng), u(rng), u(rng) - 50}, r(rng), i});
    for (rp_id i = 0; i < 500; ++i)
      obbs.push_back(rp_obb{{u(rng), u(rng), u(rng) - 50}, {r(rng), r(rng), r(rng)}, {0.1f, 0.2f, 0.3f, 1}, 5000 + i});
  }
  // Moves every tenth sphere and OBB a little; returns what moved.
  void step(int k, std::vector<rp_sphere>& moved_spheres, std::vector<rp_obb>& moved_obbs) {
    moved_spheres.clear();
    moved_obbs.clear();
    for (size_t i = size_t(k) % 10; i < spheres.size(); i += 10) {
      spheres[i].center[0] += 0.7f;
      spheres[i].radius *= 1.1f;
      moved_spheres.push_back(spheres[i]);
    }
    for (size_t i = size_t(k) % 10; i < obbs.size(); i += 10) {
      obbs[i].center[1] -= 0.9f;
      moved_obbs.push_back(obbs[i]);
    }
    instance_pose = glm::rotate(instance_pose, 0.3f, glm::vec3(0, 0, 1));
  }
  void build(rp_scene scene, rp_prototype proto) const {
    ASSERT_EQ(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), RP_OK);
    ASSERT_EQ(rp_scene_add_obbs(scene, obbs.data(), obbs.size()), RP_OK);
    ASSERT_EQ(rp_scene_add_instance(scene, proto, floats(instance_pose).data(), 9000), RP_OK);
  }
};

// What both moving-shape tests share: a context, a one-slab prototype, a camera and clicks.
struct MovingSetup {
  Context context;
  Prototype proto{context};
  rp_camera camera = look_at_camera({0, 0, 30}, {0, 0, -50}, 1280, 720);
  std::vector<float> xy;

  MovingSetup(uint64_t seed, int clicks) {
    const rp_aabb slab = {{-10, -10, -1}, {10, 10, 1}, 0};
    EXPECT_EQ(rp_prototype_add_aabbs(proto, &slab, 1), RP_OK);
    EXPECT_EQ(rp_prototype_commit(proto), RP_OK);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> px(0, 1280), py(0, 720);
    for (int i = 0; i < clicks; ++i) xy.insert(xy.end(), {px(rng), py(rng)});
  }
};

}  // namespace

// Shapes that only move are refitted in place, alone or together with a moved instance, and
// still pick exactly like a scene built from scratch in the same state.
TEST(Changes, MovedShapesAreRefittedAndMatchARebuiltScene) {
  MovingSetup setup(4, 30000);
  Context& context = setup.context;
  const Prototype& proto = setup.proto;
  const rp_camera& camera = setup.camera;
  const std::vector<float>& xy = setup.xy;
  MovingWorld world(3);
  Scene live(context);
  world.build(live, proto);
  ASSERT_EQ(rp_scene_commit(live), RP_OK);
  const CountStats stats(context);
  uint64_t refits = 0;
  std::vector<rp_sphere> moved_spheres;
  std::vector<rp_obb> moved_obbs;
  for (int k = 0; k < 6; ++k) {
    world.step(k, moved_spheres, moved_obbs);
    ASSERT_EQ(rp_scene_update_spheres(live, moved_spheres.data(), moved_spheres.size()), RP_OK);
    ASSERT_EQ(rp_scene_update_obbs(live, moved_obbs.data(), moved_obbs.size()), RP_OK);
    if (k % 2)
      ASSERT_EQ(rp_scene_set_transform(live, 9000, floats(world.instance_pose).data()), RP_OK);
    else
      world.instance_pose = glm::rotate(world.instance_pose, -0.3f, glm::vec3(0, 0, 1));  // unmoved this step
    ASSERT_EQ(rp_scene_commit(live), RP_OK);
    // The first move rebuilds the shapes as a refittable BLAS; every later one refits it.
    EXPECT_EQ(stats.now().refits, refits + (k > 0)) << "step " << k;
    refits = stats.now().refits;
    Scene fresh(context);
    world.build(fresh, proto);
    ASSERT_EQ(rp_scene_commit(fresh), RP_OK);
    std::vector<rp_hit> a(xy.size() / 2), b(xy.size() / 2);
    ASSERT_EQ(rp_pick(live, &camera, xy.data(), a.size(), a.data(), nullptr), RP_OK);
    ASSERT_EQ(rp_pick(fresh, &camera, xy.data(), b.size(), b.data(), nullptr), RP_OK);
    size_t differences = 0, hits = 0;
    for (size_t i = 0; i < a.size(); ++i) {
      // The refitted tree may differ from a fresh one, never the answer: compare what was hit.
      differences += a[i].id != b[i].id || a[i].distance != b[i].distance;
      hits += a[i].id != RP_INVALID_ID;
    }
    EXPECT_EQ(differences, 0u) << "step " << k;
    EXPECT_GT(hits, a.size() / 3);
  }
}

// Queries running while shapes move and commits refit see one whole state each, never a torn one.
TEST(Changes, PicksDuringMovingCommitsSeeOneWholeState) {
  MovingSetup setup(9, 8000);
  Context& context = setup.context;
  const Prototype& proto = setup.proto;
  const rp_camera& camera = setup.camera;
  const std::vector<float>& xy = setup.xy;
  MovingWorld world(8);
  Scene live(context);
  world.build(live, proto);
  ASSERT_EQ(rp_scene_commit(live), RP_OK);
  auto answers = [&](rp_scene scene) {
    std::vector<std::pair<rp_id, float>> out;
    for (const rp_hit& h : pick_batch(scene, camera, xy)) out.emplace_back(h.id, h.distance);
    return out;
  };
  const int steps = 6;
  std::vector<std::vector<std::pair<rp_id, float>>> states = {answers(live)};
  std::vector<std::vector<rp_sphere>> sphere_steps(steps);
  std::vector<std::vector<rp_obb>> obb_steps(steps);
  MovingWorld future = world;
  for (int k = 0; k < steps; ++k) {
    future.step(k, sphere_steps[k], obb_steps[k]);
    future.instance_pose = world.instance_pose;  // only shapes move here
    Scene fresh(context);
    future.build(fresh, proto);
    ASSERT_EQ(rp_scene_commit(fresh), RP_OK);
    states.push_back(answers(fresh));
  }
  // The picker picks until told to pause; it then says it is idle and waits to be resumed. Odd
  // steps commit while it is paused (no query holds the scene: the commit refits in place), even
  // ones while it picks (the commit refits or rebuilds, whichever the gate allows).
  std::atomic<bool> done{false}, pause{false}, idle{false};
  std::atomic<size_t> torn{0}, batches{0};
  std::thread picker([&] {
    while (!done.load()) {
      if (pause.load()) {
        idle = true;
        wait_until([&] { return !pause.load() || done.load(); });
        idle = false;
        continue;
      }
      const auto seen = answers(live);
      bool whole = false;
      for (const auto& state : states) whole = whole || state == seen;
      torn += !whole;
      ++batches;
    }
  });
  const JoinOnExit join(picker, &done);
  const CountStats stats(context);
  for (int k = 0; k < steps; ++k) {
    ASSERT_EQ(rp_scene_update_spheres(live, sphere_steps[k].data(), sphere_steps[k].size()), RP_OK);
    ASSERT_EQ(rp_scene_update_obbs(live, obb_steps[k].data(), obb_steps[k].size()), RP_OK);
    const bool quiet = k % 2 == 1;
    const size_t before = batches.load();
    if (quiet) {
      pause = true;
      wait_until([&] { return idle.load(); });
    } else {
      wait_until([&] { return batches.load() > before; });  // the picker is busy
    }
    ASSERT_EQ(rp_scene_commit(live), RP_OK);
    pause = false;
    // A batch started after this commit ends before the next commit.
    const size_t committed_at = batches.load();
    wait_until([&] { return batches.load() >= committed_at + 2; });
  }
  done = true;
  picker.join();
  EXPECT_GT(batches.load(), 0u);
  EXPECT_EQ(torn.load(), 0u);
  // Step 0 rebuilds as refittable; steps 1, 3 and 5 find no query and refit.
  EXPECT_GE(stats.now().refits, 3u);
  EXPECT_TRUE(answers(live) == states.back());
}

// Stretched but invertible placements are placements: the test is scale-aware (the determinant
// against the product of the columns' lengths), so (0.01, 0.01, 1e4), whose determinant is 1, is
// traced as its ellipsoid; columns that are nearly parallel, or an inverse no float holds, are not.
TEST(Instances, StretchedInvertibleTransformsAreAcceptedAndTraced) {
  Context context;
  Scene scene(context);
  Prototype prototype(context);
  commit_sphere_prototype(prototype);
  const float needle[16] = {0.01f, 0, 0, 0, 0, 0.01f, 0, 0, 0, 0, 1e4f, 0, 0, 0, -5e4f, 1};
  const float plank[16] = {1e-4f, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1e4f, 0, 100, 0, -5e4f, 1};
  const float sliver[16] = {1e-6f, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 200, -10, 1};
  ASSERT_EQ(rp_scene_add_instance(scene, prototype, needle, 1), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_add_instance(scene, prototype, plank, 2), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_add_instance(scene, prototype, sliver, 3), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_hit tip = intersect_one(scene, {0, 0, 0}, {0, 0, -1});
  EXPECT_EQ(tip.id, 1u);
  EXPECT_NEAR(tip.distance, 4e4f, 0.01f);
  EXPECT_NEAR(tip.normal[2], 1.0f, 1e-6f);
  const rp_hit side = intersect_one(scene, {1, 0, -5e4f}, {-1, 0, 0});
  EXPECT_EQ(side.id, 1u);
  EXPECT_NEAR(side.distance, 0.99f, 1e-5f);
  EXPECT_NEAR(side.normal[0], 1.0f, 1e-6f);
  const rp_hit board = intersect_one(scene, {101, 0, -5e4f}, {-1, 0, 0});
  EXPECT_EQ(board.id, 2u);
  EXPECT_NEAR(board.distance, 1.0f - 1e-4f, 1e-6f);
  const rp_hit thin = intersect_one(scene, {0, 200, 0}, {0, 0, -1});
  EXPECT_EQ(thin.id, 3u);
  EXPECT_NEAR(thin.distance, 9.0f, 1e-5f);

  const float parallel[16] = {1, 0, 0, 0, 1, 1e-13f, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  const float tiny[16] = {1e-39f, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  for (const float* bad : {parallel, tiny}) {
    EXPECT_EQ(rp_scene_add_instance(scene, prototype, bad, 9), RP_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::string(rp_last_error()).find("transform is not invertible"), std::string::npos) << rp_last_error();
    EXPECT_EQ(rp_scene_contains(scene, 9), 0);
  }
  EXPECT_EQ(rp_scene_set_transform(scene, 1, parallel), RP_ERROR_INVALID_ARGUMENT);
  ASSERT_EQ(rp_scene_set_transform(scene, 1, plank), RP_OK) << rp_last_error();
}
