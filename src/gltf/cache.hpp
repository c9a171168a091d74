// The meshes a context built from glTF files, by the files' contents: a file placed again (a
// prefab, under another base_id and root transform) places the meshes already built instead of
// building them again, for as long as some placement still holds them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

namespace rp {

struct Blas;

// 128 bits of the file's bytes and its buffers', and their length: what a file's meshes are built from.
struct GltfKey {
  uint64_t a = 0, b = 0;
  uint64_t bytes = 0;
  bool operator==(const GltfKey& other) const { return a == other.a && b == other.b && bytes == other.bytes; }
};

// Adds bytes to the key (two independent 64-bit hashes, 8 bytes at a time).
void add_to_key(GltfKey& key, const unsigned char* data, size_t size);

// One built mesh of a file, with what its load counted.
struct CachedMesh {
  std::shared_ptr<const Blas> blas;  // null: not built
  size_t triangles = 0, skipped_primitives = 0;
  size_t points = 0, segments = 0;
};

class GltfMeshCache {
 public:
  // The meshes of the file with this key that are still alive, by mesh index (mesh_count of them).
  std::vector<CachedMesh> find(const GltfKey& key, size_t mesh_count);
  // Remembers the built ones, and forgets the entries no placement holds any more.
  void store(const GltfKey& key, const std::vector<CachedMesh>& meshes);

 private:
  struct Entry {
    std::weak_ptr<const Blas> blas;
    size_t triangles, skipped_primitives, points, segments;
  };
  struct KeyHash {
    size_t operator()(const GltfKey& key) const { return size_t(key.a); }
  };
  std::mutex mutex_;
  std::unordered_map<GltfKey, std::vector<Entry>, KeyHash> files_;
};

}  // namespace rp
