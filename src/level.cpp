#include "level.hpp"

namespace rp {

Level::~Level() {
  if (scene) rtcReleaseScene(scene);
}

rp_id Level::object_id(unsigned geometry, unsigned primitive) const {
  switch (geometry) {
    case kSphereGeometry: return contents.spheres.ids[primitive];
    case kAabbGeometry: return contents.aabbs.ids[primitive];
    case kObbGeometry: return contents.obbs.ids[primitive];
    default: return contents.meshes[geometry - kFirstMeshGeometry].id;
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

std::shared_ptr<const Level> build_level(const std::shared_ptr<Context>& context, LevelContents contents) {
  auto level = std::make_shared<Level>();
  level->context = context;
  level->contents = std::move(contents);
  const LevelContents& c = level->contents;
  RTCDevice device = context->device();
  level->scene = rtcNewScene(device);
  check_embree("creating a scene");
  // Robust traversal: rays that graze a bounding box edge, or a shared triangle edge, are not lost.
  rtcSetSceneFlags(level->scene, RTC_SCENE_FLAG_ROBUST);
  if (!c.spheres.prims.empty()) attach(level->scene, new_sphere_geometry(device, c.spheres.prims), kSphereGeometry);
  if (!c.aabbs.prims.empty()) attach(level->scene, new_aabb_geometry(device, c.aabbs.prims), kAabbGeometry);
  if (!c.obbs.prims.empty()) attach(level->scene, new_obb_geometry(device, c.obbs.prims), kObbGeometry);
  for (size_t i = 0; i < c.meshes.size(); ++i)
    attach(level->scene, new_mesh_geometry(device, *c.meshes[i].data), kFirstMeshGeometry + static_cast<unsigned>(i));
  RTCScene built = level->scene;
  context->run([built] {
    rtcCommitScene(built);
    check_embree("building the scene");
  });
  return level;
}

}  // namespace rp
