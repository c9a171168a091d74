// glTF files with compressed geometry for the tests: a UV sphere written with meshoptimizer's
// own encoder in every EXT_meshopt_compression mode and filter, beside the uncompressed file
// holding exactly what its streams decode to; a Draco sphere likewise; GLB and JSON editing; running the command-line
// compressors (gltfpack, glTF-Transform). No GoogleTest here: the fuzzer's seed writer uses it too.
#pragma once

#include "test_files.hpp"

#include <raypick/raypick.h>

#include <glm/glm.hpp>

#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <vector>

namespace rptest {

using nlohmann::json;

// A UV sphere of radius 1 at the origin: shared vertices, counter-clockwise from outside.
struct SphereMesh {
  std::vector<float> xyz;
  std::vector<uint32_t> triangles;
  size_t vertex_count() const { return xyz.size() / 3; }
};
SphereMesh uv_sphere(int slices, int stacks);

enum class Positions { Float, Exponential, Octahedral, Quaternion };
enum class Indices { Triangles32, Triangles16, Sequence16 };
enum class Fallback { NoData, Decoded, Zeros };  // what the fallback buffer holds
struct MeshoptVariant {
  Positions positions;
  Indices indices;
  Fallback fallback;
  bool required;
  bool glb;
  std::string name() const;
};
// The sphere's radius as a variant stores it: a quaternion's xyz must stay short of 1 so that w
// is its largest component.
float variant_radius(const MeshoptVariant& variant);

struct WrittenPair {
  std::string compressed;  // the file's bytes
  std::string reference;   // the same glTF, uncompressed, holding what the streams decode to
};
// One node placing the sphere, with the variant's streams; `edit` may change the compressed
// file's JSON and streams (buffer 0) before it is packed.
WrittenPair meshopt_sphere(const MeshoptVariant& variant,
                           const std::function<void(json&, std::vector<unsigned char>&)>& edit = nullptr);

// A KHR_draco_mesh_compression sphere written with Draco's own encoder (edgebreaker, positions
// quantised to 14 bits), with or without the optional `indices` accessor, beside the uncompressed
// file holding what the stream decodes to.
struct DracoVariant {
  bool indices;
  bool required;
  bool glb;
  std::string name() const;
};
WrittenPair draco_sphere(const DracoVariant& variant);

// .glb containers: the JSON chunk, and a copy with it replaced.
json glb_json(const std::string& glb);
std::string glb_with_json(const std::string& glb, const json& document);
// The binary chunk's bytes (offset into glb, length).
std::pair<size_t, size_t> glb_binary_chunk(const std::string& glb);

// Rays from all round, 4 units out, aimed inside the central `fraction` of a sphere of `radius`
// at `centre`: none grazes its silhouette.
std::vector<rp_ray> rays_into_sphere(glm::vec3 centre, float radius, size_t count, float fraction = 0.6f);

}  // namespace rptest
