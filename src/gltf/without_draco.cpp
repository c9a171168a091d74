// A raypick built with -Ddraco=disabled: primitives compressed with KHR_draco_mesh_compression
// are refused by name; every other file loads as before.
#include "gltf/compression.hpp"

namespace rp {

void decode_draco_primitives(tinygltf::Model& model, const GltfFile& file, size_t mesh, std::vector<MemoryCharge>&) {
  const std::vector<tinygltf::Primitive>& primitives = model.meshes[mesh].primitives;
  for (size_t part = 0; part < primitives.size(); ++part) {
    if (!extension_object(primitives[part].extensions_json_string, "KHR_draco_mesh_compression").is_object()) continue;
    file.fail(RP_ERROR_UNSUPPORTED, "mesh " + std::to_string(mesh) + " primitive " + std::to_string(part) +
                                        " is KHR_draco_mesh_compression, and this raypick was built without Draco "
                                        "(meson -Ddraco=disabled); build it with -Ddraco=enabled");
  }
}

}  // namespace rp
