// raypick inside an OpenSceneGraph application: one header, no library of its own.
//
//   raypick_osg::Scene picking(context);
//   picking.add(root);                         // every osg::Geometry under root, once per path
//   picking.commit();
//   rp_camera camera = raypick_osg::camera_of(*viewer.getCamera());
//   rp_hit hit;  float xy[2] = {x, y};         // OSG window coordinates (y up), as the event gives
//   rp_pick(picking.handle(), &camera, xy, 1, &hit, nullptr);
//   const osg::NodePath& path = picking.path_of(hit.id);
//
//   // or where the application uses LineSegmentIntersector today:
//   osg::ref_ptr<raypick_osg::Intersector> picker =
//       new raypick_osg::Intersector(picking, osgUtil::Intersector::WINDOW, x, y);
//   osgUtil::IntersectionVisitor visitor(picker.get());
//   camera->accept(visitor);
//   if (picker->containsIntersections()) picker->getFirstIntersection().nodePath ...
//
// Each osg::Geometry becomes a raypick prototype built once, however many parents share it; each
// path to it from the root an instance placed by the path's world matrix (osg::computeLocalToWorld),
// with an id of its own that maps back to the path. sync() walks the graph again: moved paths are
// placed anew, vanished ones removed, new ones added. A geometry whose vertices change is given
// again with refresh(). Traversal is OSG's TRAVERSE_ACTIVE_CHILDREN with the node masks, as
// IntersectionVisitor's; LOD ranges, billboards and shaders that move vertices are not modelled.
#pragma once

#include <raypick/raypick.h>

#include <osg/Camera>
#include <osg/Geode>
#include <osg/Geometry>
#include <osg/NodeVisitor>
#include <osg/Transform>
#include <osg/TriangleIndexFunctor>
#include <osgUtil/IntersectionVisitor>
#include <osgUtil/LineSegmentIntersector>

#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace raypick_osg {

// A raypick call that failed, with rp_last_error()'s message.
struct Error : std::runtime_error {
  rp_result result;
  Error(rp_result r, const char* what) : std::runtime_error(std::string(what) + ": " + rp_last_error()), result(r) {}
};
inline void check(rp_result result, const char* what) {
  if (result != RP_OK) throw Error(result, what);
}

// OSG keeps matrices for row vectors, which is OpenGL's column-major memory: copied as they lie.
inline void copy_matrix(const osg::Matrixd& m, float out[16]) {
  for (int i = 0; i < 16; ++i) out[i] = float(m.ptr()[i]);
}
inline void copy_matrix(const osg::Matrixd& m, double out[16]) {
  for (int i = 0; i < 16; ++i) out[i] = m.ptr()[i];
}

// The engine's camera as raypick's: its own view and projection matrices, its viewport, and
// OSG's window coordinates (y up from the bottom edge, depth [-1, 1]).
inline rp_camera camera_of(const osg::Camera& camera) {
  rp_camera out;
  copy_matrix(camera.getViewMatrix(), out.view);
  copy_matrix(camera.getProjectionMatrix(), out.projection);
  const osg::Viewport* viewport = camera.getViewport();
  out.viewport[0] = viewport ? float(viewport->x()) : 0.0f;
  out.viewport[1] = viewport ? float(viewport->y()) : 0.0f;
  out.viewport[2] = viewport ? float(viewport->width()) : 1.0f;
  out.viewport[3] = viewport ? float(viewport->height()) : 1.0f;
  out.flags = RP_CAMERA_Y_UP;
  return out;
}

class Scene {
 public:
  // first_id: the id of the first path; later ones count up from it.
  explicit Scene(rp_context context, rp_id first_id = 1) : context_(context), next_id_(first_id) {
    check(rp_scene_create(context, &scene_), "rp_scene_create");
  }
  ~Scene() {
    rp_scene_destroy(scene_);
    for (auto& entry : prototypes_) rp_prototype_destroy(entry.second.handle);
  }
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  rp_scene handle() const { return scene_; }
  rp_result commit() { return rp_scene_commit(scene_); }

  // Adds every geometry under root (root itself may be one), once per path; returns how many
  // paths were added. Geometries without triangles or a float vertex array are skipped.
  size_t add(osg::Node* root) {
    roots_.push_back(root);
    const std::vector<Found> found = walk(root);
    for (const Found& f : found) place(f);
    return found.size();
  }

  // Keeps the scene in step with the graph: paths whose world matrix changed are moved, paths no
  // longer reached are removed, new ones are added. Then commit().
  void sync() {
    std::map<Key, const Found*> now;
    std::vector<Found> found;
    for (osg::Node* root : roots_) {
      std::vector<Found> more = walk(root);
      found.insert(found.end(), more.begin(), more.end());
    }
    for (const Found& f : found) now[key_of(f.path)] = &f;
    for (auto it = paths_.begin(); it != paths_.end();) {
      const auto seen = now.find(it->first);
      if (seen == now.end()) {
        check(rp_scene_remove(scene_, it->second.id), "rp_scene_remove");
        ids_.erase(it->second.id);
        it = paths_.erase(it);
        continue;
      }
      if (seen->second->world != it->second.world) {
        double transform[16];
        copy_matrix(seen->second->world, transform);
        check(rp_scene_set_transform_d(scene_, it->second.id, transform), "rp_scene_set_transform_d");
        it->second.world = seen->second->world;
      }
      ++it;
    }
    for (const Found& f : found)
      if (!paths_.count(key_of(f.path))) place(f);
  }

  // The geometry's vertices or primitives changed: its prototype is built again and every path
  // to it placed anew.
  void refresh(osg::Geometry* geometry) {
    auto proto = prototypes_.find(geometry);
    if (proto == prototypes_.end()) return;
    std::vector<Key> keys;
    for (const auto& entry : paths_)
      if (entry.second.geometry == geometry) keys.push_back(entry.first);
    std::vector<Found> again;
    for (const Key& key : keys) {
      Path& p = paths_[key];
      again.push_back(Found{p.full, p.world, geometry});
      check(rp_scene_remove(scene_, p.id), "rp_scene_remove");
      ids_.erase(p.id);
      paths_.erase(key);
    }
    rp_prototype_destroy(proto->second.handle);
    prototypes_.erase(proto);
    for (const Found& f : again) place(f);
  }

  // What an id names: the path from the root given to add() to the geometry, as OSG's
  // intersectors give it (ending at the geometry, or at its Geode for a geometry inside one),
  // and the geometry. An unknown id gives an empty path and nullptr.
  const osg::NodePath& path_of(rp_id id) const {
    static const osg::NodePath none;
    const auto it = ids_.find(id);
    return it == ids_.end() ? none : it->second->path;
  }
  osg::Geometry* geometry_of(rp_id id) const {
    const auto it = ids_.find(id);
    return it == ids_.end() ? nullptr : it->second->geometry;
  }
  // The world matrix the path was placed with (local to world, OSG's row-vector convention).
  osg::Matrixd world_of(rp_id id) const {
    const auto it = ids_.find(id);
    return it == ids_.end() ? osg::Matrixd() : it->second->world;
  }
  size_t path_count() const { return paths_.size(); }
  size_t prototype_count() const { return prototypes_.size(); }

 private:
  using Key = std::vector<const osg::Node*>;
  struct Found {
    osg::NodePath path;
    osg::Matrixd world;
    osg::Geometry* geometry;
  };
  struct Path {
    osg::NodePath path;  // as OSG's intersectors report it
    osg::NodePath full;  // to the geometry itself
    osg::Matrixd world;
    osg::Geometry* geometry = nullptr;
    rp_id id = RP_INVALID_ID;
  };
  struct Prototype {
    rp_prototype handle = nullptr;
    osg::ref_ptr<osg::Geometry> keep;  // the geometry outlives its prototype's use of its address
  };

  static Key key_of(const osg::NodePath& path) { return Key(path.begin(), path.end()); }

  struct Walker : osg::NodeVisitor {
    std::vector<Found> found;
    Walker() : osg::NodeVisitor(osg::NodeVisitor::TRAVERSE_ACTIVE_CHILDREN) {}
    void apply(osg::Geometry& geometry) override {
      found.push_back(Found{getNodePath(), osg::computeLocalToWorld(getNodePath()), &geometry});
    }
  };
  static std::vector<Found> walk(osg::Node* root) {
    Walker walker;
    root->accept(walker);
    return std::move(walker.found);
  }

  struct Triangles {
    std::vector<uint32_t> indices;
    void operator()(unsigned a, unsigned b, unsigned c) { indices.insert(indices.end(), {a, b, c}); }
  };

  // The geometry's prototype, built on first use; nullptr when it has nothing to pick.
  rp_prototype prototype_of(osg::Geometry* geometry) {
    const auto known = prototypes_.find(geometry);
    if (known != prototypes_.end()) return known->second.handle;
    const osg::Vec3Array* vertices = dynamic_cast<const osg::Vec3Array*>(geometry->getVertexArray());
    if (!vertices || vertices->empty()) return nullptr;
    osg::TriangleIndexFunctor<Triangles> triangles;
    geometry->accept(triangles);
    if (triangles.indices.empty()) return nullptr;
    rp_prototype prototype = nullptr;
    check(rp_prototype_create(context_, &prototype), "rp_prototype_create");
    rp_mesh mesh = {};
    mesh.vertices = (*vertices)[0].ptr();
    mesh.vertex_count = vertices->size();
    mesh.vertex_stride = sizeof(osg::Vec3f);
    mesh.indices = triangles.indices.data();
    mesh.triangle_count = triangles.indices.size() / 3;
    const rp_result added = rp_prototype_add_mesh(prototype, &mesh);
    if (added != RP_OK || rp_prototype_commit(prototype) != RP_OK) {
      const Error error(added != RP_OK ? added : RP_ERROR_INTERNAL, "a geometry's triangles");
      rp_prototype_destroy(prototype);
      throw error;
    }
    prototypes_[geometry] = Prototype{prototype, geometry};
    return prototype;
  }

  void place(const Found& f) {
    rp_prototype prototype = prototype_of(f.geometry);
    if (!prototype) return;
    double transform[16];
    copy_matrix(f.world, transform);
    const rp_id id = next_id_++;
    check(rp_scene_add_instance_d(scene_, prototype, transform, id), "rp_scene_add_instance_d");
    osg::NodePath as_osg = f.path;
    if (as_osg.size() >= 2 && dynamic_cast<const osg::Geode*>(as_osg[as_osg.size() - 2])) as_osg.pop_back();
    Path& p = paths_[key_of(f.path)];
    p = Path{as_osg, f.path, f.world, f.geometry, id};
    ids_[id] = &p;
  }

  rp_context context_;
  rp_scene scene_ = nullptr;
  rp_id next_id_;
  std::vector<osg::ref_ptr<osg::Node>> roots_;
  std::map<osg::Geometry*, Prototype> prototypes_;
  std::map<Key, Path> paths_;  // std::map: ids_ points into it, and nodes never move
  std::map<rp_id, const Path*> ids_;
};

// raypick in OSG's intersection framework, where an application uses LineSegmentIntersector:
// constructed with the same coordinate frame and segment (WINDOW x, y included), accepted through
// an IntersectionVisitor from a camera or node, it answers with raypick at the first node it
// enters instead of testing every drawable, and fills LineSegmentIntersector's Intersections:
// nodePath (as the picking scene's path_of gives it), drawable, matrix, local point and normal,
// ratio along the segment. Only the nearest hit is reported (as LIMIT_NEAREST would); the
// primitiveIndex is the triangle's index in osg::TriangleIndexFunctor's order.
class Intersector : public osgUtil::LineSegmentIntersector {
 public:
  Intersector(Scene& scene, CoordinateFrame frame, double x, double y)
      : LineSegmentIntersector(frame, x, y), scene_(scene) {}
  Intersector(Scene& scene, CoordinateFrame frame, const osg::Vec3d& start, const osg::Vec3d& end)
      : LineSegmentIntersector(frame, start, end), scene_(scene) {}

  osgUtil::Intersector* clone(osgUtil::IntersectionVisitor& iv) override {
    // OSG's own clone maps the segment into the visitor's current model coordinates.
    osg::ref_ptr<osgUtil::LineSegmentIntersector> mapped =
        static_cast<osgUtil::LineSegmentIntersector*>(LineSegmentIntersector::clone(iv));
    Intersector* copy = new Intersector(scene_, MODEL, mapped->getStart(), mapped->getEnd());
    copy->_parent = this;
    copy->_intersectionLimit = _intersectionLimit;
    copy->model_ = iv.getModelMatrix() ? osg::Matrixd(*iv.getModelMatrix()) : osg::Matrixd();
    return copy;
  }

  bool enter(const osg::Node&) override {
    // The intersector the application made only answers in model coordinates; in any other
    // frame the visitor's clone of it, in model coordinates, does (below the camera).
    if (!_parent && getCoordinateFrame() != MODEL) return true;
    if (answered_) return false;  // the whole graph is answered at once
    answered_ = true;
    // The segment in world space: the visitor's model matrix at this point places it.
    const osg::Vec3d start = _start * model_, end = _end * model_;
    const osg::Vec3d along = end - start;
    const double length = along.length();
    if (!(length > 0.0)) return false;
    const osg::Vec3d direction = along / length;
    rp_ray ray = {{float(start.x()), float(start.y()), float(start.z())},
                  {float(direction.x()), float(direction.y()), float(direction.z())},
                  0.0f,
                  float(length)};
    rp_hit hit;
    if (rp_intersect(scene_.handle(), &ray, 1, &hit, nullptr) != RP_OK || hit.id == RP_INVALID_ID) return false;
    Intersection found;
    found.nodePath = scene_.path_of(hit.id);
    found.drawable = scene_.geometry_of(hit.id);
    const osg::Matrixd world = scene_.world_of(hit.id);
    found.matrix = new osg::RefMatrix(world);
    const osg::Matrixd local = osg::Matrixd::inverse(world);
    const osg::Vec3d point(hit.position[0], hit.position[1], hit.position[2]);
    found.localIntersectionPoint = point * local;
    osg::Vec3 normal = osg::Matrixd::transform3x3(world, osg::Vec3d(hit.normal[0], hit.normal[1], hit.normal[2]));
    normal.normalize();
    found.localIntersectionNormal = normal;
    found.primitiveIndex = hit.primitive;
    found.ratio = double(hit.distance) / length;
    insertIntersection(found);
    return false;
  }

 private:
  Scene& scene_;
  osg::Matrixd model_;
  bool answered_ = false;
};

}  // namespace raypick_osg
