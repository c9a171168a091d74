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

namespace {

// In a dynamic level, shape geometries are refitted rather than rebuilt when they move.
RTCGeometry refittable(RTCGeometry geometry, bool dynamic) {
  if (dynamic && geometry) {
    rtcSetGeometryBuildQuality(geometry, RTC_BUILD_QUALITY_REFIT);
    rtcCommitGeometry(geometry);
  }
  return geometry;
}

}  // namespace

void commit_scene(Context& context, RTCScene scene, const char* what) {
  context.run([scene, what] {
    rtcCommitScene(scene);
    check_embree(what);
  });
}

std::shared_ptr<const Level> build_level(const std::shared_ptr<Context>& context, LevelContents contents,
                                         bool dynamic) {
  auto level = std::make_shared<Level>();
  level->context = context;
  level->contents = std::move(contents);
  level->dynamic = dynamic;
  const LevelContents& c = level->contents;
  RTCDevice device = context->device();
  level->scene = rtcNewScene(device);
  check_embree("creating a scene");
  // Robust traversal: rays that graze a bounding box edge, or a shared triangle edge, are not lost.
  rtcSetSceneFlags(level->scene, dynamic ? RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_DYNAMIC : RTC_SCENE_FLAG_ROBUST);
  // Embree honours per-geometry refitting only in its two-level (low quality) scene mode.
  if (dynamic) rtcSetSceneBuildQuality(level->scene, RTC_BUILD_QUALITY_LOW);
  if (!c.spheres.prims.empty())
    attach(level->scene, refittable(new_sphere_geometry(device, c.spheres.prims), dynamic), kSphereGeometry);
  if (!c.aabbs.prims.empty())
    attach(level->scene, refittable(new_aabb_geometry(device, c.aabbs.prims), dynamic), kAabbGeometry);
  if (!c.obbs.prims.empty())
    attach(level->scene, refittable(new_obb_geometry(device, c.obbs.prims), dynamic), kObbGeometry);
  for (size_t i = 0; i < c.meshes.size(); ++i)
    attach(level->scene, new_mesh_geometry(device, *c.meshes[i].data), kFirstMeshGeometry + static_cast<unsigned>(i));
  commit_scene(*context, level->scene, "building the scene");
  return level;
}

void refit_shapes(Level& level) {
  const LevelContents& c = level.contents;
  const bool present[3] = {!c.spheres.prims.empty(), !c.aabbs.prims.empty(), !c.obbs.prims.empty()};
  const unsigned ids[3] = {kSphereGeometry, kAabbGeometry, kObbGeometry};
  for (int k = 0; k < 3; ++k)
    if (present[k]) rtcCommitGeometry(rtcGetGeometry(level.scene, ids[k]));
  check_embree("refitting shapes");
  commit_scene(*level.context, level.scene, "refitting the scene");
}

}  // namespace rp
