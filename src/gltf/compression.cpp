// What the compression extensions need of the file before tinygltf parses it, shared by both.
#include "gltf/compression.hpp"

#include "core/error.hpp"
#include "gltf/schema.hpp"

#include <cstring>

namespace rp {

namespace {

using nlohmann::json;

json* array_member(json& object, const char* key) {
  const auto found = object.find(key);
  return found != object.end() && found->is_array() ? &*found : nullptr;
}

// extensions.<name> of a property, when it is an object.
json* extension_in(json& property, const char* name) {
  if (!property.is_object()) return nullptr;
  const auto extensions = property.find("extensions");
  if (extensions == property.end() || !extensions->is_object()) return nullptr;
  const auto found = extensions->find(name);
  return found != extensions->end() && found->is_object() ? &*found : nullptr;
}

}  // namespace

json parsed_extensions(const std::string& extensions_json) {
  return extensions_json.empty() ? json(nullptr) : json::parse(extensions_json, nullptr, false);
}

json extension_object(const json& extensions, const char* name) {
  if (!extensions.is_object()) return nullptr;
  const auto found = extensions.find(name);
  return found == extensions.end() ? json(nullptr) : *found;
}

json extension_object(const std::string& extensions_json, const char* name) {
  return extension_object(parsed_extensions(extensions_json), name);
}

bool prepared_for_tinygltf(json root, const unsigned char* bytes, size_t size, bool binary,
                           std::vector<unsigned char>& rewritten) {
  const char* text = nullptr;
  size_t length = 0;
  if (!root.is_object() || !gltf_json_text(bytes, size, binary, text, length)) return false;
  bool changed = false;
  if (json* buffers = array_member(root, "buffers"))
    // In a .glb, buffer 0 without a uri is the binary chunk.
    for (size_t i = binary ? 1 : 0; i < buffers->size(); ++i) {
      json& buffer = (*buffers)[i];
      const json* ext = extension_in(buffer, "EXT_meshopt_compression");
      if (!ext || buffer.contains("uri") || ext->value("fallback", false) != true) continue;
      buffer["byteLength"] = 1;
      buffer["uri"] = "data:application/octet-stream;base64,AA==";
      changed = true;
    }
  if (json* meshes = array_member(root, "meshes"))
    for (json& mesh : *meshes)
      if (json* primitives = mesh.is_object() ? array_member(mesh, "primitives") : nullptr)
        for (json& primitive : *primitives) {
          json* ext = extension_in(primitive, "KHR_draco_mesh_compression");
          if (!ext) continue;
          // tinygltf refuses index accessors without a bufferView, which Draco's have: the
          // decoder finds the index accessor in the extension instead.
          ext->erase("indices");
          if (primitive.contains("indices")) {
            (*ext)["indices"] = primitive["indices"];
            primitive.erase("indices");
          }
          changed = true;
        }
  if (!changed) return false;
  // Strings parsed from the file are valid UTF-8; replace rather than throw if one is not.
  const std::string json_out = root.dump(-1, ' ', false, json::error_handler_t::replace);
  rewritten.clear();
  if (!binary) {
    rewritten.assign(json_out.begin(), json_out.end());
    return true;
  }
  // The same container with the new JSON chunk (padded with spaces to 4 bytes) and every later
  // chunk as it was.
  const size_t padded = (json_out.size() + 3) / 4 * 4;
  const size_t rest_offset = 20 + length;
  const size_t rest = size - rest_offset;
  if (20 + padded + rest > UINT32_MAX) fail(RP_ERROR_PARSE, "the file is larger than a .glb can be (4 GiB)");
  rewritten.resize(20 + padded + rest);
  auto put32 = [&](size_t at, uint32_t v) { std::memcpy(rewritten.data() + at, &v, 4); };
  std::memcpy(rewritten.data(), bytes, 8);  // magic and version
  put32(8, uint32_t(rewritten.size()));
  put32(12, uint32_t(padded));
  put32(16, 0x4E4F534Au);  // "JSON"
  std::memcpy(rewritten.data() + 20, json_out.data(), json_out.size());
  std::memset(rewritten.data() + 20 + json_out.size(), ' ', padded - json_out.size());
  std::memcpy(rewritten.data() + 20 + padded, bytes + rest_offset, rest);
  return true;
}

}  // namespace rp
