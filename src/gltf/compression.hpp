// Compressed glTF geometry, decoded after tinygltf's parse and before any accessor is read:
// EXT_meshopt_compression buffer views (meshoptimizer) and KHR_draco_mesh_compression primitives
// (Draco). Only what a placed mesh's triangles read is decoded; the schema checker has already
// checked the extensions' properties.
#pragma once

#include "gltf/file.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace rp {

// The named extension's object among a property's extensions (tinygltf's original JSON text of
// them), or null.
nlohmann::json extension_object(const std::string& extensions_json, const char* name);
// The same from the extensions parsed once (parsed_extensions: null when absent or malformed),
// for a property whose several extensions are read.
nlohmann::json parsed_extensions(const std::string& extensions_json);
nlohmann::json extension_object(const nlohmann::json& extensions, const char* name);

// A JSON integer the schema checked (>= 0), as an index: values past max read as max, so that the
// range check that follows refuses them (a double beyond the target type cannot be cast).
inline uint64_t json_index(const nlohmann::json& value, uint64_t max) {
  const double v = value.get<double>();
  return v < double(max) ? uint64_t(v) : max;
}

// The file as tinygltf can parse it, in rewritten, when it uses a compression extension (root is
// its JSON as check_gltf_json parsed it, null if it did not parse): its
// EXT_meshopt_compression fallback buffers without a uri get a one-byte data URI (tinygltf would
// look for their file, or map them onto the GLB's binary chunk), and each Draco primitive's
// indices move into its extension object (tinygltf refuses index accessors without a bufferView).
// False, rewritten untouched, when nothing needs rewriting.
bool prepared_for_tinygltf(nlohmann::json root, const unsigned char* bytes, size_t size, bool binary,
                           std::vector<unsigned char>& rewritten);

// Calls visit(view index) for every buffer view that mesh `mesh`'s POSITION and index accessors
// read, sparse ones included (a view may come more than once; an accessor out of range is the
// accessor reader's to name).
template <class Visit>
void for_each_geometry_view(const tinygltf::Model& model, size_t mesh, Visit visit) {
  const auto accessor_views = [&](int index) {
    if (index < 0 || size_t(index) >= model.accessors.size()) return;
    const tinygltf::Accessor& accessor = model.accessors[size_t(index)];
    visit(accessor.bufferView);
    if (accessor.sparse.isSparse) {
      visit(accessor.sparse.indices.bufferView);
      visit(accessor.sparse.values.bufferView);
    }
  };
  for (const tinygltf::Primitive& primitive : model.meshes[mesh].primitives) {
    const auto position = primitive.attributes.find("POSITION");
    if (position != primitive.attributes.end()) accessor_views(position->second);
    accessor_views(primitive.indices);
  }
}

// Decodes, into new buffers, the EXT_meshopt_compression views that mesh `mesh`'s POSITION and
// index accessors read (sparse ones included); each view is decoded once. charges receives what
// the decoded buffers hold. Corrupt or inconsistent streams are RP_ERROR_PARSE.
void decode_meshopt_views(tinygltf::Model& model, const GltfFile& file, size_t mesh,
                          std::vector<MemoryCharge>& charges);

// Decodes mesh `mesh`'s KHR_draco_mesh_compression primitives: their POSITION and index
// accessors are pointed at new buffers holding the decoded values, in the accessors' own
// component types. Corrupt streams, or ones that disagree with the accessors, are RP_ERROR_PARSE.
void decode_draco_primitives(tinygltf::Model& model, const GltfFile& file, size_t mesh,
                             std::vector<MemoryCharge>& charges);

}  // namespace rp
