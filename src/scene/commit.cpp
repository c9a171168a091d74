// How a commit publishes: the world BLAS is refitted or rebuilt, the top level built, and the
// new snapshot swapped in for queries.
#include "scene/scene.hpp"

#include "core/error.hpp"
#include "scene/object_bounds.hpp"
#include "scene/transform.hpp"

#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include <algorithm>

namespace rp {

Snapshot::~Snapshot() {
  if (instance_top) rtcReleaseScene(instance_top);
}

void Snapshot::bounds(double lo[3], double hi[3]) const {
  for (int k = 0; k < 3; ++k) {
    lo[k] = INFINITY;
    hi[k] = -INFINITY;
  }
  if (top) {
    RTCBounds b;
    rtcGetSceneBounds(top, &b);
    const float low[3] = {b.lower_x, b.lower_y, b.lower_z}, high[3] = {b.upper_x, b.upper_y, b.upper_z};
    for (int k = 0; k < 3; ++k) {
      lo[k] = low[k];
      hi[k] = high[k];
    }
  }
  if (wire_top.empty()) return;
  for (int k = 0; k < 3; ++k) {
    lo[k] = std::min(lo[k], double(wire_top.nodes[0].lo[k]));
    hi[k] = std::max(hi[k], double(wire_top.nodes[0].hi[k]));
  }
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

// The spectral norm of m's linear part (the square root of the largest eigenvalue of its Gram
// matrix, in closed form), rounded up a little so that it never falls short of it.
double largest_stretch(const glm::dmat4& m) {
  const glm::dmat3 a(m);
  const glm::dmat3 g = glm::transpose(a) * a;
  const double off = g[0][1] * g[0][1] + g[0][2] * g[0][2] + g[1][2] * g[1][2];
  double largest;
  if (off == 0.0) {
    largest = std::max({g[0][0], g[1][1], g[2][2]});
  } else {
    const double q = (g[0][0] + g[1][1] + g[2][2]) / 3.0;
    const double p2 = (g[0][0] - q) * (g[0][0] - q) + (g[1][1] - q) * (g[1][1] - q) + (g[2][2] - q) * (g[2][2] - q) +
                      2.0 * off;
    const double p = std::sqrt(p2 / 6.0);
    const glm::dmat3 c = (g - q * glm::dmat3(1.0)) / p;
    const double r = std::min(1.0, std::max(-1.0, glm::determinant(c) / 2.0));
    largest = q + 2.0 * p * std::cos(std::acos(r) / 3.0);
    // Whatever rounding did, no eigenvalue exceeds the trace.
    largest = std::min(largest * (1.0 + 1e-6), g[0][0] + g[1][1] + g[2][2]);
  }
  return std::sqrt(largest) * (1.0 + 1e-6);
}

// The points and lines of the snapshot's BLASes as placed (transforms as traced), and the tree
// over their world boxes.
void place_wires(Context& context, Snapshot& next, const std::vector<glm::dmat4>& transforms) {
  auto add = [&](const Blas& blas, const glm::dmat4& traced, rp_id id, uint32_t mask, bool world) {
    if (!blas.wires) return;
    const glm::dmat4 inverse = glm::inverse(traced);
    next.wire_placements.push_back(WirePlacement{&blas, traced, inverse, largest_stretch(inverse), id, mask, world});
    next.wire_max_pixel_radius = std::max(next.wire_max_pixel_radius, blas.wires->max_pixel_radius);
    next.wire_max_world_radius = std::max(next.wire_max_world_radius, blas.wires->max_world_radius);
  };
  if (next.placements.empty()) {
    if (next.world) add(*next.world, relative_to(next.origin, glm::dmat4(1.0)), 0, kAllLayers, true);
  } else {
    for (size_t i = 0; i < next.placements.size(); ++i) {
      const Placement& p = next.placements[i];
      add(*p.blas, transforms[i], p.id, p.mask, p.world_geometry);
    }
  }
  if (next.wire_placements.empty()) return;
  std::vector<float> lo, hi;
  for (const WirePlacement& w : next.wire_placements) {
    const BoxNode& root = w.blas->wires->tree.nodes[0];
    Bounds box;
    for (int c = 0; c < 8; ++c)
      box.add(glm::dvec3(w.world_from_local * glm::dvec4(c & 1 ? root.hi[0] : root.lo[0],
                                                         c & 2 ? root.hi[1] : root.lo[1],
                                                         c & 4 ? root.hi[2] : root.lo[2], 1.0)));
    float flo[3], fhi[3];
    to_floats(box, flo, fhi);
    lo.insert(lo.end(), flo, flo + 3);
    hi.insert(hi.end(), fhi, fhi + 3);
  }
  next.wire_top = build_box_tree(context, lo, hi);
}

}  // namespace

BlasContents Scene::enabled_shapes() const {
  BlasContents contents;
  copy_enabled(spheres_, contents.spheres);
  copy_enabled(aabbs_, contents.aabbs);
  copy_enabled(obbs_, contents.obbs);
  copy_enabled(capsules_, contents.capsules);
  copy_enabled(cylinders_, contents.cylinders);
  copy_enabled(custom_, contents.custom);
  copy_enabled(tapered_capsules_, contents.tapered_capsules);
  copy_enabled(tapered_cylinders_, contents.tapered_cylinders);
  return contents;
}

std::shared_ptr<Blas> Scene::build_world_blas(bool dynamic) {
  BlasContents contents = enabled_shapes();
  for (const MeshItem& mesh : meshes_)
    if (mesh.enabled && !mesh.own_blas()) contents.meshes.push_back(MeshEntry{mesh.data, mesh.id, mesh.mask});
  if (contents.empty()) return nullptr;
  return build_blas(context_, std::move(contents), dynamic);
}

bool Scene::refit_and_publish(const RefitPlan& plan, const std::shared_ptr<const Snapshot>& next,
                              std::shared_ptr<const Snapshot>& previous) {
  // Every query holding a snapshot with a refittable BLAS took its share of the gate with the
  // snapshot, under snapshot_mutex_, which is held here throughout: so the gate taken whole means
  // no query holds such a BLAS, and none can take one until the refit is done.
  std::lock_guard<std::mutex> snapshot_lock(snapshot_mutex_);
  std::unique_lock<std::shared_mutex> gate(refit_gate_, std::try_to_lock);
  if (!gate.owns_lock()) return false;
  // From here the published state changes: Embree's memory for it is not refused half-way (the
  // refits replace what the BLASes hold, and the top level was built once already).
  const MemoryBudget::Unrefusable unrefusable(*context_->budget());
  std::vector<const Blas*> refitted;
  if (plan.world) {
    refit_shapes(*world_, plan.moved_shapes);
    refitted.push_back(world_.get());
  }
  for (size_t index : plan.meshes) {
    MeshItem& mesh = meshes_[index];
    refit_mesh(*mesh.alone, *mesh.data);
    mesh.data = mesh.alone->contents.meshes[0].data;  // holds the new vertices now: one copy
    mesh.deformed = false;
    refitted.push_back(mesh.alone.get());
  }
  // The refitted BLASes' bounds changed under their instances in the top level that queries will
  // trace; a top level that places none of them is left alone (queries on it may not hold the gate).
  const Snapshot* traced = next ? next.get() : snapshot_.get();
  if (traced && traced->instance_top) {
    bool touched = false;
    for (size_t i = 0; i < traced->placements.size(); ++i)
      if (std::find(refitted.begin(), refitted.end(), traced->placements[i].blas.get()) != refitted.end()) {
        rtcCommitGeometry(rtcGetGeometry(traced->instance_top, unsigned(i)));
        touched = true;
      }
    if (touched) commit_scene(*context_, traced->instance_top, "refitting the top-level scene");
  }
  if (next) {
    previous = std::move(snapshot_);
    snapshot_ = next;
  }
  return true;
}

Scene::RefitPlan Scene::plan_refits() const {
  RefitPlan plan;
  if (world_changed_ || !snapshot_) return plan;  // the world BLAS is rebuilt, or there is none yet
  if (world_moved_ && world_ && world_->dynamic) {
    plan.moved_shapes = enabled_shapes();
    plan.world = can_refit_shapes(*world_, plan.moved_shapes);
  }
  if (meshes_deformed_)
    for (size_t i = 0; i < meshes_.size(); ++i)
      if (meshes_[i].deformed && meshes_[i].alone && can_refit_mesh(*meshes_[i].alone, *meshes_[i].data))
        plan.meshes.push_back(i);
  return plan;
}

void Scene::build_top(Snapshot& next, const std::vector<size_t>& refitted_later) {
  next.origin = origin_;
  std::vector<glm::dmat4> transforms;  // as traced: relative to the origin
  auto place = [&](const std::shared_ptr<const Blas>& blas, const glm::dmat4& world_from_local, rp_id id, uint32_t mask,
                   bool world) {
    if (blas->contents.empty()) return;
    const glm::dmat4 traced = relative_to(next.origin, world_from_local);
    Placement placement{blas, id, mask, world, {}, traced};
    normal_matrix(world_from_local, placement.normal);
    next.origin_limit = std::min(next.origin_limit, static_cast<float>(origin_limit(traced)));
    next.placements.push_back(std::move(placement));
    transforms.push_back(traced);
  };
  for (const InstanceItem& instance : instances_)
    if (instance.enabled) place(instance.blas, instance.transform, instance.id, instance.mask, false);
  for (size_t index = 0; index < meshes_.size(); ++index) {
    MeshItem& mesh = meshes_[index];
    if (!mesh.own_blas()) continue;
    // A deformed mesh not refitted in place gets a new BLAS, so that queries on the last
    // snapshot keep the vertices they trace.
    const bool refitted = std::find(refitted_later.begin(), refitted_later.end(), index) != refitted_later.end();
    if (!mesh.alone || (mesh.deformed && !refitted)) {
      BlasContents contents;
      contents.meshes.push_back(MeshEntry{mesh.data, 0});
      mesh.alone = build_blas(context_, std::move(contents), mesh.deforming, mesh.deforming);
      mesh.deformed = false;
    }
    if (!mesh.enabled) continue;
    place(mesh.alone, mesh.placed ? mesh.transform : glm::dmat4(1.0), mesh.id, mesh.mask, false);
    if (mesh.deforming) next.has_deforming_meshes = true;
  }
  // The world BLAS is traced as it is only from the world's own origin.
  if (next.placements.empty() && next.origin == glm::dvec3(0.0)) {
    next.top = next.world ? next.world->scene : nullptr;
    place_wires(*context_, next, transforms);
    return;
  }
  if (next.world) place(next.world, glm::dmat4(1.0), 0, kAllLayers, true);
  place_wires(*context_, next, transforms);
  if (next.placements.empty()) return;  // an empty scene under a moved origin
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
  Stats& stats = context_->stats();
  std::shared_ptr<const Snapshot> previous;  // released outside the locks: that may free a lot

  // Moved shapes and deformed meshes are refitted in place when their BLASes allow it and no query
  // holds the gate. Everything that can still fail (a rebuilt world BLAS, new BLASes for the other
  // deformed meshes, a new top level over the BLASes as they are) is built first, so that a
  // failure publishes nothing; refit_and_publish then cannot fail on memory.
  const RefitPlan plan = plan_refits();
  if (plan.any()) {
    bool meshes_left = false;  // deformed meshes that cannot be refitted
    for (size_t i = 0; i < meshes_.size(); ++i)
      meshes_left = meshes_left ||
                    (meshes_[i].deformed && std::find(plan.meshes.begin(), plan.meshes.end(), i) == plan.meshes.end());
    const bool world_rebuilt = world_moved_ && !plan.world;
    std::shared_ptr<Snapshot> next;
    if (top_changed_ || meshes_left || world_rebuilt) {
      next = std::make_shared<Snapshot>();
      next->context = context_;
      next->world = world_rebuilt ? build_world_blas(true) : world_;
      build_top(*next, plan.meshes);
    }
    if (refit_and_publish(plan, next, previous)) {
      if (next) world_ = std::const_pointer_cast<Blas>(next->world);
      const bool rebuilt = world_rebuilt || meshes_left;
      world_moved_ = meshes_deformed_ = top_changed_ = false;
      ++commits_;
      last_refitted_ = true;
      last_rebuilt_ = rebuilt;
      if (stats.enabled()) stats.count_commit(true, rebuilt);
      return;
    }
    // A query holds the gate: what would have been refitted is rebuilt below instead.
  }

  // The world BLAS is rebuilt when objects came, went or were hidden, or when shapes moved and it
  // could not be refitted (then as a dynamic one, refittable from the next move on). Deformed
  // meshes get new BLASes in build_top.
  std::shared_ptr<Blas> world = world_;
  bool rebuilt = false;
  if (world_changed_ || !snapshot_) {
    world = build_world_blas(world_ && world_->dynamic);
    rebuilt = true;
  } else if (world_moved_) {
    world = build_world_blas(true);
    rebuilt = true;
  }
  for (const MeshItem& mesh : meshes_) rebuilt = rebuilt || mesh.deformed;

  auto next = std::make_shared<Snapshot>();
  next->context = context_;
  next->world = world;
  build_top(*next, {});
  {
    std::lock_guard<std::mutex> snapshot_lock(snapshot_mutex_);
    previous = std::move(snapshot_);
    snapshot_ = next;
  }
  world_ = std::move(world);
  world_changed_ = world_moved_ = top_changed_ = meshes_deformed_ = false;
  ++commits_;
  last_refitted_ = false;
  last_rebuilt_ = rebuilt;
  if (stats.enabled()) stats.count_commit(false, rebuilt);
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
