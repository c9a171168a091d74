// The object registry of one scene and the snapshots that commits publish to queries.
#pragma once

#include "core/ray.hpp"
#include "scene/blas.hpp"
#include "scene/object_bounds.hpp"

#include <raypick/raypick.h>

#include <glm/mat4x4.hpp>

#include <memory>
#include <mutex>
#include <shared_mutex>
#include <string>
#include <unordered_map>
#include <vector>

namespace rp {

// One instance in a snapshot's top level: a BLAS placed by a transform.
struct Placement {
  std::shared_ptr<const Blas> blas;
  rp_id id;             // what a hit reports; unused for the world geometry
  uint32_t mask;        // the object's layer mask; unused for the world geometry
  bool world_geometry;  // the scene's world BLAS, moved by -origin only: ids and masks come from the BLAS itself
  float normal[9];      // local -> world for normals, column-major 3x3
  glm::dmat4 traced;    // world (relative to the origin) from local, as given to Embree before rounding
};

// A BLAS with points or lines as a snapshot places it, for the queries that traverse their trees
// themselves (query/wire_pick.cpp).
struct WirePlacement {
  const Blas* blas;              // held by the snapshot's world or placements
  glm::dmat4 world_from_local;   // as traced: relative to the origin
  glm::dmat4 local_from_world;
  // At least the largest factor by which local_from_world lengthens a vector: a world distance r
  // is at most r * stretch in local units.
  double stretch;
  rp_id id;             // what a hit reports; unused for the world geometry
  uint32_t mask;        // unused for the world geometry
  bool world_geometry;  // ids, parts and masks come from the BLAS's entries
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
  std::shared_ptr<const Blas> world;  // the scene's world geometry: shapes and unplaced meshes; may be null
  std::vector<Placement> placements;  // by top-level geometry id; empty when there are no instances
  RTCScene top = nullptr;             // what queries trace; nullptr for an empty scene
  RTCScene instance_top = nullptr;    // the scene of instances this snapshot built and releases;
                                      // null when top is the world BLAS itself
  // Rays must start within this of the origin in every coordinate: within Embree's range, and
  // within it still once taken into every placement's local space (see origin_limit).
  float origin_limit = kMaxCoordinate;
  // The point rays and hits are relative to (rp_scene_set_origin): every placement is traced as
  // relative_to(origin, its transform).
  glm::dvec3 origin{0.0};

  Snapshot() = default;
  Snapshot(const Snapshot&) = delete;
  Snapshot& operator=(const Snapshot&) = delete;
  ~Snapshot();

  // The id and layer mask of the object a hit on Embree's (instance, geometry, primitive) is on.
  rp_id object_id(unsigned instance, unsigned geometry, unsigned primitive) const {
    const Placement* placement = instance == RTC_INVALID_GEOMETRY_ID ? nullptr : &placements[instance];
    if (placement && !placement->world_geometry) return placement->id;
    return world->object_id(geometry, primitive);
  }
  uint32_t object_mask(unsigned instance, unsigned geometry, unsigned primitive) const {
    const Placement* placement = instance == RTC_INVALID_GEOMETRY_ID ? nullptr : &placements[instance];
    if (placement && !placement->world_geometry) return placement->mask;
    return world->object_mask(geometry, primitive);
  }
  // Fills `out` and turns the normal ng from the hit object's space into world space.
  void resolve(unsigned instance, unsigned geometry, unsigned primitive, float ng[3], ResolvedHit& out) const;
  // Every BLAS with points or lines, and the tree over their world boxes (the query's frame,
  // without their radii); both empty when there are none.
  std::vector<WirePlacement> wire_placements;
  BoxTree wire_top;
  float wire_max_pixel_radius = 0.0f, wire_max_world_radius = 0.0f;  // over every placement's
  bool has_wires() const { return !wire_placements.empty(); }
  // The box around everything traced, points and lines included (lo > hi when empty).
  void bounds(double lo[3], double hi[3]) const;
  // Placements of meshes that take new vertices (rp_scene_update_mesh_vertices), refitted in place.
  bool has_deforming_meshes = false;
  // Whether a commit may refit something of this snapshot in place, so queries must hold the gate.
  bool refittable() const { return (world && world->dynamic) || has_deforming_meshes; }
};

// A BLAS placed by a transform, for rp_scene_add_instance and glTF nodes.
struct NewInstance {
  std::shared_ptr<const Blas> blas;
  glm::dmat4 transform;
  rp_id id;
};

// A query's hold on the last committed state: the snapshot and, when its world BLAS is
// refittable, a share of the scene's refit gate, so that no refit writes shapes while it traces.
struct QueryState {
  std::shared_lock<std::shared_mutex> gate;
  std::shared_ptr<const Snapshot> snapshot;  // nullptr before the first commit
};

// Throws rp::Error (RP_ERROR_INVALID_ARGUMENT) unless everything in the BLAS, placed by the
// transform, lies within Embree's range; `what` names the placement.
void require_blas_placed_in_range(const Blas& blas, const glm::dmat4& transform, const std::string& what);

// A glTF node without a mesh (a parent), for rp_scene_add_gltf: an id with a transform.
struct NewNode {
  rp_id id;
  glm::dmat4 transform;
};
// A node's place in its file's hierarchy, for RP_GLTF_CHILDREN_FOLLOW.
struct NewLink {
  rp_id id;
  rp_id parent;      // RP_INVALID_ID for a root of the file's scene
  glm::dmat4 local;  // parent from node
};

class Scene {
 public:
  explicit Scene(std::shared_ptr<Context> context);

  // Every change is atomic: validate everything, then change everything, or throw rp::Error
  // having changed nothing. Changes are seen by queries from the next commit.
  void add_spheres(const rp_sphere* spheres, size_t count);
  void add_aabbs(const rp_aabb* boxes, size_t count);
  void add_obbs(const rp_obb* boxes, size_t count);
  void add_capsules(const rp_capsule* capsules, size_t count);
  void add_cylinders(const rp_cylinder* cylinders, size_t count);
  void add_custom(const rp_custom_desc& desc);
  void add_tapered_capsules(const rp_tapered_capsule* capsules, size_t count);
  void add_tapered_cylinders(const rp_tapered_cylinder* cylinders, size_t count);
  void add_mesh(const rp_mesh& mesh);
  // Points and lines are meshes of their own kind: placed, enabled and removed as meshes are.
  void add_points(const rp_points& points);
  void add_lines(const rp_lines& lines);
  void update_points(const rp_points& points);
  void update_lines(const rp_lines& lines);
  // `what` names the batch in messages ("instance", "node").
  void add_instances(const std::vector<NewInstance>& instances, const char* what);
  // A glTF file's nodes, all or none: those with a mesh as instances, the others as nodes, and,
  // when links are given, the hierarchy along which moving a node moves its descendants.
  void add_nodes(const std::vector<NewInstance>& instances, const std::vector<NewNode>& nodes,
                 const std::vector<NewLink>& links);
  void set_transform(rp_id id, const glm::dmat4& transform);
  // From the next commit, queries are relative to this point; everything must be in range from it.
  void set_origin(const glm::dvec3& origin);
  // New vertices for a mesh (rp_scene_update_mesh_vertices): the same count, the same triangles.
  void update_mesh_vertices(rp_id id, const float* vertices, size_t vertex_count, size_t vertex_stride);
  void update_spheres(const rp_sphere* spheres, size_t count);
  void update_aabbs(const rp_aabb* boxes, size_t count);
  void update_obbs(const rp_obb* boxes, size_t count);
  void update_capsules(const rp_capsule* capsules, size_t count);
  void update_cylinders(const rp_cylinder* cylinders, size_t count);
  void update_tapered_capsules(const rp_tapered_capsule* capsules, size_t count);
  void update_tapered_cylinders(const rp_tapered_cylinder* cylinders, size_t count);
  // Asks the bounds callbacks of these custom primitives again.
  void update_custom(const rp_id* ids, size_t count);
  void set_enabled(rp_id id, bool enabled);
  void set_mask(rp_id id, uint32_t mask);
  void remove(rp_id id);
  void commit();

  // What the registry holds now, changes not yet committed included (info.cpp).
  bool contains(rp_id id) const;
  // The box around the object's geometry; lo > hi when it has none. Throws for an unknown id.
  // bounds: relative to the origin last set, rounded outward to float; bounds_world: in double.
  void bounds(rp_id id, float lo[3], float hi[3]) const;
  void bounds_world(rp_id id, double lo[3], double hi[3]) const;
  rp_scene_info info() const;

  // The last committed state (snapshot nullptr before the first commit), for a query, which
  // holds it, and so holds off in-place refits, until it is done.
  QueryState begin_query() const;
  Context& context() const { return *context_; }
  const std::shared_ptr<Context>& shared_context() const { return context_; }

 private:
  enum class Kind {
    sphere,
    aabb,
    obb,
    capsule,
    cylinder,
    custom,
    tapered_capsule,
    tapered_cylinder,
    mesh,
    instance,
    node
  };
  static const char* kind_name(Kind kind);  // "a capsule", for messages
  struct Location {
    Kind kind;
    size_t index;
  };
  template <class Prim>
  struct Shapes {
    ShapeSet<Prim> set;  // set.masks holds every shape's mask
    std::vector<uint8_t> enabled;
  };
  struct MeshItem {
    std::shared_ptr<const MeshData> data;
    rp_id id;
    bool enabled;
    uint32_t mask;
    bool placed;                  // given a transform: traced as an instance of `alone`
    glm::dmat4 transform;         // world from local, when placed
    std::shared_ptr<Blas> alone;  // this mesh as a BLAS of its own, built when first placed or deformed
    // Given new vertices once: traced as an instance of `alone` (at identity unless placed), built
    // refittable; `deformed` while new vertices wait for the commit.
    bool deforming = false;
    bool deformed = false;
    bool own_blas() const { return placed || deforming; }
  };
  struct InstanceItem {
    std::shared_ptr<const Blas> blas;
    glm::dmat4 transform;
    rp_id id;
    bool enabled;
    uint32_t mask;
    bool gltf_node;  // placed by rp_scene_add_gltf, not rp_scene_add_instance
  };

  struct NodeItem {  // a glTF node without a mesh: nothing to hit
    rp_id id;
    glm::dmat4 transform;
    bool enabled;
    uint32_t mask;
  };
  struct Link {
    rp_id parent;  // RP_INVALID_ID: a root
    std::vector<rp_id> children;
    glm::dmat4 local;  // parent from node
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
  void add_mesh_data(std::shared_ptr<const MeshData> data, rp_id id, const char* name);
  void replace_wires(std::shared_ptr<const MeshData> data, rp_id id, const char* name);
  const Location& find(rp_id id) const;  // throws RP_ERROR_INVALID_OPERATION for an unknown id
  // The box of an object's geometry relative to `origin`, in double.
  Bounds world_box(rp_id id, const glm::dvec3& origin) const;
  // The world transform of an instance or node.
  glm::dmat4 world_of(const Location& at) const;
  // set_transform for an object with a link: its descendants follow (nodes.cpp).
  void move_linked(rp_id id, const glm::dmat4& transform);
  // Takes a removed object out of the hierarchy: its children become roots where they stand.
  void unlink(rp_id id);
  template <class Prim>
  void remove_shape(Shapes<Prim>& shapes, size_t index);
  // The enabled spheres and boxes, as the world BLAS is built from them (no meshes).
  BlasContents enabled_shapes() const;
  // The world geometry's new BLAS; null when there is none.
  std::shared_ptr<Blas> build_world_blas(bool dynamic);
  // What a commit can refit in place: the world BLAS's moved shapes (moved_shapes, the enabled
  // shapes' new values), and the deformed meshes at these indices of meshes_.
  struct RefitPlan {
    bool world = false;
    BlasContents moved_shapes;
    std::vector<size_t> meshes;
    bool any() const { return world || !meshes.empty(); }
  };
  RefitPlan plan_refits() const;
  // If no query holds the gate: refits what the plan says, recommits the top level over them
  // (next's, or the published one's when next is null) and publishes next, if any, into
  // `previous`'s place, blocking new queries meanwhile. Returns whether it ran.
  bool refit_and_publish(const RefitPlan& plan, const std::shared_ptr<const Snapshot>& next,
                         std::shared_ptr<const Snapshot>& previous);
  // The top level of the snapshot being published: instances, placed meshes, and the world BLAS
  // at identity when there are any of those. Deformed meshes get new BLASes, except those at
  // refitted_later, which keep theirs to be refitted in place.
  void build_top(Snapshot& next, const std::vector<size_t>& refitted_later);

  std::shared_ptr<Context> context_;

  mutable std::mutex edit_mutex_;  // serialises changes and commits
  Shapes<SpherePrim> spheres_;
  Shapes<AabbPrim> aabbs_;
  Shapes<ObbPrim> obbs_;
  Shapes<CapsulePrim> capsules_;
  Shapes<CylinderPrim> cylinders_;
  Shapes<CustomPrim> custom_;
  Shapes<TaperedCapsulePrim> tapered_capsules_;
  Shapes<TaperedCylinderPrim> tapered_cylinders_;
  std::vector<MeshItem> meshes_;
  std::vector<InstanceItem> instances_;
  std::vector<NodeItem> nodes_;
  std::unordered_map<rp_id, Link> links_;
  std::unordered_map<rp_id, Location> where_;
  glm::dvec3 origin_{0.0};  // as last set; the snapshot's is the one queries use
  // Since the last commit: shapes or unplaced meshes added, removed, enabled or disabled; shape
  // values updated; instances or placed meshes changed.
  bool world_changed_ = true;
  bool world_moved_ = false;
  bool top_changed_ = true;
  bool meshes_deformed_ = false;  // some mesh has new vertices waiting
  // What commits did, for rp_scene_stats.
  uint64_t commits_ = 0;
  bool last_refitted_ = false, last_rebuilt_ = false;
  // The world BLAS of the last commit. Not const: the scene alone refits a dynamic one in place.
  std::shared_ptr<Blas> world_;
  MemoryCharge shapes_charge_;  // for the shapes' sets
  size_t shape_bytes() const;

  // The refit gate: queries on a refittable world BLAS share it while they trace, taking their
  // share under snapshot_mutex_ together with the snapshot; a refit holds snapshot_mutex_ and
  // tries to take the gate whole, and rebuilds instead if any query holds a share.
  mutable std::shared_mutex refit_gate_;
  mutable std::mutex snapshot_mutex_;
  std::shared_ptr<const Snapshot> snapshot_;
};

}  // namespace rp
