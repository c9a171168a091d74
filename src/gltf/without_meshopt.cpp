// A raypick built with -Dmeshopt=disabled: files whose geometry uses EXT_meshopt_compression are
// refused by name; every other file loads as before.
#include "gltf/compression.hpp"

namespace rp {

void decode_meshopt_views(tinygltf::Model& model, const GltfFile& file, size_t mesh, std::vector<MemoryCharge>&) {
  for_each_geometry_view(model, mesh, [&](int view) {
    if (view < 0 || size_t(view) >= model.bufferViews.size()) return;  // the accessor reader names it
    if (!extension_object(model.bufferViews[size_t(view)].extensions_json_string, "EXT_meshopt_compression").is_object())
      return;
    file.fail(RP_ERROR_UNSUPPORTED, "bufferViews[" + std::to_string(view) +
                                        "] is EXT_meshopt_compression, and this raypick was built without "
                                        "meshoptimizer (meson -Dmeshopt=disabled); build it with -Dmeshopt=enabled");
  });
}

}  // namespace rp
