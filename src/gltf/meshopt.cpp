// EXT_meshopt_compression: a buffer view whose bytes are a meshoptimizer stream held in another
// buffer, with an optional filter that packs normals, quaternions or floats.
#include "gltf/compression.hpp"

#include <meshoptimizer.h>

namespace rp {

namespace {

using nlohmann::json;

constexpr const char* kExtension = "EXT_meshopt_compression";

// The most a stream of `bytes` can decode to: the vertex codec spends at least 2 bits on 16 bytes
// (one byte channel of a group), the index codec one byte per triangle or index. A larger claim
// is corrupt, and refused before anything is allocated for it.
uint64_t decodable_bytes(const std::string& mode, uint64_t bytes, uint64_t stride) {
  if (mode == "ATTRIBUTES") return 64 * bytes;
  return (mode == "TRIANGLES" ? 3 : 1) * bytes * stride;
}

void decode_view(tinygltf::Model& model, const GltfFile& file, int view_index, std::vector<MemoryCharge>& charges) {
  if (view_index < 0 || size_t(view_index) >= model.bufferViews.size()) return;  // the accessor reader names it
  tinygltf::BufferView& view = model.bufferViews[size_t(view_index)];
  const json ext = extension_object(view.extensions_json_string, kExtension);
  if (!ext.is_object()) return;
  const std::string where = "bufferViews[" + std::to_string(view_index) + "].extensions." + kExtension;
  const auto number = [&](const char* key, double fallback) {
    const auto found = ext.find(key);
    return found == ext.end() ? uint64_t(fallback) : json_index(*found, UINT64_MAX);
  };
  const uint64_t buffer = number("buffer", 0), offset = number("byteOffset", 0), length = number("byteLength", 0);
  const uint64_t stride = number("byteStride", 0), count = number("count", 0);
  const std::string mode = ext.value("mode", std::string());
  const std::string filter = ext.value("filter", std::string("NONE"));

  if (buffer >= model.buffers.size())
    file.fail(RP_ERROR_PARSE, where + ".buffer " + std::to_string(buffer) + " is out of range (the file has " +
                                  std::to_string(model.buffers.size()) + ")");
  const std::vector<unsigned char>& source = model.buffers[buffer].data;
  if (offset > source.size() || length > source.size() - offset)
    file.fail(RP_ERROR_PARSE, where + ": bytes " + std::to_string(offset) + " to " + std::to_string(offset + length) +
                                  " run past the " + std::to_string(source.size()) + " bytes of buffer " +
                                  std::to_string(buffer));
  const bool attributes = mode == "ATTRIBUTES";
  if (attributes ? (stride == 0 || stride % 4 != 0 || stride > 256) : (stride != 2 && stride != 4))
    file.fail(RP_ERROR_PARSE, where + ".byteStride is " + std::to_string(stride) + "; mode " + mode + " needs " +
                                  (attributes ? "a multiple of 4 up to 256" : "2 or 4"));
  if (mode == "TRIANGLES" && count % 3 != 0)
    file.fail(RP_ERROR_PARSE, where + ".count is " + std::to_string(count) + "; TRIANGLES needs a multiple of 3");
  if (filter != "NONE" && !attributes)
    file.fail(RP_ERROR_PARSE, where + ".filter " + filter + " applies to mode ATTRIBUTES only, not " + mode);
  if ((filter == "OCTAHEDRAL" && stride != 4 && stride != 8) || (filter == "QUATERNION" && stride != 8))
    file.fail(RP_ERROR_PARSE, where + ".byteStride is " + std::to_string(stride) + "; filter " + filter + " needs " +
                                  (filter == "OCTAHEDRAL" ? "4 or 8" : "8"));
  if (count > decodable_bytes(mode, length, stride) / stride)
    file.fail(RP_ERROR_PARSE, where + ": " + std::to_string(count) + " elements of " + std::to_string(stride) +
                                  " bytes cannot come from a stream of " + std::to_string(length) + " bytes");
  const uint64_t decoded = count * stride;
  if (decoded > view.byteLength)
    file.fail(RP_ERROR_PARSE, where + ": " + std::to_string(count) + " elements of " + std::to_string(stride) +
                                  " bytes overflow the view's byteLength " + std::to_string(view.byteLength));

  // Only what the stream decodes is allocated: the view is cut to it, so that a byteLength larger
  // than the stream (a claim, not data) costs nothing, and accessors beyond it are refused.
  std::vector<unsigned char> data;
  MemoryCharge& charge = charges.emplace_back();
  file.charge(charge, decoded, "a decoded EXT_meshopt_compression buffer view");
  data.resize(decoded);
  const unsigned char* stream = source.data() + offset;
  int status = -1;
  if (attributes)
    status = meshopt_decodeVertexBuffer(data.data(), count, stride, stream, length);
  else if (mode == "TRIANGLES")
    status = meshopt_decodeIndexBuffer(data.data(), count, stride, stream, length);
  else
    status = meshopt_decodeIndexSequence(data.data(), count, stride, stream, length);
  if (status != 0)
    file.fail(RP_ERROR_PARSE,
              where + ": the " + mode + " stream does not decode (meshoptimizer error " + std::to_string(status) + ")");
  if (filter == "OCTAHEDRAL")
    meshopt_decodeFilterOct(data.data(), count, stride);
  else if (filter == "QUATERNION")
    meshopt_decodeFilterQuat(data.data(), count, stride);
  else if (filter == "EXPONENTIAL")
    meshopt_decodeFilterExp(data.data(), count, stride);

  tinygltf::Buffer decoded_buffer;
  decoded_buffer.data = std::move(data);
  model.buffers.push_back(std::move(decoded_buffer));
  view.buffer = int(model.buffers.size() - 1);
  view.byteOffset = 0;
  view.byteLength = decoded;
  if (attributes && view.byteStride == 0) view.byteStride = stride;
  view.extensions_json_string.clear();  // decoded: not again
}

}  // namespace

void decode_meshopt_views(tinygltf::Model& model, const GltfFile& file, size_t mesh,
                          std::vector<MemoryCharge>& charges) {
  for_each_geometry_view(model, mesh, [&](int view) { decode_view(model, file, view, charges); });
}

}  // namespace rp
