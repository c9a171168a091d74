#include "gltf.hpp"

#include "error.hpp"
#include "gltf_schema.hpp"

#include "tinygltf_config.hpp"

#include <tiny_gltf.h>

#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include <sys/stat.h>

namespace rp {

namespace {

using tinygltf::Model;

// Thrown as rp::Error with the file's name in front.
class Problems {
 public:
  Problems(std::string file, std::shared_ptr<MemoryBudget> budget) : file_(std::move(file)), budget_(std::move(budget)) {}
  [[noreturn]] void fail(rp_result code, const std::string& what) const { rp::fail(code, file_ + ": " + what); }
  // Charges bytes to the context's budget for what the load holds; out of memory names the file.
  void charge(MemoryCharge& charge, size_t bytes, const char* what) const {
    try {
      if (charge.active())
        charge.set(bytes, what);
      else
        charge = MemoryCharge(budget_, bytes, what);
    } catch (const Error& error) {
      fail(error.code, error.message);
    }
  }

 private:
  std::string file_;
  std::shared_ptr<MemoryBudget> budget_;
};

// What the file system callbacks saw: when a load fails after a file was missing or unreadable,
// that is an I/O error, not a parse error, whatever tinygltf makes of it.
struct FileLog {
  std::string unreadable;
};

bool regular_file(const std::string& path) {
  struct stat info;
  return ::stat(path.c_str(), &info) == 0 && S_ISREG(info.st_mode);
}

bool file_exists(const std::string& path, void* user) {
  if (regular_file(path) && std::ifstream(path, std::ios::binary).good()) return true;
  auto* log = static_cast<FileLog*>(user);
  if (log->unreadable.empty()) log->unreadable = path;
  return false;
}
std::string expand_path(const std::string& path, void*) { return path; }
bool read_whole_file(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  std::ifstream in;
  if (regular_file(path)) in.open(path, std::ios::binary);  // a directory opens, then "reads" 2^63 bytes
  if (in) {
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    in.seekg(0, std::ios::beg);
    if (size >= 0) {
      out->resize(static_cast<size_t>(size));
      if (size == 0 || in.read(reinterpret_cast<char*>(out->data()), size)) return true;
    }
  }
  auto* log = static_cast<FileLog*>(user);
  if (log->unreadable.empty()) log->unreadable = path;
  if (err) *err += "cannot read " + path + "\n";
  return false;
}
bool write_whole_file(std::string*, const std::string&, const std::vector<unsigned char>&, void*) { return false; }
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

bool read_file(const std::string& path, std::vector<unsigned char>& bytes) {
  FileLog log;
  return read_whole_file(&bytes, nullptr, path, &log);
}

std::string directory_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

// Extensions that change nothing a pick can see, and the one geometry extension handled here.
bool extension_supported(const std::string& name) {
  if (name == "KHR_mesh_quantization" || name == "KHR_lights_punctual" || name == "KHR_materials_variants")
    return true;
  return name.rfind("KHR_materials_", 0) == 0 || name.rfind("KHR_texture_", 0) == 0;
}

size_t component_size(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

// One component as glTF defines it: normalised integers map to [0, 1] or [-1, 1].
double component(const unsigned char* p, int type, bool normalized) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? *p / 255.0 : *p;
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_INT: {
      int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    default: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

// A bounds-checked view of `count` elements of `element_size` bytes, `stride` apart, starting at
// `offset` within buffer view `view_index`.
struct Span {
  const unsigned char* data;
  size_t stride;
};

Span checked_span(const Model& model, const Problems& problems, const std::string& what, int view_index, size_t offset,
                  size_t count, size_t element_size, size_t stride_override) {
  if (view_index < 0 || size_t(view_index) >= model.bufferViews.size())
    problems.fail(RP_ERROR_PARSE, what + ": bufferView " + std::to_string(view_index) + " is out of range (the file has " +
                                      std::to_string(model.bufferViews.size()) + ")");
  const tinygltf::BufferView& view = model.bufferViews[size_t(view_index)];
  if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size())
    problems.fail(RP_ERROR_PARSE, what + ": bufferView " + std::to_string(view_index) + " names buffer " +
                                      std::to_string(view.buffer) + ", which is out of range (the file has " +
                                      std::to_string(model.buffers.size()) + ")");
  const std::vector<unsigned char>& buffer = model.buffers[size_t(view.buffer)].data;
  if (view.byteOffset > buffer.size() || view.byteLength > buffer.size() - view.byteOffset)
    problems.fail(RP_ERROR_PARSE, what + ": bufferView " + std::to_string(view_index) + " (bytes " +
                                      std::to_string(view.byteOffset) + " + " + std::to_string(view.byteLength) +
                                      ") runs past the end of buffer " + std::to_string(view.buffer) + " (" +
                                      std::to_string(buffer.size()) + " bytes)");
  const size_t stride = stride_override ? stride_override : (view.byteStride ? view.byteStride : element_size);
  if (stride < element_size)
    problems.fail(RP_ERROR_PARSE, what + ": byteStride " + std::to_string(stride) + " is smaller than an element (" +
                                      std::to_string(element_size) + " bytes)");
  if (count > 0) {
    const size_t max = std::numeric_limits<size_t>::max();
    if (count - 1 > (max - element_size) / stride || offset > max - ((count - 1) * stride + element_size))
      problems.fail(RP_ERROR_PARSE, what + ": count " + std::to_string(count) + " overflows");
    const size_t end = offset + (count - 1) * stride + element_size;
    if (end > view.byteLength)
      problems.fail(RP_ERROR_PARSE, what + ": " + std::to_string(count) + " elements need " + std::to_string(end) +
                                        " bytes but bufferView " + std::to_string(view_index) + " has " +
                                        std::to_string(view.byteLength));
  }
  return Span{buffer.data() + view.byteOffset + offset, stride};
}

// An accessor without a bufferView is zeros (plus any sparse values), all of them allocated: a
// few bytes of JSON must not claim gigabytes.
constexpr size_t kMaxElementsWithoutData = size_t(1) << 24;

// Every element of accessor `index` as `components` doubles each, sparse values applied.
std::vector<double> read_accessor(const Model& model, const Problems& problems, int index, int components,
                                  const std::string& role, MemoryCharge& charge) {
  const std::string what = role + " accessor " + std::to_string(index);
  if (index < 0 || size_t(index) >= model.accessors.size())
    problems.fail(RP_ERROR_PARSE, role + " accessor " + std::to_string(index) + " is out of range (the file has " +
                                      std::to_string(model.accessors.size()) + ")");
  const tinygltf::Accessor& accessor = model.accessors[size_t(index)];
  const int wanted_type = components == 3 ? TINYGLTF_TYPE_VEC3 : TINYGLTF_TYPE_SCALAR;
  if (accessor.type != wanted_type)
    problems.fail(RP_ERROR_PARSE, what + " has type " + std::to_string(accessor.type) + "; " + role + " must be " +
                                      (components == 3 ? "VEC3" : "SCALAR"));
  const size_t size = component_size(accessor.componentType);
  if (!size)
    problems.fail(RP_ERROR_PARSE, what + " has unknown componentType " + std::to_string(accessor.componentType));
  const size_t count = accessor.count;
  // 32-bit indices address no more; and an accessor without data must not allocate without bound.
  if (count > std::numeric_limits<uint32_t>::max())
    problems.fail(RP_ERROR_PARSE, what + ": count " + std::to_string(count) + " exceeds 4294967295");
  if (accessor.bufferView < 0 && count > kMaxElementsWithoutData)
    problems.fail(RP_ERROR_PARSE, what + ": count " + std::to_string(count) + " without a bufferView exceeds " +
                                      std::to_string(kMaxElementsWithoutData) + " (its zeros would all be allocated)");
  const size_t element = size * size_t(components);
  // The data is bounds-checked before anything is allocated for it.
  Span span{nullptr, 0};
  if (accessor.bufferView >= 0)
    span = checked_span(model, problems, what, accessor.bufferView, accessor.byteOffset, count, element, 0);
  problems.charge(charge, count * size_t(components) * sizeof(double), "a glTF accessor's values");
  std::vector<double> values(count * size_t(components), 0.0);
  if (span.data) {
    for (size_t i = 0; i < count; ++i)
      for (int k = 0; k < components; ++k)
        values[i * components + k] =
            component(span.data + i * span.stride + size_t(k) * size, accessor.componentType, accessor.normalized);
  }
  if (accessor.sparse.isSparse) {
    const auto& sparse = accessor.sparse;
    if (sparse.count < 0 || size_t(sparse.count) > count)
      problems.fail(RP_ERROR_PARSE, what + ": sparse count " + std::to_string(sparse.count) + " exceeds count " +
                                        std::to_string(count));
    const size_t n = size_t(sparse.count);
    const int index_type = sparse.indices.componentType;
    const size_t index_size = component_size(index_type);
    if (index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      problems.fail(RP_ERROR_PARSE, what + ": sparse indices have componentType " + std::to_string(index_type) +
                                        "; it must be an unsigned integer type");
    if (sparse.indices.byteOffset < 0 || sparse.values.byteOffset < 0)
      problems.fail(RP_ERROR_PARSE, what + ": a sparse byteOffset is negative");
    const Span indices = checked_span(model, problems, what + " sparse indices", sparse.indices.bufferView,
                                      size_t(sparse.indices.byteOffset), n, index_size, index_size);
    const Span replacements = checked_span(model, problems, what + " sparse values", sparse.values.bufferView,
                                           size_t(sparse.values.byteOffset), n, element, element);
    for (size_t s = 0; s < n; ++s) {
      const double target = component(indices.data + s * index_size, index_type, false);
      if (!(target < double(count)))
        problems.fail(RP_ERROR_PARSE, what + ": sparse index " + std::to_string(size_t(target)) +
                                          " is out of range (count " + std::to_string(count) + ")");
      for (int k = 0; k < components; ++k)
        values[size_t(target) * components + k] =
            component(replacements.data + s * element + size_t(k) * size, accessor.componentType, accessor.normalized);
    }
  }
  return values;
}

// The triangles of one primitive as a mesh; nullptr for points and lines.
std::shared_ptr<const MeshData> primitive_mesh(const Model& model, const Problems& problems, size_t mesh_index,
                                               size_t primitive_index) {
  const tinygltf::Primitive& primitive = model.meshes[mesh_index].primitives[primitive_index];
  const std::string where = "mesh " + std::to_string(mesh_index) + " primitive " + std::to_string(primitive_index);
  const int mode = primitive.mode < 0 ? TINYGLTF_MODE_TRIANGLES : primitive.mode;
  if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
    if (mode >= TINYGLTF_MODE_POINTS && mode <= TINYGLTF_MODE_LINE_STRIP) return nullptr;
    problems.fail(RP_ERROR_PARSE, where + ": mode " + std::to_string(mode) + " is not a glTF primitive mode");
  }
  // A compression extension that is used but not required comes with uncompressed data, which is
  // what is read here; a required one was refused before any mesh was read.
  auto position = primitive.attributes.find("POSITION");
  if (position == primitive.attributes.end())
    problems.fail(RP_ERROR_PARSE, where + " has no POSITION attribute");
  MemoryCharge xyz_charge, index_charge, order_charge;
  const std::vector<double> xyz =
      read_accessor(model, problems, position->second, 3, where + " POSITION", xyz_charge);
  const size_t vertices = xyz.size() / 3;

  std::vector<uint32_t> order;  // vertex of each corner, in drawing order
  if (primitive.indices >= 0) {
    const int type = size_t(primitive.indices) < model.accessors.size() ? model.accessors[size_t(primitive.indices)].componentType : 0;
    if (size_t(primitive.indices) < model.accessors.size() && type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT && type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      problems.fail(RP_ERROR_PARSE, where + ": indices have componentType " + std::to_string(type) +
                                        "; they must be an unsigned integer type");
    const std::vector<double> values =
        read_accessor(model, problems, primitive.indices, 1, where + " indices", index_charge);
    problems.charge(order_charge, values.size() * sizeof(uint32_t), "a glTF primitive's indices");
    order.resize(values.size());
    for (size_t i = 0; i < values.size(); ++i) {
      if (!(values[i] < double(vertices)))
        problems.fail(RP_ERROR_PARSE, where + ": index " + std::to_string(i) + " is " + std::to_string(size_t(values[i])) +
                                          " but POSITION has " + std::to_string(vertices) + " vertices");
      order[i] = static_cast<uint32_t>(values[i]);
    }
  } else {
    if (vertices > std::numeric_limits<uint32_t>::max())
      problems.fail(RP_ERROR_PARSE, where + ": " + std::to_string(vertices) + " vertices overflow 32-bit indices");
    problems.charge(order_charge, vertices * sizeof(uint32_t), "a glTF primitive's indices");
    order.resize(vertices);
    for (size_t i = 0; i < vertices; ++i) order[i] = static_cast<uint32_t>(i);
  }

  auto data = std::make_shared<MeshData>();
  const size_t corners = mode == TINYGLTF_MODE_TRIANGLES ? order.size() / 3 * 3 : 3 * (order.size() > 2 ? order.size() - 2 : 0);
  problems.charge(data->charge, mesh_bytes(vertices, corners / 3), "a glTF mesh");
  data->vertex_count = vertices;
  data->vertices.resize(3 * vertices + 1, 0.0f);
  for (size_t i = 0; i < 3 * vertices; ++i) {
    const float v = static_cast<float>(xyz[i]);
    if (!std::isfinite(v))
      problems.fail(RP_ERROR_PARSE, where + ": POSITION of vertex " + std::to_string(i / 3) + " is not finite");
    data->vertices[i] = v;
  }
  try {
    find_bounds(*data, where + ": POSITION");
  } catch (const Error& error) {
    problems.fail(error.code, error.message);
  }
  std::vector<uint32_t>& indices = data->indices;
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    indices.assign(order.begin(), order.begin() + (order.size() / 3) * 3);
  } else if (order.size() >= 3) {
    indices.reserve(3 * (order.size() - 2));
    // The glTF specification's vertex order (section 3.7.2.1), which decides the barycentrics.
    for (size_t i = 0; i + 2 < order.size(); ++i) {
      if (mode == TINYGLTF_MODE_TRIANGLE_FAN)
        indices.insert(indices.end(), {order[i + 1], order[i + 2], order[0]});
      else if (i % 2 == 0)
        indices.insert(indices.end(), {order[i], order[i + 1], order[i + 2]});
      else  // every other strip triangle is wound the other way
        indices.insert(indices.end(), {order[i], order[i + 2], order[i + 1]});
    }
  }
  data->triangle_count = indices.size() / 3;
  if (data->triangle_count > std::numeric_limits<uint32_t>::max())
    problems.fail(RP_ERROR_PARSE, where + ": " + std::to_string(data->triangle_count) + " triangles overflow 32 bits");
  try {
    check_triangle_spans(*data, where + ":");
  } catch (const Error& error) {
    problems.fail(error.code, error.message);
  }
  return data;
}

glm::dmat4 local_transform(const tinygltf::Node& node, const Problems& problems, size_t index) {
  const std::string where = "node " + std::to_string(index);
  auto require_finite = [&](const std::vector<double>& values, const char* field) {
    for (double v : values)
      if (!std::isfinite(v)) problems.fail(RP_ERROR_PARSE, where + "." + field + " has a non-finite value");
  };
  if (!node.matrix.empty()) {
    if (node.matrix.size() != 16)
      problems.fail(RP_ERROR_PARSE, where + ".matrix has " + std::to_string(node.matrix.size()) + " values, not 16");
    require_finite(node.matrix, "matrix");
    const double* m = node.matrix.data();
    if (m[3] != 0.0 || m[7] != 0.0 || m[11] != 0.0 || m[15] != 1.0)
      problems.fail(RP_ERROR_PARSE, where + ".matrix has last row " + show(m[3]) + " " + show(m[7]) + " " + show(m[11]) +
                                        " " + show(m[15]) + "; glTF node matrices are affine (0 0 0 1)");
    return glm::make_mat4(m);
  }
  glm::dmat4 m(1.0);
  if (!node.translation.empty()) {
    if (node.translation.size() != 3) problems.fail(RP_ERROR_PARSE, where + ".translation does not have 3 values");
    require_finite(node.translation, "translation");
    m = glm::translate(m, glm::dvec3(node.translation[0], node.translation[1], node.translation[2]));
  }
  if (!node.rotation.empty()) {
    if (node.rotation.size() != 4) problems.fail(RP_ERROR_PARSE, where + ".rotation does not have 4 values");
    require_finite(node.rotation, "rotation");
    const glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
    const double length = glm::length(q);
    if (!(length > 0)) problems.fail(RP_ERROR_PARSE, where + ".rotation is a zero quaternion");
    m = m * glm::mat4_cast(q / length);
  }
  if (!node.scale.empty()) {
    if (node.scale.size() != 3) problems.fail(RP_ERROR_PARSE, where + ".scale does not have 3 values");
    require_finite(node.scale, "scale");
    m = glm::scale(m, glm::dvec3(node.scale[0], node.scale[1], node.scale[2]));
  }
  return m;
}

// Node graph checks: child indices in range, one parent at most, no cycle.
void check_node_graph(const Model& model, const Problems& problems) {
  const size_t n = model.nodes.size();
  std::vector<int> parent(n, -1);
  for (size_t i = 0; i < n; ++i)
    for (int child : model.nodes[i].children) {
      if (child < 0 || size_t(child) >= n)
        problems.fail(RP_ERROR_PARSE, "node " + std::to_string(i) + " has child " + std::to_string(child) +
                                          ", which is out of range (the file has " + std::to_string(n) + " nodes)");
      if (parent[size_t(child)] >= 0)
        problems.fail(RP_ERROR_PARSE, "node " + std::to_string(child) + " has two parents (nodes " +
                                          std::to_string(parent[size_t(child)]) + " and " + std::to_string(i) + ")");
      parent[size_t(child)] = int(i);
    }
  // With one parent each, a cycle is a loop of parent links.
  std::vector<uint8_t> state(n, 0);  // 0 unseen, 1 on the current walk, 2 known to reach a root
  for (size_t start = 0; start < n; ++start) {
    size_t at = start;
    std::vector<size_t> walk;
    while (state[at] == 0) {
      state[at] = 1;
      walk.push_back(at);
      if (parent[at] < 0) break;
      at = size_t(parent[at]);
    }
    if (state[at] == 1 && parent[at] >= 0 && std::find(walk.begin(), walk.end(), size_t(parent[at])) != walk.end())
      problems.fail(RP_ERROR_PARSE, "node " + std::to_string(at) + " is its own ancestor (a cycle in the node graph)");
    for (size_t w : walk) state[w] = 2;
  }
}

}  // namespace

rp_gltf_info add_gltf(Scene& scene, const GltfSource& source, rp_id base_id) {
  const Problems problems(source.path.empty() ? std::string("glTF in memory") : source.path,
                          scene.shared_context()->budget());
  std::vector<unsigned char> file;
  const unsigned char* bytes = static_cast<const unsigned char*>(source.data);
  size_t size = source.size;
  if (!bytes) {
    if (!read_file(source.path, file)) problems.fail(RP_ERROR_IO, "cannot open or read the file");
    bytes = file.data();
    size = file.size();
  }
  if (size > std::numeric_limits<unsigned int>::max())
    problems.fail(RP_ERROR_PARSE, "the file is larger than tinygltf can read (4 GiB)");

  FileLog log;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(skip_image, nullptr);
  loader.SetFsCallbacks(tinygltf::FsCallbacks{file_exists, expand_path, read_whole_file, write_whole_file, &log});
  Model model;
  std::string err, warn;
  const bool binary = size >= 4 && std::memcmp(bytes, "glTF", 4) == 0;
  const std::string base_dir = source.base_dir.empty() ? (source.path.empty() ? "." : directory_of(source.path)) : source.base_dir;
  try {
    check_gltf_json(bytes, size, binary, extension_supported);
  } catch (const Error& error) {
    problems.fail(error.code, error.message);
  }
  bool loaded = false;
  try {
    loaded = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, bytes, static_cast<unsigned int>(size), base_dir)
                    : loader.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(bytes),
                                                 static_cast<unsigned int>(size), base_dir);
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& error) {  // tinygltf's own conversions (std::out_of_range...)
    problems.fail(RP_ERROR_PARSE, std::string("tinygltf could not read it: ") + error.what());
  }
  if (!loaded && !log.unreadable.empty()) problems.fail(RP_ERROR_IO, "cannot read " + log.unreadable);
  if (!loaded) {
    while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
    problems.fail(RP_ERROR_PARSE, err.empty() ? std::string("tinygltf could not parse it") : err);
  }
  // What tinygltf holds of the file: its buffers (and the file itself, when it was read here).
  MemoryCharge file_charge;
  size_t held = file.size();
  for (const tinygltf::Buffer& buffer : model.buffers) held += buffer.data.size();
  problems.charge(file_charge, held, "the glTF file's buffers");
  check_node_graph(model, problems);
  rp_gltf_info info = {};
  if (model.scenes.empty()) return info;  // nothing to place
  const size_t scene_index = model.defaultScene >= 0 ? size_t(model.defaultScene) : 0;
  if (scene_index >= model.scenes.size())
    problems.fail(RP_ERROR_PARSE, "the default scene " + std::to_string(scene_index) + " is out of range (the file has " +
                                      std::to_string(model.scenes.size()) + ")");

  // World transforms of the nodes reached from the scene's roots.
  struct Reached {
    size_t node;
    glm::dmat4 world;
  };
  std::vector<Reached> reached;
  std::vector<std::pair<size_t, glm::dmat4>> stack;
  std::vector<uint8_t> visited(model.nodes.size(), 0);
  for (int root : model.scenes[scene_index].nodes) {
    if (root < 0 || size_t(root) >= model.nodes.size())
      problems.fail(RP_ERROR_PARSE, "scene " + std::to_string(scene_index) + " names node " + std::to_string(root) +
                                        ", which is out of range");
    stack.emplace_back(size_t(root), glm::dmat4(1.0));
  }
  while (!stack.empty()) {
    const auto [index, parent] = stack.back();
    stack.pop_back();
    if (visited[index])
      problems.fail(RP_ERROR_PARSE, "node " + std::to_string(index) + " is reached twice from the scene's roots");
    visited[index] = 1;
    const tinygltf::Node& node = model.nodes[index];
    const glm::dmat4 world = parent * local_transform(node, problems, index);
    if (node.mesh >= 0) reached.push_back(Reached{index, world});
    for (int child : node.children) stack.emplace_back(size_t(child), world);
  }

  // Each mesh once, as a level whose parts are its primitives.
  std::vector<std::shared_ptr<const Blas>> levels(model.meshes.size());
  std::vector<NewInstance> instances;
  for (const Reached& r : reached) {
    const int mesh = model.nodes[r.node].mesh;
    if (size_t(mesh) >= model.meshes.size())
      problems.fail(RP_ERROR_PARSE, "node " + std::to_string(r.node) + " names mesh " + std::to_string(mesh) +
                                        ", which is out of range (the file has " + std::to_string(model.meshes.size()) + ")");
    if (!levels[size_t(mesh)]) {
      BlasContents contents;
      for (size_t p = 0; p < model.meshes[size_t(mesh)].primitives.size(); ++p) {
        std::shared_ptr<const MeshData> data = primitive_mesh(model, problems, size_t(mesh), p);
        if (!data) {
          ++info.skipped_primitives;
          continue;
        }
        info.triangle_count += data->triangle_count;
        if (data->triangle_count) contents.meshes.push_back(MeshEntry{std::move(data), p});
      }
      levels[size_t(mesh)] = build_blas(scene.shared_context(), std::move(contents));
      ++info.mesh_count;
    }
    // Node ids must not wrap or reach RP_INVALID_ID.
    if (r.node >= RP_INVALID_ID - base_id)
      problems.fail(RP_ERROR_INVALID_OPERATION, "node " + std::to_string(r.node) + " would get id base_id + " +
                                                    std::to_string(r.node) + ", past the last valid id");
    const glm::dmat3 linear(r.world);
    if (!(std::fabs(glm::determinant(linear)) > 0))
      problems.fail(RP_ERROR_PARSE, "node " + std::to_string(r.node) + " has a singular world transform");
    instances.push_back(NewInstance{levels[size_t(mesh)], r.world, base_id + r.node});
  }
  try {
    scene.add_instances(instances, "node");
  } catch (const Error& error) {
    problems.fail(error.code, error.message);
  }
  info.instance_count = instances.size();
  return info;
}

}  // namespace rp
