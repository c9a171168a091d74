#include "level.hpp"

#include "spatial_order.hpp"

namespace rp {

Level::~Level() {
  if (scene) rtcReleaseScene(scene);
}

void Level::bounds(float lo[3], float hi[3]) const {
  RTCBounds b;
  rtcGetSceneBounds(scene, &b);
  const float low[3] = {b.lower_x, b.lower_y, b.lower_z}, high[3] = {b.upper_x, b.upper_y, b.upper_z};
  for (int k = 0; k < 3; ++k) {
    lo[k] = low[k];
    hi[k] = high[k];
  }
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

// Stores a set's shapes in spatial order, remembering where each came from.
template <class Prim>
void store_spatially(Context& context, ShapeSet<Prim>& set) {
  const size_t n = set.prims.size();
  std::vector<float> centres(3 * n);
  for (size_t i = 0; i < n; ++i) centre_of(set.prims[i], &centres[3 * i]);
  set.source = spatial_order(context, centres.data(), n);
  std::vector<Prim> prims(n);
  std::vector<rp_id> ids(n);
  for (size_t i = 0; i < n; ++i) {
    prims[i] = set.prims[set.source[i]];
    ids[i] = set.ids[set.source[i]];
  }
  set.prims.swap(prims);
  set.ids.swap(ids);
}

template <class Prim>
bool same_ids(const ShapeSet<Prim>& stored, const ShapeSet<Prim>& given) {
  if (stored.ids.size() != given.ids.size()) return false;
  for (size_t i = 0; i < stored.ids.size(); ++i)
    if (stored.ids[i] != given.ids[stored.source[i]]) return false;
  return true;
}

template <class Prim>
void take_values(ShapeSet<Prim>& stored, const ShapeSet<Prim>& given) {
  for (size_t i = 0; i < stored.prims.size(); ++i) stored.prims[i] = given.prims[stored.source[i]];
}

}  // namespace

void commit_scene(Context& context, RTCScene scene, const char* what) {
  hand_over(build_token());
  context.run([scene, what] {
    rtcCommitScene(scene);
    check_embree(what);
  });
  take_over(build_token());
}

std::shared_ptr<const Level> build_level(const std::shared_ptr<Context>& context, LevelContents contents,
                                         bool dynamic) {
  auto level = std::make_shared<Level>();
  level->context = context;
  level->charge = MemoryCharge(context->budget(), contents.stored_shape_bytes(), "the committed shapes");
  level->contents = std::move(contents);
  level->dynamic = dynamic;
  store_spatially(*context, level->contents.spheres);
  store_spatially(*context, level->contents.aabbs);
  store_spatially(*context, level->contents.obbs);
  const LevelContents& c = level->contents;
  RTCDevice device = context->device();
  level->scene = rtcNewScene(device);
  check_embree("creating a scene");
  // Robust traversal: rays that graze a bounding box edge, or a shared triangle edge, are not lost.
  rtcSetSceneFlags(level->scene, dynamic ? RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_DYNAMIC : RTC_SCENE_FLAG_ROBUST);
  // Embree honours per-geometry refitting only in its two-level (low quality) scene mode. Its
  // per-geometry builder puts several shapes in a leaf (2.6 on average for 100k spheres; a static
  // level has one), so a dynamic level traces at x0.60-0.63 of a static one, moved or not.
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

bool refit_shapes(Level& level, const LevelContents& given) {
  LevelContents& c = level.contents;
  if (!same_ids(c.spheres, given.spheres) || !same_ids(c.aabbs, given.aabbs) || !same_ids(c.obbs, given.obbs))
    return false;
  take_values(c.spheres, given.spheres);
  take_values(c.aabbs, given.aabbs);
  take_values(c.obbs, given.obbs);
  const bool present[3] = {!c.spheres.prims.empty(), !c.aabbs.prims.empty(), !c.obbs.prims.empty()};
  const unsigned ids[3] = {kSphereGeometry, kAabbGeometry, kObbGeometry};
  for (int k = 0; k < 3; ++k)
    if (present[k]) rtcCommitGeometry(rtcGetGeometry(level.scene, ids[k]));
  check_embree("refitting shapes");
  commit_scene(*level.context, level.scene, "refitting the scene");
  return true;
}

}  // namespace rp
