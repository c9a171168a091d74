// Compressed files as the tools people use write them: gltfpack (meshopt, -c, -cc, -cf) and
// glTF-Transform's CLI (meshopt, draco), from a source file written here. Each gives the nodes,
// meshes and triangles of its uncompressed source and the same picks within quantisation error;
// gltfpack's compressed files pick as its uncompressed output to float rounding. Corrupt Draco
// streams are refused and change nothing.
#include "compressed_gltf.hpp"
#include "support.hpp"

#include <gmock/gmock.h>

using namespace rptest;
using ::testing::HasSubstr;

namespace {

const std::string kGltfpack = RAYPICK_GLTFPACK;
const std::string kGltfTransform = RAYPICK_GLTF_TRANSFORM;

// A closed sphere (one vertex per pole, no seam): no degenerate triangle that a compressor's
// welding would drop, so every tool keeps its triangle count.
void closed_sphere(int slices, int stacks, std::vector<float>& xyz, std::vector<uint32_t>& tris) {
  xyz = {0, 1, 0};
  for (int i = 1; i < stacks; ++i)
    for (int j = 0; j < slices; ++j) {
      const double theta = M_PI * i / stacks, phi = 2 * M_PI * j / slices;
      xyz.insert(xyz.end(), {float(std::sin(theta) * std::cos(phi)), float(std::cos(theta)),
                             float(std::sin(theta) * std::sin(phi))});
    }
  xyz.insert(xyz.end(), {0, -1, 0});
  const auto ring = [&](int i, int j) { return uint32_t(1 + (i - 1) * slices + (j % slices)); };
  const uint32_t south = uint32_t(xyz.size() / 3 - 1);
  for (int j = 0; j < slices; ++j) tris.insert(tris.end(), {0, ring(1, j + 1), ring(1, j)});
  for (int i = 1; i + 1 < stacks; ++i)
    for (int j = 0; j < slices; ++j)
      tris.insert(tris.end(),
                  {ring(i, j), ring(i, j + 1), ring(i + 1, j), ring(i, j + 1), ring(i + 1, j + 1), ring(i + 1, j)});
  for (int j = 0; j < slices; ++j) tris.insert(tris.end(), {south, ring(stacks - 1, j), ring(stacks - 1, j + 1)});
}

struct Placed {
  glm::vec3 centre;
  float radius;  // a ball inside the object, which rays aim into
  float bound;   // a ball around it, which rays for other objects keep clear of
};

// The source: a sphere mesh placed twice (once under a scaled parent) and a box mesh, with
// normals, as .gltf and .bin. Returns where each object is.
std::vector<Placed> write_source(const std::filesystem::path& gltf, size_t& triangles) {
  std::vector<float> sphere, box, box_normals;
  std::vector<uint32_t> sphere_tris, box_tris;
  closed_sphere(24, 12, sphere, sphere_tris);
  for (int face = 0; face < 6; ++face) {  // 4 vertices per face, so that the normals are flat
    const int axis = face / 2;
    const float sign = face % 2 ? -1.0f : 1.0f;
    const uint32_t first = uint32_t(box.size() / 3);
    for (int k = 0; k < 4; ++k) {
      glm::vec3 p;
      p[axis] = sign;
      p[(axis + 1) % 3] = (k == 1 || k == 2) ? 1.0f : -1.0f;
      p[(axis + 2) % 3] = (k >= 2) ? 1.0f : -1.0f;
      box.insert(box.end(), {p.x, p.y, p.z});
      glm::vec3 n(0);
      n[axis] = sign;
      box_normals.insert(box_normals.end(), {n.x, n.y, n.z});
    }
    box_tris.insert(box_tris.end(), {first, first + 1, first + 2, first, first + 2, first + 3});
  }
  triangles = (sphere_tris.size() + box_tris.size()) / 3;
  std::string bin;
  json views = json::array(), accessors = json::array();
  const auto add = [&](const void* data, size_t bytes, json accessor, int target) {
    while (bin.size() % 4) bin += '\0';
    views.push_back({{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes}, {"target", target}});
    bin.append(static_cast<const char*>(data), bytes);
    accessor["bufferView"] = views.size() - 1;
    accessors.push_back(accessor);
    return int(accessors.size() - 1);
  };
  json meshes = json::array();
  for (const auto* mesh : {&sphere, &box}) {
    const std::vector<uint32_t>& tris = mesh == &sphere ? sphere_tris : box_tris;
    const size_t n = mesh->size() / 3;
    const std::vector<float>& normals = mesh == &box ? box_normals : sphere;  // a unit sphere's own points
    const int position = add(
        mesh->data(), mesh->size() * 4,
        {{"componentType", 5126}, {"count", n}, {"type", "VEC3"}, {"min", {-1, -1, -1}}, {"max", {1, 1, 1}}}, 34962);
    const int normal =
        add(normals.data(), normals.size() * 4, {{"componentType", 5126}, {"count", n}, {"type", "VEC3"}}, 34962);
    const int indices =
        add(tris.data(), tris.size() * 4, {{"componentType", 5125}, {"count", tris.size()}, {"type", "SCALAR"}}, 34963);
    meshes.push_back(
        {{"primitives", {{{"attributes", {{"POSITION", position}, {"NORMAL", normal}}}, {"indices", indices}}}}});
  }
  const json document = {
      {"asset", {{"version", "2.0"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0, 1, 3}}}}},
      {"nodes",
       {{{"mesh", 0}, {"translation", {0, 0, -5}}},
        {{"children", {2}}, {"translation", {3, 0, -8}}, {"scale", {2, 2, 2}}},
        {{"mesh", 0}, {"rotation", {0, 0.3826834, 0, 0.9238795}}},
        {{"mesh", 1}, {"translation", {-3, 0, -6}}, {"rotation", {0.2, 0.3, 0.1, 0.9273618}}}}},
      {"meshes", meshes},
      {"accessors", accessors},
      {"bufferViews", views},
      {"buffers", {{{"byteLength", bin.size()}, {"uri", "source.bin"}}}},
  };
  write_file(gltf, document.dump());
  write_file(gltf.parent_path() / "source.bin", bin);
  return {{{0, 0, -5}, 1.0f, 1.0f}, {{3, 0, -8}, 2.0f, 2.0f}, {{-3, 0, -6}, 1.0f, std::sqrt(3.0f)}};
}

// Rays into each object that pass no other object's bounding ball within 0.05: no ray comes near
// a silhouette that quantisation could move it across.
std::vector<rp_ray> clear_rays(const std::vector<Placed>& objects) {
  std::vector<rp_ray> rays;
  for (size_t k = 0; k < objects.size(); ++k)
    for (const rp_ray& ray : rays_into_sphere(objects[k].centre, objects[k].radius, 300, 0.5f)) {
      const glm::vec3 o = vec(ray.origin), d = glm::normalize(vec(ray.direction));
      bool clear = true;
      for (size_t other = 0; other < objects.size(); ++other) {
        if (other == k) continue;
        const glm::vec3 to = objects[other].centre - o;
        const float along = std::max(0.0f, glm::dot(to, d));
        clear = clear && glm::length(to - along * d) > objects[other].bound + 0.05f;
      }
      if (clear) rays.push_back(ray);
    }
  return rays;
}

rp_gltf_info load(rp_scene scene, const std::filesystem::path& path, rp_result expected = RP_OK) {
  rp_gltf_desc desc = {100, 0, nullptr, nullptr, nullptr, nullptr, 0, 0};
  rp_gltf_info info = {};
  EXPECT_EQ(rp_scene_add_gltf(scene, path.c_str(), &desc, &info), expected) << path << ": " << rp_last_error();
  if (expected == RP_OK) {
    EXPECT_EQ(rp_scene_commit(scene), RP_OK);
  }
  return info;
}

// The same nodes, meshes and triangles.
void expect_same_counts(const rp_gltf_info& got, const rp_gltf_info& want) {
  EXPECT_EQ(got.instance_count, want.instance_count);
  EXPECT_EQ(got.mesh_count, want.mesh_count);
  EXPECT_EQ(got.triangle_count, want.triangle_count);
}

void run_tool(const std::string& command) {
  std::string output;
  const int status = run_command(command, output);
  ASSERT_EQ(status, 0) << command << "\n" << output;
}

#define REQUIRE_TOOL(path)                                                                  \
  ASSERT_TRUE(std::filesystem::exists(path)) << path                                        \
                                             << " is missing: tests/run installs gltfpack " \
                                                "(Debian) and glTF-Transform's CLI (npm)"

// Every ray hits in both, at distances within `tolerance` and, when `same_ids`, with the same ids.
void expect_same_picks(rp_scene a, rp_scene b, const std::vector<rp_ray>& rays, float tolerance, bool same_ids,
                       const std::string& what) {
  const std::vector<rp_hit> ha = intersect_batch(a, rays), hb = intersect_batch(b, rays);
  size_t hits = 0;
  float largest = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    ASSERT_NE(ha[i].id, RP_INVALID_ID) << what << " ray " << i;
    ASSERT_NE(hb[i].id, RP_INVALID_ID) << what << " ray " << i;
    if (same_ids) {
      ASSERT_EQ(ha[i].id, hb[i].id) << what << " ray " << i;
    }
    ASSERT_NEAR(ha[i].distance, hb[i].distance, tolerance) << what << " ray " << i;
    largest = std::max(largest, std::fabs(ha[i].distance - hb[i].distance));
    ++hits;
  }
  std::printf("[ compressed ] %s: %zu rays agree, distances within %.2g (allowed %g)\n", what.c_str(), hits,
              double(largest), double(tolerance));
}

}  // namespace

TEST(CompressedTools, GltfpackMeshoptPicksAsItsUncompressedOutput) {
  REQUIRE_TOOL(kGltfpack);
  TempDir dir("gltfpack");
  size_t triangles = 0;
  const std::vector<Placed> objects = write_source(dir.path() / "source.gltf", triangles);
  const std::vector<rp_ray> rays = clear_rays(objects);
  ASSERT_GT(rays.size(), 500u);
  const std::string in = " -i " + (dir.path() / "source.gltf").string();
  run_tool(kGltfpack + in + " -o " + (dir.path() / "plain.glb").string());
  run_tool(kGltfpack + in + " -o " + (dir.path() / "c.glb").string() + " -c");
  run_tool(kGltfpack + in + " -o " + (dir.path() / "cc.gltf").string() + " -cc");
  run_tool(kGltfpack + in + " -o " + (dir.path() / "cf.glb").string() + " -cf");

  Context context;
  Scene source(context), plain(context);
  const rp_gltf_info source_info = load(source, dir.path() / "source.gltf");
  EXPECT_EQ(source_info.triangle_count, triangles);  // the sphere's mesh counts once, however often placed
  const rp_gltf_info plain_info = load(plain, dir.path() / "plain.glb");
  // gltfpack quantises (KHR_mesh_quantization) and may restructure nodes: the same surfaces.
  expect_same_picks(source, plain, rays, 2e-3f, false, "gltfpack (quantised) against the source");
  for (const char* name : {"c.glb", "cc.gltf", "cf.glb"}) {
    SCOPED_TRACE(name);
    const json document = std::string(name).find(".glb") != std::string::npos
                              ? glb_json(read_file(dir.path() / name))
                              : json::parse(read_file(dir.path() / name));
    ASSERT_TRUE(document.dump().find("EXT_meshopt_compression") != std::string::npos);
    const bool required = document.contains("extensionsRequired") &&
                          document["extensionsRequired"].dump().find("EXT_meshopt_compression") != std::string::npos;
    EXPECT_EQ(required, std::string(name) != "cf.glb");  // -cf: used only, with fallback data
    Scene compressed(context);
    expect_same_counts(load(compressed, dir.path() / name), plain_info);
    // The same quantised surfaces; the codec reorders triangles and rotates their corners, which
    // moves the hit only by float rounding.
    expect_same_picks(compressed, plain, rays, 1e-5f, true, std::string("gltfpack ") + name);
  }
}

TEST(CompressedTools, GltfTransformMeshoptAndDracoKeepTheSourceNodesAndTriangles) {
  REQUIRE_TOOL(kGltfTransform);
  TempDir dir("gltf-transform");
  size_t triangles = 0;
  const std::vector<Placed> objects = write_source(dir.path() / "source.gltf", triangles);
  const std::vector<rp_ray> rays = clear_rays(objects);
  const std::string src = " " + (dir.path() / "source.gltf").string() + " ";
  run_tool(kGltfTransform + " meshopt" + src + (dir.path() / "meshopt.glb").string());
  run_tool(kGltfTransform + " draco" + src + (dir.path() / "draco.glb").string());
  // Draco only used (not required): the compressed data is still what is read.
  json draco = glb_json(read_file(dir.path() / "draco.glb"));
  ASSERT_EQ(draco["extensionsRequired"], json::array({"KHR_draco_mesh_compression"}));
  draco.erase("extensionsRequired");
  write_file(dir.path() / "draco-used.glb", glb_with_json(read_file(dir.path() / "draco.glb"), draco));

  Context context;
  Scene source(context);
  const rp_gltf_info source_info = load(source, dir.path() / "source.gltf");
  EXPECT_EQ(source_info.instance_count, 3u);
  EXPECT_EQ(source_info.mesh_count, 2u);
  EXPECT_EQ(source_info.triangle_count, triangles);
  for (const char* name : {"meshopt.glb", "draco.glb", "draco-used.glb"}) {
    SCOPED_TRACE(name);
    Scene compressed(context);
    expect_same_counts(load(compressed, dir.path() / name), source_info);
    expect_same_picks(compressed, source, rays, 2e-3f, true, std::string("glTF-Transform ") + name);
  }
}

TEST(CompressedTools, CorruptDracoStreamsAreParseErrorsThatChangeNothing) {
  REQUIRE_TOOL(kGltfTransform);
  TempDir dir("draco-corrupt");
  size_t triangles = 0;
  write_source(dir.path() / "source.gltf", triangles);
  run_tool(kGltfTransform + " draco " + (dir.path() / "source.gltf").string() + " " +
           (dir.path() / "draco.glb").string());
  const std::string good = read_file(dir.path() / "draco.glb");
  const json document = glb_json(good);
  const auto [bin_offset, bin_length] = glb_binary_chunk(good);
  const json& first = document["meshes"][0]["primitives"][0];
  const json& view =
      document["bufferViews"][first["extensions"]["KHR_draco_mesh_compression"]["bufferView"].get<int>()];
  const size_t stream = bin_offset + view.value("byteOffset", 0);
  ASSERT_EQ(good.substr(stream, 5), "DRACO");
  ASSERT_LE(view.value("byteOffset", 0) + view["byteLength"].get<size_t>(), bin_length);

  struct Case {
    const char* name;
    std::string bytes;
    const char* message;
  };
  std::vector<Case> cases;
  std::string magic = good;
  magic[stream] = 'X';
  cases.push_back({"magic", magic, "the stream is not a Draco triangle mesh"});
  const auto edited = [&](const std::function<void(json&)>& edit) {
    json d = document;
    edit(d);
    return glb_with_json(good, d);
  };
  cases.push_back({"stream cut short", edited([&](json& d) {
                     json& v =
                         d["bufferViews"][first["extensions"]["KHR_draco_mesh_compression"]["bufferView"].get<int>()];
                     v["byteLength"] = v["byteLength"].get<size_t>() / 3;
                   }),
                   "the Draco stream does not decode"});
  cases.push_back({"position count", edited([&](json& d) {
                     json& a = d["accessors"][first["attributes"]["POSITION"].get<int>()];
                     a["count"] = a["count"].get<size_t>() + 1;
                   }),
                   "the POSITION accessor has count"});
  cases.push_back({"index count", edited([&](json& d) {
                     json& a = d["accessors"][first["indices"].get<int>()];
                     a["count"] = a["count"].get<size_t>() + 3;
                   }),
                   "the indices accessor has count"});
  cases.push_back(
      {"attribute id", edited([&](json& d) {
         d["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["attributes"]["POSITION"] = 99;
       }),
       "the stream has no attribute 99 for POSITION"});
  cases.push_back({"bufferView out of range", edited([&](json& d) {
                     d["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["bufferView"] = 99;
                   }),
                   "KHR_draco_mesh_compression.bufferView 99 is out of range"});
  cases.push_back({"attributes not an object", edited([&](json& d) {
                     d["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["attributes"] = 3;
                   }),
                   "KHR_draco_mesh_compression.attributes is 3; it must be an object"});
  cases.push_back({"on a triangle strip", edited([&](json& d) { d["meshes"][0]["primitives"][0]["mode"] = 5; }),
                   "raypick decodes Draco triangle lists (mode 4) only"});

  Context context;
  Scene scene(context);
  const rp_sphere marker = {{0, 0, 0}, 0.5f, 5000};
  ASSERT_EQ(rp_scene_add_spheres(scene, &marker, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    rp_gltf_desc desc = {100, 0, nullptr, nullptr, nullptr, nullptr, 0, 0};
    rp_gltf_info info = {7, 7, 7, 7, 7, 7, 7, 7};
    EXPECT_EQ(rp_scene_add_gltf_memory(scene, c.bytes.data(), c.bytes.size(), nullptr, &desc, &info), RP_ERROR_PARSE);
    EXPECT_THAT(rp_last_error(), HasSubstr(c.message));
    EXPECT_EQ(info.instance_count, 7u);
    ASSERT_EQ(rp_scene_commit(scene), RP_OK);
    EXPECT_EQ(intersect_one(scene, glm::vec3(0, 0, 3), glm::vec3(0, 0, -1)).id, 5000u);
  }
  rp_gltf_desc desc = {100, 0, nullptr, nullptr, nullptr, nullptr, 0, 0};
  EXPECT_EQ(rp_scene_add_gltf_memory(scene, good.data(), good.size(), nullptr, &desc, nullptr), RP_OK)
      << rp_last_error();
}
