// RP_GLTF_COLLIDERS: glTF files the tests write, with every collider kind of KHR_implicit_shapes +
// KHR_physics_rigid_bodies and of OMI_physics_shape + OMI_physics_body, hit where their shapes
// are; bad shapes refused with nothing added; and the extensions' authors' own files in
// ../shared/data/gltf-physics (skipped, visibly, without them), against their render meshes.
#include "support.hpp"
#include "test_files.hpp"

#include <nlohmann/json.hpp>

#include <sys/stat.h>

#include <cstring>
#include <map>
#include <random>

using namespace rptest;
using nlohmann::json;

namespace {

// A glTF document under construction: nodes in the default scene (or not), meshes in one buffer.
struct Doc {
  json gltf = {{"asset", {{"version", "2.0"}}},
               {"scenes", json::array({{{"nodes", json::array()}}})},
               {"scene", 0},
               {"nodes", json::array()}};
  std::string bytes;

  size_t node(json node, bool in_scene = true) {
    gltf["nodes"].push_back(std::move(node));
    const size_t index = gltf["nodes"].size() - 1;
    if (in_scene) gltf["scenes"][0]["nodes"].push_back(index);
    return index;
  }
  // A triangle mesh from float positions and uint32 indices; returns its index.
  size_t mesh(const std::vector<float>& xyz, const std::vector<uint32_t>& indices) {
    auto view = [&](const void* data, size_t size) {
      while (bytes.size() % 4) bytes.push_back('\0');
      const size_t offset = bytes.size();
      bytes.append(static_cast<const char*>(data), size);
      gltf["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", size}});
      return gltf["bufferViews"].size() - 1;
    };
    std::vector<float> lo(3, INFINITY), hi(3, -INFINITY);
    for (size_t i = 0; i < xyz.size(); ++i)
      lo[i % 3] = std::min(lo[i % 3], xyz[i]), hi[i % 3] = std::max(hi[i % 3], xyz[i]);
    const size_t positions = view(xyz.data(), xyz.size() * 4), order = view(indices.data(), indices.size() * 4);
    gltf["accessors"].push_back({{"bufferView", positions},
                                 {"componentType", 5126},
                                 {"count", xyz.size() / 3},
                                 {"type", "VEC3"},
                                 {"min", lo},
                                 {"max", hi}});
    gltf["accessors"].push_back(
        {{"bufferView", order}, {"componentType", 5125}, {"count", indices.size()}, {"type", "SCALAR"}});
    const size_t a = gltf["accessors"].size();
    gltf["meshes"].push_back(
        {{"primitives", json::array({{{"attributes", {{"POSITION", a - 2}}}, {"indices", a - 1}}})}});
    return gltf["meshes"].size() - 1;
  }
  std::string text() const {
    json out = gltf;
    if (!bytes.empty()) out["buffers"] = json::array({{{"byteLength", bytes.size()}, {"uri", data_uri(bytes)}}});
    return out.dump();
  }
};

// A quad at y = 1 over [-1, 1]^2 (flat: a trimesh, no volume), and two triangles at y = 0 and
// y = 2 whose hull is a prism over the triangle (-1, -1), (1, -1), (0, 1) in x, z.
const std::vector<float> kQuad = {-1, 1, -1, 1, 1, -1, 1, 1, 1, -1, 1, 1};
const std::vector<uint32_t> kQuadIndices = {0, 2, 1, 0, 3, 2};
const std::vector<float> kTwoTriangles = {-1, 0, -1, 1, 0, -1, 0, 0, 1, -1, 2, -1, 1, 2, -1, 0, 2, 1};
const std::vector<uint32_t> kTwoTrianglesIndices = {0, 1, 2, 3, 5, 4};

json khr_collider(json geometry) {
  return {{"KHR_physics_rigid_bodies", {{"collider", {{"geometry", std::move(geometry)}}}}}};
}
json at(float x, json node = json::object()) {
  node["translation"] = {x, 0, 0};
  return node;
}

rp_result load(rp_scene scene, const std::string& text, uint32_t flags, rp_id base = 0) {
  rp_gltf_desc desc = {};
  desc.base_id = base;
  desc.flags = flags;
  return rp_scene_add_gltf_memory(scene, text.data(), text.size(), nullptr, &desc, nullptr);
}

rp_hit down(rp_scene scene, float x, float z = 0) { return intersect_one(scene, {x, 10, z}, {0, -1, 0}); }

void expect_hit(const rp_hit& hit, rp_id id, float distance, const char* what) {
  EXPECT_EQ(hit.id, id) << what;
  if (hit.id == id) {
    EXPECT_NEAR(hit.distance, distance, 2e-5f * (1 + distance)) << what;
  }
}

// The KHR file: one node of each kind along x, and the cases the drafts single out.
Doc khr_file() {
  Doc doc;
  const json shapes = json::array({
      {{"type", "sphere"}, {"sphere", {{"radius", 0.5}}}},
      {{"type", "box"}, {"box", {{"size", {1, 2, 3}}}}},
      {{"type", "capsule"}, {"capsule", {{"height", 2}, {"radiusTop", 0.5}, {"radiusBottom", 0.5}}}},
      {{"type", "cylinder"}, {"cylinder", {{"height", 2}, {"radiusTop", 0.5}, {"radiusBottom", 0.5}}}},
      {{"type", "capsule"}, {"capsule", {{"height", 0.6}, {"radiusTop", 0.4}, {"radiusBottom", 0.25}}}},
      {{"type", "cylinder"}, {"cylinder", {{"height", 2}, {"radiusTop", 0}, {"radiusBottom", 1}}}},
      {{"type", "capsule"}},  // the draft's defaults: height 0.5, radii 0.25
  });
  doc.gltf["extensions"] = {{"KHR_implicit_shapes", {{"shapes", shapes}}}};
  doc.gltf["extensionsUsed"] = {"KHR_implicit_shapes", "KHR_physics_rigid_bodies"};
  doc.gltf["extensionsRequired"] = {"KHR_implicit_shapes", "KHR_physics_rigid_bodies"};
  const size_t quad = doc.mesh(kQuad, kQuadIndices), prism = doc.mesh(kTwoTriangles, kTwoTrianglesIndices);
  for (int k = 0; k < 7; ++k) doc.node(at(5.0f * k, {{"extensions", khr_collider({{"shape", k}})}}));  // 0-6
  doc.node(at(20, {{"scale", {1, -1, 1}}, {"extensions", khr_collider({{"shape", 4}})}}), false);      // 7 (below)
  doc.gltf["nodes"][4]["scale"] = {1, -1, 1};  // the tapered capsule mirrored: still radiusTop at +y
  const size_t quad_data = doc.node({{"mesh", quad}}, false), prism_data = doc.node({{"mesh", prism}}, false);
  doc.node(at(35, {{"extensions", khr_collider({{"node", quad_data}})}}));                         // 10
  doc.node(at(40, {{"extensions", khr_collider({{"node", prism_data}, {"convexHull", true}})}}));  // 11
  doc.node(at(45, {{"mesh", quad}}));                                                              // 12: render only
  doc.node(at(47, {{"scale", {0, 0, 0}}, {"extensions", khr_collider({{"shape", 0}})}}));          // 13: disabled
  doc.node(at(50, {{"scale", {2, 1, 1}}, {"extensions", khr_collider({{"shape", 0}})}}));          // 14: an ellipsoid
  doc.node(
      at(55, {{"extensions", {{"KHR_physics_rigid_bodies", {{"trigger", {{"geometry", {{"shape", 0}}}}}}}}}}));  // 15
  const size_t child = doc.node({{"translation", {0, 1, 0}}, {"extensions", khr_collider({{"shape", 1}})}}, false);
  doc.node(
      at(60, {{"children", {child}}, {"extensions", {{"KHR_physics_rigid_bodies", {{"motion", {{"mass", 1}}}}}}}}));
  return doc;
}

}  // namespace

TEST(GltfColliders, EveryKhrKindWhereItsShapeIs) {
  Context context;
  Scene scene(context);
  const Doc doc = khr_file();
  TempDir dir("raypick-colliders");
  write_file(dir.path() / "khr.gltf", doc.text());
  rp_gltf_desc desc = {};
  desc.base_id = 100;
  desc.flags = RP_GLTF_COLLIDERS;
  rp_gltf_info info = {};
  ASSERT_EQ(rp_scene_add_gltf(scene, (dir.path() / "khr.gltf").c_str(), &desc, &info), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(info.instance_count, 11u) << "nodes 0-6, 10, 11, 14 and the compound's child 16";
  expect_hit(down(scene, 0), 100, 9.5f, "sphere, radius 0.5");
  expect_hit(down(scene, 5), 101, 9.0f, "box 1 x 2 x 3");
  expect_hit(down(scene, 10), 102, 8.5f, "capsule: height 2 between the spheres' centres, radius 0.5");
  expect_hit(down(scene, 10.45f, 0), 102, float(10 - 1 - std::sqrt(0.25 - 0.45 * 0.45)), "capsule's cap");
  expect_hit(down(scene, 15), 103, 9.0f, "cylinder: its disc at height 1");
  expect_hit(down(scene, 15.45f), 103, 9.0f, "cylinder: the disc reaches its rim");
  expect_hit(down(scene, 20), 104, 9.3f, "tapered capsule, scale -1 on y taken as 1: radiusTop 0.4 at +y");
  expect_hit(intersect_one(scene, {20, -10, 0}, {0, 1, 0}), 104, 9.45f, "tapered capsule from below: radiusBottom");
  expect_hit(down(scene, 25.5f), 105, 10.0f, "cone: radius 1 at -y to 0 at +y, 0.5 at y = 0");
  expect_hit(down(scene, 30), 106, 9.5f, "capsule of the draft's defaults");
  expect_hit(down(scene, 35.5f, 0.5f), 110, 9.0f, "a node's mesh as a trimesh");
  expect_hit(intersect_one(scene, {40, 1, -10}, {0, 0, 1}), 111, 9.0f, "the convex hull of a node's mesh");
  EXPECT_EQ(down(scene, 45).id, RP_INVALID_ID) << "a render mesh without a collider is not hit";
  EXPECT_EQ(down(scene, 47).id, RP_INVALID_ID) << "scale 0: disabled";
  expect_hit(down(scene, 50.8f), 114, 9.7f, "sphere under scale (2, 1, 1): an ellipsoid");
  EXPECT_EQ(down(scene, 55).id, RP_INVALID_ID) << "a trigger is not a collider";
  expect_hit(down(scene, 60), 116, 8.0f, "a compound's child collider, under the child's id");
  EXPECT_EQ(rp_scene_contains(scene, 115), 1) << "every node is in the scene";
  // Without the flag: the render meshes, the required extensions accepted.
  Scene render(context);
  ASSERT_EQ(load(render, doc.text(), 0, 100), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_commit(render), RP_OK);
  expect_hit(down(render, 45), 112, 9.0f, "the render quad");
  EXPECT_EQ(down(render, 0).id, RP_INVALID_ID);
}

TEST(GltfColliders, EveryOmiKindByItsOwnDraft) {
  Doc doc;
  const json shapes = json::array({
      {{"type", "sphere"}},    // defaults: radius 0.5
      {{"type", "capsule"}},   // height 1 between the centres, radii 0.5
      {{"type", "cylinder"}},  // height 2, radii 0.5
      {{"type", "box"}},       // size 1
      {{"type", "trimesh"}, {"trimesh", {{"mesh", 0}}}},
      {{"type", "convex"}, {"convex", {{"mesh", 1}}}},
      {{"type", "cylinder"}, {"cylinder", {{"height", 2}, {"radiusTop", 0.25}, {"radiusBottom", 0.5}}}},
  });
  doc.gltf["extensions"] = {{"OMI_physics_shape", {{"shapes", shapes}}}};
  doc.gltf["extensionsUsed"] = {"OMI_physics_shape", "OMI_physics_body"};
  doc.mesh(kQuad, kQuadIndices);
  doc.mesh(kTwoTriangles, kTwoTrianglesIndices);
  for (int k = 0; k < 7; ++k)
    doc.node(at(5.0f * k, {{"extensions", {{"OMI_physics_body", {{"collider", {{"shape", k}}}}}}}}));
  doc.node(at(40, {{"extensions", {{"OMI_physics_shape", {{"shape", 0}}}}}}));  // the node-level form
  doc.node(at(45, {{"extensions", {{"OMI_physics_body", {{"trigger", {{"shape", 0}}}}}}}}));
  Context context;
  Scene scene(context);
  ASSERT_EQ(load(scene, doc.text(), RP_GLTF_COLLIDERS), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  expect_hit(down(scene, 0), 0, 9.5f, "sphere, radius 0.5");
  expect_hit(down(scene, 5), 1, 9.0f, "capsule, OMI defaults: top at 0.5 + 0.5");
  expect_hit(down(scene, 10), 2, 9.0f, "cylinder, OMI defaults: height 2");
  expect_hit(down(scene, 15), 3, 9.5f, "box, size 1");
  expect_hit(down(scene, 20.5f, 0.5f), 4, 9.0f, "trimesh");
  expect_hit(intersect_one(scene, {25, 1, -10}, {0, 0, 1}), 5, 9.0f, "convex: the hull of the mesh");
  expect_hit(down(scene, 30.2f), 6, 9.0f, "tapered cylinder: radiusTop 0.25");
  expect_hit(down(scene, 30.4f), 6, float(10 - (1 - 2 * (0.4 - 0.25) / 0.25)), "tapered cylinder's side");
  expect_hit(down(scene, 40), 7, 9.5f, "OMI_physics_shape on the node");
  EXPECT_EQ(down(scene, 45).id, RP_INVALID_ID) << "a trigger is not a collider";
}

TEST(GltfColliders, BadShapesAreRefusedWithNothingAdded) {
  struct Case {
    const char* name;
    json shape;
    rp_result expected;
    const char* words;
  };
  const Case cases[] = {
      {"a plane",
       {{"type", "plane"}, {"plane", {{"sizeX", 1}, {"sizeZ", 1}}}},
       RP_ERROR_UNSUPPORTED,
       "extensions.KHR_implicit_shapes.shapes[0].type is \"plane\""},
      {"radius 0",
       {{"type", "sphere"}, {"sphere", {{"radius", 0}}}},
       RP_ERROR_PARSE,
       "shapes[0].sphere.radius is 0; it must be > 0"},
      {"both radii 0",
       {{"type", "capsule"}, {"capsule", {{"radiusTop", 0}, {"radiusBottom", 0}}}},
       RP_ERROR_PARSE,
       "has radiusTop and radiusBottom 0"},
      {"a negative size",
       {{"type", "box"}, {"box", {{"size", {1, -1, 1}}}}},
       RP_ERROR_PARSE,
       "shapes[0].box.size[1] is -1"},
      {"a height that is text",
       {{"type", "cylinder"}, {"cylinder", {{"height", "tall"}}}},
       RP_ERROR_PARSE,
       "shapes[0].cylinder.height is not a number"},
      {"no type", {{"sphere", {{"radius", 1}}}}, RP_ERROR_PARSE, "shapes[0].type is not a string"},
      {"a cylinder too short for float",
       {{"type", "cylinder"}, {"cylinder", {{"height", 1e-30}}}},
       RP_ERROR_PARSE,
       "shapes[0].cylinder[0].a equals .b"},
  };
  Context context;
  Scene scene(context);
  const rp_sphere existing = {{0, 0, 0}, 1, 999};
  ASSERT_EQ(rp_scene_add_spheres(scene, &existing, 1), RP_OK);
  auto refused = [&](const std::string& text, rp_result expected, const char* words, const char* name) {
    EXPECT_EQ(load(scene, text, RP_GLTF_COLLIDERS), expected) << name;
    EXPECT_NE(std::string(rp_last_error()).find(words), std::string::npos) << name << ": " << rp_last_error();
    rp_scene_info info = {};
    ASSERT_EQ(rp_scene_stats(scene, &info, sizeof info), RP_OK);
    EXPECT_EQ(info.gltf_nodes + info.gltf_empty_nodes, 0u) << name << ": nothing added";
  };
  for (const Case& c : cases) {
    Doc doc;
    doc.gltf["extensions"] = {{"KHR_implicit_shapes", {{"shapes", json::array({c.shape})}}}};
    doc.node({{"extensions", khr_collider({{"shape", 0}})}});
    refused(doc.text(), c.expected, c.words, c.name);
    Scene plain(context);
    EXPECT_EQ(load(plain, doc.text(), 0), RP_OK) << c.name << ": without the flag the shapes are not read";
  }
  Doc index;
  index.gltf["extensions"] = {{"KHR_implicit_shapes", {{"shapes", json::array({{{"type", "sphere"}}})}}}};
  index.node({{"extensions", khr_collider({{"shape", 5}})}});
  refused(index.text(), RP_ERROR_PARSE, "node 0 extensions.KHR_physics_rigid_bodies.collider.geometry.shape is 5",
          "a shape index out of range");
  Doc neither;
  neither.node({{"extensions", khr_collider(json::object())}});
  refused(neither.text(), RP_ERROR_PARSE, "has neither shape nor node", "geometry without shape or node");
  Doc meshless;
  const size_t empty = meshless.node(json::object(), false);
  meshless.node({{"extensions", khr_collider({{"node", empty}})}});
  refused(meshless.text(), RP_ERROR_PARSE, "which has no mesh", "a geometry node without a mesh");
  Doc flat;
  const size_t quad = flat.node({{"mesh", flat.mesh(kQuad, kQuadIndices)}}, false);
  flat.node({{"extensions", khr_collider({{"node", quad}, {"convexHull", true}})}});
  refused(flat.text(), RP_ERROR_PARSE, "span no volume", "the convex hull of a flat mesh");
  Doc omi;
  omi.gltf["extensions"] = {{"OMI_physics_shape", {{"shapes", json::array({{{"type", "convex"}}})}}}};
  omi.node({{"extensions", {{"OMI_physics_body", {{"collider", {{"shape", 0}}}}}}}});
  refused(omi.text(), RP_ERROR_PARSE, "extensions.OMI_physics_shape.shapes[0].convex.mesh is missing",
          "an OMI convex shape without a mesh");
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(down(scene, 0).id, 999u) << "the scene kept what it had";
  rp_gltf_desc bad_flags = {};
  bad_flags.flags = 8;
  const std::string text = khr_file().text();
  EXPECT_EQ(rp_scene_add_gltf_memory(scene, text.data(), text.size(), nullptr, &bad_flags, nullptr),
            RP_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(rp_last_error()).find("RP_GLTF_COLLIDERS (2)"), std::string::npos) << rp_last_error();
}

namespace {

const std::string kPhysics = RAYPICK_SHARED_DATA "/gltf-physics";

bool physics_data_present() {
  struct stat info;
  return stat(kPhysics.c_str(), &info) == 0;
}

#define REQUIRE_PHYSICS_DATA()                        \
  if (!physics_data_present())                        \
  GTEST_SKIP() << "skipped: " << kPhysics             \
               << " is absent (the shared test data " \
                  "lives beside the project, in ../shared)"

rp_result load_file(rp_scene scene, const std::string& path, uint32_t flags) {
  rp_gltf_desc desc = {};
  desc.flags = flags;
  return rp_scene_add_gltf(scene, path.c_str(), &desc, nullptr);
}

}  // namespace

// The authors' sample of every collider kind, at the positions and sizes its file gives.
TEST(GltfColliders, ShapeTypesFromTheExtensionsAuthors) {
  REQUIRE_PHYSICS_DATA();
  Context context;
  Scene scene(context);
  ASSERT_EQ(load_file(scene, kPhysics + "/ShapeTypes/ShapeTypes.glb", RP_GLTF_COLLIDERS), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  rp_scene_info info = {};
  ASSERT_EQ(rp_scene_stats(scene, &info, sizeof info), RP_OK);
  EXPECT_EQ(info.gltf_nodes, 14u) << "14 colliders; the two headlights are triggers";
  auto from_above = [&](double x, double z) { return intersect_one(scene, {float(x), 20, float(z)}, {0, -1, 0}); };
  // From below, above the floor (StaticMesh, node 23).
  auto from_below = [&](double x, double z) { return intersect_one(scene, {float(x), 2.5f, float(z)}, {0, 1, 0}); };
  const double z = 2.961970090866089;
  // DynamicSphere (node 20): radius 0.3417187615099374 at y 3.55570387840271.
  expect_hit(from_above(3.6696457862854004, z), 20, float(20 - 3.55570387840271 - 0.3417187615099374), "sphere");
  // DynamicBox (node 0): size 0.52855 x 1 x 0.52855 at y 3.55570387840271.
  expect_hit(from_above(2.3127410411834717, 2.961970090866089), 0, float(20 - 3.55570387840271 - 0.5), "box");
  // DynamicCapsule (node 1): height 0.6, radius 0.25, below the tapered capsule.
  expect_hit(from_below(-0.5016167163848877, z), 1, float(3.55570387840271 - 0.3 - 0.25 - 2.5), "capsule");
  // DynamicCylinder (node 17): height 1, radius 0.24762332439422607 (its top at +0.5).
  expect_hit(from_above(0.9096847772598267 + 0.2, z), 25, float(20 - 5.245532989501953 - 0.5),
             "the cone above the cylinder: its top disc, radius 0.5");
  expect_hit(from_below(0.9096847772598267, z), 17, float(3.55570387840271 - 0.5 - 2.5), "cylinder from below");
  // DynamicTaperedCapsule (node 26): height 0.6, radiusTop 0.4, radiusBottom 0.25 at y 5.129024982452393.
  expect_hit(from_above(-0.5016167163848877, z), 26, float(20 - 5.129024982452393 - 0.3 - 0.4),
             "tapered capsule's top");
  const rp_hit tapered = intersect_one(scene, {-0.5016167f, 5.129025f + 0.3f + 0.4f + 1, float(z)}, {0, -1, 0});
  expect_hit(tapered, 26, 1.0f, "tapered capsule: radiusTop 0.4 above the centre 0.3 up");
  const rp_hit tapered_side = intersect_one(scene, {-0.5016167f - 2, 5.129025f + 0.3f, float(z)}, {1, 0, 0});
  expect_hit(tapered_side, 26, 1.6f, "tapered capsule across its top sphere's centre");
}

// Every pair of collider kinds, and OMI's examples: each loads with colliders. The render meshes
// are drawn inside their colliders (their vertices on the shapes, or the same triangles), so a
// grid of rays from above that meets a render mesh meets the colliders first or at the same point.
TEST(GltfColliders, ColliderTypeMatrixHoldsItsRenderMeshes) {
  REQUIRE_PHYSICS_DATA();
  Context context;
  std::vector<std::string> files;
  for (int k = 0; k < 36; ++k) {
    char name[96];
    std::snprintf(name, sizeof name, "/ColliderTypeMatrix/RigidBodies_ColliderTypeMatrix_%02d.gltf", k);
    files.push_back(kPhysics + name);
  }
  size_t rendered = 0, same_point = 0, loaded = 0;
  for (const std::string& path : files) {
    Scene colliders(context), render(context);
    ASSERT_EQ(load_file(colliders, path, RP_GLTF_COLLIDERS), RP_OK) << path << ": " << rp_last_error();
    ASSERT_EQ(load_file(render, path, 0), RP_OK) << path << ": " << rp_last_error();
    ASSERT_EQ(rp_scene_commit(colliders), RP_OK);
    ASSERT_EQ(rp_scene_commit(render), RP_OK);
    ++loaded;
    rp_scene_info info = {};
    ASSERT_EQ(rp_scene_stats(colliders, &info, sizeof info), RP_OK);
    EXPECT_EQ(info.gltf_nodes, 2u) << path << ": a static and a dynamic collider";
    for (int i = -24; i <= 24; ++i)
      for (int j = -24; j <= 24; ++j) {
        const glm::vec3 o(0.5f * i, 60, 0.5f * j);
        const rp_hit a = intersect_one(colliders, o, {0, -1, 0}), b = intersect_one(render, o, {0, -1, 0});
        if (b.id == RP_INVALID_ID) continue;
        ++rendered;
        ASSERT_NE(a.id, RP_INVALID_ID) << path << ": the render mesh is hit at " << o.x << ", " << o.z;
        EXPECT_LE(a.distance, b.distance + 1e-3f) << path << " at " << o.x << ", " << o.z;
        same_point += a.id == b.id && std::fabs(a.distance - b.distance) <= 1e-3f;
      }
  }
  for (const char* omi : {"box_collider", "capsule_collider", "cylinder_collider", "default_box", "sphere_collider"}) {
    Scene scene(context);
    const std::string path = kPhysics + "/OMI_physics_shape/" + omi + ".gltf";
    ASSERT_EQ(load_file(scene, path, RP_GLTF_COLLIDERS), RP_OK) << path << ": " << rp_last_error();
    ASSERT_EQ(rp_scene_commit(scene), RP_OK);
    ++loaded;
    EXPECT_EQ(down(scene, 0).id, 0u) << omi;
  }
  std::printf(
      "[ colliders    ] %zu files with colliders; %zu rays meet a render mesh, all meet the colliders no "
      "later, %zu at the same point\n",
      loaded, rendered, same_point);
  EXPECT_EQ(loaded, 41u);
  EXPECT_GT(rendered, 10000u);
  EXPECT_GT(same_point, rendered / 3) << "boxes and meshes are their own colliders";
}

// The convex hull of a triangle soup's vertices (convexHull true): it holds every triangle (a ray
// meeting one meets the hull no later), every hit is on a supporting plane of the vertices (none
// lies beyond it), and rays from inside always leave it.
TEST(GltfColliders, ConvexHullHoldsAndTouchesItsVertices) {
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  std::vector<float> xyz;
  std::vector<uint32_t> indices;
  for (int t = 0; t < 60; ++t) {
    const glm::vec3 c(3 * unit(rng), 2 * unit(rng), 4 * unit(rng));
    for (int k = 0; k < 3; ++k) {
      const glm::vec3 v = c + glm::vec3(unit(rng), unit(rng), unit(rng));
      xyz.insert(xyz.end(), {v.x, v.y, v.z});
      indices.push_back(uint32_t(3 * t + k));
    }
  }
  Doc doc;
  const size_t soup = doc.node({{"mesh", doc.mesh(xyz, indices)}}, false);
  doc.node({{"extensions", khr_collider({{"node", soup}, {"convexHull", true}})}});
  doc.node({{"mesh", 0}, {"translation", {100, 0, 0}}});  // the soup itself, for comparison
  Context context;
  Scene hull(context), render(context);
  ASSERT_EQ(load(hull, doc.text(), RP_GLTF_COLLIDERS, 1), RP_OK) << rp_last_error();
  ASSERT_EQ(load(render, doc.text(), 0, 1), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_commit(hull), RP_OK);
  ASSERT_EQ(rp_scene_commit(render), RP_OK);
  size_t held = 0, touched = 0;
  for (int i = 0; i < 4000; ++i) {
    const glm::vec3 o = 20.0f * glm::normalize(glm::vec3(unit(rng), unit(rng), unit(rng)));
    const glm::vec3 target(3 * unit(rng), 2 * unit(rng), 4 * unit(rng));
    const rp_hit a = intersect_one(hull, o, target - o);
    const rp_hit b = intersect_one(render, o + glm::vec3(100, 0, 0), target - o);
    if (b.id != RP_INVALID_ID) {
      ++held;
      ASSERT_EQ(a.id, 2u) << i;
      EXPECT_LE(a.distance, b.distance + 1e-4f) << i;
    }
    if (a.id == RP_INVALID_ID) continue;
    ++touched;
    const glm::vec3 p(a.position[0], a.position[1], a.position[2]), n(a.normal[0], a.normal[1], a.normal[2]);
    float beyond = -INFINITY;
    for (size_t v = 0; v < xyz.size(); v += 3)
      beyond = std::max(beyond, glm::dot(n, glm::vec3(xyz[v], xyz[v + 1], xyz[v + 2]) - p));
    EXPECT_LE(beyond, 1e-4f) << "ray " << i << ": a vertex lies beyond the hull's face";
  }
  for (int i = 0; i < 200; ++i) {
    const glm::vec3 d(unit(rng), unit(rng), unit(rng));
    EXPECT_EQ(intersect_one(hull, {0, 0, 0}, d).id, 2u) << "from inside, ray " << i;
  }
  std::printf(
      "[ colliders    ] convex hull: %zu rays met the soup and its hull no later; %zu hull hits on "
      "supporting planes\n",
      held, touched);
  EXPECT_GT(held, 500u);
  EXPECT_GT(touched, held);
}
