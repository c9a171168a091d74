// glTF: the real files in ../shared/data/gltf (well-formed and broken), files this test writes
// itself with tinygltf (hierarchies, a mesh used by many nodes, every accessor type, strips and
// fans, sparse accessors) compared with the same geometry flattened to world space, and bad files.
#include "support.hpp"

#include "gltf/tinygltf_config.hpp"

#include <tiny_gltf.h>

#include <nlohmann/json.hpp>

#include <glm/gtc/quaternion.hpp>

#include <gmock/gmock.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <set>
#include <random>
#include <sstream>
#include <pthread.h>
#include <sys/stat.h>

using namespace rptest;
using ::testing::HasSubstr;

namespace {

const std::string kData = RAYPICK_SHARED_DATA "/gltf";

bool shared_data_present() {
  struct stat info;
  return stat(kData.c_str(), &info) == 0;
}

#define REQUIRE_SHARED_DATA()                         \
  if (!shared_data_present())                         \
  GTEST_SKIP() << "skipped: " << kData                \
               << " is absent (the shared test data " \
                  "lives beside the project, in ../shared)"

rp_gltf_info load(rp_scene scene, const std::string& path, rp_id base, rp_result expected = RP_OK) {
  rp_gltf_desc desc = {base, 0, nullptr, nullptr, nullptr, nullptr, 0, 0};
  rp_gltf_info info = {};
  EXPECT_EQ(rp_scene_add_gltf(scene, path.c_str(), &desc, &info), expected) << path << ": " << rp_last_error();
  return info;
}

// Rays from far out along each axis and some diagonals, all aimed at the origin.
std::vector<rp_ray> axis_rays() {
  std::vector<rp_ray> rays;
  for (int axis = 0; axis < 3; ++axis)
    for (float sign : {-1.0f, 1.0f}) {
      glm::vec3 o(0.2f, 0.3f, -0.1f);
      o[axis] = 10 * sign;
      glm::vec3 d(0);
      d[axis] = -sign;
      rays.push_back(rp_ray{{o.x, o.y, o.z}, {d.x, d.y, d.z}, 0, INFINITY});
    }
  return rays;
}

}  // namespace

TEST(GltfFiles, WellFormedFilesLoadWithTheirCounts) {
  REQUIRE_SHARED_DATA();
  struct Expected {
    const char* file;
    size_t instances, meshes, triangles;
  };
  const Expected files[] = {
      {"/tinygltf/Cube/Cube.gltf", 1, 1, 12},
      {"/tinygltf/CubeImageUriSpaces/CubeImageUriSpaces.gltf", 1, 1, 12},
      {"/tinygltf/box01.glb", 1, 1, 12},
      {"/tinygltf/SparseMorphTargets-issue280/singleBlendshapeCube_sparse.glb", 1, 1, 12},
      {"/tinygltf/regression/unassigned-skeleton.gltf", 1, 1, 8},
      {"/tinygltf/regression/zero-sized-bin-chunk-issue-440.glb", 1, 1, 1},
      {"/assimp/BoxTextured-glTF-Embedded/BoxTextured.gltf", 1, 1, 12},
      {"/assimp/cameras/Cameras.gltf", 1, 1, 2},
      {"/assimp/TestNoRootNode/NoScene.gltf", 0, 0, 0},
      {"/assimp/TestNoRootNode/SceneWithoutNodes.gltf", 0, 0, 0},
  };
  Context context;
  for (const Expected& e : files) {
    Scene scene(context);
    const rp_gltf_info info = load(scene, kData + e.file, 0);
    EXPECT_EQ(info.instance_count, e.instances) << e.file;
    EXPECT_EQ(info.mesh_count, e.meshes) << e.file;
    EXPECT_EQ(info.triangle_count, e.triangles) << e.file;
    EXPECT_EQ(info.skipped_primitives, 0u) << e.file;
    EXPECT_EQ(rp_scene_commit(scene), RP_OK);
  }
}

TEST(GltfFiles, UnitCubeFacesByHand) {
  REQUIRE_SHARED_DATA();
  Context context;
  Scene scene(context);
  load(scene, kData + "/tinygltf/Cube/Cube.gltf", 100);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  // The cube spans [-1, 1] on every axis (node 0, so id 100): each face 9 units from the ray origin.
  const std::vector<rp_hit> hits = intersect_batch(scene, axis_rays());
  for (size_t i = 0; i < hits.size(); ++i) {
    const int axis = int(i / 2);
    const float sign = i % 2 ? 1.0f : -1.0f;
    EXPECT_EQ(hits[i].id, 100u) << i;
    EXPECT_EQ(hits[i].part, 0u);
    EXPECT_LT(hits[i].primitive, 12u);
    EXPECT_NEAR(hits[i].distance, 9.0f, 1e-5f) << i;
    EXPECT_NEAR(hits[i].normal[axis], sign, 1e-6f) << i;
    EXPECT_NEAR(hits[i].position[axis], sign, 1e-5f) << i;
  }
  // BoxTextured: a half-unit box under a parent node with a rotation matrix; its node is 1.
  Scene box(context);
  load(box, kData + "/assimp/BoxTextured-glTF-Embedded/BoxTextured.gltf", 7);
  ASSERT_EQ(rp_scene_commit(box), RP_OK);
  for (const rp_hit& hit : intersect_batch(box, axis_rays())) {
    EXPECT_EQ(hit.id, 8u);
    EXPECT_NEAR(hit.distance, 9.5f, 1e-5f);
  }
  // Cameras.gltf: the unit square [0,1]^2 in z = 0, turned by its node's rotation.
  Scene square(context);
  load(square, kData + "/assimp/cameras/Cameras.gltf", 0);
  ASSERT_EQ(rp_scene_commit(square), RP_OK);
  const glm::quat q = glm::normalize(glm::quat(0.92375f, -0.383f, 0.0f, 0.0f));
  const glm::vec3 center = q * glm::vec3(0.5f, 0.5f, 0), normal = q * glm::vec3(0, 0, 1);
  const glm::vec3 from = center + 5.0f * normal;
  const rp_hit hit = intersect_one(square, from, -normal);
  EXPECT_EQ(hit.id, 0u);
  EXPECT_NEAR(hit.distance, 5.0f, 1e-5f);
  EXPECT_NEAR(glm::dot(vec(hit.normal), normal), 1.0f, 1e-5f);
}

TEST(GltfFiles, BrokenFilesGetTheRightErrorAndChangeNothing) {
  REQUIRE_SHARED_DATA();
  Context context;
  Scene scene(context);
  load(scene, kData + "/tinygltf/Cube/Cube.gltf", 100);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const std::vector<rp_hit> before = intersect_batch(scene, axis_rays());
  struct Broken {
    const char* file;
    rp_result expected;
    const char* words;
  };
  const Broken files[] = {
      {"/tinygltf/BoundsChecking/integer-out-of-bounds.gltf", RP_ERROR_PARSE, "byteLength"},
      {"/tinygltf/BoundsChecking/invalid-buffer-index.gltf", RP_ERROR_PARSE, "buffer"},
      {"/tinygltf/BoundsChecking/invalid-buffer-view-index.gltf", RP_ERROR_PARSE, "bufferView"},
      {"/tinygltf/BoundsChecking/invalid-primitive-indices.gltf", RP_ERROR_PARSE, "indices"},
      {"/tinygltf/does-not-exist.gltf", RP_ERROR_IO, "cannot open or read the file"},
  };
  for (const Broken& b : files) {
    load(scene, kData + b.file, 0, b.expected);
    EXPECT_THAT(rp_last_error(), HasSubstr(b.file)) << "the message names the file";
    EXPECT_THAT(rp_last_error(), HasSubstr(b.words));
  }
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const std::vector<rp_hit> after = intersect_batch(scene, axis_rays());
  for (size_t i = 0; i < before.size(); ++i) EXPECT_TRUE(same_hit_bits(before[i], after[i]));
  // The ids the failed loads would have used are still free; the cube's are taken.
  load(scene, kData + "/tinygltf/Cube/Cube.gltf", 0);
  load(scene, kData + "/tinygltf/Cube/Cube.gltf", 100, RP_ERROR_INVALID_OPERATION);
  EXPECT_THAT(rp_last_error(), HasSubstr("node id 100 (0x64) is already used"));
}

namespace {

// A glTF file assembled with tinygltf: one buffer, views appended to it.
class Builder {
 public:
  Builder() {
    model.asset.version = "2.0";
    model.buffers.emplace_back();
  }

  int view(const std::vector<unsigned char>& bytes, int stride = 0) {
    std::vector<unsigned char>& data = model.buffers[0].data;
    while (data.size() % 4) data.push_back(0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = data.size();
    v.byteLength = bytes.size();
    v.byteStride = size_t(stride);
    data.insert(data.end(), bytes.begin(), bytes.end());
    model.bufferViews.push_back(v);
    return int(model.bufferViews.size() - 1);
  }

  int accessor(int view_index, size_t offset, int component, int type, size_t count, bool normalized = false) {
    tinygltf::Accessor a;
    a.bufferView = view_index;
    a.byteOffset = offset;
    a.componentType = component;
    a.type = type;
    a.count = count;
    a.normalized = normalized;
    model.accessors.push_back(a);
    return int(model.accessors.size() - 1);
  }

  template <class T>
  static std::vector<unsigned char> bytes(const std::vector<T>& values) {
    std::vector<unsigned char> out(values.size() * sizeof(T));
    std::memcpy(out.data(), values.data(), out.size());
    return out;
  }

  std::string write(bool binary) {
    std::ostringstream out;
    tinygltf::TinyGLTF writer;
    EXPECT_TRUE(writer.WriteGltfSceneToStream(&model, out, false, binary));
    return out.str();
  }

  tinygltf::Model model;
};

// Positions encoded in one accessor type, and the values a reader decodes from them.
struct Encoded {
  int accessor;
  std::vector<glm::vec3> decoded;
};

Encoded encode_positions(Builder& b, const std::vector<glm::vec3>& p, int component, bool normalized, int stride = 0) {
  Encoded e;
  std::vector<unsigned char> raw;
  auto push = [&](const void* v, size_t n) {
    const unsigned char* c = static_cast<const unsigned char*>(v);
    raw.insert(raw.end(), c, c + n);
  };
  for (const glm::vec3& v : p) {
    const size_t start = raw.size();
    glm::vec3 d;
    for (int k = 0; k < 3; ++k) {
      if (component == TINYGLTF_COMPONENT_TYPE_FLOAT) {
        push(&v[k], 4);
        d[k] = v[k];
      } else if (component == TINYGLTF_COMPONENT_TYPE_SHORT) {
        const int16_t q = int16_t(std::lround(v[k] * 32767.0f));
        push(&q, 2);
        d[k] = normalized ? std::max(q / 32767.0f, -1.0f) : float(q);
      } else if (component == TINYGLTF_COMPONENT_TYPE_BYTE) {
        const int8_t q = int8_t(std::lround(v[k] * 127.0f));
        push(&q, 1);
        d[k] = normalized ? std::max(q / 127.0f, -1.0f) : float(q);
      } else {  // UNSIGNED_BYTE, not normalised: whole units
        const uint8_t q = uint8_t(std::lround(v[k] + 2.0f));
        push(&q, 1);
        d[k] = float(q);
      }
    }
    // With a stride, junk bytes fill each vertex out to it, as interleaved attributes would.
    while (stride && raw.size() - start < size_t(stride)) raw.push_back(0xEE);
    e.decoded.push_back(d);
  }
  const int view_index = b.view(raw, stride);
  e.accessor = b.accessor(view_index, 0, component, TINYGLTF_TYPE_VEC3, p.size(), normalized);
  return e;
}

int encode_indices(Builder& b, const std::vector<uint32_t>& indices, int component) {
  std::vector<unsigned char> raw;
  for (uint32_t i : indices) {
    if (component == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) {
      raw.push_back(uint8_t(i));
    } else if (component == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
      const uint16_t v = uint16_t(i);
      raw.insert(raw.end(), reinterpret_cast<const unsigned char*>(&v), reinterpret_cast<const unsigned char*>(&v) + 2);
    } else {
      raw.insert(raw.end(), reinterpret_cast<const unsigned char*>(&i), reinterpret_cast<const unsigned char*>(&i) + 4);
    }
  }
  return b.accessor(b.view(raw), 0, component, TINYGLTF_TYPE_SCALAR, indices.size());
}

// The world-space triangles of one primitive, expanded as the glTF specification says.
struct FlatPrimitive {
  std::vector<glm::vec3> corners;  // 3 per triangle, local space
};

FlatPrimitive expand(const std::vector<glm::vec3>& v, const std::vector<uint32_t>& indices, int mode) {
  std::vector<uint32_t> order = indices;
  if (order.empty())
    for (uint32_t i = 0; i < v.size(); ++i) order.push_back(i);
  FlatPrimitive f;
  auto tri = [&](uint32_t a, uint32_t b, uint32_t c) { f.corners.insert(f.corners.end(), {v[a], v[b], v[c]}); };
  if (mode == TINYGLTF_MODE_TRIANGLES)
    for (size_t i = 0; i + 2 < order.size(); i += 3) tri(order[i], order[i + 1], order[i + 2]);
  else
    for (size_t i = 0; i + 2 < order.size(); ++i) {
      if (mode == TINYGLTF_MODE_TRIANGLE_FAN)
        tri(order[i + 1], order[i + 2], order[0]);
      else if (i % 2 == 0)
        tri(order[i], order[i + 1], order[i + 2]);
      else
        tri(order[i], order[i + 2], order[i + 1]);
    }
  return f;
}

std::vector<glm::vec3> random_points(std::mt19937_64& rng, size_t n, float extent) {
  std::uniform_real_distribution<float> u(-extent, extent);
  std::vector<glm::vec3> p(n);
  for (glm::vec3& v : p) v = glm::vec3(u(rng), u(rng), u(rng));
  return p;
}

}  // namespace

// A file written here, with every feature at once, picks like the same triangles flattened into
// world space by the test itself and added with rp_scene_add_mesh.
TEST(GltfWritten, MatchesTheFlattenedGeometry) {
  std::mt19937_64 rng(11);
  Builder b;
  std::vector<std::vector<FlatPrimitive>> meshes(2);
  tinygltf::Mesh mesh0, mesh1;
  auto add_primitive = [&](tinygltf::Mesh& mesh, size_t mesh_index, const Encoded& positions,
                           const std::vector<uint32_t>& indices, int index_type, int mode) {
    tinygltf::Primitive p;
    p.attributes["POSITION"] = positions.accessor;
    p.indices = indices.empty() ? -1 : encode_indices(b, indices, index_type);
    p.mode = mode;
    mesh.primitives.push_back(p);
    meshes[mesh_index].push_back(mode <= TINYGLTF_MODE_LINE_STRIP ? FlatPrimitive{}
                                                                  : expand(positions.decoded, indices, mode));
  };
  // Mesh 0, one primitive per accessor kind and mode.
  {
    auto p = random_points(rng, 12, 1.0f);
    std::vector<uint32_t> idx;
    for (uint32_t i = 0; i < 12; ++i) idx.push_back((i * 5) % 12);
    add_primitive(mesh0, 0, encode_positions(b, p, TINYGLTF_COMPONENT_TYPE_FLOAT, false), idx,
                  TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_MODE_TRIANGLES);
    add_primitive(mesh0, 0, encode_positions(b, random_points(rng, 9, 0.9f), TINYGLTF_COMPONENT_TYPE_SHORT, true), {},
                  0, TINYGLTF_MODE_TRIANGLE_STRIP);
    std::vector<uint32_t> fan = {0, 1, 2, 3, 4, 5, 6};
    add_primitive(mesh0, 0, encode_positions(b, random_points(rng, 7, 0.9f), TINYGLTF_COMPONENT_TYPE_BYTE, true), fan,
                  TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_MODE_TRIANGLE_FAN);
    add_primitive(mesh0, 0, encode_positions(b, random_points(rng, 5, 1.0f), TINYGLTF_COMPONENT_TYPE_FLOAT, false), {},
                  0, TINYGLTF_MODE_POINTS);
    std::vector<uint32_t> tri = {0, 1, 2, 3, 4, 5, 2, 3, 0};
    add_primitive(mesh0, 0, encode_positions(b, random_points(rng, 6, 1.0f), TINYGLTF_COMPONENT_TYPE_FLOAT, false, 20),
                  tri, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_MODE_TRIANGLES);
    add_primitive(mesh0, 0,
                  encode_positions(b, random_points(rng, 6, 1.0f), TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, false), {}, 0,
                  TINYGLTF_MODE_TRIANGLES);
    // Sparse: a base of 6 float vertices with vertices 1 and 4 replaced.
    auto base = random_points(rng, 6, 1.0f);
    Encoded sparse = encode_positions(b, base, TINYGLTF_COMPONENT_TYPE_FLOAT, false);
    const std::vector<glm::vec3> replaced = random_points(rng, 2, 1.0f);
    const std::vector<uint16_t> which = {1, 4};
    const int indices_view = b.view(Builder::bytes(which));
    std::vector<float> values;
    for (const glm::vec3& v : replaced) values.insert(values.end(), {v.x, v.y, v.z});
    const int values_view = b.view(Builder::bytes(values));
    tinygltf::Accessor& sa = b.model.accessors[size_t(sparse.accessor)];
    sa.sparse.isSparse = true;
    sa.sparse.count = 2;
    sa.sparse.indices.bufferView = indices_view;
    sa.sparse.indices.byteOffset = 0;
    sa.sparse.indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
    sa.sparse.values.bufferView = values_view;
    sa.sparse.values.byteOffset = 0;
    sparse.decoded[1] = replaced[0];
    sparse.decoded[4] = replaced[1];
    add_primitive(mesh0, 0, sparse, {}, 0, TINYGLTF_MODE_TRIANGLES);
  }
  // Mesh 1: a quad used by many nodes.
  {
    const std::vector<glm::vec3> quad = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
    add_primitive(mesh1, 1, encode_positions(b, quad, TINYGLTF_COMPONENT_TYPE_FLOAT, false), {0, 1, 2, 0, 2, 3},
                  TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_MODE_TRIANGLES);
  }
  b.model.meshes = {mesh0, mesh1};
  b.model.extensionsUsed = {"KHR_mesh_quantization"};
  b.model.extensionsRequired = {"KHR_mesh_quantization"};

  // Nodes: 0 (TRS) -> 1 (matrix) -> 2 (mesh 0); 3 (scale) -> 4..43 (TRS, mesh 1); 44 (mesh 0, at the root).
  std::uniform_real_distribution<double> u(-8, 8), q(-1, 1), s(0.5, 2);
  std::vector<tinygltf::Node> nodes(45);
  nodes[0].translation = {0, 0, -20};
  nodes[0].rotation = {0, 0.38268343236, 0, 0.92387953251};
  nodes[0].scale = {2, 2, 2};
  nodes[0].children = {1};
  const glm::dmat4 m1 = glm::rotate(glm::translate(glm::dmat4(1), glm::dvec3(3, 1, 0)), 0.5, glm::dvec3(1, 0, 0));
  nodes[1].matrix.assign(glm::value_ptr(m1), glm::value_ptr(m1) + 16);
  nodes[1].children = {2};
  nodes[2].mesh = 0;
  nodes[3].scale = {1.5, 1.5, 1.5};
  nodes[3].translation = {0, 0, -25};
  for (int i = 4; i < 44; ++i) {
    nodes[3].children.push_back(i);
    nodes[size_t(i)].mesh = 1;
    nodes[size_t(i)].translation = {u(rng), u(rng), u(rng)};
    const glm::dquat r = glm::normalize(glm::dquat(q(rng) + 1.5, q(rng), q(rng), q(rng)));
    nodes[size_t(i)].rotation = {r.x, r.y, r.z, r.w};
    nodes[size_t(i)].scale = {s(rng), s(rng), s(rng)};
  }
  nodes[44].mesh = 0;
  nodes[44].translation = {-6, -4, -15};
  b.model.nodes = nodes;
  tinygltf::Scene scene_def;
  scene_def.nodes = {0, 3, 44};
  b.model.scenes = {scene_def};
  b.model.defaultScene = 0;

  // The test's own world transforms, composed parent to child.
  auto local = [&](const tinygltf::Node& n) {
    if (!n.matrix.empty()) return glm::dmat4(glm::make_mat4(n.matrix.data()));
    glm::dmat4 m(1);
    if (!n.translation.empty()) m = glm::translate(m, glm::dvec3(n.translation[0], n.translation[1], n.translation[2]));
    if (!n.rotation.empty())
      m = m * glm::mat4_cast(glm::dquat(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]));
    if (!n.scale.empty()) m = glm::scale(m, glm::dvec3(n.scale[0], n.scale[1], n.scale[2]));
    return m;
  };
  std::vector<glm::dmat4> world(nodes.size());
  world[0] = local(nodes[0]);
  world[1] = world[0] * local(nodes[1]);
  world[2] = world[1] * local(nodes[2]);
  world[3] = local(nodes[3]);
  for (int i = 4; i < 44; ++i) world[size_t(i)] = world[3] * local(nodes[size_t(i)]);
  world[44] = local(nodes[44]);

  Context context;
  for (bool binary : {false, true}) {
    const std::string file = b.write(binary);
    Scene gltf(context), flat(context);
    rp_gltf_desc desc = {1000, RP_GLTF_SKIP_POINTS_LINES, nullptr, nullptr, nullptr, nullptr, 0, 0};
    rp_gltf_info info;
    ASSERT_EQ(rp_scene_add_gltf_memory(gltf, file.data(), file.size(), nullptr, &desc, &info), RP_OK)
        << rp_last_error();
    size_t triangles = 0;
    for (const auto& mesh : meshes)
      for (const FlatPrimitive& p : mesh) triangles += p.corners.size() / 3;
    EXPECT_EQ(info.instance_count, 42u);
    EXPECT_EQ(info.mesh_count, 2u);
    EXPECT_EQ(info.triangle_count, triangles);
    EXPECT_EQ(info.skipped_primitives, 1u);
    for (size_t node = 0; node < nodes.size(); ++node) {
      if (nodes[node].mesh < 0) continue;
      const auto& prims = meshes[size_t(nodes[node].mesh)];
      for (size_t p = 0; p < prims.size(); ++p) {
        if (prims[p].corners.empty()) continue;
        std::vector<float> vertices;
        std::vector<uint32_t> indices;
        for (const glm::vec3& c : prims[p].corners) {
          const glm::dvec4 w = world[node] * glm::dvec4(glm::dvec3(c), 1.0);
          vertices.insert(vertices.end(), {float(w.x), float(w.y), float(w.z)});
          indices.push_back(uint32_t(indices.size()));
        }
        const rp_mesh m = {vertices.data(), vertices.size() / 3, 0, indices.data(), indices.size() / 3, node * 100 + p, nullptr, 0};
        ASSERT_EQ(rp_scene_add_mesh(flat, &m), RP_OK);
      }
    }
    ASSERT_EQ(rp_scene_commit(gltf), RP_OK);
    ASSERT_EQ(rp_scene_commit(flat), RP_OK);

    const rp_camera camera = look_at_camera({0, 0, 0}, {0, 0, -20}, 1280, 720);
    std::uniform_real_distribution<float> px(0, 1280), py(0, 720);
    std::vector<float> xy;
    for (int i = 0; i < 40000; ++i) xy.insert(xy.end(), {px(rng), py(rng)});
    std::vector<rp_hit> a(20000), c(20000);
    ASSERT_EQ(rp_pick(gltf, &camera, xy.data(), a.size(), a.data(), nullptr), RP_OK);
    ASSERT_EQ(rp_pick(flat, &camera, xy.data(), c.size(), c.data(), nullptr), RP_OK);
    size_t hits = 0, agree = 0, ties = 0;
    std::set<rp_id> seen;
    for (size_t i = 0; i < a.size(); ++i) {
      hits += c[i].id != RP_INVALID_ID;
      if (a[i].id == RP_INVALID_ID && c[i].id == RP_INVALID_ID) {
        ++agree;
        continue;
      }
      if (a[i].id != RP_INVALID_ID && c[i].id != RP_INVALID_ID && (a[i].id - 1000) * 100 + a[i].part == c[i].id &&
          a[i].primitive == c[i].primitive) {
        ++agree;
        seen.insert(c[i].id);
        EXPECT_NEAR(a[i].distance, c[i].distance, 1e-4f * (1 + c[i].distance));
        EXPECT_NEAR(std::fabs(glm::dot(vec(a[i].normal), vec(c[i].normal))), 1.0f, 1e-3f);
        // The same vertex order as the specification's: the barycentrics agree too.
        EXPECT_NEAR(a[i].uv[0], c[i].uv[0], 1e-3f) << "node/primitive " << c[i].id;
        EXPECT_NEAR(a[i].uv[1], c[i].uv[1], 1e-3f) << "node/primitive " << c[i].id;
        continue;
      }
      ++ties;  // an edge graze or a near-tie, where the two float forms round differently
    }
    std::printf("[ gltf       ] %s: %zu clicks, %zu hits, %zu agree, %zu grazes; %zu node/primitive pairs hit\n",
                binary ? "glb" : "gltf", a.size(), hits, agree, ties, seen.size());
    EXPECT_LE(ties, a.size() / 1000);
    EXPECT_GT(hits, a.size() / 10);
    EXPECT_GE(seen.size(), 20u) << "most primitives and nodes should be seen";
  }
}

// Points and lines in a written file (modes 0 to 3, indexed or not, two nodes, one of them scaled
// unevenly) pick as the same points and lines added in world space with rp_scene_add_points and
// rp_scene_add_lines; RP_GLTF_SKIP_POINTS_LINES leaves them out as before.
TEST(GltfWritten, PointsAndLinesPickAsAdded) {
  std::mt19937_64 rng(29);
  Builder b;
  tinygltf::Mesh mesh;
  struct Wire {
    int mode;
    std::vector<glm::vec3> positions;
    std::vector<uint32_t> indices;  // empty: in order
  };
  std::vector<Wire> wires = {
      {TINYGLTF_MODE_POINTS, random_points(rng, 40, 2.0f), {}},
      {TINYGLTF_MODE_LINE, random_points(rng, 10, 2.0f), {0, 3, 5, 1, 9, 2, 4, 8}},
      {TINYGLTF_MODE_LINE_LOOP, random_points(rng, 6, 2.0f), {}},
      {TINYGLTF_MODE_LINE_STRIP, random_points(rng, 8, 2.0f), {7, 6, 0, 1, 2}},
  };
  wires[0].indices = {3, 1, 4, 1, 5, 9, 2, 6, 5, 3, 5, 8, 9, 7, 9, 3, 2, 3, 8, 4};  // points by index, some twice
  for (const Wire& w : wires) {
    tinygltf::Primitive p;
    p.attributes["POSITION"] = encode_positions(b, w.positions, TINYGLTF_COMPONENT_TYPE_FLOAT, false).accessor;
    p.indices = w.indices.empty() ? -1 : encode_indices(b, w.indices, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
    p.mode = w.mode;
    mesh.primitives.push_back(p);
  }
  b.model.meshes = {mesh};
  std::vector<tinygltf::Node> nodes(2);
  nodes[0].mesh = 0;
  nodes[0].translation = {0, 0, -12};
  nodes[1].mesh = 0;
  nodes[1].translation = {3, -1, -16};
  nodes[1].rotation = {0, 0.38268343236, 0, 0.92387953251};
  nodes[1].scale = {2.5, 0.5, 1};
  b.model.nodes = nodes;
  tinygltf::Scene scene_def;
  scene_def.nodes = {0, 1};
  b.model.scenes = {scene_def};
  b.model.defaultScene = 0;
  const std::string file = b.write(true);

  Context context;
  Scene gltf(context), flat(context), skipped(context);
  rp_gltf_desc desc = {100, 0, nullptr, nullptr, nullptr, nullptr, 2.5f, 0.01f};
  rp_gltf_info info;
  ASSERT_EQ(rp_scene_add_gltf_memory(gltf, file.data(), file.size(), nullptr, &desc, &info), RP_OK) << rp_last_error();
  EXPECT_EQ(info.skipped_primitives, 0u);
  EXPECT_EQ(info.point_count, 20u);
  EXPECT_EQ(info.segment_count, 4u + 6u + 4u);
  desc.flags = RP_GLTF_SKIP_POINTS_LINES;
  ASSERT_EQ(rp_scene_add_gltf_memory(skipped, file.data(), file.size(), nullptr, &desc, &info), RP_OK);
  EXPECT_EQ(info.skipped_primitives, 4u);
  EXPECT_EQ(info.point_count + info.segment_count, 0u);
  // The same in world space: object id 1000 * node + 10 * primitive.
  const glm::dmat4 world[2] = {
      glm::translate(glm::dmat4(1), glm::dvec3(0, 0, -12)),
      glm::scale(glm::translate(glm::dmat4(1), glm::dvec3(3, -1, -16)) *
                     glm::mat4_cast(glm::dquat(0.92387953251, 0, 0.38268343236, 0)),
                 glm::dvec3(2.5, 0.5, 1))};
  for (int node = 0; node < 2; ++node)
    for (size_t p = 0; p < wires.size(); ++p) {
      const Wire& w = wires[p];
      std::vector<glm::vec3> placed;
      for (const glm::vec3& v : w.positions) placed.push_back(glm::vec3(world[node] * glm::dvec4(v, 1)));
      std::vector<uint32_t> order = w.indices;
      if (order.empty())
        for (uint32_t i = 0; i < w.positions.size(); ++i) order.push_back(i);
      const rp_id id = rp_id(1000 * node + 10 * p);
      if (w.mode == TINYGLTF_MODE_POINTS) {
        std::vector<glm::vec3> points;
        for (uint32_t i : order) points.push_back(placed[i]);
        const rp_points add = {&points[0].x, points.size(), 0, 2.5f, 0.01f, id};
        ASSERT_EQ(rp_scene_add_points(flat, &add), RP_OK) << rp_last_error();
        continue;
      }
      if (w.mode == TINYGLTF_MODE_LINE_LOOP) order.push_back(order[0]);
      const rp_lines add = {&placed[0].x, placed.size(), 0, order.data(), order.size(),
                            w.mode == TINYGLTF_MODE_LINE ? 0u : 1u, 2.5f, 0.01f, id};
      ASSERT_EQ(rp_scene_add_lines(flat, &add), RP_OK) << rp_last_error();
    }
  ASSERT_EQ(rp_scene_commit(gltf), RP_OK);
  ASSERT_EQ(rp_scene_commit(flat), RP_OK);
  ASSERT_EQ(rp_scene_commit(skipped), RP_OK);
  const rp_camera camera = look_at_camera({1, 2, 4}, {1, -1, -14}, 320, 240);
  std::vector<float> xy;
  for (int j = 0; j < 240; ++j)
    for (int i = 0; i < 320; ++i) xy.insert(xy.end(), {i + 0.5f, j + 0.5f});
  const std::vector<rp_hit> a = pick_batch(gltf, camera, xy), f = pick_batch(flat, camera, xy);
  size_t hits = 0, by_mode[4] = {0, 0, 0, 0};
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].id == RP_INVALID_ID, f[i].id == RP_INVALID_ID) << "click " << i;
    if (f[i].id == RP_INVALID_ID) continue;
    ++hits;
    const rp_id node = f[i].id / 1000, part = (f[i].id % 1000) / 10;
    EXPECT_EQ(a[i].id, 100 + node) << "click " << i;
    EXPECT_EQ(a[i].part, part) << "click " << i;
    EXPECT_EQ(a[i].primitive, f[i].primitive) << "click " << i;
    EXPECT_NEAR(a[i].distance, f[i].distance, 1e-4f * f[i].distance);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[i].position[k], f[i].position[k], 1e-4f);
    ++by_mode[part];
  }
  for (int mode = 0; mode < 4; ++mode) EXPECT_GT(by_mode[mode], 50u) << "mode " << mode;
  EXPECT_GT(hits, 1500u);
  for (const rp_hit& hit : pick_batch(skipped, camera, xy)) ASSERT_EQ(hit.id, RP_INVALID_ID);
}

namespace {

// A minimal valid file: one triangle, one node; `edit` spoils it.
std::string triangle_file(const std::function<void(tinygltf::Model&)>& edit, bool binary = false) {
  Builder b;
  const std::vector<glm::vec3> p = {{-1, -1, -5}, {1, -1, -5}, {0, 1, -5}};
  const Encoded e = encode_positions(b, p, TINYGLTF_COMPONENT_TYPE_FLOAT, false);
  tinygltf::Primitive prim;
  prim.attributes["POSITION"] = e.accessor;
  prim.indices = encode_indices(b, {0, 1, 2}, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  tinygltf::Mesh mesh;
  mesh.primitives = {prim};
  b.model.meshes = {mesh};
  tinygltf::Node node;
  node.mesh = 0;
  tinygltf::Node spare;  // nodes without a mesh, for the graph cases (named: an empty one is written as null)
  spare.name = "spare";
  b.model.nodes = {node, spare, spare};
  tinygltf::Scene scene;
  scene.nodes = {0};
  b.model.scenes = {scene};
  b.model.defaultScene = 0;
  edit(b.model);
  return b.write(binary);
}

}  // namespace

TEST(GltfWritten, BadFilesGetClearErrorsAndChangeNothing) {
  Context context;
  Scene scene(context);
  const std::string good = triangle_file([](tinygltf::Model&) {});
  rp_gltf_desc desc = {50, 0, nullptr, nullptr, nullptr, nullptr, 0, 0};
  ASSERT_EQ(rp_scene_add_gltf_memory(scene, good.data(), good.size(), nullptr, &desc, nullptr), RP_OK)
      << rp_last_error();
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_hit before = intersect_one(scene, {0, 0, 0}, {0, 0, -1});
  ASSERT_EQ(before.id, 50u);

  struct Bad {
    const char* name;
    std::string file;
    rp_result expected;
    const char* words;
  };
  std::string truncated = triangle_file([](tinygltf::Model&) {}, true);
  truncated.resize(truncated.size() / 2);
  // The BIN chunk's length counts 8 bytes that are not there, the file's own length agreeing.
  std::string short_bin = triangle_file([](tinygltf::Model&) {}, true);
  short_bin.resize(short_bin.size() - 8);
  const uint32_t short_length = uint32_t(short_bin.size());
  std::memcpy(&short_bin[8], &short_length, 4);
  const Bad cases[] = {
      {"malformed JSON", "{ \"asset\": { \"version\": ", RP_ERROR_PARSE, "glTF in memory"},
      {"truncated .glb", truncated, RP_ERROR_PARSE, "glTF in memory"},
      {"BIN chunk past the end", short_bin, RP_ERROR_PARSE, "BIN chunk claims"},
      {"cycle", triangle_file([](tinygltf::Model& m) {
         m.nodes[1].children = {2};
         m.nodes[2].children = {1};
       }),
       RP_ERROR_PARSE, "cycle"},
      {"two parents", triangle_file([](tinygltf::Model& m) {
         m.nodes[1].children = {0};
         m.nodes[2].children = {0};
       }),
       RP_ERROR_PARSE, "two parents"},
      {"index out of range", triangle_file([](tinygltf::Model& m) {
         std::vector<unsigned char>& data = m.buffers[0].data;
         const size_t at = m.bufferViews[size_t(m.accessors[1].bufferView)].byteOffset;
         data[at + 2] = 99;  // the second index becomes 99
       }),
       RP_ERROR_PARSE, "index 1 is 99 but POSITION has 3 vertices"},
      {"accessor past its view", triangle_file([](tinygltf::Model& m) { m.accessors[0].count = 1000; }), RP_ERROR_PARSE,
       "accessor 0"},
      {"count beyond 32 bits", triangle_file([](tinygltf::Model& m) {
         m.accessors[0].bufferView = -1;  // all zeros, so no buffer bounds the count
         m.accessors[0].count = size_t(1) << 40;
       }),
       RP_ERROR_PARSE, "count 1099511627776 exceeds"},
      {"GPU instancing required", triangle_file([](tinygltf::Model& m) {
         m.extensionsUsed = {"EXT_mesh_gpu_instancing"};
         m.extensionsRequired = {"EXT_mesh_gpu_instancing"};
       }),
       RP_ERROR_UNSUPPORTED, "EXT_mesh_gpu_instancing"},
      {"node beyond Embree's range", triangle_file([](tinygltf::Model& m) {
         m.nodes[0].translation = {5e18, 0, 0};
       }),
       RP_ERROR_INVALID_ARGUMENT, "node id 0 (0x0) under its transform reaches 5e+18 on axis 0"},
      {"vertex beyond Embree's range", triangle_file([](tinygltf::Model& m) {
         std::vector<unsigned char>& data = m.buffers[0].data;
         const size_t at = m.bufferViews[size_t(m.accessors[0].bufferView)].byteOffset;
         const float far = -3e18f;
         std::memcpy(&data[at], &far, sizeof far);  // vertex 0's x
       }),
       RP_ERROR_INVALID_ARGUMENT, "mesh 0 primitive 0: POSITION[0] reaches -3e+18 on axis 0"},
      {"missing external buffer", triangle_file([](tinygltf::Model& m) { m.buffers[0].uri = "no-such-file.bin"; }),
       RP_ERROR_IO, "no-such-file.bin"},
  };
  for (const Bad& bad : cases) {
    std::string file = bad.file;
    if (std::string(bad.name) == "missing external buffer") {
      // Written with an external buffer name but no data: the loader must look for the file.
      const size_t at = file.find("\"uri\":\"data:");
      if (at != std::string::npos) {
        const size_t end = file.find('"', at + 7);
        file = file.substr(0, at) + "\"uri\":\"no-such-file.bin\"" + file.substr(end + 1);
      }
    }
    desc.base_id = 0;
    rp_gltf_info info = {7, 7, 7, 7, 7, 7, 7, 7};
    EXPECT_EQ(rp_scene_add_gltf_memory(scene, file.data(), file.size(), "/nonexistent-dir", &desc, &info), bad.expected)
        << bad.name << ": " << rp_last_error();
    EXPECT_THAT(rp_last_error(), HasSubstr(bad.words)) << bad.name;
    EXPECT_EQ(info.instance_count, 7u) << "info is written only on success";
  }
  desc.flags = 8;
  EXPECT_EQ(rp_scene_add_gltf_memory(scene, good.data(), good.size(), nullptr, &desc, nullptr),
            RP_ERROR_INVALID_ARGUMENT);
  EXPECT_THAT(rp_last_error(), HasSubstr("desc->flags is 8; only RP_GLTF_CHILDREN_FOLLOW (1), RP_GLTF_COLLIDERS (2) "
                                         "and RP_GLTF_SKIP_POINTS_LINES (4) are defined"));
  desc.flags = 0;
  desc.pixel_radius = -2;
  EXPECT_EQ(rp_scene_add_gltf_memory(scene, good.data(), good.size(), nullptr, &desc, nullptr),
            RP_ERROR_INVALID_ARGUMENT);
  EXPECT_THAT(rp_last_error(), HasSubstr("desc->pixel_radius is -2; it must be in [0, 64]"));
  desc.pixel_radius = 0;
  desc.world_radius = INFINITY;
  EXPECT_EQ(rp_scene_add_gltf_memory(scene, good.data(), good.size(), nullptr, &desc, nullptr),
            RP_ERROR_INVALID_ARGUMENT);
  EXPECT_THAT(rp_last_error(), HasSubstr("desc->world_radius is inf"));
  desc.world_radius = 0;
  const float projective[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0.5f, 0, 0, 0, 1};
  desc.root_transform = projective;
  EXPECT_EQ(rp_scene_add_gltf_memory(scene, good.data(), good.size(), nullptr, &desc, nullptr),
            RP_ERROR_INVALID_ARGUMENT);
  EXPECT_THAT(rp_last_error(), HasSubstr("desc->root_transform"));
  desc.root_transform = nullptr;
  EXPECT_EQ(rp_scene_add_gltf(scene, nullptr, nullptr, nullptr), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(rp_scene_add_gltf_memory(scene, nullptr, 10, nullptr, nullptr, nullptr), RP_ERROR_INVALID_ARGUMENT);
  desc = rp_gltf_desc{RP_INVALID_ID, 0, nullptr, nullptr, nullptr, nullptr, 0, 0};  // node 0 would get RP_INVALID_ID
  EXPECT_EQ(rp_scene_add_gltf_memory(scene, good.data(), good.size(), nullptr, &desc, nullptr),
            RP_ERROR_INVALID_OPERATION);

  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_TRUE(same_hit_bits(before, intersect_one(scene, {0, 0, 0}, {0, 0, -1})));
  // Nodes of glTF files move, hide and go away like instances.
  const glm::mat4 moved = glm::translate(glm::mat4(1), glm::vec3(0, 0, -3));
  ASSERT_EQ(rp_scene_set_transform(scene, 50, glm::value_ptr(moved)), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_FLOAT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}).distance, 8.0f);
  ASSERT_EQ(rp_scene_set_enabled(scene, 50, 0), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}).id, RP_INVALID_ID);
  ASSERT_EQ(rp_scene_remove(scene, 50), RP_OK);
  ASSERT_EQ(rp_scene_add_gltf_memory(scene, good.data(), good.size(), nullptr, &desc, nullptr),
            RP_ERROR_INVALID_OPERATION);
  desc.base_id = 50;
  ASSERT_EQ(rp_scene_add_gltf_memory(scene, good.data(), good.size(), nullptr, &desc, nullptr), RP_OK);
}

namespace {

// The triangle file's JSON, edited as JSON: for the schema violations tinygltf itself would
// never write.
std::string edited_json(const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json file = nlohmann::json::parse(triangle_file([](tinygltf::Model&) {}));
  edit(file);
  return file.dump();
}

}  // namespace

// glTF that is wrong in ways tinygltf tolerates, or that is hostile: each gets the right code and
// a message naming the property, and the scene stays as it was.
TEST(GltfWritten, SchemaViolationsAndHostileFilesAreRefused) {
  using nlohmann::json;
  Context context;
  Scene scene(context);
  const std::string good = triangle_file([](tinygltf::Model&) {});
  rp_gltf_desc desc = {50, 0, nullptr, nullptr, nullptr, nullptr, 0, 0};
  ASSERT_EQ(rp_scene_add_gltf_memory(scene, good.data(), good.size(), nullptr, &desc, nullptr), RP_OK)
      << rp_last_error();
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_hit before = intersect_one(scene, {0, 0, 0}, {0, 0, -1});
  ASSERT_EQ(before.id, 50u);

  std::string deep = "[";
  for (int i = 0; i < 3000; ++i) deep += "[";
  for (int i = 0; i < 3001; ++i) deep += "]";
  json chain_nodes = json::array();  // 420 nodes in a chain, each scaled 0.9: 0.9^420 = 6e-20
  for (int i = 0; i < 420; ++i) {
    json node = {{"scale", {0.9, 0.9, 0.9}}};
    if (i + 1 < 420)
      node["children"] = {i + 1};
    else
      node["mesh"] = 0;
    chain_nodes.push_back(node);
  }
  struct Bad {
    const char* name;
    std::string file;
    rp_result expected;
    const char* words;
  };
  const Bad cases[] = {
      {"primitives as an object", edited_json([](json& j) { j["meshes"][0]["primitives"] = json::object(); }),
       RP_ERROR_PARSE, "meshes[0].primitives is an object; it must be an array"},
      {"no primitives", edited_json([](json& j) { j["meshes"][0]["primitives"] = json::array(); }), RP_ERROR_PARSE,
       "meshes[0].primitives has 0 items; it needs at least 1"},
      {"attributes missing", edited_json([](json& j) { j["meshes"][0]["primitives"][0].erase("attributes"); }),
       RP_ERROR_PARSE, "meshes[0].primitives[0].attributes is missing; it is required"},
      {"negative bufferView", edited_json([](json& j) { j["accessors"][0]["bufferView"] = -5; }), RP_ERROR_PARSE,
       "accessors[0].bufferView is -5; it must be an integer >= 0"},
      {"negative byteOffset", edited_json([](json& j) { j["accessors"][1]["byteOffset"] = -4; }), RP_ERROR_PARSE,
       "accessors[1].byteOffset is -4"},
      {"negative indices", edited_json([](json& j) { j["meshes"][0]["primitives"][0]["indices"] = -1; }),
       RP_ERROR_PARSE, "meshes[0].primitives[0].indices is -1"},
      {"negative mesh", edited_json([](json& j) { j["nodes"][0]["mesh"] = -2; }), RP_ERROR_PARSE,
       "nodes[0].mesh is -2"},
      {"negative scene", edited_json([](json& j) { j["scene"] = -1; }), RP_ERROR_PARSE, "scene is -1"},
      {"fractional count", edited_json([](json& j) { j["accessors"][0]["count"] = 2.5; }), RP_ERROR_PARSE,
       "accessors[0].count is 2.5; it must be an integer"},
      {"count as a string", edited_json([](json& j) { j["accessors"][0]["count"] = "3"; }), RP_ERROR_PARSE,
       "accessors[0].count is a string; it must be an integer"},
      {"unknown componentType", edited_json([](json& j) { j["accessors"][0]["componentType"] = 5124; }), RP_ERROR_PARSE,
       "accessors[0].componentType is 5124; it must be one of 5120, 5121, 5122, 5123, 5125, 5126"},
      {"unknown accessor type", edited_json([](json& j) { j["accessors"][0]["type"] = "VEC5"; }), RP_ERROR_PARSE,
       "accessors[0].type is a string; it must be SCALAR, VEC2"},
      {"bad mode", edited_json([](json& j) { j["meshes"][0]["primitives"][0]["mode"] = 9; }), RP_ERROR_PARSE,
       "meshes[0].primitives[0].mode is 9; it must be from 0 to 6"},
      {"byteStride not a multiple of 4", edited_json([](json& j) { j["bufferViews"][0]["byteStride"] = 13; }),
       RP_ERROR_PARSE, "bufferViews[0].byteStride is 13; it must be a multiple of 4"},
      {"buffer without byteLength", edited_json([](json& j) { j["buffers"][0].erase("byteLength"); }), RP_ERROR_PARSE,
       "buffers[0].byteLength is missing; it is required"},
      {"matrix of 15 values", edited_json([](json& j) { j["nodes"][0]["matrix"] = std::vector<double>(15, 0.0); }),
       RP_ERROR_PARSE, "nodes[0].matrix has 15 values; it must have 16"},
      {"children not integers", edited_json([](json& j) { j["nodes"][1]["children"] = {"two"}; }), RP_ERROR_PARSE,
       "nodes[1].children[0] is a string; it must be an integer >= 0"},
      {"no asset", edited_json([](json& j) { j.erase("asset"); }), RP_ERROR_PARSE, "asset is missing"},
      {"projective matrix",
       edited_json([](json& j) { j["nodes"][0]["matrix"] = {1, 0, 0, 0.5, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }),
       RP_ERROR_PARSE, "node 0.matrix has last row 0.5 0 0 1; glTF node matrices are affine"},
      {"matrix with a zero last row",
       edited_json([](json& j) { j["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0}; }),
       RP_ERROR_PARSE, "last row 0 0 0 0"},
      {"JSON nested 3000 deep", edited_json([&](json& j) { j["nodes"][0]["extras"] = "DEEP"; }), RP_ERROR_PARSE,
       "nests arrays and objects deeper than 128 levels"},
      {"2e9 indices over a 6-byte view", edited_json([](json& j) { j["accessors"][1]["count"] = 2000000000; }),
       RP_ERROR_PARSE, "2000000000 elements need 4000000000 bytes but bufferView 1 has"},
      {"zeros without a view", edited_json([](json& j) {
         j["accessors"][0].erase("bufferView");
         j["accessors"][0]["count"] = 100000000;
       }),
       RP_ERROR_PARSE, "count 100000000 without a bufferView exceeds 16777216"},
      {"instancing required, data unreadable without it", edited_json([](json& j) {
         j["extensionsUsed"] = {"EXT_mesh_gpu_instancing"};
         j["extensionsRequired"] = {"EXT_mesh_gpu_instancing"};
         j["buffers"][0]["byteLength"] = 999999;  // what tinygltf would fail on first
         j["accessors"][0]["bufferView"] = 99;
       }),
       RP_ERROR_UNSUPPORTED, "requires extension EXT_mesh_gpu_instancing, which raypick does not implement"},
      {"an unknown extension required, before any schema check", edited_json([](json& j) {
         j["extensionsRequired"] = {"EXT_nobody_implements_this"};
         j["meshes"][0]["primitives"] = json::object();
       }),
       RP_ERROR_UNSUPPORTED, "EXT_nobody_implements_this"},
      {"buffer uri of a directory", edited_json([](json& j) { j["buffers"][0]["uri"] = "."; }), RP_ERROR_IO,
       "cannot read"},
      {"scaled 1e-20 along one axis", edited_json([](json& j) {
         j["nodes"][0]["scale"] = {1.0, 1e-20, 1.0};
       }),
       RP_ERROR_INVALID_ARGUMENT, "node id 1000 (0x3e8) under its transform shrinks space so much"},
      {"a chain of 420 nodes scaled 0.9", edited_json([&](json& j) {
         j["nodes"] = chain_nodes;
         j["scenes"][0]["nodes"] = {0};
       }),
       RP_ERROR_INVALID_ARGUMENT, "shrinks space so much"},
  };
  desc.base_id = 1000;
  for (const Bad& bad : cases) {
    std::string file = bad.file;
    const size_t deep_at = file.find("\"DEEP\"");
    if (deep_at != std::string::npos) file = file.substr(0, deep_at) + deep + file.substr(deep_at + 6);
    rp_gltf_info info = {7, 7, 7, 7, 7, 7, 7, 7};
    const auto start = std::chrono::steady_clock::now();
    EXPECT_EQ(rp_scene_add_gltf_memory(scene, file.data(), file.size(), ".", &desc, &info), bad.expected)
        << bad.name << ": " << rp_last_error();
    EXPECT_THAT(rp_last_error(), HasSubstr(bad.words)) << bad.name;
    EXPECT_EQ(info.instance_count, 7u) << "info is written only on success";
    // Refused from what the file says, not after allocating what it claims (that took 15 GB).
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0) << bad.name;
  }
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_TRUE(same_hit_bits(before, intersect_one(scene, {0, 0, 0}, {0, 0, -1})));
}

// A load on a thread with a small stack, as engines load assets: deep JSON is refused before any
// recursive walk could overflow it.
TEST(GltfWritten, DeepJsonOnASmallStackIsRefused) {
  Context context;
  Scene scene(context);
  std::string file = edited_json([](nlohmann::json& j) { j["nodes"][0]["extras"] = "DEEP"; });
  std::string deep;
  for (int i = 0; i < 3000; ++i) deep += "{\"a\":";
  deep += "1";
  for (int i = 0; i < 3000; ++i) deep += "}";
  const size_t at = file.find("\"DEEP\"");
  file = file.substr(0, at) + deep + file.substr(at + 6);
  rp_result result = RP_OK;
  std::string message;
  pthread_attr_t attributes;
  pthread_attr_init(&attributes);
  pthread_attr_setstacksize(&attributes, 1 << 20);
  struct Job {
    rp_scene scene;
    const std::string* file;
    rp_result* result;
    std::string* message;
  } job{scene, &file, &result, &message};
  pthread_t thread;
  ASSERT_EQ(pthread_create(
                &thread, &attributes,
                [](void* argument) -> void* {
                  Job& j = *static_cast<Job*>(argument);
                  *j.result =
                      rp_scene_add_gltf_memory(j.scene, j.file->data(), j.file->size(), nullptr, nullptr, nullptr);
                  *j.message = rp_last_error();
                  return nullptr;
                },
                &job),
            0);
  pthread_join(thread, nullptr);
  pthread_attr_destroy(&attributes);
  EXPECT_EQ(result, RP_ERROR_PARSE);
  EXPECT_THAT(message, HasSubstr("deeper than 128 levels"));
}

// What the real files in ../shared test, on files written here, so that a clone without ../shared
// tests it too: images and textures (never read, even when missing or named with spaces), morph
// targets, a skin whose skeleton is no scene root, cameras, a .glb with its buffer in the BIN chunk, files
// without scenes or with an empty scene, the BoundsChecking cases and a missing file.
TEST(GltfWritten, CoversWhatTheSharedFilesTest) {
  using nlohmann::json;
  Context context;
  struct Loads {
    const char* name;
    std::string file;
    size_t instances, triangles;
  };
  auto with_triangle_json = [](const std::function<void(json&)>& edit) { return edited_json(edit); };
  const Loads loads[] = {
      {"images and textures", with_triangle_json([](json& j) {
         j["images"] = {{{"uri", "no such image.png"}}, {{"uri", "2x2 image has spaces.png"}}};
         j["samplers"] = {json::object()};
         j["textures"] = {{{"source", 0}, {"sampler", 0}}, {{"source", 1}}};
         j["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
         j["meshes"][0]["primitives"][0]["material"] = 0;
       }),
       1, 1},
      {"morph targets", with_triangle_json([](json& j) {
         j["meshes"][0]["primitives"][0]["targets"] = {{{"POSITION", 0}}};
         j["meshes"][0]["weights"] = {0.5};
       }),
       1, 1},
      {"a skin whose skeleton is no root", with_triangle_json([](json& j) {
         j["skins"] = {{{"joints", {1}}, {"skeleton", 2}}};
         j["nodes"][0]["skin"] = 0;
       }),
       1, 1},
      {"cameras", with_triangle_json([](json& j) {
         j["cameras"] = {{{"type", "perspective"}, {"perspective", {{"yfov", 1.0}, {"znear", 0.1}}}}};
         j["nodes"][1]["camera"] = 0;
         j["scenes"][0]["nodes"] = {0, 1};
       }),
       1, 1},
      {"a .glb whose buffer is its BIN chunk", triangle_file([](tinygltf::Model&) {}, true), 1, 1},
      {"no scenes", with_triangle_json([](json& j) {
         j.erase("scenes");
         j.erase("scene");
       }),
       0, 0},
      {"a scene without nodes", with_triangle_json([](json& j) { j["scenes"][0].erase("nodes"); }), 0, 0},
  };
  for (const Loads& l : loads) {
    Scene scene(context);
    rp_gltf_desc desc = {0, 0, nullptr, nullptr, nullptr, nullptr, 0, 0};
    rp_gltf_info info = {};
    ASSERT_EQ(rp_scene_add_gltf_memory(scene, l.file.data(), l.file.size(), "/nonexistent-dir", &desc, &info), RP_OK)
        << l.name << ": " << rp_last_error();
    EXPECT_EQ(info.instance_count, l.instances) << l.name;
    EXPECT_EQ(info.triangle_count, l.triangles) << l.name;
    ASSERT_EQ(rp_scene_commit(scene), RP_OK);
    EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}).id, l.instances ? 0u : RP_INVALID_ID) << l.name;
  }

  Scene scene(context);
  const std::string good = triangle_file([](tinygltf::Model&) {});
  rp_gltf_desc desc = {50, 0, nullptr, nullptr, nullptr, nullptr, 0, 0};
  ASSERT_EQ(rp_scene_add_gltf_memory(scene, good.data(), good.size(), nullptr, &desc, nullptr), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_hit before = intersect_one(scene, {0, 0, 0}, {0, 0, -1});
  struct Broken {
    const char* name;
    std::string file;
    rp_result expected;
    const char* words;
  };
  const Broken broken[] = {
      {"a buffer view past its buffer (integer-out-of-bounds)",
       with_triangle_json([](json& j) { j["bufferViews"][0]["byteLength"] = 4000000000u; }), RP_ERROR_PARSE,
       "bufferView 0 (bytes 0 + 4000000000) runs past the end of buffer 0"},
      {"an invalid buffer index", with_triangle_json([](json& j) { j["bufferViews"][0]["buffer"] = 7; }),
       RP_ERROR_PARSE, "buffer"},
      {"an invalid buffer view index", with_triangle_json([](json& j) { j["accessors"][0]["bufferView"] = 9; }),
       RP_ERROR_PARSE, "bufferView"},
      {"invalid primitive indices",
       with_triangle_json([](json& j) { j["meshes"][0]["primitives"][0]["indices"] = 12; }), RP_ERROR_PARSE, "indices"},
  };
  desc.base_id = 500;
  for (const Broken& b : broken) {
    EXPECT_EQ(rp_scene_add_gltf_memory(scene, b.file.data(), b.file.size(), nullptr, &desc, nullptr), b.expected)
        << b.name << ": " << rp_last_error();
    EXPECT_THAT(rp_last_error(), HasSubstr(b.words)) << b.name;
    EXPECT_THAT(rp_last_error(), HasSubstr("glTF in memory")) << "the message names the source";
  }
  EXPECT_EQ(rp_scene_add_gltf(scene, "/nonexistent-dir/does-not-exist.gltf", &desc, nullptr), RP_ERROR_IO);
  EXPECT_THAT(rp_last_error(), HasSubstr("/nonexistent-dir/does-not-exist.gltf: cannot open or read the file"));
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_TRUE(same_hit_bits(before, intersect_one(scene, {0, 0, 0}, {0, 0, -1})));
  // The ids the failed loads would have taken are free.
  EXPECT_EQ(rp_scene_add_gltf_memory(scene, good.data(), good.size(), nullptr, &desc, nullptr), RP_OK);
}
