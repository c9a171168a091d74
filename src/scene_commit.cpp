// How a commit publishes: the world BLAS is refitted or rebuilt, the top level built, and the
// new snapshot swapped in for queries.
#include "scene.hpp"

#include "error.hpp"
#include "transform.hpp"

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
    if (mesh.enabled && !mesh.placed) contents.meshes.push_back(MeshEntry{mesh.data, mesh.id, mesh.mask});
  if (contents.empty()) return nullptr;
  return build_blas(context_, std::move(contents), dynamic);
}

bool Scene::refit_world_blas() {
  if (!world_ || !world_->dynamic) return false;
  // Every query holding a snapshot with this BLAS took its share of the gate with the snapshot,
  // under snapshot_mutex_, which is held here throughout: so the gate taken whole means no query
  // holds the BLAS, and none can take it until the refit is done.
  std::lock_guard<std::mutex> snapshot_lock(snapshot_mutex_);
  std::unique_lock<std::shared_mutex> gate(refit_gate_, std::try_to_lock);
  if (!gate.owns_lock()) return false;
  if (!refit_shapes(*world_, enabled_shapes())) return false;
  if (snapshot_ && snapshot_->instance_top) {
    // The world BLAS's bounds changed under its instance in the top level.
    for (size_t i = 0; i < snapshot_->placements.size(); ++i)
      if (snapshot_->placements[i].world_geometry)
        rtcCommitGeometry(rtcGetGeometry(snapshot_->instance_top, unsigned(i)));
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
    if (!mesh.enabled || !mesh.placed) continue;
    if (!mesh.alone) {
      BlasContents contents;
      contents.meshes.push_back(MeshEntry{mesh.data, 0});
      mesh.alone = build_blas(context_, std::move(contents));
    }
    place(mesh.alone, mesh.transform, mesh.id, mesh.mask, false);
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
  if (!world_changed_ && !world_moved_ && !top_changed_ && snapshot_) return;

  // The world BLAS: rebuilt when objects came, went or were hidden; refitted in place when shapes
  // only moved and no query holds it, else rebuilt as a dynamic (refittable) one.
  std::shared_ptr<Blas> world = world_;
  bool refitted = false, rebuilt = false;
  if (world_changed_ || !snapshot_) {
    world = build_world_blas(world_ && world_->dynamic);
    rebuilt = true;
  } else if (world_moved_) {
    refitted = refit_world_blas();
    if (!refitted) {
      world = build_world_blas(true);
      rebuilt = true;
    }
  }
  Stats& stats = context_->stats();
  if (refitted && !top_changed_) {  // the published snapshot already traces the refitted BLAS
    world_moved_ = false;
    if (stats.enabled()) stats.count_commit(true, false);
    return;
  }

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
  world_changed_ = world_moved_ = top_changed_ = false;
  if (stats.enabled()) stats.count_commit(refitted, rebuilt);
}

QueryState Scene::begin_query() const {
  QueryState state;
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  state.snapshot = snapshot_;
  // With the snapshot, under the same lock: a refit that holds the gate holds the lock too.
  if (state.snapshot && state.snapshot->world_is_refittable())
    state.gate = std::shared_lock<std::shared_mutex>(refit_gate_);
  return state;
}

}  // namespace rp
