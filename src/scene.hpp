// The object registry of one scene and the snapshots that commits publish to queries.
#pragma once

#include "context.hpp"
#include "mesh.hpp"
#include "shapes/shapes.hpp"

#include <raypick/raypick.h>

#include <memory>
#include <mutex>
#include <unordered_set>
#include <vector>

namespace rp {

// Embree geometry ids within a snapshot's RTCScene.
enum : unsigned {
  kSphereGeometry = 0,
  kAabbGeometry = 1,
  kObbGeometry = 2,
  kFirstMeshGeometry = 3,  // mesh i has geometry id kFirstMeshGeometry + i
};

template <class Prim>
struct ShapeSet {
  std::vector<Prim> prims;
  std::vector<rp_id> ids;  // ids[i] belongs to prims[i]
};

struct MeshEntry {
  std::shared_ptr<const MeshData> data;  // shared between the registry and every snapshot
  rp_id id;
};

// The immutable state a commit published: an Embree scene plus the data its geometries read.
// Queries hold a shared_ptr, so a commit never pulls data from under a running query.
struct Snapshot {
  std::shared_ptr<Context> context;
  ShapeSet<SpherePrim> spheres;
  ShapeSet<AabbPrim> aabbs;
  ShapeSet<ObbPrim> obbs;
  std::vector<MeshEntry> meshes;
  RTCScene scene = nullptr;

  Snapshot() = default;
  Snapshot(const Snapshot&) = delete;
  Snapshot& operator=(const Snapshot&) = delete;
  ~Snapshot();

  // The caller's id for a hit on (geometry, primitive).
  rp_id object_id(unsigned geometry, unsigned primitive) const;
};

class Scene {
 public:
  explicit Scene(std::shared_ptr<Context> context);

  // Atomic: validate everything, then add everything, or throw rp::Error having changed nothing.
  void add_spheres(const rp_sphere* spheres, size_t count);
  void add_aabbs(const rp_aabb* boxes, size_t count);
  void add_obbs(const rp_obb* boxes, size_t count);
  void add_mesh(const rp_mesh& mesh);
  void commit();

  // The last committed state; nullptr before the first commit.
  std::shared_ptr<const Snapshot> snapshot() const;
  Context& context() const { return *context_; }

 private:
  // Throws unless every items[i].id is new to the scene and to the call, and not RP_INVALID_ID.
  template <class Item>
  void check_new_ids(const Item* items, size_t count, const char* name) const;
  // Records the ids; on failure (out of memory) records none of them.
  template <class Item>
  void insert_ids(const Item* items, size_t count);
  template <class Prim, class Item>
  void append(ShapeSet<Prim>& set, std::vector<Prim> prims, const Item* items, size_t count, const char* name);

  std::shared_ptr<Context> context_;

  std::mutex edit_mutex_;  // serialises adds and commits
  ShapeSet<SpherePrim> spheres_;
  ShapeSet<AabbPrim> aabbs_;
  ShapeSet<ObbPrim> obbs_;
  std::vector<MeshEntry> meshes_;
  std::unordered_set<rp_id> ids_;
  bool changed_since_commit_ = true;

  mutable std::mutex snapshot_mutex_;
  std::shared_ptr<const Snapshot> snapshot_;
};

}  // namespace rp
