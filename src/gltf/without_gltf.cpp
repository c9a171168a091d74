// A raypick built with -Dgltf=disabled: no tinygltf, no JSON reader, and every glTF load is
// refused by name, so that an engine learns why rather than meeting a missing symbol.
#include "gltf/loader.hpp"

#include "core/error.hpp"

namespace rp {

rp_gltf_info add_gltf(Scene&, const GltfSource& source, const GltfPlacement&) {
  fail(RP_ERROR_UNSUPPORTED, "glTF " + (source.path.empty() ? std::string("in memory") : source.path) +
                                 ": this raypick was built without glTF support (meson -Dgltf=disabled); "
                                 "build it with -Dgltf=enabled to load glTF files");
}

}  // namespace rp
