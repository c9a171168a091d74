#include "scene/blas.hpp"

#include "scene/spatial_order.hpp"

#include <algorithm>

namespace rp {

Blas::~Blas() {
  if (scene) rtcReleaseScene(scene);
}

void Blas::bounds(float lo[3], float hi[3]) const {
  RTCBounds b;
  rtcGetSceneBounds(scene, &b);
  const float low[3] = {b.lower_x, b.lower_y, b.lower_z}, high[3] = {b.upper_x, b.upper_y, b.upper_z};
  for (int k = 0; k < 3; ++k) {
    lo[k] = low[k];
    hi[k] = high[k];
  }
  if (!wires) return;
  const BoxNode& root = wires->tree.nodes[0];
  for (int k = 0; k < 3; ++k) {
    lo[k] = std::min(lo[k], root.lo[k]);
    hi[k] = std::max(hi[k], root.hi[k]);
  }
}

rp_id Blas::object_id(unsigned geometry, unsigned primitive) const {
  switch (geometry) {
    case kSphereGeometry: return contents.spheres.ids[primitive];
    case kAabbGeometry: return contents.aabbs.ids[primitive];
    case kObbGeometry: return contents.obbs.ids[primitive];
    case kCapsuleGeometry: return contents.capsules.ids[primitive];
    case kCylinderGeometry: return contents.cylinders.ids[primitive];
    case kCustomGeometry: return contents.custom.ids[primitive];
    case kTaperedCapsuleGeometry: return contents.tapered_capsules.ids[primitive];
    case kTaperedCylinderGeometry: return contents.tapered_cylinders.ids[primitive];
    default: return contents.meshes[geometry - kFirstMeshGeometry].id;
  }
}

namespace {

template <class Prim>
uint32_t mask_in(const ShapeSet<Prim>& set, unsigned primitive) {
  return set.masks.empty() ? kAllLayers : set.masks[primitive];
}

}  // namespace

uint32_t Blas::object_mask(unsigned geometry, unsigned primitive) const {
  switch (geometry) {
    case kSphereGeometry: return mask_in(contents.spheres, primitive);
    case kAabbGeometry: return mask_in(contents.aabbs, primitive);
    case kObbGeometry: return mask_in(contents.obbs, primitive);
    case kCapsuleGeometry: return mask_in(contents.capsules, primitive);
    case kCylinderGeometry: return mask_in(contents.cylinders, primitive);
    case kCustomGeometry: return mask_in(contents.custom, primitive);
    case kTaperedCapsuleGeometry: return mask_in(contents.tapered_capsules, primitive);
    case kTaperedCylinderGeometry: return mask_in(contents.tapered_cylinders, primitive);
    default: return contents.meshes[geometry - kFirstMeshGeometry].mask;
  }
}

namespace {

// Attaches a new geometry under a fixed id and drops our reference: the scene keeps it alive.
void attach(RTCScene scene, RTCGeometry geometry, unsigned id) {
  if (!geometry) return;
  rtcAttachGeometryByID(scene, geometry, id);
  rtcReleaseGeometry(geometry);
  check_embree("attaching a geometry");
}

}  // namespace

namespace {

// In a dynamic BLAS, shape geometries are refitted rather than rebuilt when they move.
RTCGeometry refittable(RTCGeometry geometry, bool dynamic) {
  if (dynamic && geometry) {
    rtcSetGeometryBuildQuality(geometry, RTC_BUILD_QUALITY_REFIT);
    rtcCommitGeometry(geometry);
  }
  return geometry;
}

// Stores a set's shapes in spatial order, remembering where each came from.
template <class Prim>
void store_spatially(Context& context, ShapeSet<Prim>& set) {
  const size_t n = set.prims.size();
  std::vector<float> centers(3 * n);
  for (size_t i = 0; i < n; ++i) center_of(set.prims[i], &centers[3 * i]);
  set.source = spatial_order(context, centers.data(), n);
  std::vector<Prim> prims(n);
  std::vector<rp_id> ids(n);
  for (size_t i = 0; i < n; ++i) {
    prims[i] = set.prims[set.source[i]];
    ids[i] = set.ids[set.source[i]];
  }
  set.prims.swap(prims);
  set.ids.swap(ids);
  if (!set.masks.empty()) {
    std::vector<uint32_t> masks(n);
    for (size_t i = 0; i < n; ++i) masks[i] = set.masks[set.source[i]];
    set.masks.swap(masks);
  }
}

RTCGeometry new_shape_geometry(RTCDevice device, const std::vector<SpherePrim>& p) {
  return new_sphere_geometry(device, p);
}
RTCGeometry new_shape_geometry(RTCDevice device, const std::vector<AabbPrim>& p) {
  return new_aabb_geometry(device, p);
}
RTCGeometry new_shape_geometry(RTCDevice device, const std::vector<ObbPrim>& p) { return new_obb_geometry(device, p); }
RTCGeometry new_shape_geometry(RTCDevice device, const std::vector<CapsulePrim>& p) {
  return new_capsule_geometry(device, p);
}
RTCGeometry new_shape_geometry(RTCDevice device, const std::vector<CylinderPrim>& p) {
  return new_cylinder_geometry(device, p);
}
RTCGeometry new_shape_geometry(RTCDevice device, const std::vector<CustomPrim>& p) {
  return new_custom_geometry(device, p);
}
RTCGeometry new_shape_geometry(RTCDevice device, const std::vector<TaperedCapsulePrim>& p) {
  return new_tapered_capsule_geometry(device, p);
}
RTCGeometry new_shape_geometry(RTCDevice device, const std::vector<TaperedCylinderPrim>& p) {
  return new_tapered_cylinder_geometry(device, p);
}

template <class Prim>
bool same_ids(const ShapeSet<Prim>& stored, const ShapeSet<Prim>& given) {
  if (stored.ids.size() != given.ids.size()) return false;
  for (size_t i = 0; i < stored.ids.size(); ++i)
    if (stored.ids[i] != given.ids[stored.source[i]]) return false;
  return true;
}

template <class Prim>
void take_values(ShapeSet<Prim>& stored, const ShapeSet<Prim>& given) {
  for (size_t i = 0; i < stored.prims.size(); ++i) stored.prims[i] = given.prims[stored.source[i]];
}

}  // namespace

void commit_scene(Context& context, RTCScene scene, const char* what) {
  hand_over(build_token());
  context.run([scene, what] {
    rtcCommitScene(scene);
    check_embree(what);
  });
  take_over(build_token());
}

std::shared_ptr<Blas> build_blas(const std::shared_ptr<Context>& context, BlasContents contents, bool dynamic,
                                 bool refittable_meshes) {
  auto blas = std::make_shared<Blas>();
  blas->context = context;
  blas->charge = MemoryCharge(context->budget(), contents.stored_shape_bytes(), "the committed shapes");
  blas->contents = std::move(contents);
  blas->dynamic = dynamic;
  blas->contents.each_shape_set([&](auto& set, unsigned) { store_spatially(*context, set); });
  const BlasContents& c = blas->contents;
  RTCDevice device = context->device();
  blas->scene = rtcNewScene(device);
  check_embree("creating a scene");
  // Robust traversal: rays that graze a bounding box edge, or a shared triangle edge, are not lost.
  // The context filter is how queries apply masks, ignore lists and culling to triangles.
  const RTCSceneFlags flags = RTCSceneFlags(RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
  rtcSetSceneFlags(blas->scene, dynamic ? RTCSceneFlags(flags | RTC_SCENE_FLAG_DYNAMIC) : flags);
  // Embree honours per-geometry refitting only in its two-level (low quality) scene mode, whose
  // builder puts several shapes in a leaf: a dynamic BLAS traces slower than a static one.
  if (dynamic) rtcSetSceneBuildQuality(blas->scene, RTC_BUILD_QUALITY_LOW);
  c.each_shape_set([&](const auto& set, unsigned geometry) {
    if (!set.prims.empty()) attach(blas->scene, refittable(new_shape_geometry(device, set.prims), dynamic), geometry);
  });
  blas->refittable_meshes = dynamic && refittable_meshes;
  for (size_t i = 0; i < c.meshes.size(); ++i)
    attach(blas->scene, refittable(new_mesh_geometry(device, *c.meshes[i].data), blas->refittable_meshes),
           kFirstMeshGeometry + static_cast<unsigned>(i));
  commit_scene(*context, blas->scene, "building the scene");
  blas->wires = build_wire_set(*context, c.meshes);
  return blas;
}

bool can_refit_shapes(const Blas& blas, const BlasContents& given) {
  const BlasContents& c = blas.contents;
  return blas.dynamic && same_ids(c.spheres, given.spheres) && same_ids(c.aabbs, given.aabbs) &&
         same_ids(c.obbs, given.obbs) && same_ids(c.capsules, given.capsules) &&
         same_ids(c.cylinders, given.cylinders) && same_ids(c.custom, given.custom) &&
         same_ids(c.tapered_capsules, given.tapered_capsules) && same_ids(c.tapered_cylinders, given.tapered_cylinders);
}

bool refit_shapes(Blas& blas, const BlasContents& given) {
  if (!can_refit_shapes(blas, given)) return false;
  BlasContents& c = blas.contents;
  take_values(c.spheres, given.spheres);
  take_values(c.aabbs, given.aabbs);
  take_values(c.obbs, given.obbs);
  take_values(c.capsules, given.capsules);
  take_values(c.cylinders, given.cylinders);
  take_values(c.custom, given.custom);
  take_values(c.tapered_capsules, given.tapered_capsules);
  take_values(c.tapered_cylinders, given.tapered_cylinders);
  c.each_shape_set([&](const auto& set, unsigned geometry) {
    if (!set.prims.empty()) rtcCommitGeometry(rtcGetGeometry(blas.scene, geometry));
  });
  check_embree("refitting shapes");
  commit_scene(*blas.context, blas.scene, "refitting the scene");
  return true;
}

}  // namespace rp

namespace rp {

bool can_refit_mesh(const Blas& blas, const MeshData& next) {
  if (!blas.refittable_meshes || blas.contents.meshes.size() != 1) return false;
  const MeshData& live = *blas.contents.meshes[0].data;
  const bool traced = live.triangle_count > 0 && !live.collapsed;
  const bool traced_next = next.triangle_count > 0 && !next.collapsed;
  // A shared mesh's vertices are the caller's: never written here.
  return traced && traced_next && !live.shared() && !next.shared() && live.vertex_count == next.vertex_count &&
         same_triangles(live, next);
}

bool refit_mesh(Blas& blas, const MeshData& next) {
  if (!can_refit_mesh(blas, next)) return false;
  // The BLAS's mesh data is its own (made non-const, shared only with the scene's registry,
  // which takes it back once refitted): written in place while no query reads it.
  MeshData& live = const_cast<MeshData&>(*blas.contents.meshes[0].data);
  std::copy(next.vertices.begin(), next.vertices.end(), live.vertices.begin());
  for (int k = 0; k < 3; ++k) {
    live.lo[k] = next.lo[k];
    live.hi[k] = next.hi[k];
  }
  RTCGeometry geometry = rtcGetGeometry(blas.scene, kFirstMeshGeometry);
  rtcUpdateGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0);
  rtcCommitGeometry(geometry);
  check_embree("refitting a mesh");
  commit_scene(*blas.context, blas.scene, "refitting a mesh");
  return true;
}

}  // namespace rp
