#include "compressed_gltf.hpp"

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <meshoptimizer.h>

#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>

namespace rptest {

namespace {

void pad4(std::vector<unsigned char>& bytes) {
  while (bytes.size() % 4) bytes.push_back(0);
}

// A document and its binary chunk as a .glb, or as a .gltf with buffer 0 a data URI.
std::string pack(json document, std::vector<unsigned char> bin, bool glb) {
  if (!glb) {
    document["buffers"][0]["uri"] = data_uri(bin.data(), bin.size());
    return document.dump();
  }
  std::string text = document.dump();
  while (text.size() % 4) text += ' ';
  pad4(bin);
  std::string out = "glTF";
  auto u32 = [&](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  u32(2);
  u32(uint32_t(12 + 8 + text.size() + 8 + bin.size()));
  u32(uint32_t(text.size()));
  out += "JSON";
  out += text;
  u32(uint32_t(bin.size()));
  out.append("BIN\0", 4);
  out.append(reinterpret_cast<const char*>(bin.data()), bin.size());
  return out;
}

}  // namespace

SphereMesh uv_sphere(int slices, int stacks) {
  SphereMesh mesh;
  for (int i = 0; i <= stacks; ++i)
    for (int j = 0; j <= slices; ++j) {
      const double theta = M_PI * i / stacks, phi = 2 * M_PI * j / slices;
      mesh.xyz.insert(mesh.xyz.end(), {float(std::sin(theta) * std::cos(phi)), float(std::cos(theta)),
                                       float(std::sin(theta) * std::sin(phi))});
    }
  for (int i = 0; i < stacks; ++i)
    for (int j = 0; j < slices; ++j) {
      const uint32_t a = uint32_t(i * (slices + 1) + j), b = a + uint32_t(slices + 1);
      mesh.triangles.insert(mesh.triangles.end(), {a, a + 1, b, a + 1, b + 1, b});
    }
  return mesh;
}

std::string MeshoptVariant::name() const {
  static const char* const kPositions[] = {"float", "exponential", "octahedral", "quaternion"};
  static const char* const kIndices[] = {"triangles32", "triangles16", "sequence16"};
  static const char* const kFallback[] = {"no-fallback-data", "decoded-fallback", "zero-fallback"};
  return std::string(kPositions[int(positions)]) + "/" + kIndices[int(indices)] + "/" + kFallback[int(fallback)] +
         (required ? "/required" : "/used") + (glb ? "/glb" : "/gltf");
}

float variant_radius(const MeshoptVariant& variant) { return variant.positions == Positions::Quaternion ? 0.5f : 1.0f; }

WrittenPair meshopt_sphere(const MeshoptVariant& variant,
                           const std::function<void(json&, std::vector<unsigned char>&)>& edit) {
  const SphereMesh sphere = uv_sphere(32, 16);
  const size_t n = sphere.vertex_count();
  const float radius = variant_radius(variant);

  // The vertex stream's input (what an uncompressed file would hold, before any filter's decode).
  size_t stride = 12;
  int component = 5126;
  bool normalized = false;
  std::vector<unsigned char> raw;
  if (variant.positions == Positions::Float || variant.positions == Positions::Exponential) {
    std::vector<float> xyz(sphere.xyz);
    for (float& v : xyz) v *= radius;
    raw.resize(n * 12);
    if (variant.positions == Positions::Float)
      std::memcpy(raw.data(), xyz.data(), raw.size());
    else
      meshopt_encodeFilterExp(raw.data(), n, 12, 20, xyz.data());
  } else {
    stride = 8;
    component = 5122;  // SHORT, normalised: KHR_mesh_quantization
    normalized = true;
    std::vector<float> four(4 * n);
    for (size_t i = 0; i < n; ++i) {
      const glm::vec3 p = radius * glm::vec3(sphere.xyz[3 * i], sphere.xyz[3 * i + 1], sphere.xyz[3 * i + 2]);
      const float w = variant.positions == Positions::Quaternion ? std::sqrt(1.0f - glm::dot(p, p)) : 0.0f;
      four[4 * i] = p.x, four[4 * i + 1] = p.y, four[4 * i + 2] = p.z, four[4 * i + 3] = w;
    }
    raw.resize(n * 8);
    if (variant.positions == Positions::Octahedral)
      meshopt_encodeFilterOct(raw.data(), n, 8, 16, four.data());
    else
      meshopt_encodeFilterQuat(raw.data(), n, 8, 16, four.data());
  }
  std::vector<unsigned char> decoded_positions(raw);
  if (variant.positions == Positions::Exponential) meshopt_decodeFilterExp(decoded_positions.data(), n, 12);
  if (variant.positions == Positions::Octahedral) meshopt_decodeFilterOct(decoded_positions.data(), n, 8);
  if (variant.positions == Positions::Quaternion) meshopt_decodeFilterQuat(decoded_positions.data(), n, 8);

  const size_t index_count = sphere.triangles.size();
  const size_t index_stride = variant.indices == Indices::Triangles32 ? 4 : 2;
  std::vector<unsigned char> streams(meshopt_encodeVertexBufferBound(n, stride));
  streams.resize(meshopt_encodeVertexBuffer(streams.data(), streams.size(), raw.data(), n, stride));
  const size_t vertex_stream = streams.size();
  pad4(streams);
  const size_t index_offset = streams.size();
  std::vector<unsigned char> index_stream(variant.indices == Indices::Sequence16
                                              ? meshopt_encodeIndexSequenceBound(index_count, n)
                                              : meshopt_encodeIndexBufferBound(index_count, n));
  index_stream.resize(
      variant.indices == Indices::Sequence16
          ? meshopt_encodeIndexSequence(index_stream.data(), index_stream.size(), sphere.triangles.data(), index_count)
          : meshopt_encodeIndexBuffer(index_stream.data(), index_stream.size(), sphere.triangles.data(), index_count));
  streams.insert(streams.end(), index_stream.begin(), index_stream.end());
  // The index codec may rotate a triangle's corners (keeping its winding): the decoded order is
  // what an uncompressed file holds.
  std::vector<unsigned char> decoded_indices(index_count * index_stride);
  const int decoded = variant.indices == Indices::Sequence16
                          ? meshopt_decodeIndexSequence(decoded_indices.data(), index_count, index_stride,
                                                        index_stream.data(), index_stream.size())
                          : meshopt_decodeIndexBuffer(decoded_indices.data(), index_count, index_stride,
                                                      index_stream.data(), index_stream.size());
  if (decoded != 0) throw std::runtime_error("meshoptimizer cannot decode its own index stream");

  // The uncompressed layout, which the fallback buffer and the reference file share.
  std::vector<unsigned char> plain(decoded_positions);
  pad4(plain);
  const size_t plain_index_offset = plain.size();
  plain.insert(plain.end(), decoded_indices.begin(), decoded_indices.end());

  json extensions_used = json::array({"EXT_meshopt_compression"});
  if (normalized) extensions_used.push_back("KHR_mesh_quantization");
  json position_accessor = {{"bufferView", 0}, {"componentType", component}, {"count", n}, {"type", "VEC3"}};
  if (normalized) position_accessor["normalized"] = true;
  const float bound = radius * 1.001f;
  position_accessor["min"] = {-bound, -bound, -bound};
  position_accessor["max"] = {bound, bound, bound};
  json document = {
      {"asset", {{"version", "2.0"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes", {{{"mesh", 0}}}},
      {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}}}}}},
      {"accessors",
       {position_accessor,
        {{"bufferView", 1},
         {"componentType", index_stride == 4 ? 5125 : 5123},
         {"count", index_count},
         {"type", "SCALAR"}}}},
  };
  json reference = document;
  reference["buffers"] = {{{"byteLength", plain.size()}}};
  reference["bufferViews"] = {
      {{"buffer", 0}, {"byteLength", decoded_positions.size()}, {"byteStride", stride}},
      {{"buffer", 0}, {"byteOffset", plain_index_offset}, {"byteLength", decoded_indices.size()}}};
  if (normalized) reference["extensionsUsed"] = reference["extensionsRequired"] = {"KHR_mesh_quantization"};

  json position_ext = {
      {"buffer", 0}, {"byteLength", vertex_stream}, {"byteStride", stride}, {"mode", "ATTRIBUTES"}, {"count", n}};
  if (variant.positions == Positions::Exponential) position_ext["filter"] = "EXPONENTIAL";
  if (variant.positions == Positions::Octahedral) position_ext["filter"] = "OCTAHEDRAL";
  if (variant.positions == Positions::Quaternion) position_ext["filter"] = "QUATERNION";
  const json index_ext = {{"buffer", 0},
                          {"byteOffset", index_offset},
                          {"byteLength", index_stream.size()},
                          {"byteStride", index_stride},
                          {"mode", variant.indices == Indices::Sequence16 ? "INDICES" : "TRIANGLES"},
                          {"count", index_count}};
  json fallback = {{"byteLength", plain.size()}, {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}};
  if (variant.fallback == Fallback::Decoded) fallback["uri"] = data_uri(plain.data(), plain.size());
  if (variant.fallback == Fallback::Zeros) fallback["uri"] = data_uri(std::string(plain.size(), '\0'));
  document["buffers"] = {{{"byteLength", streams.size()}}, fallback};
  document["bufferViews"] = {{{"buffer", 1},
                              {"byteLength", decoded_positions.size()},
                              {"byteStride", stride},
                              {"extensions", {{"EXT_meshopt_compression", position_ext}}}},
                             {{"buffer", 1},
                              {"byteOffset", plain_index_offset},
                              {"byteLength", decoded_indices.size()},
                              {"extensions", {{"EXT_meshopt_compression", index_ext}}}}};
  document["extensionsUsed"] = extensions_used;
  json required = json::array();
  if (variant.required) required.push_back("EXT_meshopt_compression");
  if (normalized) required.push_back("KHR_mesh_quantization");
  if (!required.empty()) document["extensionsRequired"] = required;
  if (edit) edit(document, streams);
  document["buffers"][0]["byteLength"] = streams.size();
  return {pack(document, streams, variant.glb), pack(reference, plain, variant.glb)};
}

std::string DracoVariant::name() const {
  return std::string(indices ? "indices" : "no-indices") + (required ? "/required" : "/used") + (glb ? "/glb" : "/gltf");
}

WrittenPair draco_sphere(const DracoVariant& variant) {
  const SphereMesh sphere = uv_sphere(32, 16);
  draco::Mesh mesh;
  mesh.set_num_points(uint32_t(sphere.vertex_count()));
  draco::GeometryAttribute position;
  position.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false, 12, 0);
  const int attribute = mesh.AddAttribute(position, true, uint32_t(sphere.vertex_count()));
  for (size_t i = 0; i < sphere.vertex_count(); ++i)
    mesh.attribute(attribute)->SetAttributeValue(draco::AttributeValueIndex(uint32_t(i)), &sphere.xyz[3 * i]);
  for (size_t t = 0; t < sphere.triangles.size(); t += 3)
    mesh.AddFace({draco::PointIndex(sphere.triangles[t]), draco::PointIndex(sphere.triangles[t + 1]),
                  draco::PointIndex(sphere.triangles[t + 2])});
  draco::Encoder encoder;
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 14);
  draco::EncoderBuffer encoded;
  if (!encoder.EncodeMeshToBuffer(mesh, &encoded).ok()) throw std::runtime_error("Draco cannot encode the sphere");
  const uint32_t unique_id = mesh.attribute(attribute)->unique_id();

  // What the stream decodes to (edgebreaker renumbers the points), as the reference file holds it.
  draco::DecoderBuffer stream;
  stream.Init(encoded.data(), encoded.size());
  auto decoded = draco::Decoder().DecodeMeshFromBuffer(&stream);
  if (!decoded.ok()) throw std::runtime_error("Draco cannot decode its own stream");
  const std::unique_ptr<draco::Mesh> back = std::move(decoded).value();
  const draco::PointAttribute* xyz = back->GetAttributeByUniqueId(unique_id);
  const size_t points = back->num_points(), faces = back->num_faces();
  std::vector<unsigned char> plain(points * 12 + faces * 12);
  for (size_t i = 0; i < points; ++i) {
    float value[3];
    xyz->ConvertValue<float>(xyz->mapped_index(draco::PointIndex(uint32_t(i))), 3, value);
    std::memcpy(plain.data() + 12 * i, value, 12);
  }
  for (size_t f = 0; f < faces; ++f)
    for (size_t k = 0; k < 3; ++k) {
      const uint32_t index = back->face(draco::FaceIndex(uint32_t(f)))[k].value();
      std::memcpy(plain.data() + points * 12 + (3 * f + k) * 4, &index, 4);
    }

  json position_accessor = {
      {"componentType", 5126}, {"count", points}, {"type", "VEC3"}, {"min", {-1, -1, -1}}, {"max", {1, 1, 1}}};
  json primitive = {{"attributes", {{"POSITION", 0}}}};
  json accessors = json::array({position_accessor});
  if (variant.indices) {
    primitive["indices"] = 1;
    accessors.push_back({{"componentType", 5125}, {"count", 3 * faces}, {"type", "SCALAR"}});
  }
  json base = {{"asset", {{"version", "2.0"}}}, {"scene", 0}, {"scenes", {{{"nodes", {0}}}}}, {"nodes", {{{"mesh", 0}}}}};
  json reference = base;
  json indexed = {{"attributes", {{"POSITION", 0}}}, {"indices", 1}};
  reference["meshes"] = json::array({{{"primitives", json::array({indexed})}}});
  reference["accessors"] = {position_accessor, {{"bufferView", 1}, {"componentType", 5125}, {"count", 3 * faces}, {"type", "SCALAR"}}};
  reference["accessors"][0]["bufferView"] = 0;
  reference["buffers"] = {{{"byteLength", plain.size()}}};
  reference["bufferViews"] = {{{"buffer", 0}, {"byteLength", points * 12}},
                              {{"buffer", 0}, {"byteOffset", points * 12}, {"byteLength", faces * 12}}};

  json document = base;
  primitive["extensions"] = {
      {"KHR_draco_mesh_compression", {{"bufferView", 0}, {"attributes", {{"POSITION", unique_id}}}}}};
  document["meshes"] = json::array({{{"primitives", json::array({primitive})}}});
  document["accessors"] = accessors;
  std::vector<unsigned char> bin(encoded.data(), encoded.data() + encoded.size());
  document["buffers"] = {{{"byteLength", bin.size()}}};
  document["bufferViews"] = {{{"buffer", 0}, {"byteLength", bin.size()}}};
  document["extensionsUsed"] = json::array({"KHR_draco_mesh_compression"});
  if (variant.required) document["extensionsRequired"] = json::array({"KHR_draco_mesh_compression"});
  return {pack(document, bin, variant.glb), pack(reference, plain, variant.glb)};
}

json glb_json(const std::string& glb) {
  uint32_t length;
  std::memcpy(&length, glb.data() + 12, 4);
  return json::parse(glb.substr(20, length));
}

std::pair<size_t, size_t> glb_binary_chunk(const std::string& glb) {
  uint32_t json_length, bin_length;
  std::memcpy(&json_length, glb.data() + 12, 4);
  std::memcpy(&bin_length, glb.data() + 20 + json_length, 4);
  return {20 + json_length + 8, bin_length};
}

std::string glb_with_json(const std::string& glb, const json& document) {
  const auto [offset, length] = glb_binary_chunk(glb);
  std::vector<unsigned char> bin(glb.begin() + long(offset), glb.begin() + long(offset + length));
  return pack(document, bin, true);
}

std::vector<rp_ray> rays_into_sphere(glm::vec3 centre, float radius, size_t count, float fraction) {
  std::mt19937_64 rng(count);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  std::vector<rp_ray> rays;
  for (size_t i = 0; i < count; ++i) {
    // Fibonacci directions, each aimed at a random point of the central disc facing it.
    const double z = 1 - (2 * (double(i) + 0.5) / double(count)), r = std::sqrt(1 - z * z);
    const double phi = double(i) * 2.399963229728653;
    const glm::vec3 out(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
    glm::vec3 aim(unit(rng), unit(rng), unit(rng));
    aim -= out * glm::dot(aim, out);
    if (glm::length(aim) > 1) aim = glm::normalize(aim);
    const glm::vec3 origin = centre + out * (4.0f * radius);
    const glm::vec3 target = centre + aim * (fraction * radius);
    const glm::vec3 d = target - origin;
    rays.push_back({{origin.x, origin.y, origin.z}, {d.x, d.y, d.z}, 0.0f, INFINITY});
  }
  return rays;
}

}  // namespace rptest
