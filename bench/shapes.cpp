// Capsules, cylinders and the engine's own shapes against built-in spheres of the same layout:
// each shape has a sphere's centre and radius (a capsule's and a cylinder's axis as long as that
// radius, in a random direction), so that the ratio is the cost of the shape's own test.
#include "bench.hpp"

#include <cmath>
#include <cstring>
#include <random>
#include <string>

namespace bench {

namespace {

// A sphere answered by the engine's callback, as an engine with shapes of its own would.
struct CustomSpheres {
  const std::vector<rp_sphere>* spheres;
  static int bounds(void* user, size_t i, float lo[3], float hi[3]) {
    const rp_sphere& s = (*static_cast<const CustomSpheres*>(user)->spheres)[i];
    for (int k = 0; k < 3; ++k) lo[k] = s.center[k] - s.radius, hi[k] = s.center[k] + s.radius;
    return 1;
  }
  static int intersect(void* user, size_t i, const float o[3], const float d[3], float tmin, float tmax, float* t,
                       float normal[3]) {
    const rp_sphere& s = (*static_cast<const CustomSpheres*>(user)->spheres)[i];
    const float f[3] = {o[0] - s.center[0], o[1] - s.center[1], o[2] - s.center[2]};
    const float a = d[0] * d[0] + d[1] * d[1] + d[2] * d[2], b = f[0] * d[0] + f[1] * d[1] + f[2] * d[2];
    const float c = f[0] * f[0] + f[1] * f[1] + f[2] * f[2] - s.radius * s.radius, disc = b * b - a * c;
    if (disc < 0) return 0;
    const float root = (-b - std::sqrt(disc)) / a;
    if (root < tmin || root > tmax) return 0;
    *t = root;
    for (int k = 0; k < 3; ++k) normal[k] = f[k] + root * d[k];
    return 1;
  }
};

// A capsule along y, height 1 between its spheres' centres, radius 0.5, as a render mesh would
// draw it: `around` segments, `rings` per hemisphere.
Grid capsule_mesh(int around, int rings) {
  Grid g;
  const double pi = 3.14159265358979;
  for (int hemisphere = 0; hemisphere < 2; ++hemisphere)
    for (int r = 0; r <= rings; ++r) {
      const double polar = (hemisphere ? r : rings - r) * 0.5 * pi / rings;  // 0 at the pole
      const double y = (hemisphere ? -0.5 : 0.5) + (hemisphere ? -1 : 1) * 0.5 * std::cos(polar);
      for (int a = 0; a < around; ++a) {
        const double angle = 2 * pi * a / around;
        g.vertices.insert(g.vertices.end(), {float(0.5 * std::sin(polar) * std::cos(angle)), float(y),
                                             float(0.5 * std::sin(polar) * std::sin(angle))});
      }
    }
  const int rows = 2 * (rings + 1);
  for (int r = 0; r + 1 < rows; ++r)
    for (int a = 0; a < around; ++a) {
      const uint32_t p = uint32_t(r * around + a), q = uint32_t(r * around + (a + 1) % around);
      g.indices.insert(g.indices.end(), {p, q, p + uint32_t(around), q, q + uint32_t(around), p + uint32_t(around)});
    }
  return g;
}

// A .glb of one capsule mesh placed by `count` nodes (at the spheres' centres, scaled by their
// radii), each with a KHR_implicit_shapes capsule collider of the same shape.
std::string capsule_nodes_glb(const Grid& mesh, const std::vector<rp_sphere>& at) {
  std::string nodes;
  for (size_t i = 0; i < at.size(); ++i) {
    const rp_sphere& s = at[i];
    char node[320];
    const float scale = 2 * s.radius;
    std::snprintf(node, sizeof node,
                  "%s{\"mesh\":0,\"translation\":[%.9g,%.9g,%.9g],\"scale\":[%.9g,%.9g,%.9g],"
                  "\"extensions\":{\"KHR_physics_rigid_bodies\":{\"collider\":{\"geometry\":{\"shape\":0}}}}}",
                  i ? "," : "", s.center[0], s.center[1], s.center[2], scale, scale, scale);
    nodes += node;
  }
  std::string scene_nodes;
  for (size_t i = 0; i < at.size(); ++i) scene_nodes += (i ? "," : "") + std::to_string(i);
  const size_t vertex_bytes = mesh.vertices.size() * 4, index_bytes = mesh.indices.size() * 4;
  char head[1024];
  std::snprintf(
      head, sizeof head,
      "{\"asset\":{\"version\":\"2.0\"},\"extensionsUsed\":[\"KHR_implicit_shapes\",\"KHR_physics_rigid_bodies\"],"
      "\"extensions\":{\"KHR_implicit_shapes\":{\"shapes\":[{\"type\":\"capsule\",\"capsule\":{\"height\":1,"
      "\"radiusTop\":0.5,\"radiusBottom\":0.5}}]}},\"buffers\":[{\"byteLength\":%zu}],"
      "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":%zu},"
      "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%zu}],"
      "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":%zu,\"type\":\"VEC3\","
      "\"min\":[-0.5,-1,-0.5],\"max\":[0.5,1,0.5]},"
      "{\"bufferView\":1,\"componentType\":5125,\"count\":%zu,\"type\":\"SCALAR\"}],"
      "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1}]}],\"nodes\":[",
      vertex_bytes + index_bytes, vertex_bytes, vertex_bytes, index_bytes, mesh.vertices.size() / 3,
      mesh.indices.size());
  std::string json = head + nodes + "],\"scenes\":[{\"nodes\":[" + scene_nodes + "]}],\"scene\":0}";
  while (json.size() % 4) json += ' ';
  std::string bin(vertex_bytes + index_bytes, '\0');
  std::memcpy(&bin[0], mesh.vertices.data(), vertex_bytes);
  std::memcpy(&bin[vertex_bytes], mesh.indices.data(), index_bytes);
  auto u32 = [](std::string& out, uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  std::string glb = "glTF";
  u32(glb, 2);
  u32(glb, uint32_t(12 + 8 + json.size() + 8 + bin.size()));
  u32(glb, uint32_t(json.size()));
  glb += "JSON" + json;
  u32(glb, uint32_t(bin.size()));
  glb.append("BIN\0", 4);
  return glb + bin;
}

}  // namespace

void Bench::gltf_colliders() {
  progress_.step("glTF colliders");
  const Settings& s = settings_;
  const std::vector<float>& xy = clicks_[0];
  const size_t n = xy.size() / 2;
  const size_t count = options_.quick ? 200 : 10000;
  const Grid mesh = capsule_mesh(24, 8);
  const std::string glb = capsule_nodes_glb(mesh, make_spheres(count, 7, 1));
  auto load = [&](uint32_t flags, double& ms) {
    rp_scene scene;
    check(rp_scene_create(context_, &scene), "creating a scene");
    rp_gltf_desc desc = {};
    desc.flags = flags;
    const Clock::time_point start = Clock::now();
    check(rp_scene_add_gltf_memory(scene, glb.data(), glb.size(), nullptr, &desc, nullptr), "loading the glTF");
    check(rp_scene_commit(scene), "committing");
    ms = 1e3 * seconds_since(start);
    return scene;
  };
  std::vector<double> collider_ms, render_ms;
  rp_scene colliders = nullptr, render = nullptr;
  for (int round = 0; round < 3; ++round) {
    double a = 0, b = 0;
    if (colliders) rp_scene_destroy(colliders), rp_scene_destroy(render);
    colliders = load(RP_GLTF_COLLIDERS, a);
    render = load(0, b);
    collider_ms.push_back(a), render_ms.push_back(b);
  }
  const std::vector<double> t = alternate(
      s.batches, {[&] { check(rp_pick(colliders, &camera_, xy.data(), n, hits_.data(), nullptr), "rp_pick"); },
                  [&] { check(rp_pick(render, &camera_, xy.data(), n, hits_.data(), nullptr), "rp_pick"); }});
  const std::string label = std::to_string(count) + " glTF nodes";
  report_.figures.push_back({"rp_pick, " + label + " as KHR capsule colliders", double(n) / t[0] / 1e6, "Mclick/s",
                             "their " + std::to_string(mesh.indices.size() / 3) + "-triangle render meshes",
                             double(n) / t[1] / 1e6});
  report_.figures.push_back({"load + commit, " + label + " with RP_GLTF_COLLIDERS", median(collider_ms), "ms",
                             "the same file's render meshes", median(render_ms)});
  rp_scene_destroy(colliders);
  rp_scene_destroy(render);
}

void Bench::shape_kinds() {
  const Settings& s = settings_;
  const std::vector<float>& xy = clicks_[0];
  const size_t n = xy.size() / 2;
  auto rate = [n](double seconds) { return double(n) / seconds / 1e6; };
  const std::vector<rp_sphere> spheres = make_spheres(s.shapes, 7, 1);
  std::mt19937_64 rng(41);
  std::normal_distribution<float> gauss;
  std::vector<rp_capsule> capsules(spheres.size());
  std::vector<rp_cylinder> cylinders(spheres.size());
  std::vector<rp_id> ids(spheres.size());
  for (size_t i = 0; i < spheres.size(); ++i) {
    float u[3] = {gauss(rng), gauss(rng), gauss(rng)};
    const float length = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) + 1e-12f;
    const rp_sphere& ball = spheres[i];
    rp_capsule& c = capsules[i];
    for (int k = 0; k < 3; ++k) {
      const float half = 0.5f * ball.radius * u[k] / length;
      c.a[k] = ball.center[k] - half;
      c.b[k] = ball.center[k] + half;
    }
    c.radius = ball.radius;
    c.id = ball.id;
    cylinders[i] = rp_cylinder{{c.a[0], c.a[1], c.a[2]}, {c.b[0], c.b[1], c.b[2]}, c.radius, c.id};
    ids[i] = ball.id;
  }
  auto scene_of = [&](const std::function<rp_result(rp_scene)>& add) {
    rp_scene scene;
    check(rp_scene_create(context_, &scene), "creating a scene");
    check(add(scene), "adding the shapes");
    check(rp_scene_commit(scene), "committing");
    return scene;
  };
  rp_scene sphere_scene =
      scene_of([&](rp_scene scene) { return rp_scene_add_spheres(scene, spheres.data(), spheres.size()); });
  auto row = [&](const std::string& name, rp_scene other) {
    progress_.step(name);
    const std::vector<double> t = alternate(
        s.batches, {[&] { check(rp_pick(sphere_scene, &camera_, xy.data(), n, hits_.data(), nullptr), "rp_pick"); },
                    [&] { check(rp_pick(other, &camera_, xy.data(), n, hits_.data(), nullptr), "rp_pick"); }});
    report_.figures.push_back({name, rate(t[1]), "Mclick/s", "built-in spheres, same layout", rate(t[0])});
    rp_scene_destroy(other);
  };
  const std::string count = std::to_string(s.shapes / (options_.quick ? 1 : 1000)) + (options_.quick ? "" : "k");
  row("rp_pick, " + count + " capsules",
      scene_of([&](rp_scene scene) { return rp_scene_add_capsules(scene, capsules.data(), capsules.size()); }));
  row("rp_pick, " + count + " cylinders",
      scene_of([&](rp_scene scene) { return rp_scene_add_cylinders(scene, cylinders.data(), cylinders.size()); }));
  CustomSpheres engine{&spheres};
  const rp_custom_desc desc = {ids.size(), ids.data(), &engine, CustomSpheres::bounds, CustomSpheres::intersect,
                               nullptr};
  row("rp_pick, " + count + " custom spheres (engine callback)",
      scene_of([&](rp_scene scene) { return rp_scene_add_custom(scene, &desc); }));
  // Tapered: the capsules' and cylinders' axes, radius r at a and 0.6 r at b.
  std::vector<rp_tapered_capsule> tapered_capsules(spheres.size());
  std::vector<rp_tapered_cylinder> tapered_cylinders(spheres.size());
  for (size_t i = 0; i < spheres.size(); ++i) {
    const rp_capsule& c = capsules[i];
    tapered_capsules[i] =
        rp_tapered_capsule{{c.a[0], c.a[1], c.a[2]}, {c.b[0], c.b[1], c.b[2]}, c.radius, 0.6f * c.radius, c.id};
    tapered_cylinders[i] =
        rp_tapered_cylinder{{c.a[0], c.a[1], c.a[2]}, {c.b[0], c.b[1], c.b[2]}, c.radius, 0.6f * c.radius, c.id};
  }
  row("rp_pick, " + count + " tapered capsules", scene_of([&](rp_scene scene) {
        return rp_scene_add_tapered_capsules(scene, tapered_capsules.data(), tapered_capsules.size());
      }));
  row("rp_pick, " + count + " tapered cylinders", scene_of([&](rp_scene scene) {
        return rp_scene_add_tapered_cylinders(scene, tapered_cylinders.data(), tapered_cylinders.size());
      }));
  rp_scene_destroy(sphere_scene);
}

}  // namespace bench
