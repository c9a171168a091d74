#include "gltf/cache.hpp"

#include "scene/blas.hpp"

#include <cstring>

namespace rp {

namespace {

uint64_t mix(uint64_t h) {
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdull;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ull;
  return h ^ (h >> 33);
}

}  // namespace

void add_to_key(GltfKey& key, const unsigned char* data, size_t size) {
  uint64_t a = key.a ^ 0x9e3779b97f4a7c15ull, b = key.b ^ 0x632be59bd9b4e019ull;
  size_t i = 0;
  for (; i + 8 <= size; i += 8) {
    uint64_t word;
    std::memcpy(&word, data + i, 8);
    a = (a ^ word) * 0x100000001b3ull;
    b = (b + word) * 0xbf58476d1ce4e5b9ull;
    b ^= b >> 31;
  }
  uint64_t tail = 0;
  if (size > i) std::memcpy(&tail, data + i, size - i);
  a = (a ^ tail) * 0x100000001b3ull;
  b = (b + tail) * 0xbf58476d1ce4e5b9ull;
  key.a = mix(a ^ size);
  key.b = mix(b + size);
  key.bytes += size;
}

std::vector<CachedMesh> GltfMeshCache::find(const GltfKey& key, size_t mesh_count) {
  std::vector<CachedMesh> meshes(mesh_count);
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = files_.find(key);
  if (it == files_.end() || it->second.size() != mesh_count) return meshes;
  for (size_t i = 0; i < mesh_count; ++i) {
    const Entry& entry = it->second[i];
    meshes[i].blas = entry.blas.lock();
    if (meshes[i].blas) {
      meshes[i].triangles = entry.triangles;
      meshes[i].skipped_primitives = entry.skipped_primitives;
      meshes[i].points = entry.points;
      meshes[i].segments = entry.segments;
    }
  }
  return meshes;
}

void GltfMeshCache::store(const GltfKey& key, const std::vector<CachedMesh>& meshes) {
  std::vector<Entry> entries(meshes.size());
  for (size_t i = 0; i < meshes.size(); ++i)
    entries[i] =
        Entry{meshes[i].blas, meshes[i].triangles, meshes[i].skipped_primitives, meshes[i].points, meshes[i].segments};
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto it = files_.begin(); it != files_.end();) {
    bool alive = false;
    for (const Entry& entry : it->second) alive = alive || !entry.blas.expired();
    it = alive ? std::next(it) : files_.erase(it);
  }
  files_[key] = std::move(entries);
}

}  // namespace rp
