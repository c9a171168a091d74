// raypick inside an Irrlicht application: one header, no library of its own.
//
//   raypick_irrlicht::Scene picking(context, smgr->getRootSceneNode());
//   picking.commit();
//   rp_camera camera = raypick_irrlicht::camera_of(smgr->getActiveCamera(), driver->getScreenSize());
//   float xy[2] = {mouse.X + 0.5f, mouse.Y + 0.5f};   // integer mouse positions are pixel corners
//   rp_hit hit;
//   rp_pick(picking.handle(), &camera, xy, 1, &hit, nullptr);
//   irr::scene::ISceneNode* node = picking.node_of(hit.id);
//
// Every visible mesh scene node (meshes, octrees, cubes, spheres) is an instance of its IMesh,
// built once as a prototype however many nodes share it (each mesh buffer a part), placed by the
// node's absolute transformation. Irrlicht's vertices stay where Irrlicht keeps them: each mesh
// buffer is an RP_MESH_SHARED mesh reading its S3DVertex array (any vertex type) and 16-bit
// indices in place, and the adapter holds a reference to every IMesh it reads, until sync() or the
// adapter's end has committed its removal. sync() walks the tree again (after Irrlicht has updated
// the absolute transformations: drawAll or OnAnimate): moved nodes are placed anew, vanished or
// hidden ones removed, new ones added. A mesh whose vertices change is given again with refresh().
#pragma once

#include <raypick/raypick.h>

#include <irrlicht/irrlicht.h>

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace raypick_irrlicht {

struct Error : std::runtime_error {
  rp_result result;
  Error(rp_result r, const char* what) : std::runtime_error(std::string(what) + ": " + rp_last_error()), result(r) {}
};
inline void check(rp_result result, const char* what) {
  if (result != RP_OK) throw Error(result, what);
}

// The engine's camera as raypick's: Irrlicht's own matrices (left-handed, clip depth [0, 1]) and
// the screen, whose y grows downward as its mouse positions do. Irrlicht updates a camera's
// matrices when it renders it (drawAll).
inline rp_camera camera_of(const irr::scene::ICameraSceneNode* camera, irr::core::dimension2d<irr::u32> screen) {
  rp_camera out;
  const irr::f32* view = camera->getViewMatrix().pointer();
  const irr::f32* projection = camera->getProjectionMatrix().pointer();
  for (int i = 0; i < 16; ++i) {
    out.view[i] = view[i];
    out.projection[i] = projection[i];
  }
  out.viewport[0] = 0.0f;
  out.viewport[1] = 0.0f;
  out.viewport[2] = float(screen.Width);
  out.viewport[3] = float(screen.Height);
  out.flags = RP_CAMERA_DEPTH_ZERO_TO_ONE;
  return out;
}

class Scene {
 public:
  // Walks root's visible mesh scene nodes into a new scene; ids count up from first_id.
  Scene(rp_context context, irr::scene::ISceneNode* root, rp_id first_id = 1)
      : context_(context), root_(root), next_id_(first_id) {
    check(rp_scene_create(context, &scene_), "rp_scene_create");
    root_->grab();
    std::vector<irr::scene::IMeshSceneNode*> found;
    walk(root_, found);
    for (irr::scene::IMeshSceneNode* node : found) place(node);
  }
  ~Scene() {
    rp_scene_destroy(scene_);  // before the meshes it reads are let go
    for (auto& entry : prototypes_) {
      rp_prototype_destroy(entry.second);
      entry.first->drop();
    }
    for (auto& entry : nodes_) entry.first->drop();
    root_->drop();
  }
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  rp_scene handle() const { return scene_; }
  rp_result commit() {
    const rp_result result = rp_scene_commit(scene_);
    if (result == RP_OK) release_retired();
    return result;
  }

  // Keeps the scene in step with the tree; then commit().
  void sync() {
    std::vector<irr::scene::IMeshSceneNode*> found;
    walk(root_, found);
    std::map<irr::scene::ISceneNode*, irr::scene::IMeshSceneNode*> now;
    for (irr::scene::IMeshSceneNode* node : found) now[node] = node;
    for (auto it = nodes_.begin(); it != nodes_.end();) {
      const auto seen = now.find(it->first);
      if (seen == now.end() || seen->second->getMesh() != it->second.mesh) {
        check(rp_scene_remove(scene_, it->second.id), "rp_scene_remove");
        ids_.erase(it->second.id);
        retired_nodes_.push_back(it->first);  // dropped once the removal is committed
        it = nodes_.erase(it);
        continue;
      }
      const irr::core::matrix4& world = it->first->getAbsoluteTransformation();
      if (!(world == it->second.world)) {
        check(rp_scene_set_transform(scene_, it->second.id, world.pointer()), "rp_scene_set_transform");
        it->second.world = world;
      }
      ++it;
    }
    for (irr::scene::IMeshSceneNode* node : found)
      if (!nodes_.count(node)) place(node);
  }

  // The mesh's vertices or indices changed: its prototype is built again, its nodes placed anew.
  void refresh(irr::scene::IMesh* mesh) {
    const auto proto = prototypes_.find(mesh);
    if (proto == prototypes_.end()) return;
    std::vector<irr::scene::IMeshSceneNode*> again;
    for (auto it = nodes_.begin(); it != nodes_.end();) {
      if (it->second.mesh != mesh) {
        ++it;
        continue;
      }
      check(rp_scene_remove(scene_, it->second.id), "rp_scene_remove");
      ids_.erase(it->second.id);
      again.push_back(static_cast<irr::scene::IMeshSceneNode*>(it->first));
      retired_nodes_.push_back(it->first);
      it = nodes_.erase(it);
    }
    rp_prototype_destroy(proto->second);  // the scene's instances keep what they trace
    retired_meshes_.push_back(proto->first);
    prototypes_.erase(proto);
    for (irr::scene::IMeshSceneNode* node : again) place(node);
  }

  // The node an id names; nullptr for an unknown id.
  irr::scene::ISceneNode* node_of(rp_id id) const {
    const auto it = ids_.find(id);
    return it == ids_.end() ? nullptr : it->second;
  }
  size_t node_count() const { return nodes_.size(); }
  size_t prototype_count() const { return prototypes_.size(); }

 private:
  struct Placed {
    irr::scene::IMesh* mesh;
    irr::core::matrix4 world;
    rp_id id;
  };

  // Visible mesh scene nodes, as Irrlicht's collision manager tests them.
  static void walk(irr::scene::ISceneNode* node, std::vector<irr::scene::IMeshSceneNode*>& found) {
    if (!node->isVisible()) return;
    switch (node->getType()) {
      case irr::scene::ESNT_MESH:
      case irr::scene::ESNT_OCTREE:
      case irr::scene::ESNT_CUBE:
      case irr::scene::ESNT_SPHERE: {
        auto* mesh_node = static_cast<irr::scene::IMeshSceneNode*>(node);
        if (mesh_node->getMesh()) found.push_back(mesh_node);
        break;
      }
      default: break;
    }
    for (irr::scene::ISceneNode* child : node->getChildren()) walk(child, found);
  }

  // The mesh's prototype: each mesh buffer read in place (RP_MESH_SHARED), 16-bit indices as
  // they are; nullptr when it has nothing to pick.
  rp_prototype prototype_of(irr::scene::IMesh* mesh) {
    const auto known = prototypes_.find(mesh);
    if (known != prototypes_.end()) return known->second;
    rp_prototype prototype = nullptr;
    check(rp_prototype_create(context_, &prototype), "rp_prototype_create");
    size_t added = 0;
    for (irr::u32 b = 0; b < mesh->getMeshBufferCount(); ++b) {
      const irr::scene::IMeshBuffer* buffer = mesh->getMeshBuffer(b);
      if (!buffer || buffer->getVertexCount() == 0 || buffer->getIndexCount() < 3) continue;
      rp_mesh part = {};
      part.vertices = static_cast<const float*>(buffer->getVertices());  // the position leads every vertex type
      part.vertex_count = buffer->getVertexCount();
      part.vertex_stride = irr::video::getVertexPitchFromType(buffer->getVertexType());
      part.triangle_count = buffer->getIndexCount() / 3;
      if (buffer->getIndexType() == irr::video::EIT_16BIT)
        part.indices16 = buffer->getIndices();
      else
        part.indices = reinterpret_cast<const uint32_t*>(buffer->getIndices());
      part.id = b;
      part.flags = RP_MESH_SHARED;
      const rp_result result = rp_prototype_add_mesh(prototype, &part);
      if (result != RP_OK) {
        const Error error(result, "an Irrlicht mesh buffer");
        rp_prototype_destroy(prototype);
        throw error;
      }
      ++added;
    }
    if (added == 0 || rp_prototype_commit(prototype) != RP_OK) {
      rp_prototype_destroy(prototype);
      if (added) throw Error(RP_ERROR_INTERNAL, "committing an Irrlicht mesh");
      return nullptr;
    }
    mesh->grab();  // its buffers are read in place for as long as the prototype may be traced
    prototypes_[mesh] = prototype;
    return prototype;
  }

  void place(irr::scene::IMeshSceneNode* node) {
    irr::scene::IMesh* mesh = node->getMesh();
    rp_prototype prototype = prototype_of(mesh);
    if (!prototype) return;
    const rp_id id = next_id_++;
    const irr::core::matrix4& world = node->getAbsoluteTransformation();
    check(rp_scene_add_instance(scene_, prototype, world.pointer(), id), "rp_scene_add_instance");
    node->grab();
    nodes_[node] = Placed{mesh, world, id};
    ids_[id] = node;
  }

  // What a committed removal let go: nothing reads them any more (queries on this scene run
  // between the application's calls, not beside them).
  void release_retired() {
    for (irr::scene::ISceneNode* node : retired_nodes_) node->drop();
    retired_nodes_.clear();
    for (irr::scene::IMesh* mesh : retired_meshes_) mesh->drop();
    retired_meshes_.clear();
  }

  rp_context context_;
  irr::scene::ISceneNode* root_;
  rp_scene scene_ = nullptr;
  rp_id next_id_;
  std::map<irr::scene::IMesh*, rp_prototype> prototypes_;
  std::map<irr::scene::ISceneNode*, Placed> nodes_;
  std::map<rp_id, irr::scene::ISceneNode*> ids_;
  std::vector<irr::scene::ISceneNode*> retired_nodes_;
  std::vector<irr::scene::IMesh*> retired_meshes_;
};

}  // namespace raypick_irrlicht
