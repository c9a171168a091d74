// glTF 2.0's schema for the properties raypick reads, checked on the file's JSON before it is
// parsed into a model.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <functional>
#include <string>

namespace rp {

// The JSON text of a .gltf, or of a .glb's first chunk; false when the container is too broken
// to find it (tinygltf then says what is wrong with it).
bool gltf_json_text(const unsigned char* bytes, size_t size, bool binary, const char*& text, size_t& length);

// Throws rp::Error: RP_ERROR_PARSE naming the property ("meshes[0].primitives is an object; it
// must be an array") for a schema violation or JSON nested too deep to walk safely,
// RP_ERROR_UNSUPPORTED for a required extension that extension_supported refuses (checked before
// any other property). JSON that does not parse is left for the parser to report. Returns the
// parsed document (null when it does not parse), for what else reads the JSON before tinygltf.
nlohmann::json check_gltf_json(const unsigned char* bytes, size_t size, bool binary,
                               const std::function<bool(const std::string&)>& extension_supported);

}  // namespace rp
