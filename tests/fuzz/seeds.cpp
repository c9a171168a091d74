// Writes the seed files of the glTF fuzzer into the directory given: small valid .gltf and .glb
// files of the shapes the glTF tests use (a triangle; a node hierarchy with translation,
// rotation, scale and a matrix; a strip and a fan; indexed and not; a sparse accessor; every
// index type; compressed spheres of every EXT_meshopt_compression and KHR_draco_mesh_compression
// form), so that the fuzzer starts from files that load.
#include "../compressed_gltf.hpp"
#include "gltf/tinygltf_config.hpp"

#include <tiny_gltf.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace {

struct Builder {
  tinygltf::Model model;
  // Appends bytes to buffer 0 in a view of their own; returns the view.
  int view(const void* data, size_t size, int stride = 0) {
    if (model.buffers.empty()) model.buffers.emplace_back();
    std::vector<unsigned char>& bytes = model.buffers[0].data;
    while (bytes.size() % 4) bytes.push_back(0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = bytes.size();
    v.byteLength = size;
    v.byteStride = size_t(stride);
    const unsigned char* p = static_cast<const unsigned char*>(data);
    bytes.insert(bytes.end(), p, p + size);
    model.bufferViews.push_back(v);
    return int(model.bufferViews.size() - 1);
  }
  int accessor(int view, int component_type, int type, size_t count, std::vector<double> lo = {},
               std::vector<double> hi = {}) {
    tinygltf::Accessor a;
    a.bufferView = view;
    a.componentType = component_type;
    a.type = type;
    a.count = count;
    a.minValues = lo;
    a.maxValues = hi;
    model.accessors.push_back(a);
    return int(model.accessors.size() - 1);
  }
  int positions(const std::vector<float>& xyz) {
    const int v = view(xyz.data(), xyz.size() * sizeof(float));
    return accessor(v, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, xyz.size() / 3, {-2, -2, -6}, {2, 2, -4});
  }
  template <class Index>
  int indices(const std::vector<Index>& values, int component_type) {
    const int v = view(values.data(), values.size() * sizeof(Index));
    return accessor(v, component_type, TINYGLTF_TYPE_SCALAR, values.size());
  }
  int mesh(int position, int index, int mode) {
    tinygltf::Primitive p;
    p.attributes["POSITION"] = position;
    p.indices = index;
    p.mode = mode;
    tinygltf::Mesh m;
    m.primitives = {p};
    model.meshes.push_back(m);
    return int(model.meshes.size() - 1);
  }
  void write(const std::string& path, bool binary) {
    model.asset.version = "2.0";
    if (model.scenes.empty()) {
      tinygltf::Scene scene;
      for (size_t i = 0; i < model.nodes.size(); ++i) scene.nodes.push_back(int(i));
      model.scenes = {scene};
    }
    model.defaultScene = 0;
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToFile(&model, path, true, true, false, binary))
      std::fprintf(stderr, "could not write %s\n", path.c_str());
  }
};

const std::vector<float> kTriangle = {-1, -1, -5, 1, -1, -5, 0, 1, -5};
const std::vector<float> kQuad = {-1, -1, -5, 1, -1, -5, 1, 1, -5, -1, 1, -5};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIRECTORY\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  for (bool binary : {false, true}) {
    const std::string ext = binary ? ".glb" : ".gltf";
    {
      Builder b;
      const int p = b.positions(kTriangle);
      b.model.nodes.emplace_back();
      b.model.nodes.back().mesh = b.mesh(p, b.indices<uint16_t>({0, 1, 2}, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT), 4);
      b.write(dir + "/triangle" + ext, binary);
    }
    {
      // Points and every kind of line, indexed and not.
      Builder b;
      const int p = b.positions(kQuad);
      const int points = b.mesh(p, b.indices<uint16_t>({3, 0, 2, 2}, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT), 0);
      const int lines = b.mesh(p, b.indices<uint8_t>({0, 1, 2, 3}, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE), 1);
      const int loop = b.mesh(p, -1, 2);
      const int strip = b.mesh(p, b.indices<uint32_t>({3, 1, 0}, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT), 3);
      for (int mesh : {points, lines, loop, strip}) {
        b.model.nodes.emplace_back();
        b.model.nodes.back().mesh = mesh;
        b.model.nodes.back().translation = {double(mesh), 0, -3};
      }
      tinygltf::Scene scene;
      scene.nodes = {0, 1, 2, 3};
      b.model.scenes = {scene};
      b.write(dir + "/lines" + ext, binary);
    }
    {
      Builder b;
      const int p = b.positions(kQuad);
      const int strip = b.mesh(p, b.indices<uint8_t>({0, 1, 3, 2}, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE), 5);
      const int fan = b.mesh(p, b.indices<uint32_t>({0, 1, 2, 3}, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT), 6);
      const int plain = b.mesh(p, -1, 4);
      tinygltf::Node root, child, leaf, matrix;
      root.translation = {0, 0, -2};
      root.rotation = {0, 0.3826834, 0, 0.9238795};
      root.scale = {2, 2, 2};
      root.children = {1, 2};
      root.mesh = strip;
      child.mesh = fan;
      child.translation = {3, 0, 0};
      child.children = {3};
      leaf.mesh = plain;
      leaf.scale = {0.5, 1, 1};
      matrix.mesh = strip;
      matrix.matrix = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 5, 0, 1};
      b.model.nodes = {root, child, matrix, leaf};
      tinygltf::Scene scene;
      scene.nodes = {0};
      b.model.scenes = {scene};
      b.write(dir + "/hierarchy" + ext, binary);
    }
    {
      Builder b;
      const int p = b.positions(kTriangle);
      // Vertex 1 moved by a sparse accessor over the same positions.
      const uint16_t which[] = {1};
      const float moved[] = {2, -1, -5};
      tinygltf::Accessor& a = b.model.accessors[size_t(p)];
      a.sparse.isSparse = true;
      a.sparse.count = 1;
      a.sparse.indices.bufferView = b.view(which, sizeof which);
      a.sparse.indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
      a.sparse.values.bufferView = b.view(moved, sizeof moved);
      b.model.nodes.emplace_back();
      b.model.nodes.back().mesh = b.mesh(p, -1, 4);
      b.write(dir + "/sparse" + ext, binary);
    }
  }
  // Colliders of each kind (RP_GLTF_COLLIDERS), in both drafts, with a mesh for trimesh and hull.
  {
    using nlohmann::json;
    using rptest::read_file;
    using rptest::write_file;
    Builder b;
    const int p = b.positions(kQuad);
    const int quad = b.mesh(p, b.indices<uint8_t>({0, 1, 2, 0, 2, 3}, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE), 4);
    b.model.nodes.resize(10);
    b.model.nodes[8].mesh = quad;
    b.model.nodes[9].mesh = quad;
    tinygltf::Scene scene;
    scene.nodes = {0, 1, 2, 3, 4, 5, 6, 7};
    b.model.scenes = {scene};
    std::string path = dir + "/colliders.gltf";
    b.write(path, false);
    json file = json::parse(read_file(path));
    file["extensionsUsed"] = {"KHR_implicit_shapes", "KHR_physics_rigid_bodies", "OMI_physics_shape",
                              "OMI_physics_body"};
    file["extensions"]["KHR_implicit_shapes"]["shapes"] = json::parse(R"([
      {"type": "sphere", "sphere": {"radius": 0.5}}, {"type": "box", "box": {"size": [1, 2, 3]}},
      {"type": "capsule", "capsule": {"height": 1, "radiusTop": 0.4, "radiusBottom": 0.2}},
      {"type": "cylinder", "cylinder": {"height": 2, "radiusTop": 0, "radiusBottom": 1}}])");
    file["extensions"]["OMI_physics_shape"]["shapes"] =
        json::parse(R"([{"type": "capsule"}, {"type": "trimesh", "trimesh": {"mesh": 0}}])");
    for (int k = 0; k < 4; ++k) {
      file["nodes"][k]["extensions"]["KHR_physics_rigid_bodies"]["collider"]["geometry"]["shape"] = k;
      file["nodes"][k]["translation"] = {3.0 * k, 0, -5};
    }
    file["nodes"][4]["extensions"]["KHR_physics_rigid_bodies"]["collider"]["geometry"] = {{"node", 8},
                                                                                          {"convexHull", false}};
    file["nodes"][5]["extensions"]["KHR_physics_rigid_bodies"]["collider"]["geometry"] = {{"shape", 2},
                                                                                          {"convexHull", true}};
    file["nodes"][6]["extensions"]["OMI_physics_body"]["collider"]["shape"] = 0;
    file["nodes"][7]["extensions"]["OMI_physics_body"]["collider"]["shape"] = 1;
    write_file(path, file.dump());
  }
  // Compressed spheres (EXT_meshopt_compression, as tests/compressed_gltf.cpp writes them): a few
  // modes and filters, and streams corrupted as the tests corrupt them. tests/fuzz/run adds
  // gltfpack's and glTF-Transform's files (Draco among them).
  using namespace rptest;
  const MeshoptVariant variants[] = {
      {Positions::Float, Indices::Triangles32, Fallback::NoData, true, true},
      {Positions::Octahedral, Indices::Sequence16, Fallback::NoData, true, false},
      {Positions::Quaternion, Indices::Triangles16, Fallback::Decoded, false, true},
      {Positions::Exponential, Indices::Triangles16, Fallback::Zeros, false, true},
  };
  int written = 0;
  for (const MeshoptVariant& v : variants)
    write_file(dir + "/meshopt-" + std::to_string(written++) + (v.glb ? ".glb" : ".gltf"),
               meshopt_sphere(v).compressed);
  const MeshoptVariant base = variants[0];
  const auto corrupt = [&](const std::function<void(json&, std::vector<unsigned char>&)>& edit) {
    write_file(dir + "/meshopt-corrupt-" + std::to_string(written++) + ".glb", meshopt_sphere(base, edit).compressed);
  };
  corrupt([](json&, std::vector<unsigned char>& s) { s[0] = 0; });
  corrupt([](json&, std::vector<unsigned char>& s) { s[s.size() / 2] ^= 0x5a; });
  corrupt([](json& d, std::vector<unsigned char>&) {
    json& e = d["bufferViews"][1]["extensions"]["EXT_meshopt_compression"];
    e["byteLength"] = e["byteLength"].get<int>() - 4;
  });
  corrupt([](json& d, std::vector<unsigned char>&) {
    d["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]["count"] = 600;
  });
  // Draco spheres in every form, .gltf among them: in a .glb the JSON chunk's length is fixed in
  // its header, so only mutations that keep the JSON's length (never dropping "indices") survive.
  for (bool indices : {true, false})
    for (bool required : {true, false})
      for (bool glb : {true, false}) {
        const DracoVariant v = {indices, required, glb};
        write_file(dir + "/draco-" + std::to_string(written++) + (glb ? ".glb" : ".gltf"), draco_sphere(v).compressed);
      }
  return 0;
}
