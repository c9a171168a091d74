// A BLAS (bottom-level acceleration structure): one Embree scene of plain geometry (shapes and
// meshes, no instances) together with the data its geometries read. A scene's world geometry
// (what was added to it directly, at world coordinates) is one BLAS; every prototype and every
// glTF mesh is another, placed by instances. A BLAS is immutable once built and shared by
// shared_ptr, so that a query never sees one change under it, with one exception: the shape
// values and mesh vertices of a dynamic BLAS, which only the scene that built it refits in place
// (refit_shapes, refit_mesh), while it holds the scene's refit gate (scene.hpp).
#pragma once

#include "core/context.hpp"
#include "scene/mesh.hpp"
#include "scene/wires.hpp"
#include "shapes/shapes.hpp"

#include <raypick/raypick.h>

#include <memory>
#include <vector>

namespace rp {

// An object's layer mask until rp_scene_set_mask changes it.
constexpr uint32_t kAllLayers = 0xFFFFFFFFu;

// Embree geometry ids within a BLAS.
enum : unsigned {
  kSphereGeometry = 0,
  kAabbGeometry = 1,
  kObbGeometry = 2,
  kCapsuleGeometry = 3,
  kCylinderGeometry = 4,
  kCustomGeometry = 5,
  kTaperedCapsuleGeometry = 6,
  kTaperedCylinderGeometry = 7,
  kFirstMeshGeometry = 8,  // mesh i has geometry id kFirstMeshGeometry + i
};

template <class Prim>
struct ShapeSet {
  std::vector<Prim> prims;
  std::vector<rp_id> ids;  // ids[i] belongs to prims[i]: an object id, or a part index in a prototype
  // masks[i] is the layer mask of object ids[i] (rp_scene_set_mask); empty in a prototype, whose
  // members take their instance's mask.
  std::vector<uint32_t> masks;
  // In a built BLAS, which stores them in spatial order: prims[i] was element source[i] of the set
  // build_blas was given. Empty in a set given to it.
  std::vector<uint32_t> source;
};

// The bytes a set keeps (its shapes, their ids and their stored order).
template <class Prim>
size_t bytes_of(const ShapeSet<Prim>& set) {
  return set.prims.size() * sizeof(Prim) + set.ids.size() * sizeof(rp_id) +
         (set.masks.size() + set.source.size()) * sizeof(uint32_t);
}

struct MeshEntry {
  std::shared_ptr<const MeshData> data;  // shared, never copied
  rp_id id;                              // an object id, or a part index in a prototype
  uint32_t mask = kAllLayers;            // its layer mask, as ShapeSet::masks
};

struct BlasContents {
  ShapeSet<SpherePrim> spheres;
  ShapeSet<AabbPrim> aabbs;
  ShapeSet<ObbPrim> obbs;
  ShapeSet<CapsulePrim> capsules;
  ShapeSet<CylinderPrim> cylinders;
  ShapeSet<CustomPrim> custom;
  ShapeSet<TaperedCapsulePrim> tapered_capsules;
  ShapeSet<TaperedCylinderPrim> tapered_cylinders;
  std::vector<MeshEntry> meshes;

  // f(set, geometry id) for each shape kind's set.
  template <class F>
  void each_shape_set(F&& f) {
    f(spheres, kSphereGeometry), f(aabbs, kAabbGeometry), f(obbs, kObbGeometry);
    f(capsules, kCapsuleGeometry), f(cylinders, kCylinderGeometry), f(custom, kCustomGeometry);
    f(tapered_capsules, kTaperedCapsuleGeometry), f(tapered_cylinders, kTaperedCylinderGeometry);
  }
  template <class F>
  void each_shape_set(F&& f) const {
    const_cast<BlasContents*>(this)->each_shape_set([&f](const auto& set, unsigned geometry) { f(set, geometry); });
  }
  bool any_shapes() const {
    bool any = false;
    each_shape_set([&any](const auto& set, unsigned) { any |= !set.prims.empty(); });
    return any;
  }
  bool empty() const { return !any_shapes() && meshes.empty(); }
  // What the shapes keep (meshes carry charges of their own), once stored in spatial order.
  size_t stored_shape_bytes() const {
    size_t bytes = 0;
    each_shape_set(
        [&bytes](const auto& set, unsigned) { bytes += bytes_of(set) + set.prims.size() * sizeof(uint32_t); });
    return bytes;
  }
};

struct Blas {
  std::shared_ptr<Context> context;  // keeps the device alive as long as the Embree scene
  BlasContents contents;
  RTCScene scene = nullptr;
  // Built for moving shapes: a two-level structure whose shape geometries can be refitted in
  // place when only their values change (Scene::commit), at some cost in tracing speed.
  bool dynamic = false;
  bool refittable_meshes = false;  // its meshes take new vertices in place (refit_mesh)
  MemoryCharge charge;             // for the shapes' copies in contents
  // Its points and lines, which Embree does not trace (wires.hpp); null when it has none.
  std::unique_ptr<WireSet> wires;

  Blas() = default;
  Blas(const Blas&) = delete;
  Blas& operator=(const Blas&) = delete;
  ~Blas();

  // The box around everything in the BLAS, points and lines included (lo > hi when it is empty).
  void bounds(float lo[3], float hi[3]) const;
  // The id (or part) stored for a hit on (geometry, primitive).
  rp_id object_id(unsigned geometry, unsigned primitive) const;
  // The layer mask stored for it (kAllLayers in a prototype).
  uint32_t object_mask(unsigned geometry, unsigned primitive) const;
  static bool is_mesh(unsigned geometry) { return geometry >= kFirstMeshGeometry; }
};

// Builds and commits a BLAS on the context's threads. refittable_meshes (in a dynamic BLAS): its
// meshes can take new vertices in place (refit_mesh).
std::shared_ptr<Blas> build_blas(const std::shared_ptr<Context>& context, BlasContents contents, bool dynamic = false,
                                 bool refittable_meshes = false);

// Builds `scene` on the context's threads; `what` names it in an Embree error. The callbacks
// Embree calls from its build threads take over build_token() first and hand it over last.
void commit_scene(Context& context, RTCScene scene, const char* what);

// Whether refit_shapes can take `given`: a dynamic BLAS, and shapes with the ids, in the order,
// that build_blas was given.
bool can_refit_shapes(const Blas& blas, const BlasContents& given);
// Takes new values for the BLAS's shapes from `given` and refits it; false, changing nothing,
// unless can_refit_shapes. Only for a BLAS that no query can be using.
bool refit_shapes(Blas& blas, const BlasContents& given);

// Whether refit_mesh can take `next`: the BLAS was built with refittable meshes, and the mesh
// gives Embree a geometry before and after (not empty or collapsed) of the same triangles.
bool can_refit_mesh(const Blas& blas, const MeshData& next);
// Takes the vertices of `next` into the BLAS's one mesh and refits it; false, changing nothing,
// unless can_refit_mesh. Only for a BLAS no query can be using.
bool refit_mesh(Blas& blas, const MeshData& next);

}  // namespace rp
