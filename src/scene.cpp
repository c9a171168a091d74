#include "scene.hpp"

#include "error.hpp"

#include <unordered_map>

namespace rp {

Snapshot::~Snapshot() {
  if (scene) rtcReleaseScene(scene);
}

rp_id Snapshot::object_id(unsigned geometry, unsigned primitive) const {
  switch (geometry) {
    case kSphereGeometry: return spheres.ids[primitive];
    case kAabbGeometry: return aabbs.ids[primitive];
    case kObbGeometry: return obbs.ids[primitive];
    default: return meshes[geometry - kFirstMeshGeometry].id;
  }
}

Scene::Scene(std::shared_ptr<Context> context) : context_(std::move(context)) {}

template <class Item>
void Scene::check_new_ids(const Item* items, size_t count, const char* name) const {
  std::unordered_map<rp_id, size_t> first_index;
  first_index.reserve(count);
  for (size_t i = 0; i < count; ++i) {
    const rp_id id = items[i].id;
    const std::string where = count == 1 && !name[0] ? std::string("mesh.id")
                                                     : std::string(name) + "[" + std::to_string(i) + "].id";
    if (id == RP_INVALID_ID)
      fail(RP_ERROR_INVALID_OPERATION, where + " is RP_INVALID_ID, which is reserved for misses");
    if (ids_.count(id))
      fail(RP_ERROR_INVALID_OPERATION, where + " " + std::to_string(id) + " is already used in this scene");
    auto inserted = first_index.emplace(id, i);
    if (!inserted.second)
      fail(RP_ERROR_INVALID_OPERATION, where + " " + std::to_string(id) + " repeats " + name + "[" +
                                           std::to_string(inserted.first->second) + "].id");
  }
}

template <class Item>
void Scene::insert_ids(const Item* items, size_t count) {
  size_t inserted = 0;
  try {
    ids_.reserve(ids_.size() + count);
    for (; inserted < count; ++inserted) ids_.insert(items[inserted].id);
  } catch (...) {
    for (size_t i = 0; i < inserted; ++i) ids_.erase(items[i].id);
    throw;
  }
}

template <class Prim, class Item>
void Scene::append(ShapeSet<Prim>& set, std::vector<Prim> prims, const Item* items, size_t count,
                   const char* name) {
  check_new_ids(items, count, name);
  // Reserve first so that nothing can fail once the ids are taken.
  set.prims.reserve(set.prims.size() + count);
  set.ids.reserve(set.ids.size() + count);
  insert_ids(items, count);
  set.prims.insert(set.prims.end(), prims.begin(), prims.end());
  for (size_t i = 0; i < count; ++i) set.ids.push_back(items[i].id);
  changed_since_commit_ = true;
}

void Scene::add_spheres(const rp_sphere* spheres, size_t count) {
  std::vector<SpherePrim> prims = make_sphere_prims(spheres, count, "spheres");
  std::lock_guard<std::mutex> lock(edit_mutex_);
  append(spheres_, std::move(prims), spheres, count, "spheres");
}

void Scene::add_aabbs(const rp_aabb* boxes, size_t count) {
  std::vector<AabbPrim> prims = make_aabb_prims(boxes, count, "boxes");
  std::lock_guard<std::mutex> lock(edit_mutex_);
  append(aabbs_, std::move(prims), boxes, count, "boxes");
}

void Scene::add_obbs(const rp_obb* boxes, size_t count) {
  std::vector<ObbPrim> prims = make_obb_prims(boxes, count, "boxes");
  std::lock_guard<std::mutex> lock(edit_mutex_);
  append(obbs_, std::move(prims), boxes, count, "boxes");
}

void Scene::add_mesh(const rp_mesh& mesh) {
  auto data = std::make_shared<const MeshData>(make_mesh_data(mesh));
  std::lock_guard<std::mutex> lock(edit_mutex_);
  check_new_ids(&mesh, 1, "");
  meshes_.reserve(meshes_.size() + 1);
  insert_ids(&mesh, 1);
  meshes_.push_back(MeshEntry{std::move(data), mesh.id});
  changed_since_commit_ = true;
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

void Scene::commit() {
  std::lock_guard<std::mutex> lock(edit_mutex_);
  if (!changed_since_commit_) return;

  auto next = std::make_shared<Snapshot>();
  next->context = context_;
  next->spheres = spheres_;
  next->aabbs = aabbs_;
  next->obbs = obbs_;
  next->meshes = meshes_;

  RTCDevice device = context_->device();
  next->scene = rtcNewScene(device);
  check_embree("creating a scene");
  // Robust traversal: rays that graze a bounding box edge are not lost to rounding.
  rtcSetSceneFlags(next->scene, RTC_SCENE_FLAG_ROBUST);
  if (!next->spheres.prims.empty())
    attach(next->scene, new_sphere_geometry(device, next->spheres.prims), kSphereGeometry);
  if (!next->aabbs.prims.empty())
    attach(next->scene, new_aabb_geometry(device, next->aabbs.prims), kAabbGeometry);
  if (!next->obbs.prims.empty())
    attach(next->scene, new_obb_geometry(device, next->obbs.prims), kObbGeometry);
  for (size_t i = 0; i < next->meshes.size(); ++i)
    attach(next->scene, new_mesh_geometry(device, *next->meshes[i].data),
           kFirstMeshGeometry + static_cast<unsigned>(i));

  RTCScene built = next->scene;
  context_->run([built] {
    rtcCommitScene(built);
    check_embree("building the scene");
  });

  std::shared_ptr<const Snapshot> previous;  // released outside the lock: that may free a lot
  {
    std::lock_guard<std::mutex> snapshot_lock(snapshot_mutex_);
    previous = std::move(snapshot_);
    snapshot_ = std::move(next);
  }
  changed_since_commit_ = false;
}

std::shared_ptr<const Snapshot> Scene::snapshot() const {
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  return snapshot_;
}

}  // namespace rp
