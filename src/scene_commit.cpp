// How a commit publishes: the world BLAS is refitted or rebuilt, the top level built, and the
// new snapshot swapped in for queries.
#include "scene.hpp"

#include "error.hpp"
#include "transform.hpp"

#include <algorithm>

namespace rp {

Snapshot::~Snapshot() {
  if (instance_top) rtcReleaseScene(instance_top);
}

void Snapshot::resolve(unsigned instance, unsigned geometry, unsigned primitive, float ng[3], ResolvedHit& out) const {
  const Placement* placement = instance == RTC_INVALID_GEOMETRY_ID ? nullptr : &placements[instance];
  const Blas& blas = placement ? *placement->blas : *world;
  out.triangle = Blas::is_mesh(geometry);
  out.primitive = out.triangle ? primitive : 0;
  if (!placement || placement->world_geometry) {
    out.id = blas.object_id(geometry, primitive);
    out.part = 0;
    return;
  }
  out.id = placement->id;
  out.part = static_cast<uint32_t>(blas.object_id(geometry, primitive));
  const float* m = placement->normal;
  const float x = ng[0], y = ng[1], z = ng[2];
  ng[0] = m[0] * x + m[3] * y + m[6] * z;
  ng[1] = m[1] * x + m[4] * y + m[7] * z;
  ng[2] = m[2] * x + m[5] * y + m[8] * z;
}

namespace {

template <class Prim, class Shapes>
void copy_enabled(const Shapes& from, ShapeSet<Prim>& to) {
  for (size_t i = 0; i < from.set.prims.size(); ++i) {
    if (!from.enabled[i]) continue;
    to.prims.push_back(from.set.prims[i]);
    to.ids.push_back(from.set.ids[i]);
    to.masks.push_back(from.set.masks[i]);
  }
}

// An instance of `blas` under a fixed top-level id.
void attach_instance(RTCDevice device, RTCScene top, const Blas& blas, const glm::dmat4& transform, unsigned id) {
  RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
  check_embree("creating an instance");
  rtcSetGeometryInstancedScene(geometry, blas.scene);
  float m[16];
  to_floats(transform, m);
  rtcSetGeometryTransform(geometry, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, m);
  rtcCommitGeometry(geometry);
  rtcAttachGeometryByID(top, geometry, id);
  rtcReleaseGeometry(geometry);
  check_embree("placing an instance");
}

}  // namespace

BlasContents Scene::enabled_shapes() const {
  BlasContents contents;
  copy_enabled(spheres_, contents.spheres);
  copy_enabled(aabbs_, contents.aabbs);
  copy_enabled(obbs_, contents.obbs);
  return contents;
}

std::shared_ptr<Blas> Scene::build_world_blas(bool dynamic) {
  BlasContents contents = enabled_shapes();
  for (const MeshItem& mesh : meshes_)
    if (mesh.enabled && !mesh.own_blas()) contents.meshes.push_back(MeshEntry{mesh.data, mesh.id, mesh.mask});
  if (contents.empty()) return nullptr;
  return build_blas(context_, std::move(contents), dynamic);
}

bool Scene::refit_in_place(bool refit_world, bool refit_meshes, bool& world_refitted, size_t& meshes_refitted) {
  world_refitted = false;
  meshes_refitted = 0;
  // Every query holding a snapshot with a refittable BLAS took its share of the gate with the
  // snapshot, under snapshot_mutex_, which is held here throughout: so the gate taken whole means
  // no query holds such a BLAS, and none can take one until the refit is done.
  std::lock_guard<std::mutex> snapshot_lock(snapshot_mutex_);
  std::unique_lock<std::shared_mutex> gate(refit_gate_, std::try_to_lock);
  if (!gate.owns_lock()) return false;
  if (refit_world && world_ && world_->dynamic) world_refitted = refit_shapes(*world_, enabled_shapes());
  std::vector<const Blas*> refitted;
  for (MeshItem& mesh : meshes_) {
    if (!refit_meshes || !mesh.deformed || !mesh.alone || !refit_mesh(*mesh.alone, *mesh.data)) continue;
    mesh.data = mesh.alone->contents.meshes[0].data;  // holds the new vertices now: one copy
    mesh.deformed = false;
    refitted.push_back(mesh.alone.get());
  }
  meshes_refitted = refitted.size();
  if (snapshot_ && snapshot_->instance_top && (world_refitted || !refitted.empty())) {
    // The refitted BLASes' bounds changed under their instances in the top level.
    for (size_t i = 0; i < snapshot_->placements.size(); ++i) {
      const Placement& placement = snapshot_->placements[i];
      if ((placement.world_geometry && world_refitted) ||
          std::find(refitted.begin(), refitted.end(), placement.blas.get()) != refitted.end())
        rtcCommitGeometry(rtcGetGeometry(snapshot_->instance_top, unsigned(i)));
    }
    commit_scene(*context_, snapshot_->instance_top, "refitting the top-level scene");
  }
  return true;
}

void Scene::build_top(Snapshot& next) {
  std::vector<glm::dmat4> transforms;
  auto place = [&](const std::shared_ptr<const Blas>& blas, const glm::dmat4& transform, rp_id id, uint32_t mask,
                   bool world) {
    if (blas->contents.empty()) return;
    Placement placement{blas, id, mask, world, {}};
    normal_matrix(transform, placement.normal);
    if (!world) next.origin_limit = std::min(next.origin_limit, static_cast<float>(origin_limit(transform)));
    next.placements.push_back(std::move(placement));
    transforms.push_back(transform);
  };
  for (const InstanceItem& instance : instances_)
    if (instance.enabled) place(instance.blas, instance.transform, instance.id, instance.mask, false);
  for (MeshItem& mesh : meshes_) {
    if (!mesh.own_blas()) continue;
    // A deformed mesh not refitted in place gets a new BLAS, so that queries on the last
    // snapshot keep the vertices they trace.
    if (!mesh.alone || mesh.deformed) {
      BlasContents contents;
      contents.meshes.push_back(MeshEntry{mesh.data, 0});
      mesh.alone = build_blas(context_, std::move(contents), mesh.deforming, mesh.deforming);
      mesh.deformed = false;
    }
    if (!mesh.enabled) continue;
    place(mesh.alone, mesh.placed ? mesh.transform : glm::dmat4(1.0), mesh.id, mesh.mask, false);
    if (mesh.deforming) next.has_deforming_meshes = true;
  }
  if (next.placements.empty()) {
    next.top = next.world ? next.world->scene : nullptr;
    return;
  }
  if (next.world) place(next.world, glm::dmat4(1.0), 0, kAllLayers, true);
  RTCDevice device = context_->device();
  next.instance_top = rtcNewScene(device);
  check_embree("creating the top-level scene");
  rtcSetSceneFlags(next.instance_top, RTC_SCENE_FLAG_ROBUST);
  for (size_t i = 0; i < next.placements.size(); ++i)
    attach_instance(device, next.instance_top, *next.placements[i].blas, transforms[i], static_cast<unsigned>(i));
  commit_scene(*context_, next.instance_top, "building the top-level scene");
  next.top = next.instance_top;
}

void Scene::commit() {
  std::lock_guard<std::mutex> lock(edit_mutex_);
  if (!world_changed_ && !world_moved_ && !top_changed_ && !meshes_deformed_ && snapshot_) return;

  // The world BLAS: rebuilt when objects came, went or were hidden; refitted in place when shapes
  // only moved and no query holds it, else rebuilt as a dynamic (refittable) one. Deformed meshes
  // likewise: refitted in place, or given new BLASes by build_top.
  std::shared_ptr<Blas> world = world_;
  bool world_refitted = false, rebuilt = false;
  size_t meshes_refitted = 0;
  // Not when the world BLAS is rebuilt anyway: a refit is published at once, and the rebuild
  // could still fail.
  const bool refit_world = world_moved_ && !world_changed_ && snapshot_;
  const bool refit_meshes = meshes_deformed_ && !world_changed_ && snapshot_;
  const bool in_place =
      (refit_world || refit_meshes) && refit_in_place(refit_world, refit_meshes, world_refitted, meshes_refitted);
  bool meshes_left = false;  // deformed meshes that were not refitted
  for (const MeshItem& mesh : meshes_) meshes_left = meshes_left || mesh.deformed;
  if (world_changed_ || !snapshot_) {
    world = build_world_blas(world_ && world_->dynamic);
    rebuilt = true;
  } else if (world_moved_ && !world_refitted) {
    world = build_world_blas(true);
    rebuilt = true;
  }
  const bool refitted = world_refitted || meshes_refitted > 0;
  Stats& stats = context_->stats();
  if (in_place && !rebuilt && !meshes_left && !top_changed_) {  // the published snapshot traces the refits
    world_moved_ = meshes_deformed_ = false;
    ++commits_;
    last_refitted_ = true;
    last_rebuilt_ = false;
    if (stats.enabled()) stats.count_commit(true, false);
    return;
  }
  if (meshes_left) rebuilt = true;

  auto next = std::make_shared<Snapshot>();
  next->context = context_;
  next->world = world;
  build_top(*next);

  std::shared_ptr<const Snapshot> previous;  // released outside the lock: that may free a lot
  {
    std::lock_guard<std::mutex> snapshot_lock(snapshot_mutex_);
    previous = std::move(snapshot_);
    snapshot_ = next;
  }
  world_ = std::move(world);
  world_changed_ = world_moved_ = top_changed_ = meshes_deformed_ = false;
  ++commits_;
  last_refitted_ = refitted;
  last_rebuilt_ = rebuilt;
  if (stats.enabled()) stats.count_commit(refitted, rebuilt);
}

QueryState Scene::begin_query() const {
  QueryState state;
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  state.snapshot = snapshot_;
  // With the snapshot, under the same lock: a refit that holds the gate holds the lock too.
  if (state.snapshot && state.snapshot->refittable()) state.gate = std::shared_lock<std::shared_mutex>(refit_gate_);
  return state;
}

}  // namespace rp
