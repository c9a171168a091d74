#include "gltf/accessors.hpp"

#include <algorithm>
#include <cstring>
#include <limits>

namespace rp {

namespace {

using tinygltf::Model;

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

bool unsigned_integer(int type) {
  return type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE || type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
         type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
}

template <class T>
T load(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// One component as glTF defines it: normalised integers map to [0, 1] or [-1, 1].
double real_component(const unsigned char* p, int type, bool normalized) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const int8_t v = load<int8_t>(p);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? *p / 255.0 : *p;
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      const int16_t v = load<int16_t>(p);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      const uint16_t v = load<uint16_t>(p);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return load<uint32_t>(p);
    case TINYGLTF_COMPONENT_TYPE_INT: return load<int32_t>(p);
    default: return load<float>(p);
  }
}

// An unsigned integer component (unsigned_integer(type) holds).
uint32_t integer_component(const unsigned char* p, int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return *p;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return load<uint16_t>(p);
    default: return load<uint32_t>(p);
  }
}

// A bounds-checked view of `count` elements of `element_size` bytes, `stride` apart, starting at
// `offset` within buffer view `view_index`.
struct Span {
  const unsigned char* data;
  size_t stride;
};

Span checked_span(const Model& model, const GltfFile& file, const std::string& what, int view_index, size_t offset,
                  size_t count, size_t element_size, size_t stride_override) {
  if (view_index < 0 || size_t(view_index) >= model.bufferViews.size())
    file.fail(RP_ERROR_PARSE, what + ": bufferView " + std::to_string(view_index) + " is out of range (the file has " +
                                  std::to_string(model.bufferViews.size()) + ")");
  const tinygltf::BufferView& view = model.bufferViews[size_t(view_index)];
  if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size())
    file.fail(RP_ERROR_PARSE, what + ": bufferView " + std::to_string(view_index) + " names buffer " +
                                  std::to_string(view.buffer) + ", which is out of range (the file has " +
                                  std::to_string(model.buffers.size()) + ")");
  const std::vector<unsigned char>& buffer = model.buffers[size_t(view.buffer)].data;
  if (view.byteOffset > buffer.size() || view.byteLength > buffer.size() - view.byteOffset)
    file.fail(RP_ERROR_PARSE, what + ": bufferView " + std::to_string(view_index) + " (bytes " +
                                  std::to_string(view.byteOffset) + " + " + std::to_string(view.byteLength) +
                                  ") runs past the end of buffer " + std::to_string(view.buffer) + " (" +
                                  std::to_string(buffer.size()) + " bytes)");
  const size_t stride = stride_override ? stride_override : (view.byteStride ? view.byteStride : element_size);
  if (stride < element_size)
    file.fail(RP_ERROR_PARSE, what + ": byteStride " + std::to_string(stride) + " is smaller than an element (" +
                                  std::to_string(element_size) + " bytes)");
  if (count > 0) {
    const size_t max = std::numeric_limits<size_t>::max();
    if (count - 1 > (max - element_size) / stride || offset > max - ((count - 1) * stride + element_size))
      file.fail(RP_ERROR_PARSE, what + ": count " + std::to_string(count) + " overflows");
    const size_t end = offset + (count - 1) * stride + element_size;
    if (end > view.byteLength)
      file.fail(RP_ERROR_PARSE, what + ": " + std::to_string(count) + " elements need " + std::to_string(end) +
                                    " bytes but bufferView " + std::to_string(view_index) + " has " +
                                    std::to_string(view.byteLength));
  }
  return Span{buffer.data() + view.byteOffset + offset, stride};
}

// An accessor without a bufferView is zeros (plus any sparse values), all of them allocated: a
// few bytes of JSON must not claim gigabytes.
constexpr size_t kMaxElementsWithoutData = size_t(1) << 24;

// Every element of accessor `index` as `components` values of T, sparse values applied;
// convert(pointer, componentType, normalized) reads one component.
template <class T, class Convert>
std::vector<T> read_accessor(const Model& model, const GltfFile& file, int index, int components,
                             const std::string& role, MemoryCharge& charge, const Convert& convert) {
  const std::string what = role + " accessor " + std::to_string(index);
  if (index < 0 || size_t(index) >= model.accessors.size())
    file.fail(RP_ERROR_PARSE, what + " is out of range (the file has " + std::to_string(model.accessors.size()) + ")");
  const tinygltf::Accessor& accessor = model.accessors[size_t(index)];
  const int wanted_type = components == 3 ? TINYGLTF_TYPE_VEC3 : TINYGLTF_TYPE_SCALAR;
  if (accessor.type != wanted_type)
    file.fail(RP_ERROR_PARSE, what + " has type " + std::to_string(accessor.type) + "; " + role + " must be " +
                                  (components == 3 ? "VEC3" : "SCALAR"));
  const size_t size = component_size(accessor.componentType);
  if (!size) file.fail(RP_ERROR_PARSE, what + " has unknown componentType " + std::to_string(accessor.componentType));
  const size_t count = accessor.count;
  // 32-bit indices address no more; and an accessor without data must not allocate without bound.
  if (count > std::numeric_limits<uint32_t>::max())
    file.fail(RP_ERROR_PARSE, what + ": count " + std::to_string(count) + " exceeds 4294967295");
  if (accessor.bufferView < 0 && count > kMaxElementsWithoutData)
    file.fail(RP_ERROR_PARSE, what + ": count " + std::to_string(count) + " without a bufferView exceeds " +
                                  std::to_string(kMaxElementsWithoutData) + " (its zeros would all be allocated)");
  const size_t element = size * size_t(components);
  Span span{nullptr, 0};
  if (accessor.bufferView >= 0)
    span = checked_span(model, file, what, accessor.bufferView, accessor.byteOffset, count, element, 0);
  file.charge(charge, count * size_t(components) * sizeof(T), "a glTF accessor's values");
  std::vector<T> values(count * size_t(components), T(0));
  const int type = accessor.componentType;
  if (span.data) {
    for (size_t i = 0; i < count; ++i)
      for (int k = 0; k < components; ++k)
        values[i * components + k] = convert(span.data + i * span.stride + size_t(k) * size, type, accessor.normalized);
  }
  if (!accessor.sparse.isSparse) return values;
  const auto& sparse = accessor.sparse;
  if (sparse.count < 0 || size_t(sparse.count) > count)
    file.fail(RP_ERROR_PARSE,
              what + ": sparse count " + std::to_string(sparse.count) + " exceeds count " + std::to_string(count));
  const size_t n = size_t(sparse.count);
  const int index_type = sparse.indices.componentType;
  const size_t index_size = component_size(index_type);
  if (!unsigned_integer(index_type))
    file.fail(RP_ERROR_PARSE, what + ": sparse indices have componentType " + std::to_string(index_type) +
                                  "; it must be an unsigned integer type");
  if (sparse.indices.byteOffset < 0 || sparse.values.byteOffset < 0)
    file.fail(RP_ERROR_PARSE, what + ": a sparse byteOffset is negative");
  const Span indices = checked_span(model, file, what + " sparse indices", sparse.indices.bufferView,
                                    size_t(sparse.indices.byteOffset), n, index_size, index_size);
  const Span replacements = checked_span(model, file, what + " sparse values", sparse.values.bufferView,
                                         size_t(sparse.values.byteOffset), n, element, element);
  for (size_t s = 0; s < n; ++s) {
    const uint32_t target = integer_component(indices.data + s * index_size, index_type);
    if (target >= count)
      file.fail(RP_ERROR_PARSE, what + ": sparse index " + std::to_string(target) + " is out of range (count " +
                                    std::to_string(count) + ")");
    for (int k = 0; k < components; ++k)
      values[size_t(target) * components + k] =
          convert(replacements.data + s * element + size_t(k) * size, type, accessor.normalized);
  }
  return values;
}

}  // namespace

std::vector<double> read_positions(const Model& model, const GltfFile& file, int index, const std::string& role,
                                   MemoryCharge& charge) {
  return read_accessor<double>(model, file, index, 3, role, charge, real_component);
}

std::vector<uint32_t> read_indices(const Model& model, const GltfFile& file, int index, const std::string& role,
                                   MemoryCharge& charge) {
  if (index >= 0 && size_t(index) < model.accessors.size()) {
    const int type = model.accessors[size_t(index)].componentType;
    if (!unsigned_integer(type))
      file.fail(RP_ERROR_PARSE,
                role + " have componentType " + std::to_string(type) + "; they must be an unsigned integer type");
  }
  return read_accessor<uint32_t>(model, file, index, 1, role, charge,
                                 [](const unsigned char* p, int type, bool) { return integer_component(p, type); });
}

}  // namespace rp
