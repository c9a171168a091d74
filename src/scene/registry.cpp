// The object registry: what adds, updates, removals and enabling change before a commit.
#include "scene/scene.hpp"

#include "core/error.hpp"
#include "core/validate.hpp"
#include "scene/object_bounds.hpp"
#include "scene/transform.hpp"

#include <unordered_map>

namespace rp {

Scene::Scene(std::shared_ptr<Context> context)
    : context_(std::move(context)), shapes_charge_(context_->budget(), 0, "shapes") {}

// An id's entry in the registry (where_): a hash node and its share of the buckets, about.
constexpr size_t kRegistryBytes = 48;

// Room for `extra` more elements, growing geometrically: reserve(size() + 1) would reallocate and
// move everything on every add, so adding objects one at a time would take quadratic time.
template <class Vector>
void reserve_more(Vector& v, size_t extra) {
  const size_t needed = v.size() + extra;
  if (needed > v.capacity()) v.reserve(std::max(needed, 2 * v.capacity()));
}
template <class Map>
void reserve_more_keys(Map& map, size_t extra) {
  const size_t needed = map.size() + extra;
  if (double(needed) > double(map.bucket_count()) * map.max_load_factor())
    map.reserve(std::max(needed, 2 * map.size()));
}

// Under a moved origin the scene's own shapes are traced relative to it too: each must stay within
// Embree's range there.
template <class Prim>
void require_near_origin(const std::vector<Prim>& prims, const glm::dvec3& origin, const char* name) {
  if (origin == glm::dvec3(0.0)) return;  // checked against Embree's range when made
  const glm::dmat4 traced = relative_to(origin, glm::dmat4(1.0));
  for (size_t i = 0; i < prims.size(); ++i) {
    Bounds box;
    add_bounds(box, prims[i], traced);
    for (int k = 0; k < 3; ++k)
      if (!in_range(box.lo[k], box.hi[k]))
        fail_out_of_range(box.lo[k], box.hi[k], k, element(name, i) + " relative to the origin");
  }
}

size_t Scene::shape_bytes() const {
  size_t bytes = 0;
  auto count = [&bytes](const auto& shapes) {
    bytes += bytes_of(shapes.set) + shapes.enabled.size() * (1 + kRegistryBytes);
  };
  count(spheres_), count(aabbs_), count(obbs_), count(capsules_), count(cylinders_), count(custom_);
  count(tapered_capsules_), count(tapered_cylinders_);
  return bytes;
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
      fail(RP_ERROR_INVALID_OPERATION, where(i) + " " + show_id(id) + " is already used in this scene");
    auto inserted = first_index.emplace(id, i);
    if (!inserted.second)
      fail(RP_ERROR_INVALID_OPERATION, where(i) + " " + show_id(id) + " repeats " + where(inserted.first->second));
  }
}

template <class IdOf>
void Scene::insert_locations(size_t count, const IdOf& id_of, Kind kind, size_t first) {
  reserve_more_keys(where_, count);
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
  check_new_ids(
      count, [&](size_t i) { return items[i].id; }, [&](size_t i) { return element_field(name, i, "id"); });
  require_near_origin(prims, origin_, name);
  const size_t charged = shape_bytes();
  shapes_charge_.set(charged + count * (sizeof(Prim) + sizeof(rp_id) + sizeof(uint32_t) + 1 + kRegistryBytes), name);
  try {
    // Reserve first so that nothing can fail once the ids are taken.
    reserve_more(shapes.set.prims, count);
    reserve_more(shapes.set.ids, count);
    reserve_more(shapes.set.masks, count);
    reserve_more(shapes.enabled, count);
    insert_locations(
        count, [&](size_t i) { return items[i].id; }, kind, shapes.set.prims.size());
  } catch (...) {
    shapes_charge_.set(charged, name);  // less: never fails
    throw;
  }
  shapes.set.prims.insert(shapes.set.prims.end(), prims.begin(), prims.end());
  for (size_t i = 0; i < count; ++i) {
    shapes.set.ids.push_back(items[i].id);
    shapes.set.masks.push_back(kAllLayers);
    shapes.enabled.push_back(1);
  }
  if (count) world_changed_ = true;
}

void Scene::add_spheres(const rp_sphere* spheres, size_t count) {
  std::vector<SpherePrim> prims = make_sphere_prims(spheres, count, "spheres");
  std::lock_guard<std::mutex> lock(edit_mutex_);
  append(spheres_, Kind::sphere, std::move(prims), spheres, count, "spheres");
}

void Scene::add_aabbs(const rp_aabb* boxes, size_t count) {
  std::vector<AabbPrim> prims = make_aabb_prims(boxes, count, "aabbs");
  std::lock_guard<std::mutex> lock(edit_mutex_);
  append(aabbs_, Kind::aabb, std::move(prims), boxes, count, "aabbs");
}

void Scene::add_obbs(const rp_obb* boxes, size_t count) {
  std::vector<ObbPrim> prims = make_obb_prims(boxes, count, "obbs");
  std::lock_guard<std::mutex> lock(edit_mutex_);
  append(obbs_, Kind::obb, std::move(prims), boxes, count, "obbs");
}

void Scene::add_capsules(const rp_capsule* capsules, size_t count) {
  std::vector<CapsulePrim> prims = make_capsule_prims(capsules, count, "capsules");
  std::lock_guard<std::mutex> lock(edit_mutex_);
  append(capsules_, Kind::capsule, std::move(prims), capsules, count, "capsules");
}

void Scene::add_cylinders(const rp_cylinder* cylinders, size_t count) {
  std::vector<CylinderPrim> prims = make_cylinder_prims(cylinders, count, "cylinders");
  std::lock_guard<std::mutex> lock(edit_mutex_);
  append(cylinders_, Kind::cylinder, std::move(prims), cylinders, count, "cylinders");
}

void Scene::add_tapered_capsules(const rp_tapered_capsule* capsules, size_t count) {
  std::vector<TaperedCapsulePrim> prims = make_tapered_capsule_prims(capsules, count, "capsules");
  std::lock_guard<std::mutex> lock(edit_mutex_);
  append(tapered_capsules_, Kind::tapered_capsule, std::move(prims), capsules, count, "capsules");
}

void Scene::add_tapered_cylinders(const rp_tapered_cylinder* cylinders, size_t count) {
  std::vector<TaperedCylinderPrim> prims = make_tapered_cylinder_prims(cylinders, count, "cylinders");
  std::lock_guard<std::mutex> lock(edit_mutex_);
  append(tapered_cylinders_, Kind::tapered_cylinder, std::move(prims), cylinders, count, "cylinders");
}

namespace {

// A custom primitive's id as the shape adds and updates read items.
struct IdItem {
  rp_id id;
};

std::vector<IdItem> id_items(const rp_id* ids, size_t count) {
  std::vector<IdItem> items(count);
  for (size_t i = 0; i < count; ++i) items[i].id = ids[i];
  return items;
}

}  // namespace

void Scene::add_custom(const rp_custom_desc& desc) {
  const auto kind = make_custom_kind(desc, &context_->stats());
  const std::vector<IdItem> items = id_items(desc.ids, desc.count);
  std::lock_guard<std::mutex> lock(edit_mutex_);
  // The ids first, so that a taken one fails before any callback runs.
  check_new_ids(
      desc.count, [&](size_t i) { return items[i].id; }, [&](size_t i) { return element("desc->ids", i); });
  append(custom_, Kind::custom, make_custom_prims(kind, desc.count), items.data(), desc.count, "desc->ids");
}

void Scene::add_mesh(const rp_mesh& mesh) {
  add_mesh_data(std::make_shared<MeshData>(make_mesh_data(mesh, context_->budget())), mesh.id, "mesh");
}

void Scene::add_points(const rp_points& points) {
  add_mesh_data(std::make_shared<MeshData>(make_points_data(points, context_->budget())), points.id, "points");
}

void Scene::add_lines(const rp_lines& lines) {
  add_mesh_data(std::make_shared<MeshData>(make_lines_data(lines, context_->budget())), lines.id, "lines");
}

void Scene::add_mesh_data(std::shared_ptr<const MeshData> data, rp_id id, const char* name) {
  std::lock_guard<std::mutex> lock(edit_mutex_);
  check_new_ids(
      1, [&](size_t) { return id; }, [name](size_t) { return std::string(name) + ".id"; });
  require_placed_in_range(data->lo, data->hi, relative_to(origin_, glm::dmat4(1.0)),
                          std::string(name) + " id " + show_id(id) + " relative to the origin");
  reserve_more(meshes_, 1);
  where_.emplace(id, Location{Kind::mesh, meshes_.size()});
  MeshItem item{std::move(data), id, true, kAllLayers, false, glm::dmat4(1.0), nullptr};
  meshes_.push_back(std::move(item));
  world_changed_ = true;
}

void Scene::update_points(const rp_points& points) {
  replace_wires(std::make_shared<MeshData>(make_points_data(points, context_->budget())), points.id, "points");
}

void Scene::update_lines(const rp_lines& lines) {
  replace_wires(std::make_shared<MeshData>(make_lines_data(lines, context_->budget())), lines.id, "lines");
}

void Scene::replace_wires(std::shared_ptr<const MeshData> data, rp_id id, const char* name) {
  std::lock_guard<std::mutex> lock(edit_mutex_);
  const Location& at = find(id);
  const std::string what = std::string(name) + ".id " + show_id(id);
  if (at.kind != Kind::mesh || meshes_[at.index].data->kind != data->kind)
    fail(RP_ERROR_INVALID_OPERATION, what + " is not an object of " + name + "; update it as its kind is");
  MeshItem& item = meshes_[at.index];
  require_placed_in_range(data->lo, data->hi, relative_to(origin_, item.placed ? item.transform : glm::dmat4(1.0)),
                          what + (item.placed ? " under its transform" : " relative to the origin"));
  item.data = std::move(data);
  if (item.own_blas()) {
    item.alone = nullptr;  // rebuilt by the next commit; the last snapshot keeps its own
    top_changed_ = true;
  } else {
    world_changed_ = true;
  }
}

void Scene::set_origin(const glm::dvec3& origin) {
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(origin[k]))
      fail(RP_ERROR_INVALID_ARGUMENT,
           "origin[" + std::to_string(k) + "] is " + show(origin[k]) + "; it must be finite");
  std::lock_guard<std::mutex> lock(edit_mutex_);
  if (origin == origin_) return;
  // Everything is traced relative to the new origin: all of it must stay in range there.
  const std::string relative = " relative to the origin";
  require_near_origin(spheres_.set.prims, origin, "the scene's spheres");
  require_near_origin(aabbs_.set.prims, origin, "the scene's aabbs");
  require_near_origin(obbs_.set.prims, origin, "the scene's obbs");
  require_near_origin(capsules_.set.prims, origin, "the scene's capsules");
  require_near_origin(cylinders_.set.prims, origin, "the scene's cylinders");
  require_near_origin(custom_.set.prims, origin, "the scene's custom primitives");
  require_near_origin(tapered_capsules_.set.prims, origin, "the scene's tapered capsules");
  require_near_origin(tapered_cylinders_.set.prims, origin, "the scene's tapered cylinders");
  for (const MeshItem& mesh : meshes_)
    require_placed_in_range(mesh.data->lo, mesh.data->hi,
                            relative_to(origin, mesh.placed ? mesh.transform : glm::dmat4(1.0)),
                            "mesh id " + show_id(mesh.id) + relative);
  for (const InstanceItem& instance : instances_)
    require_blas_placed_in_range(*instance.blas, relative_to(origin, instance.transform),
                                 (instance.gltf_node ? "node id " : "instance id ") + show_id(instance.id) + relative);
  origin_ = origin;
  top_changed_ = true;
}

void require_blas_placed_in_range(const Blas& blas, const glm::dmat4& transform, const std::string& what) {
  float lo[3], hi[3];
  blas.bounds(lo, hi);
  require_placed_in_range(lo, hi, transform, what);
}

void Scene::add_instances(const std::vector<NewInstance>& instances, const char* what) {
  std::lock_guard<std::mutex> lock(edit_mutex_);
  const size_t count = instances.size();
  check_new_ids(
      count, [&](size_t i) { return instances[i].id; }, [&](size_t) { return std::string(what) + " id"; });
  for (const NewInstance& instance : instances)
    require_blas_placed_in_range(*instance.blas, relative_to(origin_, instance.transform),
                                 std::string(what) + " id " + show_id(instance.id) + " under its transform");
  reserve_more(instances_, count);
  insert_locations(
      count, [&](size_t i) { return instances[i].id; }, Kind::instance, instances_.size());
  for (const NewInstance& instance : instances)
    instances_.push_back(InstanceItem{instance.blas, instance.transform, instance.id, true, kAllLayers, false});
  if (count) top_changed_ = true;
}

void Scene::add_nodes(const std::vector<NewInstance>& instances, const std::vector<NewNode>& nodes,
                      const std::vector<NewLink>& links) {
  std::lock_guard<std::mutex> lock(edit_mutex_);
  const size_t with_mesh = instances.size(), count = with_mesh + nodes.size();
  auto id_of = [&](size_t i) { return i < with_mesh ? instances[i].id : nodes[i - with_mesh].id; };
  check_new_ids(count, id_of, [](size_t) { return std::string("node id"); });
  for (const NewInstance& instance : instances)
    require_blas_placed_in_range(*instance.blas, relative_to(origin_, instance.transform),
                                 "node id " + show_id(instance.id) + " under its transform");
  // Everything that can fail (allocations) before anything changes.
  reserve_more(instances_, with_mesh);
  reserve_more(nodes_, nodes.size());
  std::unordered_map<rp_id, Link> new_links;
  new_links.reserve(links.size());
  for (const NewLink& link : links) new_links.emplace(link.id, Link{link.parent, {}, link.local});
  for (const NewLink& link : links)
    if (link.parent != RP_INVALID_ID) new_links.at(link.parent).children.push_back(link.id);
  reserve_more_keys(links_, new_links.size());
  insert_locations(
      with_mesh, [&](size_t i) { return instances[i].id; }, Kind::instance, instances_.size());
  try {
    insert_locations(
        nodes.size(), [&](size_t i) { return nodes[i].id; }, Kind::node, nodes_.size());
  } catch (...) {
    for (size_t i = 0; i < with_mesh; ++i) where_.erase(instances[i].id);
    throw;
  }
  for (const NewInstance& instance : instances)
    instances_.push_back(InstanceItem{instance.blas, instance.transform, instance.id, true, kAllLayers, true});
  for (const NewNode& node : nodes) nodes_.push_back(NodeItem{node.id, node.transform, true, kAllLayers});
  for (auto& entry : new_links) links_.emplace(entry.first, std::move(entry.second));
  if (with_mesh) top_changed_ = true;
}

const Scene::Location& Scene::find(rp_id id) const {
  auto it = where_.find(id);
  if (it == where_.end()) fail(RP_ERROR_INVALID_OPERATION, "id " + show_id(id) + " is not in this scene");
  return it->second;
}

void Scene::set_transform(rp_id id, const glm::dmat4& transform) {
  std::lock_guard<std::mutex> lock(edit_mutex_);
  const Location& at = find(id);
  const std::string placed = "id " + show_id(id) + " under this transform";
  if (links_.count(id)) {
    move_linked(id, transform);
  } else if (at.kind == Kind::node) {
    nodes_[at.index].transform = transform;
  } else if (at.kind == Kind::instance) {
    require_blas_placed_in_range(*instances_[at.index].blas, relative_to(origin_, transform), placed);
    instances_[at.index].transform = transform;
    top_changed_ = true;
  } else if (at.kind == Kind::mesh) {
    MeshItem& mesh = meshes_[at.index];
    require_placed_in_range(mesh.data->lo, mesh.data->hi, relative_to(origin_, transform), placed);
    if (!mesh.own_blas()) world_changed_ = true;  // it leaves the world BLAS
    mesh.placed = true;
    mesh.transform = transform;
    top_changed_ = true;
  } else {
    fail(RP_ERROR_INVALID_OPERATION,
         "id " + show_id(id) + " is a shape; move it with rp_scene_update_spheres, _aabbs, _obbs, _capsules, " +
             "_cylinders, _tapered_capsules, _tapered_cylinders or _custom, as its kind is");
  }
}

void Scene::update_mesh_vertices(rp_id id, const float* vertices, size_t vertex_count, size_t vertex_stride) {
  std::lock_guard<std::mutex> lock(edit_mutex_);
  const Location& at = find(id);
  if (at.kind != Kind::mesh)
    fail(RP_ERROR_INVALID_OPERATION,
         "id " + show_id(id) + " is not a mesh; only meshes added with rp_scene_add_mesh take new vertices");
  MeshItem& item = meshes_[at.index];
  const MeshData& now = *item.data;
  if (now.is_wire())
    fail(RP_ERROR_INVALID_OPERATION, "id " + show_id(id) + " is " +
                                         (now.kind == MeshKind::points ? "points" : "lines") +
                                         ", not a mesh; give it new positions with rp_scene_update_" +
                                         (now.kind == MeshKind::points ? "points" : "lines"));
  if (vertex_count != now.vertex_count)
    fail(RP_ERROR_INVALID_ARGUMENT, "vertex_count is " + show(static_cast<unsigned long long>(vertex_count)) +
                                        " but mesh id " + show_id(id) + " has " +
                                        show(static_cast<unsigned long long>(now.vertex_count)) +
                                        " vertices; its triangles stay, so the count must too");
  // Checked as an add checks them, against the mesh's own triangles.
  // Copied, even for a shared mesh: the caller's new positions may be anywhere.
  const rp_mesh next_mesh = {vertices, vertex_count, vertex_stride, now.index_data(), now.triangle_count, id, nullptr, 0};
  auto next = std::make_shared<MeshData>(make_mesh_data(next_mesh, context_->budget()));
  require_placed_in_range(
      next->lo, next->hi, relative_to(origin_, item.placed ? item.transform : glm::dmat4(1.0)),
      "id " + show_id(id) + " with these vertices " + (item.placed ? "under its transform" : "relative to the origin"));
  if (!item.own_blas()) world_changed_ = true;  // it leaves the world BLAS for a refittable one
  item.data = std::move(next);
  item.deforming = item.deformed = true;
  meshes_deformed_ = true;
}

const char* Scene::kind_name(Kind kind) {
  switch (kind) {
    case Kind::sphere: return "a sphere";
    case Kind::aabb: return "an AABB";
    case Kind::obb: return "an OBB";
    case Kind::capsule: return "a capsule";
    case Kind::cylinder: return "a cylinder";
    case Kind::custom: return "a custom primitive";
    case Kind::tapered_capsule: return "a tapered capsule";
    case Kind::tapered_cylinder: return "a tapered cylinder";
    default: return "a shape";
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
      fail(RP_ERROR_INVALID_OPERATION, element_field(name, i, "id") + " " + show_id(id) + " is not in this scene");
    if (it->second.kind != kind)
      fail(RP_ERROR_INVALID_OPERATION, element_field(name, i, "id") + " " + show_id(id) + " is not " + kind_name(kind));
    auto inserted = first_index.emplace(id, i);
    if (!inserted.second)
      fail(RP_ERROR_INVALID_OPERATION, element_field(name, i, "id") + " " + show_id(id) + " repeats " +
                                           element_field(name, inserted.first->second, "id"));
    index[i] = it->second.index;
  }
  require_near_origin(prims, origin_, name);
  for (size_t i = 0; i < count; ++i) shapes.set.prims[index[i]] = prims[i];
  if (count) world_moved_ = true;
}

void Scene::update_spheres(const rp_sphere* spheres, size_t count) {
  std::vector<SpherePrim> prims = make_sphere_prims(spheres, count, "spheres");
  std::lock_guard<std::mutex> lock(edit_mutex_);
  update(spheres_, Kind::sphere, std::move(prims), spheres, count, "spheres");
}

void Scene::update_aabbs(const rp_aabb* boxes, size_t count) {
  std::vector<AabbPrim> prims = make_aabb_prims(boxes, count, "aabbs");
  std::lock_guard<std::mutex> lock(edit_mutex_);
  update(aabbs_, Kind::aabb, std::move(prims), boxes, count, "aabbs");
}

void Scene::update_obbs(const rp_obb* boxes, size_t count) {
  std::vector<ObbPrim> prims = make_obb_prims(boxes, count, "obbs");
  std::lock_guard<std::mutex> lock(edit_mutex_);
  update(obbs_, Kind::obb, std::move(prims), boxes, count, "obbs");
}

void Scene::update_capsules(const rp_capsule* capsules, size_t count) {
  std::vector<CapsulePrim> prims = make_capsule_prims(capsules, count, "capsules");
  std::lock_guard<std::mutex> lock(edit_mutex_);
  update(capsules_, Kind::capsule, std::move(prims), capsules, count, "capsules");
}

void Scene::update_cylinders(const rp_cylinder* cylinders, size_t count) {
  std::vector<CylinderPrim> prims = make_cylinder_prims(cylinders, count, "cylinders");
  std::lock_guard<std::mutex> lock(edit_mutex_);
  update(cylinders_, Kind::cylinder, std::move(prims), cylinders, count, "cylinders");
}

void Scene::update_tapered_capsules(const rp_tapered_capsule* capsules, size_t count) {
  std::vector<TaperedCapsulePrim> prims = make_tapered_capsule_prims(capsules, count, "capsules");
  std::lock_guard<std::mutex> lock(edit_mutex_);
  update(tapered_capsules_, Kind::tapered_capsule, std::move(prims), capsules, count, "capsules");
}

void Scene::update_tapered_cylinders(const rp_tapered_cylinder* cylinders, size_t count) {
  std::vector<TaperedCylinderPrim> prims = make_tapered_cylinder_prims(cylinders, count, "cylinders");
  std::lock_guard<std::mutex> lock(edit_mutex_);
  update(tapered_cylinders_, Kind::tapered_cylinder, std::move(prims), cylinders, count, "cylinders");
}

void Scene::update_custom(const rp_id* ids, size_t count) {
  const std::vector<IdItem> items = id_items(ids, count);
  std::lock_guard<std::mutex> lock(edit_mutex_);
  // Which primitives these are, checked (as update checks them) before any callback runs.
  std::vector<CustomPrim> now;
  now.reserve(count);
  for (size_t i = 0; i < count; ++i) {
    auto it = where_.find(ids[i]);
    if (it == where_.end() || it->second.kind != Kind::custom)
      fail(RP_ERROR_INVALID_OPERATION,
           element("ids", i) + " " + show_id(ids[i]) +
               (it == where_.end() ? " is not in this scene" : " is not a custom primitive"));
    now.push_back(custom_.set.prims[it->second.index]);
  }
  update(custom_, Kind::custom, remake_custom_prims(now), items.data(), count, "ids");
}

void Scene::set_enabled(rp_id id, bool enabled) {
  std::lock_guard<std::mutex> lock(edit_mutex_);
  const Location& at = find(id);
  const uint8_t flag = enabled ? 1 : 0;
  auto toggle = [&](auto& value, bool in_world_blas) {
    if (value == flag) return;
    value = flag;
    (in_world_blas ? world_changed_ : top_changed_) = true;
  };
  switch (at.kind) {
    case Kind::sphere: toggle(spheres_.enabled[at.index], true); break;
    case Kind::aabb: toggle(aabbs_.enabled[at.index], true); break;
    case Kind::obb: toggle(obbs_.enabled[at.index], true); break;
    case Kind::capsule: toggle(capsules_.enabled[at.index], true); break;
    case Kind::cylinder: toggle(cylinders_.enabled[at.index], true); break;
    case Kind::custom: toggle(custom_.enabled[at.index], true); break;
    case Kind::tapered_capsule: toggle(tapered_capsules_.enabled[at.index], true); break;
    case Kind::tapered_cylinder: toggle(tapered_cylinders_.enabled[at.index], true); break;
    case Kind::mesh: toggle(meshes_[at.index].enabled, !meshes_[at.index].own_blas()); break;
    case Kind::instance: toggle(instances_[at.index].enabled, false); break;
    case Kind::node: nodes_[at.index].enabled = enabled; break;
  }
}

void Scene::set_mask(rp_id id, uint32_t mask) {
  std::lock_guard<std::mutex> lock(edit_mutex_);
  const Location& at = find(id);
  auto change = [&](uint32_t& value, bool in_world_blas) {
    if (value == mask) return;
    value = mask;
    (in_world_blas ? world_changed_ : top_changed_) = true;
  };
  switch (at.kind) {
    case Kind::sphere: change(spheres_.set.masks[at.index], true); break;
    case Kind::aabb: change(aabbs_.set.masks[at.index], true); break;
    case Kind::obb: change(obbs_.set.masks[at.index], true); break;
    case Kind::capsule: change(capsules_.set.masks[at.index], true); break;
    case Kind::cylinder: change(cylinders_.set.masks[at.index], true); break;
    case Kind::custom: change(custom_.set.masks[at.index], true); break;
    case Kind::tapered_capsule: change(tapered_capsules_.set.masks[at.index], true); break;
    case Kind::tapered_cylinder: change(tapered_cylinders_.set.masks[at.index], true); break;
    case Kind::mesh: change(meshes_[at.index].mask, !meshes_[at.index].own_blas()); break;
    case Kind::instance: change(instances_[at.index].mask, false); break;
    case Kind::node: nodes_[at.index].mask = mask; break;
  }
}

template <class Prim>
void Scene::remove_shape(Shapes<Prim>& shapes, size_t index) {
  const size_t last = shapes.set.prims.size() - 1;
  if (index != last) {
    shapes.set.prims[index] = shapes.set.prims[last];
    shapes.set.ids[index] = shapes.set.ids[last];
    shapes.set.masks[index] = shapes.set.masks[last];
    shapes.enabled[index] = shapes.enabled[last];
    where_[shapes.set.ids[index]].index = index;
  }
  shapes.set.prims.pop_back();
  shapes.set.ids.pop_back();
  shapes.set.masks.pop_back();
  shapes.enabled.pop_back();
  shapes_charge_.set(shape_bytes(), "shapes");  // less: never fails
  world_changed_ = true;
}

void Scene::remove(rp_id id) {
  std::lock_guard<std::mutex> lock(edit_mutex_);
  const Location at = find(id);
  unlink(id);
  where_.erase(id);
  switch (at.kind) {
    case Kind::sphere: remove_shape(spheres_, at.index); break;
    case Kind::aabb: remove_shape(aabbs_, at.index); break;
    case Kind::obb: remove_shape(obbs_, at.index); break;
    case Kind::capsule: remove_shape(capsules_, at.index); break;
    case Kind::cylinder: remove_shape(cylinders_, at.index); break;
    case Kind::custom: remove_shape(custom_, at.index); break;
    case Kind::tapered_capsule: remove_shape(tapered_capsules_, at.index); break;
    case Kind::tapered_cylinder: remove_shape(tapered_cylinders_, at.index); break;
    case Kind::mesh: {
      (meshes_[at.index].own_blas() ? top_changed_ : world_changed_) = true;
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
    case Kind::node: {
      if (at.index + 1 != nodes_.size()) {
        nodes_[at.index] = std::move(nodes_.back());
        where_[nodes_[at.index].id].index = at.index;
      }
      nodes_.pop_back();
      break;
    }
  }
}

}  // namespace rp
