#include "scene.hpp"

#include "error.hpp"
#include "transform.hpp"
#include "validate.hpp"

#include <unordered_map>

namespace rp {

Snapshot::~Snapshot() {
  if (owned_top) rtcReleaseScene(owned_top);
}

void Snapshot::resolve(unsigned instance, unsigned geometry, unsigned primitive, float ng[3], ResolvedHit& out) const {
  const Placement* placement = instance == RTC_INVALID_GEOMETRY_ID ? nullptr : &placements[instance];
  const Level& level = placement ? *placement->level : *own;
  out.triangle = Level::is_mesh(geometry);
  out.primitive = out.triangle ? primitive : 0;
  if (!placement || placement->own) {
    out.id = level.object_id(geometry, primitive);
    out.part = 0;
    return;
  }
  out.id = placement->id;
  out.part = static_cast<uint32_t>(level.object_id(geometry, primitive));
  const float* m = placement->normal;
  const float x = ng[0], y = ng[1], z = ng[2];
  ng[0] = m[0] * x + m[3] * y + m[6] * z;
  ng[1] = m[1] * x + m[4] * y + m[7] * z;
  ng[2] = m[2] * x + m[5] * y + m[8] * z;
}

Scene::Scene(std::shared_ptr<Context> context)
    : context_(std::move(context)), shapes_charge_(context_->budget(), 0, "shapes") {}

// An id's entry in the registry (where_): a hash node and its share of the buckets, about.
constexpr size_t kRegistryBytes = 48;

size_t Scene::shape_bytes() const {
  const size_t shapes = spheres_.enabled.size() + aabbs_.enabled.size() + obbs_.enabled.size();
  return bytes_of(spheres_.set) + bytes_of(aabbs_.set) + bytes_of(obbs_.set) + shapes * (1 + kRegistryBytes);
}

template <class IdOf, class Where>
void Scene::check_new_ids(size_t count, const IdOf& id_of, const Where& where) const {
  std::unordered_map<rp_id, size_t> first_index;
  first_index.reserve(count);
  for (size_t i = 0; i < count; ++i) {
    const rp_id id = id_of(i);
    if (id == RP_INVALID_ID)
      fail(RP_ERROR_INVALID_OPERATION, where(i) + " is RP_INVALID_ID, which is reserved for misses");
    if (where_.count(id))
      fail(RP_ERROR_INVALID_OPERATION, where(i) + " " + std::to_string(id) + " is already used in this scene");
    auto inserted = first_index.emplace(id, i);
    if (!inserted.second)
      fail(RP_ERROR_INVALID_OPERATION,
           where(i) + " " + std::to_string(id) + " repeats " + where(inserted.first->second));
  }
}

template <class IdOf>
void Scene::insert_locations(size_t count, const IdOf& id_of, Kind kind, size_t first) {
  where_.reserve(where_.size() + count);
  size_t inserted = 0;
  try {
    for (; inserted < count; ++inserted) where_.emplace(id_of(inserted), Location{kind, first + inserted});
  } catch (...) {
    for (size_t i = 0; i < inserted; ++i) where_.erase(id_of(i));
    throw;
  }
}

template <class Prim, class Item>
void Scene::append(Shapes<Prim>& shapes, Kind kind, std::vector<Prim> prims, const Item* items, size_t count,
                   const char* name) {
  check_new_ids(count, [&](size_t i) { return items[i].id; }, [&](size_t i) { return element_field(name, i, "id"); });
  const size_t charged = shape_bytes();
  shapes_charge_.set(charged + count * (sizeof(Prim) + sizeof(rp_id) + 1 + kRegistryBytes), name);
  try {
    // Reserve first so that nothing can fail once the ids are taken.
    shapes.set.prims.reserve(shapes.set.prims.size() + count);
    shapes.set.ids.reserve(shapes.set.ids.size() + count);
    shapes.enabled.reserve(shapes.enabled.size() + count);
    insert_locations(count, [&](size_t i) { return items[i].id; }, kind, shapes.set.prims.size());
  } catch (...) {
    shapes_charge_.set(charged, name);  // less: never fails
    throw;
  }
  shapes.set.prims.insert(shapes.set.prims.end(), prims.begin(), prims.end());
  for (size_t i = 0; i < count; ++i) {
    shapes.set.ids.push_back(items[i].id);
    shapes.enabled.push_back(1);
  }
  if (count) own_changed_ = true;
}

void Scene::add_spheres(const rp_sphere* spheres, size_t count) {
  std::vector<SpherePrim> prims = make_sphere_prims(spheres, count, "spheres");
  std::lock_guard<std::mutex> lock(edit_mutex_);
  append(spheres_, Kind::sphere, std::move(prims), spheres, count, "spheres");
}

void Scene::add_aabbs(const rp_aabb* boxes, size_t count) {
  std::vector<AabbPrim> prims = make_aabb_prims(boxes, count, "boxes");
  std::lock_guard<std::mutex> lock(edit_mutex_);
  append(aabbs_, Kind::aabb, std::move(prims), boxes, count, "boxes");
}

void Scene::add_obbs(const rp_obb* boxes, size_t count) {
  std::vector<ObbPrim> prims = make_obb_prims(boxes, count, "boxes");
  std::lock_guard<std::mutex> lock(edit_mutex_);
  append(obbs_, Kind::obb, std::move(prims), boxes, count, "boxes");
}

void Scene::add_mesh(const rp_mesh& mesh) {
  auto data = std::make_shared<const MeshData>(make_mesh_data(mesh, context_->budget()));
  std::lock_guard<std::mutex> lock(edit_mutex_);
  check_new_ids(1, [&](size_t) { return mesh.id; }, [](size_t) { return std::string("mesh.id"); });
  meshes_.reserve(meshes_.size() + 1);
  where_.emplace(mesh.id, Location{Kind::mesh, meshes_.size()});
  meshes_.push_back(MeshItem{std::move(data), mesh.id, true, false, glm::dmat4(1.0), nullptr});
  own_changed_ = true;
}

namespace {

// Everything in the level, placed by the transform, must lie within Embree's range.
void require_level_placed_in_range(const Level& level, const glm::dmat4& transform, const std::string& what) {
  float lo[3], hi[3];
  level.bounds(lo, hi);
  require_placed_in_range(lo, hi, transform, what);
}

}  // namespace

void Scene::add_instances(const std::vector<NewInstance>& instances, const char* what) {
  std::lock_guard<std::mutex> lock(edit_mutex_);
  const size_t count = instances.size();
  check_new_ids(count, [&](size_t i) { return instances[i].id; },
                [&](size_t) { return std::string(what) + " id"; });
  for (const NewInstance& instance : instances)
    require_level_placed_in_range(*instance.level, instance.transform,
                                  std::string(what) + " id " + std::to_string(instance.id) + " under its transform");
  instances_.reserve(instances_.size() + count);
  insert_locations(count, [&](size_t i) { return instances[i].id; }, Kind::instance, instances_.size());
  for (const NewInstance& instance : instances)
    instances_.push_back(InstanceItem{instance.level, instance.transform, instance.id, true});
  if (count) top_changed_ = true;
}

const Scene::Location& Scene::find(rp_id id) const {
  auto it = where_.find(id);
  if (it == where_.end()) fail(RP_ERROR_INVALID_OPERATION, "id " + std::to_string(id) + " is not in this scene");
  return it->second;
}

void Scene::set_transform(rp_id id, const glm::dmat4& transform) {
  std::lock_guard<std::mutex> lock(edit_mutex_);
  const Location& at = find(id);
  const std::string placed = "id " + std::to_string(id) + " under this transform";
  if (at.kind == Kind::instance) {
    require_level_placed_in_range(*instances_[at.index].level, transform, placed);
    instances_[at.index].transform = transform;
    top_changed_ = true;
  } else if (at.kind == Kind::mesh) {
    MeshItem& mesh = meshes_[at.index];
    require_placed_in_range(mesh.data->lo, mesh.data->hi, transform, placed);
    if (!mesh.placed) own_changed_ = true;  // it leaves the scene's own level
    mesh.placed = true;
    mesh.transform = transform;
    top_changed_ = true;
  } else {
    fail(RP_ERROR_INVALID_OPERATION, "id " + std::to_string(id) +
                                         " is a sphere or box; move it with rp_scene_update_spheres, _aabbs or _obbs");
  }
}

template <class Prim, class Item>
void Scene::update(Shapes<Prim>& shapes, Kind kind, std::vector<Prim> prims, const Item* items, size_t count,
                   const char* name) {
  std::vector<size_t> index(count);
  std::unordered_map<rp_id, size_t> first_index;
  first_index.reserve(count);
  for (size_t i = 0; i < count; ++i) {
    const rp_id id = items[i].id;
    auto it = where_.find(id);
    if (it == where_.end())
      fail(RP_ERROR_INVALID_OPERATION,
           element_field(name, i, "id") + " " + std::to_string(id) + " is not in this scene");
    if (it->second.kind != kind)
      fail(RP_ERROR_INVALID_OPERATION, element_field(name, i, "id") + " " + std::to_string(id) + " is not a " +
                                           (kind == Kind::sphere ? "sphere" : kind == Kind::aabb ? "AABB" : "OBB"));
    auto inserted = first_index.emplace(id, i);
    if (!inserted.second)
      fail(RP_ERROR_INVALID_OPERATION, element_field(name, i, "id") + " " + std::to_string(id) + " repeats " +
                                           element_field(name, inserted.first->second, "id"));
    index[i] = it->second.index;
  }
  for (size_t i = 0; i < count; ++i) shapes.set.prims[index[i]] = prims[i];
  if (count) own_moved_ = true;
}

void Scene::update_spheres(const rp_sphere* spheres, size_t count) {
  std::vector<SpherePrim> prims = make_sphere_prims(spheres, count, "spheres");
  std::lock_guard<std::mutex> lock(edit_mutex_);
  update(spheres_, Kind::sphere, std::move(prims), spheres, count, "spheres");
}

void Scene::update_aabbs(const rp_aabb* boxes, size_t count) {
  std::vector<AabbPrim> prims = make_aabb_prims(boxes, count, "boxes");
  std::lock_guard<std::mutex> lock(edit_mutex_);
  update(aabbs_, Kind::aabb, std::move(prims), boxes, count, "boxes");
}

void Scene::update_obbs(const rp_obb* boxes, size_t count) {
  std::vector<ObbPrim> prims = make_obb_prims(boxes, count, "boxes");
  std::lock_guard<std::mutex> lock(edit_mutex_);
  update(obbs_, Kind::obb, std::move(prims), boxes, count, "boxes");
}

void Scene::set_enabled(rp_id id, bool enabled) {
  std::lock_guard<std::mutex> lock(edit_mutex_);
  const Location& at = find(id);
  const uint8_t flag = enabled ? 1 : 0;
  auto toggle = [&](auto& value, bool own_level) {
    if (value == flag) return;
    value = flag;
    (own_level ? own_changed_ : top_changed_) = true;
  };
  switch (at.kind) {
    case Kind::sphere: toggle(spheres_.enabled[at.index], true); break;
    case Kind::aabb: toggle(aabbs_.enabled[at.index], true); break;
    case Kind::obb: toggle(obbs_.enabled[at.index], true); break;
    case Kind::mesh: toggle(meshes_[at.index].enabled, !meshes_[at.index].placed); break;
    case Kind::instance: toggle(instances_[at.index].enabled, false); break;
  }
}

template <class Prim>
void Scene::remove_shape(Shapes<Prim>& shapes, size_t index) {
  const size_t last = shapes.set.prims.size() - 1;
  if (index != last) {
    shapes.set.prims[index] = shapes.set.prims[last];
    shapes.set.ids[index] = shapes.set.ids[last];
    shapes.enabled[index] = shapes.enabled[last];
    where_[shapes.set.ids[index]].index = index;
  }
  shapes.set.prims.pop_back();
  shapes.set.ids.pop_back();
  shapes.enabled.pop_back();
  shapes_charge_.set(shape_bytes(), "shapes");  // less: never fails
  own_changed_ = true;
}

void Scene::remove(rp_id id) {
  std::lock_guard<std::mutex> lock(edit_mutex_);
  const Location at = find(id);
  where_.erase(id);
  switch (at.kind) {
    case Kind::sphere: remove_shape(spheres_, at.index); break;
    case Kind::aabb: remove_shape(aabbs_, at.index); break;
    case Kind::obb: remove_shape(obbs_, at.index); break;
    case Kind::mesh: {
      (meshes_[at.index].placed ? top_changed_ : own_changed_) = true;
      if (at.index + 1 != meshes_.size()) {
        meshes_[at.index] = std::move(meshes_.back());
        where_[meshes_[at.index].id].index = at.index;
      }
      meshes_.pop_back();
      break;
    }
    case Kind::instance: {
      top_changed_ = true;
      if (at.index + 1 != instances_.size()) {
        instances_[at.index] = std::move(instances_.back());
        where_[instances_[at.index].id].index = at.index;
      }
      instances_.pop_back();
      break;
    }
  }
}

namespace {

template <class Prim, class Shapes>
void copy_enabled(const Shapes& from, ShapeSet<Prim>& to) {
  for (size_t i = 0; i < from.set.prims.size(); ++i) {
    if (!from.enabled[i]) continue;
    to.prims.push_back(from.set.prims[i]);
    to.ids.push_back(from.set.ids[i]);
  }
}

// An instance of `level` under a fixed top-level id.
void attach_instance(RTCDevice device, RTCScene top, const Level& level, const glm::dmat4& transform, unsigned id) {
  RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
  check_embree("creating an instance");
  rtcSetGeometryInstancedScene(geometry, level.scene);
  float m[16];
  to_floats(transform, m);
  rtcSetGeometryTransform(geometry, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, m);
  rtcCommitGeometry(geometry);
  rtcAttachGeometryByID(top, geometry, id);
  rtcReleaseGeometry(geometry);
  check_embree("placing an instance");
}

}  // namespace

std::shared_ptr<const Level> Scene::build_own_level(bool dynamic) {
  LevelContents contents;
  copy_enabled(spheres_, contents.spheres);
  copy_enabled(aabbs_, contents.aabbs);
  copy_enabled(obbs_, contents.obbs);
  for (const MeshItem& mesh : meshes_)
    if (mesh.enabled && !mesh.placed) contents.meshes.push_back(MeshEntry{mesh.data, mesh.id});
  if (contents.empty()) return nullptr;
  return build_level(context_, std::move(contents), dynamic);
}

bool Scene::refit_own_level() {
  if (!own_ || !own_->dynamic) return false;
  // No query is tracing while the gate is held whole, and queries that start meanwhile wait for
  // it; the gate's release orders the refit's writes before their reads.
  std::unique_lock<std::shared_mutex> gate(refit_gate_, std::try_to_lock);
  if (!gate.owns_lock()) return false;
  std::lock_guard<std::mutex> snapshot_lock(snapshot_mutex_);
  // Every holder of the own level must be this scene or its current snapshot, and the snapshot
  // must be held by nobody else (a query's snapshot is released before its share of the gate).
  if (snapshot_ && snapshot_.use_count() != 1) return false;
  long holders = 1;
  if (snapshot_) {
    holders += snapshot_->own == own_;
    for (const Placement& placement : snapshot_->placements) holders += placement.level == own_;
  }
  if (own_.use_count() != holders) return false;
  Level& level = const_cast<Level&>(*own_);  // built non-const by build_level; nobody else sees it now
  LevelContents given;  // as build_own_level gives them
  copy_enabled(spheres_, given.spheres);
  copy_enabled(aabbs_, given.aabbs);
  copy_enabled(obbs_, given.obbs);
  if (!refit_shapes(level, given)) return false;
  if (snapshot_ && snapshot_->owned_top) {
    // The own level's bounds changed under its instance in the top level.
    for (size_t i = 0; i < snapshot_->placements.size(); ++i)
      if (snapshot_->placements[i].own) rtcCommitGeometry(rtcGetGeometry(snapshot_->owned_top, unsigned(i)));
    commit_scene(*context_, snapshot_->owned_top, "refitting the top-level scene");
  }
  return true;
}

void Scene::commit() {
  std::lock_guard<std::mutex> lock(edit_mutex_);
  if (!own_changed_ && !own_moved_ && !top_changed_ && snapshot_) return;

  // Shapes that only moved are refitted in place when nobody is tracing them; otherwise the own
  // level is rebuilt, as a dynamic (refittable) one once its shapes have moved.
  std::shared_ptr<const Level> own;  // taken only after the refit check, which counts holders
  if (own_changed_ || !snapshot_) {
    own = build_own_level(own_ && own_->dynamic);
  } else if (own_moved_) {
    if (refit_own_level()) {
      own_moved_ = false;
      if (!top_changed_) return;
      own = own_;
    } else {
      own = build_own_level(true);
    }
  } else {
    own = own_;
  }

  auto next = std::make_shared<Snapshot>();
  next->context = context_;
  next->own = own;

  // The top level: instances, meshes given a transform, and (if there are any of those) the
  // scene's own level at identity.
  std::vector<glm::dmat4> transforms;
  auto place = [&](const std::shared_ptr<const Level>& level, const glm::dmat4& transform, rp_id id, bool own) {
    if (level->contents.empty()) return;
    Placement placement{level, id, own, {}};
    normal_matrix(transform, placement.normal);
    if (!own) next->origin_limit = std::min(next->origin_limit, static_cast<float>(origin_limit(transform)));
    next->placements.push_back(std::move(placement));
    transforms.push_back(transform);
  };
  for (const InstanceItem& instance : instances_)
    if (instance.enabled) place(instance.level, instance.transform, instance.id, false);
  for (MeshItem& mesh : meshes_) {
    if (!mesh.enabled || !mesh.placed) continue;
    if (!mesh.alone) {
      LevelContents contents;
      contents.meshes.push_back(MeshEntry{mesh.data, 0});
      mesh.alone = build_level(context_, std::move(contents));
    }
    place(mesh.alone, mesh.transform, mesh.id, false);
  }
  if (next->placements.empty()) {
    next->top = next->own ? next->own->scene : nullptr;
  } else {
    if (next->own) place(next->own, glm::dmat4(1.0), 0, true);
    RTCDevice device = context_->device();
    next->owned_top = rtcNewScene(device);
    check_embree("creating the top-level scene");
    rtcSetSceneFlags(next->owned_top, RTC_SCENE_FLAG_ROBUST);
    for (size_t i = 0; i < next->placements.size(); ++i)
      attach_instance(device, next->owned_top, *next->placements[i].level, transforms[i], static_cast<unsigned>(i));
    commit_scene(*context_, next->owned_top, "building the top-level scene");
    next->top = next->owned_top;
  }

  std::shared_ptr<const Snapshot> previous;  // released outside the lock: that may free a lot
  {
    std::lock_guard<std::mutex> snapshot_lock(snapshot_mutex_);
    previous = std::move(snapshot_);
    snapshot_ = next;
  }
  own_ = next->own;
  own_changed_ = own_moved_ = top_changed_ = false;
}

std::shared_ptr<const Snapshot> Scene::snapshot() const {
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  return snapshot_;
}

QueryState Scene::begin_query() const {
  QueryState state;
  state.snapshot = snapshot();
  // Only a dynamic own level is ever refitted in place. A refit that began before the snapshot was
  // taken has finished (it holds snapshot_mutex_ throughout); one that begins after it sees this
  // query hold the snapshot and rebuilds instead, or waits for the gate's share taken here.
  if (state.snapshot && state.snapshot->own && state.snapshot->own->dynamic)
    state.gate = std::shared_lock<std::shared_mutex>(refit_gate_);
  return state;
}

}  // namespace rp
