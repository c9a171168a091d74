// The glTF 2.0 schema for every property raypick reads, checked on the JSON before tinygltf sees
// it: tinygltf tolerates some violations silently (a mesh whose primitives are an object loads as
// nothing, a negative bufferView reads as none), reports required extensions only after failing on
// data they compress, and walks JSON recursively (a few thousand nested levels overflow a worker
// thread's stack).
#include "gltf/schema.hpp"

#include "core/error.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <string>

namespace rp {

namespace {

using nlohmann::json;

// Far deeper than any glTF's own structure and its extras need, far shallower than a 1 MiB stack
// can hold in tinygltf's recursive walk.
constexpr int kMaxNesting = 128;

// Fails at the first point where arrays and objects nest deeper than kMaxNesting; strings are
// skipped with their escapes, so brackets inside them do not count.
void check_nesting(const char* text, size_t size) {
  int depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < size; ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxNesting)
        fail(RP_ERROR_PARSE, "the JSON nests arrays and objects deeper than " + std::to_string(kMaxNesting) +
                                 " levels (at byte " + std::to_string(i) + ")");
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

// Where a value sits, as glTF's own paths name it: "meshes[2].primitives".
std::string at(const std::string& parent, const char* key) { return parent.empty() ? key : parent + "." + key; }
std::string at(const std::string& parent, size_t index) { return parent + "[" + std::to_string(index) + "]"; }

std::string kind_of(const json& value) {
  switch (value.type()) {
    case json::value_t::null: return "null";
    case json::value_t::object: return "an object";
    case json::value_t::array: return "an array";
    case json::value_t::string: return "a string";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::discarded: return "invalid";
    default: return "a number";
  }
}

[[noreturn]] void wrong(const std::string& where, const std::string& what, const json& value) {
  fail(RP_ERROR_PARSE, where + " is " + (value.is_number() ? value.dump() : kind_of(value)) + "; it must be " + what);
}

// JSON Schema's integer: a number with no fractional part (1.0 counts).
bool is_integer(const json& value) {
  if (value.is_number_integer()) return true;
  if (!value.is_number_float()) return false;
  const double v = value.get<double>();
  return std::isfinite(v) && v == std::floor(v);
}

// The property, or nullptr when it is absent; absent and required is a violation.
const json* member(const json& object, const std::string& where, const char* key, bool required = false) {
  const auto found = object.find(key);
  if (found != object.end()) return &*found;
  if (required) fail(RP_ERROR_PARSE, at(where, key) + " is missing; it is required");
  return nullptr;
}

// An integer property >= minimum (and <= maximum); absent is fine unless required.
void integer(const json& object, const std::string& where, const char* key, double minimum, bool required = false,
             double maximum = INFINITY) {
  const json* value = member(object, where, key, required);
  if (!value) return;
  if (!is_integer(*value)) wrong(at(where, key), "an integer", *value);
  const double v = value->get<double>();
  if (v < minimum || v > maximum)
    wrong(at(where, key),
          maximum < INFINITY ? "from " + show(minimum) + " to " + show(maximum) : "an integer >= " + show(minimum),
          *value);
}

void one_of(const json& object, const std::string& where, const char* key, std::initializer_list<int> allowed) {
  const json* value = member(object, where, key, true);
  if (is_integer(*value))
    for (int a : allowed)
      if (value->get<double>() == a) return;
  std::string list;
  for (int a : allowed) list += (list.empty() ? "" : ", ") + std::to_string(a);
  wrong(at(where, key), "one of " + list, *value);
}

// A property that must be an array; returns it, or nullptr if absent.
const json* array(const json& object, const std::string& where, const char* key, bool required = false,
                  size_t min_items = 0) {
  const json* value = member(object, where, key, required);
  if (!value) return nullptr;
  if (!value->is_array()) wrong(at(where, key), "an array", *value);
  if (value->size() < min_items)
    fail(RP_ERROR_PARSE, at(where, key) + " has " + std::to_string(value->size()) + " items; it needs at least " +
                             std::to_string(min_items));
  return value;
}

// Each item of the array must be an object; calls check(item, "key[i]").
template <class Check>
void objects(const json& object, const std::string& where, const char* key, const Check& check, bool required = false,
             size_t min_items = 0) {
  const json* items = array(object, where, key, required, min_items);
  if (!items) return;
  for (size_t i = 0; i < items->size(); ++i) {
    const json& item = (*items)[i];
    const std::string path = at(at(where, key), i);
    if (!item.is_object()) wrong(path, "an object", item);
    check(item, path);
  }
}

void integers(const json& object, const std::string& where, const char* key, double minimum) {
  const json* items = array(object, where, key);
  if (!items) return;
  for (size_t i = 0; i < items->size(); ++i) {
    const json& item = (*items)[i];
    if (!is_integer(item) || item.get<double>() < minimum)
      wrong(at(at(where, key), i), "an integer >= " + show(minimum), item);
  }
}

void numbers(const json& object, const std::string& where, const char* key, size_t count) {
  const json* items = array(object, where, key);
  if (!items) return;
  if (items->size() != count)
    fail(RP_ERROR_PARSE,
         at(where, key) + " has " + std::to_string(items->size()) + " values; it must have " + std::to_string(count));
  for (size_t i = 0; i < count; ++i)
    if (!(*items)[i].is_number()) wrong(at(at(where, key), i), "a number", (*items)[i]);
}

void strings(const json& object, const std::string& where, const char* key) {
  const json* items = array(object, where, key);
  if (!items) return;
  for (size_t i = 0; i < items->size(); ++i)
    if (!(*items)[i].is_string()) wrong(at(at(where, key), i), "a string", (*items)[i]);
}

void string_property(const json& object, const std::string& where, const char* key, bool required) {
  const json* value = member(object, where, key, required);
  if (!value) return;
  if (!value->is_string()) wrong(at(where, key), "a string", *value);
}

void object_property(const json& object, const std::string& where, const char* key, bool required) {
  const json* value = member(object, where, key, required);
  if (!value) return;
  if (!value->is_object()) wrong(at(where, key), "an object", *value);
}

// A string property that must be one of `allowed`.
void string_enum(const json& object, const std::string& where, const char* key, bool required,
                 std::initializer_list<const char*> allowed) {
  const json* value = member(object, where, key, required);
  if (!value) return;
  if (value->is_string())
    for (const char* a : allowed)
      if (value->get<std::string>() == a) return;
  std::string list;
  for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
  fail(RP_ERROR_PARSE, at(where, key) + " is " + value->dump() + "; it must be one of " + list);
}

// extensions.<name> of a property, which must be an object; nullptr when absent.
const json* extension(const json& object, const std::string& where, const char* name) {
  const json* extensions = member(object, where, "extensions");
  if (!extensions) return nullptr;
  if (!extensions->is_object()) wrong(at(where, "extensions"), "an object", *extensions);
  const json* found = member(*extensions, at(where, "extensions"), name);
  if (found && !found->is_object()) wrong(at(at(where, "extensions"), name), "an object", *found);
  return found;
}

void check_accessor(const json& a, const std::string& where) {
  integer(a, where, "bufferView", 0);
  integer(a, where, "byteOffset", 0);
  one_of(a, where, "componentType", {5120, 5121, 5122, 5123, 5125, 5126});
  if (const json* normalized = member(a, where, "normalized"))
    if (!normalized->is_boolean()) wrong(at(where, "normalized"), "a boolean", *normalized);
  integer(a, where, "count", 1, true);
  const json* type = member(a, where, "type", true);
  static const char* const types[] = {"SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4"};
  bool known = false;
  if (type->is_string())
    for (const char* t : types) known = known || type->get<std::string>() == t;
  if (!known) wrong(at(where, "type"), "SCALAR, VEC2, VEC3, VEC4, MAT2, MAT3 or MAT4", *type);
  if (const json* sparse = member(a, where, "sparse")) {
    const std::string s = at(where, "sparse");
    if (!sparse->is_object()) wrong(s, "an object", *sparse);
    integer(*sparse, s, "count", 1, true);
    object_property(*sparse, s, "indices", true);
    object_property(*sparse, s, "values", true);
    const json& indices = (*sparse)["indices"];
    integer(indices, at(s, "indices"), "bufferView", 0, true);
    integer(indices, at(s, "indices"), "byteOffset", 0);
    one_of(indices, at(s, "indices"), "componentType", {5121, 5123, 5125});
    const json& values = (*sparse)["values"];
    integer(values, at(s, "values"), "bufferView", 0, true);
    integer(values, at(s, "values"), "byteOffset", 0);
  }
}

void check_mesh(const json& mesh, const std::string& where) {
  objects(
      mesh, where, "primitives",
      [](const json& primitive, const std::string& path) {
        object_property(primitive, path, "attributes", true);
        const json& attributes = primitive["attributes"];
        for (auto it = attributes.begin(); it != attributes.end(); ++it)
          if (!is_integer(*it) || it->get<double>() < 0)
            wrong(at(path, "attributes") + "." + it.key(), "an accessor index (an integer >= 0)", *it);
        integer(primitive, path, "indices", 0);
        integer(primitive, path, "mode", 0, false, 6);
        if (const json* draco = extension(primitive, path, "KHR_draco_mesh_compression")) {
          const std::string d = at(at(path, "extensions"), "KHR_draco_mesh_compression");
          integer(*draco, d, "bufferView", 0, true);
          object_property(*draco, d, "attributes", true);
          const json& ids = (*draco)["attributes"];
          for (auto it = ids.begin(); it != ids.end(); ++it)
            if (!is_integer(*it) || it->get<double>() < 0)
              wrong(at(d, "attributes") + "." + it.key(), "a Draco attribute id (an integer >= 0)", *it);
        }
      },
      true, 1);
}

void check_node(const json& node, const std::string& where) {
  integers(node, where, "children", 0);
  integer(node, where, "mesh", 0);
  numbers(node, where, "matrix", 16);
  numbers(node, where, "translation", 3);
  numbers(node, where, "rotation", 4);
  numbers(node, where, "scale", 3);
}

void check_buffer_view(const json& view, const std::string& where) {
  integer(view, where, "buffer", 0, true);
  integer(view, where, "byteOffset", 0);
  integer(view, where, "byteLength", 1, true);
  integer(view, where, "byteStride", 4, false, 252);
  if (const json* stride = member(view, where, "byteStride"))
    if (std::fmod(stride->get<double>(), 4.0) != 0.0) wrong(at(where, "byteStride"), "a multiple of 4", *stride);
  if (const json* meshopt = extension(view, where, "EXT_meshopt_compression")) {
    const std::string m = at(at(where, "extensions"), "EXT_meshopt_compression");
    integer(*meshopt, m, "buffer", 0, true);
    integer(*meshopt, m, "byteOffset", 0);
    integer(*meshopt, m, "byteLength", 1, true);
    integer(*meshopt, m, "byteStride", 1, true, 256);
    integer(*meshopt, m, "count", 1, true);
    string_enum(*meshopt, m, "mode", true, {"ATTRIBUTES", "TRIANGLES", "INDICES"});
    string_enum(*meshopt, m, "filter", false, {"NONE", "OCTAHEDRAL", "QUATERNION", "EXPONENTIAL"});
  }
}

void check_buffer(const json& buffer, const std::string& where) {
  integer(buffer, where, "byteLength", 1, true);
  string_property(buffer, where, "uri", false);
  if (const json* meshopt = extension(buffer, where, "EXT_meshopt_compression"))
    if (const json* fallback = member(*meshopt, at(at(where, "extensions"), "EXT_meshopt_compression"), "fallback"))
      if (!fallback->is_boolean())
        wrong(at(at(at(where, "extensions"), "EXT_meshopt_compression"), "fallback"), "a boolean", *fallback);
}

}  // namespace

bool gltf_json_text(const unsigned char* bytes, size_t size, bool binary, const char*& text, size_t& length) {
  if (!binary) {
    text = reinterpret_cast<const char*>(bytes);
    length = size;
    return true;
  }
  if (size < 20) return false;
  uint32_t chunk_length, chunk_type;
  std::memcpy(&chunk_length, bytes + 12, 4);
  std::memcpy(&chunk_type, bytes + 16, 4);
  if (chunk_type != 0x4E4F534Au || chunk_length > size - 20) return false;  // "JSON"
  text = reinterpret_cast<const char*>(bytes + 20);
  length = chunk_length;
  return true;
}

json check_gltf_json(const unsigned char* bytes, size_t size, bool binary,
                     const std::function<bool(const std::string&)>& extension_supported) {
  const char* text = nullptr;
  size_t length = 0;
  if (!gltf_json_text(bytes, size, binary, text, length)) return nullptr;
  check_nesting(text, length);
  json root = json::parse(text, text + length, nullptr, false);
  if (root.is_discarded() || !root.is_object()) return nullptr;  // tinygltf names the syntax error

  // Before anything else: a required extension may change what every other property means.
  strings(root, "", "extensionsRequired");
  if (const json* required = member(root, "", "extensionsRequired"))
    for (const json& name : *required)
      if (!extension_supported(name.get<std::string>()))
        fail(RP_ERROR_UNSUPPORTED,
             "requires extension " + name.get<std::string>() + ", which raypick does not implement");
  strings(root, "", "extensionsUsed");

  object_property(root, "", "asset", true);
  string_property(root["asset"], "asset", "version", true);
  integer(root, "", "scene", 0);
  objects(root, "", "scenes", [](const json& scene, const std::string& path) { integers(scene, path, "nodes", 0); });
  objects(root, "", "nodes", check_node);
  objects(root, "", "meshes", check_mesh);
  objects(root, "", "accessors", check_accessor);
  objects(root, "", "bufferViews", check_buffer_view);
  objects(root, "", "buffers", check_buffer);
  return root;
}

}  // namespace rp
