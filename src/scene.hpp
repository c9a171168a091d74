// The object registry of one scene and the snapshots that commits publish to queries.
#pragma once

#include "level.hpp"
#include "ray.hpp"

#include <raypick/raypick.h>

#include <glm/mat4x4.hpp>

#include <memory>
#include <mutex>
#include <shared_mutex>
#include <unordered_map>
#include <vector>

namespace rp {

// One instance in a snapshot's top level: a level placed by a transform.
struct Placement {
  std::shared_ptr<const Level> level;
  rp_id id;        // what a hit reports; unused for the scene's own level
  bool own;        // the scene's own objects, at identity: ids come from the level itself
  float normal[9]; // local -> world for normals, column-major 3x3
};

// What a hit on Embree's (instance, geometry, primitive) means in the caller's terms.
struct ResolvedHit {
  rp_id id;
  uint32_t part, primitive;
  bool triangle;
};

// The immutable state a commit published. Queries hold a shared_ptr, so a commit never pulls
// data from under a running query.
struct Snapshot {
  std::shared_ptr<Context> context;
  std::shared_ptr<const Level> own;   // the scene's own shapes and meshes; may be null
  std::vector<Placement> placements;  // by top-level geometry id; empty when there are no instances
  RTCScene top = nullptr;             // what queries trace; nullptr for an empty scene
  RTCScene owned_top = nullptr;       // set when the top level is a scene of instances of its own
  // Rays must start within this of the origin in every coordinate: within Embree's range, and
  // within it still once taken into every placement's local space (see origin_limit).
  float origin_limit = kMaxCoordinate;

  Snapshot() = default;
  Snapshot(const Snapshot&) = delete;
  Snapshot& operator=(const Snapshot&) = delete;
  ~Snapshot();

  // Fills `out` and turns the normal ng from the hit object's space into world space.
  void resolve(unsigned instance, unsigned geometry, unsigned primitive, float ng[3], ResolvedHit& out) const;
};

// A level placed by a transform, for rp_scene_add_instance and glTF nodes.
struct NewInstance {
  std::shared_ptr<const Level> level;
  glm::dmat4 transform;
  rp_id id;
};

// A query's hold on the last committed state: the snapshot, and a share of its scene's refit
// gate, so that an in-place refit never writes shapes while a query reads them.
struct QueryState {
  std::shared_lock<std::shared_mutex> gate;
  std::shared_ptr<const Snapshot> snapshot;  // nullptr before the first commit
};

class Scene {
 public:
  explicit Scene(std::shared_ptr<Context> context);

  // Every change is atomic: validate everything, then change everything, or throw rp::Error
  // having changed nothing. Changes are seen by queries from the next commit.
  void add_spheres(const rp_sphere* spheres, size_t count);
  void add_aabbs(const rp_aabb* boxes, size_t count);
  void add_obbs(const rp_obb* boxes, size_t count);
  void add_mesh(const rp_mesh& mesh);
  // `what` names the batch in messages ("instance", "node").
  void add_instances(const std::vector<NewInstance>& instances, const char* what);
  void set_transform(rp_id id, const glm::dmat4& transform);
  void update_spheres(const rp_sphere* spheres, size_t count);
  void update_aabbs(const rp_aabb* boxes, size_t count);
  void update_obbs(const rp_obb* boxes, size_t count);
  void set_enabled(rp_id id, bool enabled);
  void remove(rp_id id);
  void commit();

  // The last committed state; nullptr before the first commit.
  std::shared_ptr<const Snapshot> snapshot() const;
  // The same for a query, which holds it (and so holds off in-place refits) until it is done.
  QueryState begin_query() const;
  Context& context() const { return *context_; }
  const std::shared_ptr<Context>& shared_context() const { return context_; }

 private:
  enum class Kind { sphere, aabb, obb, mesh, instance };
  struct Location {
    Kind kind;
    size_t index;
  };
  template <class Prim>
  struct Shapes {
    ShapeSet<Prim> set;
    std::vector<uint8_t> enabled;
  };
  struct MeshItem {
    std::shared_ptr<const MeshData> data;
    rp_id id;
    bool enabled;
    bool placed;           // given a transform: traced as an instance of `alone`
    glm::dmat4 transform;  // world from local, when placed
    std::shared_ptr<const Level> alone;  // this mesh as a level of its own, built when first placed
  };
  struct InstanceItem {
    std::shared_ptr<const Level> level;
    glm::dmat4 transform;
    rp_id id;
    bool enabled;
  };

  // Throws unless every id is new to the scene and to the batch, and not RP_INVALID_ID.
  // where(i) names item i in messages ("spheres[3].id").
  template <class IdOf, class Where>
  void check_new_ids(size_t count, const IdOf& id_of, const Where& where) const;
  // Records where items [0, count) will be (at first, first + 1, ...): all of them, or on failure
  // (out of memory) none.
  template <class IdOf>
  void insert_locations(size_t count, const IdOf& id_of, Kind kind, size_t first);
  template <class Prim, class Item>
  void append(Shapes<Prim>& shapes, Kind kind, std::vector<Prim> prims, const Item* items, size_t count,
              const char* name);
  template <class Prim, class Item>
  void update(Shapes<Prim>& shapes, Kind kind, std::vector<Prim> prims, const Item* items, size_t count,
              const char* name);
  const Location& find(rp_id id) const;  // throws RP_ERROR_INVALID_OPERATION for an unknown id
  template <class Prim>
  void remove_shape(Shapes<Prim>& shapes, size_t index);
  std::shared_ptr<const Level> build_own_level(bool dynamic);
  // When only shape values changed and nothing but this scene holds its own level: refits that
  // level in place (blocking new queries meanwhile) and returns true.
  bool refit_own_level();

  std::shared_ptr<Context> context_;

  std::mutex edit_mutex_;  // serialises changes and commits
  Shapes<SpherePrim> spheres_;
  Shapes<AabbPrim> aabbs_;
  Shapes<ObbPrim> obbs_;
  std::vector<MeshItem> meshes_;
  std::vector<InstanceItem> instances_;
  std::unordered_map<rp_id, Location> where_;
  bool own_changed_ = true;  // shapes or unplaced meshes added, removed, enabled or disabled since the last commit
  bool own_moved_ = false;   // shape values updated since the last commit
  bool top_changed_ = true;  // instances or placed meshes changed
  std::shared_ptr<const Level> own_;  // the own level of the last commit
  MemoryCharge shapes_charge_;        // for spheres_, aabbs_ and obbs_
  size_t shape_bytes() const;

  // Queries share it while they trace; an in-place refit takes it whole, or rebuilds instead.
  // Taken before snapshot_mutex_ where both are.
  mutable std::shared_mutex refit_gate_;
  mutable std::mutex snapshot_mutex_;
  std::shared_ptr<const Snapshot> snapshot_;
};

}  // namespace rp
