// What an engine asks of the registry: whether an id is there, an object's world box, and the
// scene's counts (rp_scene_contains, rp_scene_bounds, rp_scene_stats).
#include "scene/scene.hpp"

#include "scene/object_bounds.hpp"
#include "scene/transform.hpp"

namespace rp {

bool Scene::contains(rp_id id) const {
  std::lock_guard<std::mutex> lock(edit_mutex_);
  return where_.count(id) != 0;
}

Bounds Scene::world_box(rp_id id, const glm::dvec3& origin) const {
  const Location& at = find(id);
  Bounds box;
  const glm::dmat4 here = relative_to(origin, glm::dmat4(1.0));
  switch (at.kind) {
    case Kind::sphere: add_bounds(box, spheres_.set.prims[at.index], here); break;
    case Kind::aabb: add_bounds(box, aabbs_.set.prims[at.index], here); break;
    case Kind::obb: add_bounds(box, obbs_.set.prims[at.index], here); break;
    case Kind::capsule: add_bounds(box, capsules_.set.prims[at.index], here); break;
    case Kind::cylinder: add_bounds(box, cylinders_.set.prims[at.index], here); break;
    case Kind::custom: add_bounds(box, custom_.set.prims[at.index], here); break;
    case Kind::tapered_capsule: add_bounds(box, tapered_capsules_.set.prims[at.index], here); break;
    case Kind::tapered_cylinder: add_bounds(box, tapered_cylinders_.set.prims[at.index], here); break;
    case Kind::mesh: {
      const MeshItem& mesh = meshes_[at.index];
      add_bounds(box, *mesh.data, mesh.placed ? relative_to(origin, mesh.transform) : here);
      break;
    }
    case Kind::instance:
      add_bounds(box, instances_[at.index].blas->contents, relative_to(origin, instances_[at.index].transform));
      break;
    case Kind::node: break;  // nothing to hit
  }
  return box;
}

void Scene::bounds(rp_id id, float lo[3], float hi[3]) const {
  std::lock_guard<std::mutex> lock(edit_mutex_);
  to_floats(world_box(id, origin_), lo, hi);
}

void Scene::bounds_world(rp_id id, double lo[3], double hi[3]) const {
  std::lock_guard<std::mutex> lock(edit_mutex_);
  const Bounds box = world_box(id, glm::dvec3(0.0));
  for (int k = 0; k < 3; ++k) {
    lo[k] = box.lo[k];
    hi[k] = box.hi[k];
  }
}

rp_scene_info Scene::info() const {
  std::lock_guard<std::mutex> lock(edit_mutex_);
  rp_scene_info info = {};
  info.spheres = spheres_.set.prims.size();
  info.aabbs = aabbs_.set.prims.size();
  info.obbs = obbs_.set.prims.size();
  info.capsules = capsules_.set.prims.size();
  info.cylinders = cylinders_.set.prims.size();
  info.custom = custom_.set.prims.size();
  info.tapered_capsules = tapered_capsules_.set.prims.size();
  info.tapered_cylinders = tapered_cylinders_.set.prims.size();
  for (const MeshItem& mesh : meshes_) {
    info.deforming_meshes += mesh.deforming;
    switch (mesh.data->kind) {
      case MeshKind::triangles: ++info.meshes; break;
      case MeshKind::points:
        ++info.points;
        info.point_count += mesh.data->wire_count;
        break;
      case MeshKind::lines:
        ++info.lines;
        info.segment_count += mesh.data->wire_count;
        break;
    }
  }
  for (const InstanceItem& instance : instances_) (instance.gltf_node ? info.gltf_nodes : info.instances) += 1;
  info.gltf_empty_nodes = nodes_.size();
  info.commits = commits_;
  info.last_commit_refitted = last_refitted_;
  info.last_commit_rebuilt = last_rebuilt_;
  info.pending = world_changed_ || world_moved_ || top_changed_ || meshes_deformed_ || !snapshot_;
  // Commits publish snapshot_ under edit_mutex_ too, so it can be read here.
  for (int k = 0; k < 3; ++k) info.origin[k] = snapshot_ ? snapshot_->origin[k] : 0.0;
  return info;
}

}  // namespace rp
