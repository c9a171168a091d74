// Large worlds: placements in double, and a scene origin that queries are relative to. Objects 1e7
// m from the world origin are picked against a double-precision reference in absolute coordinates,
// beside the same scene near 0 and the float workaround it replaces; far glTF files; an origin
// that flies 1,000 km; picks on threads while the origin moves; bad input.
#include "reference.hpp"
#include "support.hpp"

#include "gltf/tinygltf_config.hpp"

#include <tiny_gltf.h>

#include <glm/gtc/quaternion.hpp>

#include <gmock/gmock.h>

#include <algorithm>
#include <cstdio>
#include <iterator>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

using namespace rptest;
using ::testing::HasSubstr;

namespace {

using dmat4 = glm::dmat4;

// The world point the far scenes are built around: 1e7 m from the world origin on x and z.
const dvec3 kFar(1.0e7, -2.5e6, 1.0e7);

std::vector<double> doubles(const dmat4& m) {
  std::vector<double> out(16);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) out[c * 4 + r] = m[c][r];
  return out;
}
dmat4 translation(const dvec3& t) { return glm::translate(dmat4(1.0), t); }

rp_scene_info stats(rp_scene scene) {
  rp_scene_info info = {};
  EXPECT_EQ(rp_scene_stats(scene, &info, sizeof info), RP_OK);
  return info;
}

void set_origin(rp_scene scene, const dvec3& origin) {
  const double o[3] = {origin.x, origin.y, origin.z};
  ASSERT_EQ(rp_scene_set_origin(scene, o), RP_OK) << rp_last_error();
}

// 1 cm spheres, 5 cm boxes and a 10 cm octahedron, each a prototype placed many times.
enum Shape { kSphere, kBox, kOctahedron };
constexpr double kSphereRadius = 0.01, kBoxHalf = 0.025, kOctahedronRadius = 0.05;

std::vector<dvec3> octahedron_vertices() {
  const double r = kOctahedronRadius;
  return {{r, 0, 0}, {-r, 0, 0}, {0, r, 0}, {0, -r, 0}, {0, 0, r}, {0, 0, -r}};
}
const std::vector<uint32_t> kOctahedronIndices = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4,
                                                  2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};

struct Prototypes {
  Prototype sphere, box, octahedron;
  explicit Prototypes(rp_context context) : sphere(context), box(context), octahedron(context) {
    const rp_sphere s = {{0, 0, 0}, float(kSphereRadius), 0};
    EXPECT_EQ(rp_prototype_add_spheres(sphere, &s, 1), RP_OK);
    const float h = float(kBoxHalf);
    const rp_aabb b = {{-h, -h, -h}, {h, h, h}, 0};
    EXPECT_EQ(rp_prototype_add_aabbs(box, &b, 1), RP_OK);
    std::vector<float> v;
    for (const dvec3& p : octahedron_vertices()) v.insert(v.end(), {float(p.x), float(p.y), float(p.z)});
    const rp_mesh m = {v.data(), 6, 0, kOctahedronIndices.data(), 8, 0, nullptr, 0};
    EXPECT_EQ(rp_prototype_add_mesh(octahedron, &m), RP_OK);
    for (rp_prototype p : {sphere.handle, box.handle, octahedron.handle}) EXPECT_EQ(rp_prototype_commit(p), RP_OK);
  }
  rp_prototype of(Shape shape) const {
    return shape == kSphere ? sphere.handle : shape == kBox ? box.handle : octahedron.handle;
  }
};

// One placed object: its shape, id and rigid placement relative to the cluster's centre.
struct Thing {
  Shape shape;
  rp_id id;
  dmat4 local;  // cluster from object (rotation, then translation)
};

std::vector<Thing> random_things(std::mt19937_64& rng, size_t count, double extent) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Thing> things;
  for (size_t i = 0; i < count; ++i) {
    const dvec3 p{extent * (2 * unit(rng) - 1), extent * (2 * unit(rng) - 1), extent * (2 * unit(rng) - 1)};
    const glm::dquat q = glm::normalize(glm::dquat{unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5});
    const Shape shape = i % 10 == 0 ? kOctahedron : i % 3 == 0 ? kBox : kSphere;
    things.push_back({shape, 1000 + i, translation(p) * glm::mat4_cast(q)});
  }
  return things;
}

// The nearest object along a ray in double, in the frame the things were placed in, with whether
// float rounding could change the answer: a graze within kGraze of a silhouette or an edge, or
// another object within kGraze along the ray.
constexpr double kGraze = 1.5e-4;
struct Answer {
  rp_id id = RP_INVALID_ID;
  double t = INFINITY;
  bool definite = true;
  double facing = 1;  // |cos| of the angle between the ray and the surface normal at the hit
};

// exact, and with every surface kGraze out or in: the three answers one object gives.
struct Tests {
  bool exact, out, in;
  double t, facing;
};
Tests test_thing(const Thing& thing, const dvec3& o_world, const dvec3& d_world, double tmin, double tmax) {
  const dmat4 to_local = glm::inverse(thing.local);
  const dvec3 o = dvec3(to_local * glm::dvec4(o_world, 1.0)), d = glm::dmat3(to_local) * d_world;
  Tests r{false, false, false, INFINITY, 1};
  const dvec3 unit_d = glm::normalize(d);
  double t = 0, t_out = 0, t_in = 0;
  if (thing.shape == kSphere) {
    r.exact = sphere_root(o, d, dvec3(0), kSphereRadius, tmin, tmax, t);
    r.out = sphere_root(o, d, dvec3(0), kSphereRadius + kGraze, tmin, tmax, t_out);
    r.in = sphere_root(o, d, dvec3(0), kSphereRadius - kGraze, tmin, tmax, t_in);
    r.facing = std::fabs(glm::dot(glm::normalize(o + (r.exact ? t : t_out) * d), unit_d));
  } else if (thing.shape == kBox) {
    int axis = 0;
    double tie = 0;
    const dvec3 h(kBoxHalf);
    r.exact = box_hit(o, d, -h, h, tmin, tmax, t, axis, tie);
    r.facing = std::fabs(unit_d[axis]);
    r.out = box_hit(o, d, -h - kGraze, h + kGraze, tmin, tmax, t_out, axis, tie);
    r.in = box_hit(o, d, -h + kGraze, h - kGraze, tmin, tmax, t_in, axis, tie);
  } else {
    const std::vector<dvec3> p = octahedron_vertices();
    double best = INFINITY, best_out = INFINITY, best_in = INFINITY;
    for (size_t tri = 0; tri < 8; ++tri) {
      const dvec3 a = p[kOctahedronIndices[3 * tri]], b = p[kOctahedronIndices[3 * tri + 1]],
                  c = p[kOctahedronIndices[3 * tri + 2]];
      const dvec3 n = glm::normalize(glm::cross(b - a, c - a));
      const double denominator = glm::dot(n, d);
      if (std::fabs(denominator) < 1e-12) continue;
      const double tt = glm::dot(n, a - o) / denominator;
      if (tt < tmin || tt > tmax) continue;
      const dvec3 x = o + tt * d;
      double inside = INFINITY;
      const dvec3 corner[3] = {a, b, c};
      for (int k = 0; k < 3; ++k) {
        const dvec3 e0 = corner[k], e1 = corner[(k + 1) % 3];
        inside = std::min(inside, glm::dot(glm::cross(e1 - e0, x - e0), n) / glm::length(e1 - e0));
      }
      if (inside >= 0 && tt < best) r.facing = std::fabs(glm::dot(n, unit_d));
      if (inside >= 0) best = std::min(best, tt);
      if (inside >= -kGraze) best_out = std::min(best_out, tt);
      if (inside >= kGraze) best_in = std::min(best_in, tt);
    }
    r.exact = best < INFINITY;
    r.out = best_out < INFINITY;
    r.in = best_in < INFINITY;
    t = best;
    t_out = best_out;
  }
  r.t = r.exact ? t : t_out;
  return r;
}

Answer reference_answer(const std::vector<Thing>& things, const dvec3& o, const dvec3& d_raw, double tmax) {
  const dvec3 d = glm::normalize(d_raw);
  Answer a;
  double second = INFINITY;  // the next candidate's distance, definite or not
  for (const Thing& thing : things) {
    // A cheap reject: the ray passes farther than the object's bounding radius, with room.
    const dvec3 c(thing.local[3]);
    const dvec3 f = c - o;
    const double along = glm::dot(f, d);
    if (glm::dot(f, f) - along * along > 0.01) continue;  // 10 cm from the ray: beyond every shape
    const Tests r = test_thing(thing, o, d, 0.0, tmax);
    if (!r.out) continue;
    const bool definite = r.exact == r.out && r.exact == r.in;
    if (r.t < a.t) {
      second = a.t;
      a.id = thing.id;
      a.t = r.t;
      a.definite = definite;
      a.facing = r.facing;
    } else {
      second = std::min(second, r.t);
    }
  }
  if (second - a.t <= kGraze) a.definite = false;  // a near-tie
  return a;
}

// Where a point lands on screen, or false when it is behind the eye.
bool project(const CameraCase& c, const dmat4& view, const dvec3& p, double& x, double& y) {
  const glm::dvec4 h = dmat4(glm::make_mat4(c.camera.projection)) * view * glm::dvec4(p, 1.0);
  if (!(h.w > 0)) return false;
  const float* vp = c.camera.viewport;
  const double nx = h.x / h.w, ny = (c.camera.flags & RP_CAMERA_Y_UP) ? h.y / h.w : -h.y / h.w;
  x = vp[0] + (nx + 1) / 2 * vp[2];
  y = vp[1] + (ny + 1) / 2 * vp[3];
  return std::isfinite(x) && std::isfinite(y);
}

rp_camera with_view(const CameraCase& c, const dmat4& view) {
  rp_camera camera = c.camera;
  const std::vector<float> v = floats(glm::mat4(view));
  std::copy(v.begin(), v.end(), camera.view);
  return camera;
}

// How far a hit's distance may be from the reference's: 1e-4 m, and 2e-6 of the ray's distance
// from the origin, where floats hold the ray and the placement to 6e-8 of it and Embree's float
// inverse of an instance's transform multiplies that by up to 20 (1.2e-6 on Embree's sse4.2
// path); at a grazing angle (the surface met at less than 30 degrees) a shift across the ray
// moves the hit along it by over 1/sin.
constexpr double kFacing = 0.5;
inline double allowed_error(double from_origin, double facing) {
  return (1e-4 + 2e-6 * from_origin) / (facing >= kFacing ? 1.0 : std::max(facing, 0.02));
}
struct Agreement {
  size_t clicks = 0, definite = 0, agree = 0, beyond = 0;
  double worst_distance = 0, worst_grazing = 0, worst_within_50 = 0;
  void judge(const Answer& reference, const rp_hit& hit, double from_origin) {
    ++clicks;
    if (!reference.definite) return;
    ++definite;
    if (hit.id != reference.id) return;
    ++agree;
    if (hit.id == RP_INVALID_ID) return;
    const double error = std::fabs(double(hit.distance) - reference.t);
    double& worst = reference.facing >= kFacing ? worst_distance : worst_grazing;
    worst = std::max(worst, error);
    if (from_origin <= 50 && reference.facing >= kFacing) worst_within_50 = std::max(worst_within_50, error);
    beyond += error > allowed_error(from_origin, reference.facing);
  }
  double share() const { return definite ? double(agree) / double(definite) : 1.0; }
};

}  // namespace

TEST(LargeWorlds, PicksTenThousandKilometresOutMatchTheReferenceUnderAnOrigin) {
  std::mt19937_64 rng(20261222);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const std::vector<Thing> things = random_things(rng, 1500, 5.0);
  Context context;
  Prototypes prototypes(context);
  // far: placed in double at kFar, with an origin near the camera. near: the same at the world
  // origin. in_float: at kFar in float, no origin: the workaround a float API leaves an engine.
  Scene far(context), near(context), in_float(context);
  for (const Thing& t : things) {
    const std::vector<double> placed = doubles(translation(kFar) * t.local);
    ASSERT_EQ(rp_scene_add_instance_d(far, prototypes.of(t.shape), placed.data(), t.id), RP_OK) << rp_last_error();
    ASSERT_EQ(rp_scene_add_instance_d(near, prototypes.of(t.shape), doubles(t.local).data(), t.id), RP_OK);
    ASSERT_EQ(rp_scene_add_instance(in_float, prototypes.of(t.shape),
                                    floats(glm::mat4(translation(kFar) * t.local)).data(), t.id),
              RP_OK);
  }
  ASSERT_EQ(rp_scene_commit(near), RP_OK);
  ASSERT_EQ(rp_scene_commit(in_float), RP_OK);

  Agreement pick_far, pick_near, pick_floats, intersect_far, all_far;
  size_t ids_differ = 0, all_first_differs = 0, rect_differs = 0, rects = 0;
  const CameraSpan span{4.0f, 2.0f, 50.0f};
  for (int kind = 0; kind < kCameraKinds; ++kind)
    for (int round = 0; round < 2; ++round) {
      const CameraCase c = random_camera(rng, kind, span);
      const dmat4 view_cluster = dmat4(glm::make_mat4(c.camera.view));  // the engine's camera, in double
      // The origin: within 1 km of the camera.
      const dvec3 eye_cluster = dvec3(glm::inverse(view_cluster)[3]);
      const dvec3 offset{unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5};
      const double reach = round == 0 ? 1000.0 : 50.0;  // within 1 km, and within 50 m
      const dvec3 origin = kFar + eye_cluster + glm::normalize(offset) * (reach * unit(rng));
      set_origin(far, origin);
      ASSERT_EQ(rp_scene_commit(far), RP_OK);
      const rp_camera camera_far = with_view(c, view_cluster * translation(origin - kFar));
      const rp_camera camera_floats = with_view(c, view_cluster * translation(-kFar));
      const rp_camera camera_near = c.camera;

      // Clicks near the objects' images, so that most land on or beside one.
      std::vector<float> xy;
      for (size_t i = 0; xy.size() < 2 * 1200 && i < 20 * things.size(); ++i) {
        const Thing& t = things[rng() % things.size()];
        double x = 0, y = 0;
        if (!project(c, view_cluster, dvec3(t.local[3]), x, y)) continue;
        x += 3 * (unit(rng) - 0.5);
        y += 3 * (unit(rng) - 0.5);
        const float* vp = c.camera.viewport;
        if (x < vp[0] || y < vp[1] || x > vp[0] + vp[2] || y > vp[1] + vp[3]) continue;
        xy.insert(xy.end(), {float(x), float(y)});
      }
      const size_t n = xy.size() / 2;
      ASSERT_GT(n, 100u) << c.name;
      std::vector<rp_hit> hits_far(n), hits_near(n), hits_floats(n), all(4 * n);
      std::vector<rp_id> ids_far(n);
      double traced[3] = {0, 0, 0};
      rp_query query = {};
      query.traced_origin = traced;
      ASSERT_EQ(rp_pick(far, &camera_far, xy.data(), n, hits_far.data(), &query), RP_OK) << rp_last_error();
      for (int k = 0; k < 3; ++k) EXPECT_EQ(traced[k], origin[k]);
      ASSERT_EQ(rp_pick(near, &camera_near, xy.data(), n, hits_near.data(), nullptr), RP_OK);
      ASSERT_EQ(rp_pick(in_float, &camera_floats, xy.data(), n, hits_floats.data(), nullptr), RP_OK);
      ASSERT_EQ(rp_pick_ids(far, &camera_far, xy.data(), n, ids_far.data(), nullptr), RP_OK);
      ASSERT_EQ(rp_pick_all(far, &camera_far, xy.data(), n, 4, all.data(), nullptr), RP_OK);
      // The same rays as world rays relative to the origin.
      std::vector<rp_ray> rays(n);
      std::vector<Answer> answers(n);
      for (size_t i = 0; i < n; ++i) {
        dvec3 o, d;
        double tmax = 0;
        reference_camera_ray(c, view_cluster, xy[2 * i], xy[2 * i + 1], o, d, tmax);
        answers[i] = reference_answer(things, o, d, tmax);
        const dvec3 o_relative = o + kFar - origin;
        rays[i] = rp_ray{{float(o_relative.x), float(o_relative.y), float(o_relative.z)},
                         {float(d.x), float(d.y), float(d.z)},
                         0.0f,
                         float(std::min(tmax, 1e30))};
      }
      std::vector<rp_hit> intersected(n);
      ASSERT_EQ(rp_intersect(far, rays.data(), n, intersected.data(), nullptr), RP_OK);
      for (size_t i = 0; i < n; ++i) {
        const double from_origin = glm::length(origin - kFar - eye_cluster), from_zero = glm::length(eye_cluster);
        pick_far.judge(answers[i], hits_far[i], from_origin);
        pick_near.judge(answers[i], hits_near[i], from_zero);
        pick_floats.judge(answers[i], hits_floats[i], glm::length(kFar));
        intersect_far.judge(answers[i], intersected[i], from_origin);
        all_far.judge(answers[i], all[4 * i], from_origin);
        ids_differ += ids_far[i] != hits_far[i].id;
        all_first_differs += all[4 * i].id != hits_far[i].id;
      }
      // Marquees: the far scene under its origin selects what the same scene at 0 does.
      for (int r = 0; r < 3; ++r) {
        const float* vp = c.camera.viewport;
        const float x0 = vp[0] + float(unit(rng)) * vp[2], y0 = vp[1] + float(unit(rng)) * vp[3];
        const float rect[4] = {x0, y0, x0 + float(unit(rng)) * vp[2] / 3, y0 + float(unit(rng)) * vp[3] / 3};
        for (rp_select_mode mode : {RP_SELECT_TOUCHING, RP_SELECT_ENCLOSED}) {
          std::vector<rp_id> a(things.size()), b(things.size());
          size_t na = 0, nb = 0;
          ASSERT_EQ(rp_select_rect(far, &camera_far, rect, mode, nullptr, a.data(), a.size(), &na), RP_OK);
          ASSERT_EQ(rp_select_rect(near, &camera_near, rect, mode, nullptr, b.data(), b.size(), &nb), RP_OK);
          a.resize(na);
          b.resize(nb);
          std::vector<rp_id> only;
          std::set_symmetric_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(only));
          rect_differs += only.size();
          ++rects;
        }
      }
    }
  auto line = [](const char* what, const Agreement& a) {
    std::printf(
        "[ large world ] %-44s ids agree on %zu of %zu definite clicks (%.4f%%) of %zu; worst distance "
        "%.2e m (%.2e m with the eye within 50 m of the origin, %.2e m at grazing angles), %zu beyond "
        "the allowance\n",
        what, a.agree, a.definite, 100 * a.share(), a.clicks, a.worst_distance, a.worst_within_50, a.worst_grazing,
        a.beyond);
  };
  line("rp_pick at 1e7 m, origin within 1 km", pick_far);
  line("rp_intersect at 1e7 m, origin within 1 km", intersect_far);
  line("rp_pick_all's nearest at 1e7 m", all_far);
  line("rp_pick, the same scene at the world origin", pick_near);
  line("rp_pick at 1e7 m in float, no origin", pick_floats);
  std::printf(
      "[ large world ] rp_pick_ids differs from rp_pick on %zu clicks, rp_pick_all's first on %zu; "
      "%zu marquees select %zu objects differently from the scene at 0\n",
      ids_differ, all_first_differs, rects, rect_differs);
  for (const Agreement* a : {&pick_far, &intersect_far, &all_far, &pick_near}) {
    EXPECT_GE(a->share(), 0.9999);
    EXPECT_EQ(a->beyond, 0u);
    EXPECT_LE(a->worst_within_50, 1e-4);
  }
  EXPECT_GT(pick_far.definite, 15000u);
  EXPECT_EQ(ids_differ, 0u);
  EXPECT_EQ(all_first_differs, 0u);
  EXPECT_EQ(rect_differs, 0u);
  // Without an origin, floats hold 1e7 to 1 m: most picks of centimetre objects go wrong.
  EXPECT_LT(pick_floats.share(), 0.9);
}

namespace {

// A .glb of two doors 30 cm wide side by side (nodes 1 and 2, boxes 0.3 x 2 x 0.05 m), under a
// root node (0) translated by `root` as the file writes it, in double.
std::string doors_file(const dvec3& root) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  const float w = 0.15f, h = 1.0f, d = 0.025f;
  std::vector<float> p;
  for (int i = 0; i < 8; ++i) p.insert(p.end(), {i & 1 ? w : -w, i & 2 ? h : -h, i & 4 ? d : -d});
  const std::vector<uint16_t> index = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
                                       2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
  tinygltf::Buffer buffer;
  buffer.data.resize(p.size() * 4 + index.size() * 2);
  std::memcpy(buffer.data.data(), p.data(), p.size() * 4);
  std::memcpy(buffer.data.data() + p.size() * 4, index.data(), index.size() * 2);
  model.buffers = {buffer};
  tinygltf::BufferView positions, indices;
  positions.buffer = indices.buffer = 0;
  positions.byteLength = p.size() * 4;
  indices.byteOffset = p.size() * 4;
  indices.byteLength = index.size() * 2;
  model.bufferViews = {positions, indices};
  tinygltf::Accessor a, b;
  a.bufferView = 0;
  a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a.type = TINYGLTF_TYPE_VEC3;
  a.count = 8;
  a.minValues = {-w, -h, -d};
  a.maxValues = {w, h, d};
  b.bufferView = 1;
  b.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  b.type = TINYGLTF_TYPE_SCALAR;
  b.count = index.size();
  model.accessors = {a, b};
  tinygltf::Primitive prim;
  prim.attributes["POSITION"] = 0;
  prim.indices = 1;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  tinygltf::Mesh mesh;
  mesh.primitives = {prim};
  model.meshes = {mesh};
  tinygltf::Node parent, left, right;
  parent.name = "building";
  if (root != dvec3(0)) parent.translation = {root.x, root.y, root.z};
  parent.children = {1, 2};
  left.mesh = right.mesh = 0;
  left.translation = {-0.15, 0.0, 0.0};
  right.translation = {0.15, 0.0, 0.0};
  model.nodes = {parent, left, right};
  tinygltf::Scene scene;
  scene.nodes = {0};
  model.scenes = {scene};
  model.defaultScene = 0;
  std::ostringstream out;
  tinygltf::TinyGLTF writer;
  EXPECT_TRUE(writer.WriteGltfSceneToStream(&model, out, false, true));
  return out.str();
}

// Clicks across the two doors from 3 m in front of them: the id each pixel column must get.
struct DoorClicks {
  std::vector<float> xy;
  std::vector<rp_id> expected;  // RP_INVALID_ID within 2 mm of the doors' edges: not judged
};
DoorClicks door_clicks(const glm::dmat4& view, const glm::mat4& projection, float width, float height, rp_id base) {
  DoorClicks clicks;
  const glm::dmat4 clip_to_view = glm::inverse(glm::dmat4(projection));
  for (float x = 0.5f; x < width; x += 1.0f) {
    const float y = height / 2 + 0.5f;
    // Where this pixel's ray meets the doors' front plane (z = 0.025 in the building's frame).
    const double nx = 2 * x / width - 1;
    const glm::dvec4 a = clip_to_view * glm::dvec4(nx, 0.0, -1.0, 1.0),
                     b = clip_to_view * glm::dvec4(nx, 0.0, 1.0, 1.0);
    const glm::dmat4 world_from_view = glm::inverse(view);
    const dvec3 pa = dvec3(world_from_view * (a / a.w)), pb = dvec3(world_from_view * (b / b.w));
    const dvec3 dir = glm::normalize(pb - pa);
    const double t = (0.025 - pa.z) / dir.z;
    const double hx = pa.x + t * dir.x;  // in the building's frame, x across the doors
    rp_id expected = RP_INVALID_ID;
    if (std::fabs(hx) > 0.002 && std::fabs(hx) < 0.298) expected = base + (hx < 0 ? 1 : 2);
    if (std::fabs(hx) > 0.302) expected = RP_INVALID_ID - 1;  // a miss
    clicks.xy.insert(clicks.xy.end(), {x, y});
    clicks.expected.push_back(expected);
  }
  return clicks;
}

// How many judged clicks got the id they should (a miss for RP_INVALID_ID - 1), of how many.
std::pair<size_t, size_t> score(rp_scene scene, const rp_camera& camera, const DoorClicks& clicks) {
  const std::vector<rp_hit> hits = pick_batch(scene, camera, clicks.xy);
  size_t judged = 0, right = 0;
  for (size_t i = 0; i < hits.size(); ++i) {
    if (clicks.expected[i] == RP_INVALID_ID) continue;
    ++judged;
    const rp_id want = clicks.expected[i] == RP_INVALID_ID - 1 ? RP_INVALID_ID : clicks.expected[i];
    right += hits[i].id == want;
  }
  return {right, judged};
}

}  // namespace

TEST(LargeWorlds, FarGltfBuildingsArePickedDoorByDoor) {
  // A building at UTM-like coordinates: its two doors 30 cm wide, 3 m in front of the camera.
  const dvec3 building(500000.0, 0.0, 5000000.0);
  const float width = 400, height = 300;
  const glm::mat4 projection = glm::perspective(glm::radians(20.0f), width / height, 0.1f, 100.0f);
  // The camera in the building's frame, looking at the doors from 3 m.
  const dmat4 view_building = glm::lookAt(dvec3(0.05, 0.3, 3.0), dvec3(0.05, 0.3, 0.0), dvec3(0, 1, 0));
  const DoorClicks clicks = door_clicks(view_building, projection, width, height, 100);
  Context context;
  const std::string far_file = doors_file(building), near_file = doors_file(dvec3(0));
  const dvec3 origin = building + dvec3(12.25, -3.5, 40.75);  // near the camera, not at it
  const rp_camera relative =
      make_camera(glm::mat4(view_building * translation(origin - building)), projection, width, height);

  // The file's own root translation, loaded under the origin.
  Scene from_file(context);
  set_origin(from_file, origin);
  std::vector<rp_gltf_node> nodes;
  rp_gltf_desc desc = {};
  desc.base_id = 100;
  desc.on_node = [](void* user, const rp_gltf_node* node) {
    static_cast<std::vector<rp_gltf_node>*>(user)->push_back(*node);
  };
  desc.user_data = &nodes;
  ASSERT_EQ(rp_scene_add_gltf_memory(from_file, far_file.data(), far_file.size(), ".", &desc, nullptr), RP_OK)
      << rp_last_error();
  ASSERT_EQ(rp_scene_commit(from_file), RP_OK);
  // The node callback gives the placement in double: the right door's world x is exact.
  ASSERT_EQ(nodes.size(), 3u);
  EXPECT_EQ(nodes[2].world_d[12], 500000.15);
  EXPECT_EQ(nodes[2].world_d[14], 5000000.0);

  // A file near 0 placed there by a double root transform.
  Scene placed(context);
  set_origin(placed, origin);
  const std::vector<double> root = doubles(translation(building));
  rp_gltf_desc root_desc = {};
  root_desc.base_id = 100;
  root_desc.root_transform_d = root.data();
  ASSERT_EQ(rp_scene_add_gltf_memory(placed, near_file.data(), near_file.size(), ".", &root_desc, nullptr), RP_OK)
      << rp_last_error();
  ASSERT_EQ(rp_scene_commit(placed), RP_OK);

  // The workaround without an origin: the camera in absolute float coordinates.
  Scene absolute(context);
  rp_gltf_desc plain = {};
  plain.base_id = 100;
  ASSERT_EQ(rp_scene_add_gltf_memory(absolute, far_file.data(), far_file.size(), ".", &plain, nullptr), RP_OK);
  ASSERT_EQ(rp_scene_commit(absolute), RP_OK);
  const rp_camera in_floats = make_camera(glm::mat4(view_building * translation(-building)), projection, width, height);

  const auto file_score = score(from_file, relative, clicks), placed_score = score(placed, relative, clicks),
             float_score = score(absolute, in_floats, clicks);
  std::printf(
      "[ large world ] two 30 cm doors at (500000, 0, 5000000): %zu / %zu columns right from the file's root, "
      "%zu / %zu placed in double, %zu / %zu in float without an origin\n",
      file_score.first, file_score.second, placed_score.first, placed_score.second, float_score.first,
      float_score.second);
  EXPECT_GT(file_score.second, 300u);
  EXPECT_EQ(file_score.first, file_score.second);
  EXPECT_EQ(placed_score.first, placed_score.second);
  EXPECT_LT(float_score.first, float_score.second);  // 345-383 of 397, by Embree path
}

namespace {

// A lattice of spheres (radius 0.4, 1 m apart) far out along x, placed in double as one
// prototype's instances, with the reference nearest sphere of any absolute ray.
struct Lattice {
  static constexpr int kSide = 12;
  dvec3 corner;
  explicit Lattice(const dvec3& at) : corner(at) {}
  dvec3 centre(int i, int j, int k) const { return corner + dvec3(i, j, k); }
  rp_id id(int i, int j, int k) const { return 1 + rp_id(i) + kSide * (rp_id(j) + kSide * rp_id(k)); }
  // Each sphere under id(i, j, k) + id_offset.
  void add(rp_scene scene, rp_prototype sphere, rp_id id_offset = 0) const {
    for (int i = 0; i < kSide; ++i)
      for (int j = 0; j < kSide; ++j)
        for (int k = 0; k < kSide; ++k)
          ASSERT_EQ(rp_scene_add_instance_d(scene, sphere, doubles(translation(centre(i, j, k))).data(),
                                            id(i, j, k) + id_offset),
                    RP_OK);
  }
  // The nearest sphere along the ray, and whether it is definite (no graze within 1e-4, no tie).
  Answer nearest(const dvec3& o, const dvec3& d) const {
    Answer a;
    double second = INFINITY;
    for (int i = 0; i < kSide; ++i)
      for (int j = 0; j < kSide; ++j)
        for (int k = 0; k < kSide; ++k) {
          double t = 0, t_out = 0, t_in = 0;
          const dvec3 c = centre(i, j, k);
          const bool exact = sphere_root(o, d, c, 0.4, 0, INFINITY, t),
                     out = sphere_root(o, d, c, 0.4 + 1e-4, 0, INFINITY, t_out),
                     in = sphere_root(o, d, c, 0.4 - 1e-4, 0, INFINITY, t_in);
          if (!out) continue;
          const double tt = exact ? t : t_out;
          if (tt < a.t) {
            second = a.t;
            a = Answer{id(i, j, k), tt, exact && in, std::fabs(glm::dot(glm::normalize(o + tt * d - c), d))};
          } else {
            second = std::min(second, tt);
          }
        }
    if (second - a.t <= 1e-4) a.definite = false;
    return a;
  }
};

}  // namespace

TEST(LargeWorlds, AnOriginThatFliesAThousandKilometresStaysExactAndRebuildsNothing) {
  Context context;
  Prototype sphere(context);
  commit_sphere_prototype(sphere, 0.4f);
  Scene scene(context);
  // A lattice every 100 km along the flight, 2,000 instances in all.
  std::vector<Lattice> lattices;
  for (int stop = 0; stop <= 10; ++stop) lattices.emplace_back(dvec3(3.0e6 + stop * 1.0e5, 2.0e5, -4.0e6));
  for (size_t l = 0; l < lattices.size(); ++l) lattices[l].add(scene, sphere, 10000 * rp_id(l));
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  size_t judged = 0, right = 0, rebuilt = 0, commits = 0;
  for (int step = 0; step <= 100; ++step) {
    // The camera 8 m outside the lattice of the nearest stop, the origin 150 m behind it.
    const size_t l = size_t(step / 10);
    const Lattice& lattice = lattices[l];
    const dvec3 eye = lattice.corner + dvec3(5.5 + 0.01 * step, 5.5, -8.0);
    const dvec3 origin = eye - dvec3(100.0 + step, 50.0, 100.0);
    set_origin(scene, origin);
    const uint64_t before = stats(scene).commits;
    ASSERT_EQ(rp_scene_commit(scene), RP_OK);
    const rp_scene_info info = stats(scene);
    commits += info.commits - before;
    rebuilt += info.last_commit_rebuilt;
    for (int k = 0; k < 3; ++k) EXPECT_EQ(info.origin[k], origin[k]);
    // Rays from the eye into the lattice, relative to the origin.
    std::vector<rp_ray> rays;
    std::vector<Answer> answers;
    for (int r = 0; r < 150; ++r) {
      const dvec3 d = glm::normalize(dvec3(unit(rng) - 0.5, unit(rng) - 0.5, 1.0));
      const dvec3 o = eye - origin;
      rays.push_back(rp_ray{{float(o.x), float(o.y), float(o.z)}, {float(d.x), float(d.y), float(d.z)}, 0, INFINITY});
      // The reference, from the float ray the engine gave, taken back to absolute coordinates.
      const dvec3 fo(rays.back().origin[0], rays.back().origin[1], rays.back().origin[2]);
      const dvec3 fd(rays.back().direction[0], rays.back().direction[1], rays.back().direction[2]);
      Answer a = lattice.nearest(fo + origin, glm::normalize(fd));
      if (a.id != RP_INVALID_ID) a.id += 10000 * rp_id(l);
      answers.push_back(a);
    }
    const std::vector<rp_hit> hits = intersect_batch(scene, rays);
    for (size_t i = 0; i < hits.size(); ++i) {
      if (!answers[i].definite) continue;
      ++judged;
      right += hits[i].id == answers[i].id &&
               (hits[i].id == RP_INVALID_ID || std::fabs(hits[i].distance - answers[i].t) <=
                                                   allowed_error(glm::length(eye - origin), answers[i].facing));
    }
  }
  std::printf(
      "[ large world ] origin flown 1,000 km in 100 commits over %zu instances: %zu / %zu rays right, "
      "%zu commits rebuilt any structure\n",
      lattices.size() * Lattice::kSide * Lattice::kSide * Lattice::kSide, right, judged, rebuilt);
  EXPECT_EQ(commits, 101u);
  EXPECT_EQ(rebuilt, 0u);  // only the top level is built anew: no object's structure
  EXPECT_GT(judged, 12000u);
  EXPECT_EQ(right, judged);
}

TEST(LargeWorlds, PicksOnFourThreadsSeeExactlyOneCommittedOrigin) {
  Context context;
  Prototype sphere(context);
  commit_sphere_prototype(sphere, 0.4f);
  Scene scene(context);
  const Lattice lattice(dvec3(-6.0e6, 1.0e6, 8.0e6));
  lattice.add(scene, sphere);
  const dvec3 eye = lattice.corner + dvec3(5.5, 5.5, -6.0);
  // Origins half a lattice step apart: a ray made for one and traced under another hits another sphere.
  auto origin_of = [&](uint64_t k) { return eye - dvec3(20.0 + 0.5 * double(k % 7), 0.25 * double(k % 5), 30.0); };
  set_origin(scene, origin_of(0));
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  constexpr uint64_t kMoves = 60;
  std::atomic<uint64_t> published{0};  // the index of the last origin committed
  std::atomic<bool> stop{false};
  std::mutex failures_mutex;
  std::vector<std::string> failures;
  std::atomic<size_t> picks{0}, stale{0};
  auto picker = [&](unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    while (!stop.load()) {
      const uint64_t k = published.load();
      const dvec3 made_for = origin_of(k);
      std::vector<rp_ray> rays;
      for (int r = 0; r < 64; ++r) {
        const dvec3 d = glm::normalize(dvec3(unit(rng) - 0.5, unit(rng) - 0.5, 1.0)), o = eye - made_for;
        rays.push_back(rp_ray{{float(o.x), float(o.y), float(o.z)}, {float(d.x), float(d.y), float(d.z)}, 0, INFINITY});
      }
      std::vector<rp_hit> hits(rays.size());
      double traced[3];
      rp_query query = {};
      query.traced_origin = traced;
      if (rp_intersect(scene, rays.data(), rays.size(), hits.data(), &query) != RP_OK) {
        std::lock_guard<std::mutex> lock(failures_mutex);
        failures.push_back(rp_last_error());
        return;
      }
      const dvec3 origin(traced[0], traced[1], traced[2]);
      // The origin traced is one that was committed: the one the rays were made for, or a later one
      // (published is set once a commit has returned, so the one being published may be newer still).
      bool committed = false;
      for (uint64_t j = k; j <= kMoves && !committed; ++j) committed = origin_of(j) == origin;
      stale += origin != made_for;
      for (size_t i = 0; i < rays.size(); ++i) {
        const dvec3 o(rays[i].origin[0], rays[i].origin[1], rays[i].origin[2]);
        const dvec3 d(rays[i].direction[0], rays[i].direction[1], rays[i].direction[2]);
        const Answer a = lattice.nearest(o + origin, glm::normalize(d));  // the ray as that origin places it
        if (committed && (!a.definite || hits[i].id == a.id)) continue;
        std::lock_guard<std::mutex> lock(failures_mutex);
        failures.push_back("ray " + std::to_string(i) + " hit id " + std::to_string(hits[i].id) + ", expected " +
                           std::to_string(a.id) + (committed ? "" : " (the origin it reports was never committed)"));
      }
      ++picks;
    }
  };
  std::vector<std::thread> threads;
  for (unsigned t = 0; t < 4; ++t) threads.emplace_back(picker, 100 + t);
  size_t moves = 0;
  for (uint64_t k = 1; k <= kMoves; ++k) {
    set_origin(scene, origin_of(k));
    ASSERT_EQ(rp_scene_commit(scene), RP_OK);
    published = k;
    ++moves;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  stop = true;
  for (std::thread& t : threads) t.join();
  std::printf(
      "[ large world ] %zu origins committed beside %zu batches of 64 rays on 4 threads; %zu batches traced "
      "an origin newer than their rays', each consistent with it\n",
      moves, picks.load(), stale.load());
  EXPECT_TRUE(failures.empty()) << failures.size() << " failures, first: " << (failures.empty() ? "" : failures[0]);
  EXPECT_GT(picks.load(), 60u);
}

TEST(LargeWorlds, OriginZeroIsTheWorldFrameBitForBit) {
  std::mt19937_64 rng(3);
  Context context;
  Prototypes prototypes(context);
  const std::vector<Thing> things = random_things(rng, 300, 5.0);
  Scene plain(context), zero(context), moved_back(context);
  for (rp_scene scene : {plain.handle, zero.handle, moved_back.handle})
    for (const Thing& t : things)
      ASSERT_EQ(rp_scene_add_instance(scene, prototypes.of(t.shape), floats(glm::mat4(t.local)).data(), t.id), RP_OK);
  const rp_sphere world = {{0.5f, 0.25f, -0.75f}, 0.5f, 7};
  for (rp_scene scene : {plain.handle, zero.handle, moved_back.handle})
    ASSERT_EQ(rp_scene_add_spheres(scene, &world, 1), RP_OK);
  set_origin(zero, dvec3(0));
  set_origin(moved_back, dvec3(1e6, 2e6, -3e6));
  ASSERT_EQ(rp_scene_commit(moved_back), RP_OK);
  set_origin(moved_back, dvec3(0));
  for (rp_scene scene : {plain.handle, zero.handle, moved_back.handle}) ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_camera camera = look_at_camera({3, 4, 12}, {0, 0, 0}, 640, 480);
  std::vector<float> xy;
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) xy.insert(xy.end(), {x + 0.5f, y + 0.5f});
  const std::vector<rp_hit> a = pick_batch(plain, camera, xy), b = pick_batch(zero, camera, xy),
                            c = pick_batch(moved_back, camera, xy);
  size_t hits = 0, differ = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    hits += a[i].id != RP_INVALID_ID;
    differ += !same_hit_bits(a[i], b[i]) || !same_hit_bits(a[i], c[i]);
  }
  EXPECT_GT(hits, 1000u);
  EXPECT_EQ(differ, 0u);
}

TEST(LargeWorlds, WorldShapesBoundsAndMarqueesFollowTheOrigin) {
  Context context;
  Scene scene(context);
  // A world sphere (float coordinates, in world space) and a far instance placed in double.
  const rp_sphere ball = {{100.0f, 0.0f, 0.0f}, 1.0f, 1};
  ASSERT_EQ(rp_scene_add_spheres(scene, &ball, 1), RP_OK);
  Prototype box(context);
  const rp_aabb unit_box = {{-0.5f, -0.5f, -0.5f}, {0.5f, 0.5f, 0.5f}, 0};
  ASSERT_EQ(rp_prototype_add_aabbs(box, &unit_box, 1), RP_OK);
  ASSERT_EQ(rp_prototype_commit(box), RP_OK);
  const dvec3 far(123456789.125, 0.0, 0.0);
  ASSERT_EQ(rp_scene_add_instance_d(scene, box, doubles(translation(far)).data(), 2), RP_OK);
  set_origin(scene, dvec3(90.0, 0.0, 0.0));
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  // The world sphere traces where it is: 10 m out along x from the origin.
  rp_hit hit = intersect_one(scene, {0, 0, 0}, {1, 0, 0});
  EXPECT_EQ(hit.id, 1u);
  EXPECT_FLOAT_EQ(hit.distance, 9.0f);
  EXPECT_FLOAT_EQ(hit.position[0], 9.0f);
  float lo[3], hi[3];
  ASSERT_EQ(rp_scene_bounds(scene, 1, lo, hi), RP_OK);
  EXPECT_FLOAT_EQ(lo[0], 9.0f);
  EXPECT_FLOAT_EQ(hi[0], 11.0f);
  double dlo[3], dhi[3];
  ASSERT_EQ(rp_scene_bounds_d(scene, 2, dlo, dhi), RP_OK);
  EXPECT_EQ(dlo[0], 123456788.625);
  EXPECT_EQ(dhi[0], 123456789.625);
  // Moved next to the far box: its face 0.5 m away, exactly.
  set_origin(scene, far - dvec3(2.0, 0.0, 0.0));
  ASSERT_EQ(rp_scene_bounds(scene, 2, lo, hi), RP_OK);
  EXPECT_EQ(lo[0], 1.5f);
  EXPECT_EQ(hi[0], 2.5f);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  hit = intersect_one(scene, {0, 0, 0}, {1, 0, 0});
  EXPECT_EQ(hit.id, 2u);
  EXPECT_EQ(hit.distance, 1.5f);
  // A marquee over the box from 5 m, relative to the origin, selects it and not the far sphere.
  const rp_camera camera = look_at_camera({2, 0, 5}, {2, 0, 0}, 400, 300);
  const float rect[4] = {150, 100, 250, 200};
  rp_id ids[4];
  size_t count = 0;
  ASSERT_EQ(rp_select_rect(scene, &camera, rect, RP_SELECT_TOUCHING, nullptr, ids, 4, &count), RP_OK);
  ASSERT_EQ(count, 1u);
  EXPECT_EQ(ids[0], 2u);
}

TEST(LargeWorlds, BadOriginsAndDoublePlacementsAreRefusedAndChangeNothing) {
  Context context;
  Scene scene(context);
  Prototype sphere(context);
  commit_sphere_prototype(sphere);
  const std::vector<double> here = doubles(translation(dvec3(1.0e6, 0, 0)));
  ASSERT_EQ(rp_scene_add_instance_d(scene, sphere, here.data(), 1), RP_OK);
  const rp_sphere ball = {{0, 0, 0}, 1, 2};
  ASSERT_EQ(rp_scene_add_spheres(scene, &ball, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  auto refused = [&](rp_result result, const char* message) {
    EXPECT_EQ(result, RP_ERROR_INVALID_ARGUMENT);
    EXPECT_THAT(rp_last_error(), HasSubstr(message));
  };
  const double nan_origin[3] = {0, NAN, 0}, inf_origin[3] = {INFINITY, 0, 0};
  refused(rp_scene_set_origin(scene, nan_origin), "origin[1] is nan");
  refused(rp_scene_set_origin(scene, inf_origin), "origin[0] is inf");
  refused(rp_scene_set_origin(nullptr, nan_origin), "scene");
  refused(rp_scene_set_origin(scene, nullptr), "origin");
  // An origin from which the world sphere or the instance would leave Embree's range.
  const double beyond[3] = {1.9e18, 0, 0};
  refused(rp_scene_set_origin(scene, beyond), "relative to the origin");
  std::vector<double> bad = here;
  bad[5] = NAN;
  refused(rp_scene_add_instance_d(scene, sphere, bad.data(), 3), "transform[5] is nan");
  bad = here;
  bad[3] = 0.5;
  refused(rp_scene_set_transform_d(scene, 1, bad.data()), "the last row must be 0 0 0 1");
  bad = doubles(glm::scale(dmat4(1.0), dvec3(1, 0, 1)));
  refused(rp_scene_add_instance_d(scene, sphere, bad.data(), 3), "not invertible");
  refused(rp_scene_add_instance_d(scene, sphere, nullptr, 3), "transform");
  // Far placements are fine in double; beyond Embree's range from the origin they are not.
  const std::vector<double> too_far = doubles(translation(dvec3(0, 2.0e18, 0)));
  refused(rp_scene_add_instance_d(scene, sphere, too_far.data(), 3), "1.844e18");
  // Under a moved origin, what the world adds or moves is checked against it.
  const double moved[3] = {1.0e18, 0, 0};
  ASSERT_EQ(rp_scene_set_origin(scene, moved), RP_OK) << rp_last_error();
  rp_sphere west = {{-1.0e18f, 0, 0}, 1, 4};
  refused(rp_scene_add_spheres(scene, &west, 1), "relative to the origin");
  west.id = 2;
  refused(rp_scene_update_spheres(scene, &west, 1), "relative to the origin");
  refused(rp_scene_set_transform_d(scene, 1, doubles(translation(dvec3(-1.0e18, 0, 0))).data()), "1.844e18");
  const double zero[3] = {0, 0, 0};
  ASSERT_EQ(rp_scene_set_origin(scene, zero), RP_OK);
  // Both root transforms for a glTF file.
  const std::string file = doors_file(dvec3(0));
  const float root_f[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  const std::vector<double> root_d = doubles(dmat4(1.0));
  rp_gltf_desc desc = {};
  desc.base_id = 100;
  desc.root_transform = root_f;
  desc.root_transform_d = root_d.data();
  refused(rp_scene_add_gltf_memory(scene, file.data(), file.size(), ".", &desc, nullptr), "both given");
  // Nothing of that changed the scene.
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_scene_info info = stats(scene);
  EXPECT_EQ(info.instances, 1u);
  EXPECT_EQ(info.spheres, 1u);
  EXPECT_EQ(info.gltf_nodes, 0u);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(info.origin[k], 0.0);
  EXPECT_EQ(intersect_one(scene, {0, 0, -5}, {0, 0, 1}).id, 2u);
  EXPECT_EQ(intersect_one(scene, {1.0e6f, 0, -5}, {0, 0, 1}).id, 1u);
}
