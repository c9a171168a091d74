// KHR_draco_mesh_compression: a primitive whose attributes and indices are one Draco stream in a
// buffer view; its accessors carry only count, type and component type.
#include "gltf/compression.hpp"

#include <draco/compression/decode.h>

#include <cstring>

namespace rp {

namespace {

using nlohmann::json;

constexpr const char* kExtension = "KHR_draco_mesh_compression";

// A new buffer and tightly packed view holding data; returns the view's index.
int add_view(tinygltf::Model& model, std::vector<unsigned char> data) {
  tinygltf::Buffer buffer;
  buffer.data = std::move(data);
  model.buffers.push_back(std::move(buffer));
  tinygltf::BufferView view;
  view.buffer = int(model.buffers.size() - 1);
  view.byteOffset = 0;
  view.byteLength = model.buffers.back().data.size();
  model.bufferViews.push_back(std::move(view));
  return int(model.bufferViews.size() - 1);
}

template <class T>
bool convert_positions(const draco::PointAttribute& attribute, size_t points, unsigned char* out) {
  for (size_t i = 0; i < points; ++i) {
    T value[3];
    if (!attribute.ConvertValue<T>(attribute.mapped_index(draco::PointIndex(uint32_t(i))), 3, value)) return false;
    std::memcpy(out + i * sizeof value, value, sizeof value);
  }
  return true;
}

// Point i's position in the accessor's own component type, so that the accessor reader applies
// glTF's normalisation (KHR_mesh_quantization) exactly as for an uncompressed file.
bool convert(const draco::PointAttribute& attribute, int component_type, size_t points, unsigned char* out) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: return convert_positions<int8_t>(attribute, points, out);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return convert_positions<uint8_t>(attribute, points, out);
    case TINYGLTF_COMPONENT_TYPE_SHORT: return convert_positions<int16_t>(attribute, points, out);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return convert_positions<uint16_t>(attribute, points, out);
    case TINYGLTF_COMPONENT_TYPE_INT: return convert_positions<int32_t>(attribute, points, out);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return convert_positions<uint32_t>(attribute, points, out);
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return convert_positions<float>(attribute, points, out);
    default: return false;
  }
}

size_t component_bytes(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    default: return 4;
  }
}

void decode_primitive(tinygltf::Model& model, const GltfFile& file, size_t mesh, size_t part,
                      std::vector<MemoryCharge>& charges) {
  tinygltf::Primitive& primitive = model.meshes[mesh].primitives[part];
  const json ext = extension_object(primitive.extensions_json_string, kExtension);
  if (!ext.is_object()) return;
  const std::string where = "mesh " + std::to_string(mesh) + " primitive " + std::to_string(part) + ": " + kExtension;
  if (primitive.mode >= 0 && primitive.mode != TINYGLTF_MODE_TRIANGLES)
    file.fail(RP_ERROR_PARSE, where + " on mode " + std::to_string(primitive.mode) +
                                  ": raypick decodes Draco triangle lists (mode 4) only");
  const size_t view_index = json_index(ext["bufferView"], SIZE_MAX);
  if (view_index >= model.bufferViews.size())
    file.fail(RP_ERROR_PARSE, where + ".bufferView " + std::to_string(view_index) + " is out of range (the file has " +
                                  std::to_string(model.bufferViews.size()) + ")");
  const tinygltf::BufferView& view = model.bufferViews[view_index];
  if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size() ||
      view.byteOffset > model.buffers[size_t(view.buffer)].data.size() ||
      view.byteLength > model.buffers[size_t(view.buffer)].data.size() - view.byteOffset)
    file.fail(RP_ERROR_PARSE, where + ": bufferView " + std::to_string(view_index) + " runs past its buffer");
  draco::DecoderBuffer stream;
  stream.Init(reinterpret_cast<const char*>(model.buffers[size_t(view.buffer)].data.data() + view.byteOffset),
              view.byteLength);
  const auto geometry = draco::Decoder::GetEncodedGeometryType(&stream);
  if (!geometry.ok() || geometry.value() != draco::TRIANGULAR_MESH)
    file.fail(RP_ERROR_PARSE, where + ": the stream is not a Draco triangle mesh" +
                                  (geometry.ok() ? std::string() : " (" + geometry.status().error_msg_string() + ")"));
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&stream);
  if (!decoded.ok())
    file.fail(RP_ERROR_PARSE,
              where + ": the Draco stream does not decode (" + decoded.status().error_msg_string() + ")");
  const std::unique_ptr<draco::Mesh> draco_mesh = std::move(decoded).value();
  const size_t points = draco_mesh->num_points(), faces = draco_mesh->num_faces();

  const auto position = primitive.attributes.find("POSITION");
  const json& ids = ext["attributes"];
  if (position == primitive.attributes.end() || !ids.contains("POSITION")) return;  // primitive_mesh names it
  if (position->second < 0 || size_t(position->second) >= model.accessors.size())
    file.fail(RP_ERROR_PARSE, where + ": POSITION accessor " + std::to_string(position->second) + " is out of range");
  const draco::PointAttribute* attribute =
      draco_mesh->GetAttributeByUniqueId(uint32_t(json_index(ids["POSITION"], UINT32_MAX)));
  if (!attribute)
    file.fail(RP_ERROR_PARSE, where + ": the stream has no attribute " + ids["POSITION"].dump() + " for POSITION");
  // By index, never by reference: an index accessor may be appended to model.accessors below.
  const size_t xyz = size_t(position->second);
  const int component_type = model.accessors[xyz].componentType;
  if (model.accessors[xyz].type != TINYGLTF_TYPE_VEC3 || attribute->num_components() < 3)
    file.fail(RP_ERROR_PARSE, where + ": POSITION must be VEC3 and its Draco attribute must have 3 components");
  if (model.accessors[xyz].count != points)
    file.fail(RP_ERROR_PARSE, where + ": the POSITION accessor has count " + std::to_string(model.accessors[xyz].count) +
                                  " but the stream decodes " + std::to_string(points) + " points");
  std::vector<unsigned char> values;
  file.charge(charges.emplace_back(), 3 * points * component_bytes(component_type), "decoded Draco positions");
  values.resize(3 * points * component_bytes(component_type));
  if (!convert(*attribute, component_type, points, values.data()))
    file.fail(RP_ERROR_PARSE, where + ": the stream's POSITION values do not convert to the accessor's componentType " +
                                  std::to_string(component_type));

  std::vector<unsigned char> corners;
  file.charge(charges.emplace_back(), 3 * faces * sizeof(uint32_t), "decoded Draco indices");
  corners.resize(3 * faces * sizeof(uint32_t));
  for (size_t f = 0; f < faces; ++f) {
    const draco::Mesh::Face& face = draco_mesh->face(draco::FaceIndex(uint32_t(f)));
    for (size_t k = 0; k < 3; ++k) {
      const uint32_t index = face[k].value();
      std::memcpy(corners.data() + (3 * f + k) * sizeof index, &index, sizeof index);
    }
  }
  if (ext.contains("indices")) {  // see prepared_for_tinygltf
    const uint64_t indices = json_index(ext["indices"], UINT64_MAX);
    if (indices >= model.accessors.size())
      file.fail(RP_ERROR_PARSE, where + ": indices accessor " + ext["indices"].dump() +
                                    " is out of range (the file has " + std::to_string(model.accessors.size()) + ")");
    primitive.indices = int(indices);
  }
  if (primitive.indices >= 0) {
    if (size_t(primitive.indices) >= model.accessors.size())
      file.fail(RP_ERROR_PARSE, where + ": indices accessor " + std::to_string(primitive.indices) + " is out of range");
    if (model.accessors[size_t(primitive.indices)].count != 3 * faces)
      file.fail(RP_ERROR_PARSE, where + ": the indices accessor has count " +
                                    std::to_string(model.accessors[size_t(primitive.indices)].count) +
                                    " but the stream decodes " + std::to_string(faces) + " triangles");
  } else {
    model.accessors.emplace_back();
    primitive.indices = int(model.accessors.size() - 1);
  }

  tinygltf::Accessor& positions = model.accessors[xyz];
  positions.bufferView = add_view(model, std::move(values));
  positions.byteOffset = 0;
  positions.sparse.isSparse = false;
  tinygltf::Accessor& index_accessor = model.accessors[size_t(primitive.indices)];
  index_accessor.bufferView = add_view(model, std::move(corners));
  index_accessor.byteOffset = 0;
  index_accessor.count = 3 * faces;
  index_accessor.type = TINYGLTF_TYPE_SCALAR;
  index_accessor.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  index_accessor.sparse.isSparse = false;
  primitive.extensions_json_string.clear();  // decoded: not again
}

}  // namespace

void decode_draco_primitives(tinygltf::Model& model, const GltfFile& file, size_t mesh,
                             std::vector<MemoryCharge>& charges) {
  for (size_t part = 0; part < model.meshes[mesh].primitives.size(); ++part)
    decode_primitive(model, file, mesh, part, charges);
}

}  // namespace rp
