#include "naive.hpp"

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace bench {

// An OBB as the box's frame: world = center + axes * local.
struct NaiveObb {
  glm::vec3 center, half;
  glm::mat3 axes;
};

namespace {

using Obb = NaiveObb;

// The tutorial's ray: NDC -> clip (z = -1) -> eye -> world, all in float, origin on the near plane.
struct TutorialCamera {
  glm::mat4 clip_to_world;
  float vx, vy, vw, vh;
  explicit TutorialCamera(const rp_camera& c)
      : clip_to_world(glm::inverse(glm::make_mat4(c.projection) * glm::make_mat4(c.view))),
        vx(c.viewport[0]),
        vy(c.viewport[1]),
        vw(c.viewport[2]),
        vh(c.viewport[3]) {}
  void ray(float x, float y, glm::vec3& origin, glm::vec3& direction, float& tfar) const {
    const float nx = 2.0f * (x - vx) / vw - 1.0f, ny = 1.0f - 2.0f * (y - vy) / vh;
    const glm::vec4 near = clip_to_world * glm::vec4(nx, ny, -1.0f, 1.0f);
    const glm::vec4 far = clip_to_world * glm::vec4(nx, ny, 1.0f, 1.0f);
    origin = glm::vec3(near) / near.w;
    const glm::vec3 to_far = glm::vec3(far) / far.w - origin;
    tfar = glm::length(to_far);
    direction = to_far / tfar;
  }
};

enum : unsigned { kSpheres = 0, kAabbs = 1, kObbs = 2, kFirstMesh = 3 };

void fail_on_embree_error(void*, RTCError, const char* message) {
  std::fprintf(stderr, "bench: Embree failed in the naive scene: %s\n", message);
  std::exit(1);
}

// The user-geometry callbacks, as Embree's tutorials write them: rtcIntersect1 gives N = 1.
template <class Shape>
void bounds_of(const RTCBoundsFunctionArguments* args);

template <>
void bounds_of<rp_sphere>(const RTCBoundsFunctionArguments* args) {
  const rp_sphere& s = static_cast<const rp_sphere*>(args->geometryUserPtr)[args->primID];
  *args->bounds_o = RTCBounds{s.center[0] - s.radius, s.center[1] - s.radius, s.center[2] - s.radius, 0,
                              s.center[0] + s.radius, s.center[1] + s.radius, s.center[2] + s.radius, 0};
}

template <>
void bounds_of<rp_aabb>(const RTCBoundsFunctionArguments* args) {
  const rp_aabb& b = static_cast<const rp_aabb*>(args->geometryUserPtr)[args->primID];
  *args->bounds_o = RTCBounds{b.min[0], b.min[1], b.min[2], 0, b.max[0], b.max[1], b.max[2], 0};
}

template <>
void bounds_of<Obb>(const RTCBoundsFunctionArguments* args) {
  const Obb& b = static_cast<const Obb*>(args->geometryUserPtr)[args->primID];
  const glm::vec3 extent =
      glm::abs(b.axes[0]) * b.half.x + glm::abs(b.axes[1]) * b.half.y + glm::abs(b.axes[2]) * b.half.z;
  const glm::vec3 lo = b.center - extent, hi = b.center + extent;
  *args->bounds_o = RTCBounds{lo.x, lo.y, lo.z, 0, hi.x, hi.y, hi.z, 0};
}

// Reports a hit at t with normal n if it is nearer than the ray's tfar.
void report(const RTCIntersectFunctionNArguments* args, float t, const glm::vec3& n) {
  RTCRayHit* rh = reinterpret_cast<RTCRayHit*>(args->rayhit);
  if (!(t >= rh->ray.tnear && t < rh->ray.tfar)) return;
  rh->ray.tfar = t;
  rh->hit.Ng_x = n.x;
  rh->hit.Ng_y = n.y;
  rh->hit.Ng_z = n.z;
  rh->hit.u = rh->hit.v = 0;
  rh->hit.primID = args->primID;
  rh->hit.geomID = args->geomID;
  rh->hit.instID[0] = args->context->instID[0];
}

struct LocalRay {
  glm::vec3 o, d;
  float tnear, tfar;
};
LocalRay ray_of(const RTCIntersectFunctionNArguments* args) {
  const RTCRay& r = reinterpret_cast<RTCRayHit*>(args->rayhit)->ray;
  return {{r.org_x, r.org_y, r.org_z}, {r.dir_x, r.dir_y, r.dir_z}, r.tnear, r.tfar};
}

void intersect_sphere(const RTCIntersectFunctionNArguments* args) {
  if (args->N != 1 || !args->valid[0]) return;
  const rp_sphere& s = static_cast<const rp_sphere*>(args->geometryUserPtr)[args->primID];
  const LocalRay r = ray_of(args);
  const glm::vec3 center(s.center[0], s.center[1], s.center[2]), v = r.o - center;
  const float a = glm::dot(r.d, r.d), b = 2.0f * glm::dot(v, r.d), c = glm::dot(v, v) - s.radius * s.radius;
  const float discriminant = b * b - 4.0f * a * c;
  if (discriminant < 0.0f) return;
  const float q = std::sqrt(discriminant), t0 = 0.5f * (-b - q) / a, t1 = 0.5f * (-b + q) / a;
  report(args, t0, r.o + t0 * r.d - center);
  report(args, t1, r.o + t1 * r.d - center);
}

// The slab test in the box's own frame; the normal is the axis of the face entered.
bool slabs(const glm::vec3& o, const glm::vec3& d, const glm::vec3& lo, const glm::vec3& hi, float& t, glm::vec3& n) {
  float t0 = -INFINITY, t1 = INFINITY;
  int axis = 0;
  for (int k = 0; k < 3; ++k) {
    const float inverse = 1.0f / d[k];
    float near = (lo[k] - o[k]) * inverse, far = (hi[k] - o[k]) * inverse;
    if (near > far) std::swap(near, far);
    if (near > t0) t0 = near, axis = k;
    t1 = std::min(t1, far);
  }
  if (t0 > t1) return false;
  t = t0;
  n = glm::vec3(0);
  n[axis] = 1;
  return true;
}

void intersect_aabb(const RTCIntersectFunctionNArguments* args) {
  if (args->N != 1 || !args->valid[0]) return;
  const rp_aabb& b = static_cast<const rp_aabb*>(args->geometryUserPtr)[args->primID];
  const LocalRay r = ray_of(args);
  float t;
  glm::vec3 n;
  if (slabs(r.o, r.d, glm::make_vec3(b.min), glm::make_vec3(b.max), t, n)) report(args, t, n);
}

void intersect_obb(const RTCIntersectFunctionNArguments* args) {
  if (args->N != 1 || !args->valid[0]) return;
  const Obb& b = static_cast<const Obb*>(args->geometryUserPtr)[args->primID];
  const LocalRay r = ray_of(args);
  const glm::mat3 to_local = glm::transpose(b.axes);
  float t;
  glm::vec3 n;
  if (slabs(to_local * (r.o - b.center), to_local * r.d, -b.half, b.half, t, n)) report(args, t, b.axes * n);
}

template <class Shape>
void attach_shapes(RTCDevice device, RTCScene scene, const Shape* shapes, size_t count, unsigned id,
                   RTCIntersectFunctionN intersect) {
  if (!count) return;
  RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(geometry, unsigned(count));
  rtcSetGeometryUserData(geometry, const_cast<Shape*>(shapes));
  rtcSetGeometryBoundsFunction(geometry, bounds_of<Shape>, nullptr);
  rtcSetGeometryIntersectFunction(geometry, intersect);
  rtcCommitGeometry(geometry);
  rtcAttachGeometryByID(scene, geometry, id);
  rtcReleaseGeometry(geometry);
}

void attach_mesh(RTCDevice device, RTCScene scene, const Grid& grid, unsigned id) {
  RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, grid.vertices.data(), 0,
                             3 * sizeof(float), grid.vertices.size() / 3);
  rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, grid.indices.data(), 0,
                             3 * sizeof(uint32_t), grid.indices.size() / 3);
  rtcCommitGeometry(geometry);
  rtcAttachGeometryByID(scene, geometry, id);
  rtcReleaseGeometry(geometry);
}

std::vector<Obb> obbs_of(const std::vector<rp_obb>& boxes) {
  std::vector<Obb> out;
  for (const rp_obb& b : boxes) {
    const glm::quat q = glm::normalize(glm::quat(b.rotation[3], b.rotation[0], b.rotation[1], b.rotation[2]));
    out.push_back(Obb{glm::make_vec3(b.center), glm::make_vec3(b.half_extents), glm::mat3_cast(q)});
  }
  return out;
}

}  // namespace

NaiveScene::NaiveScene(const SceneData& data) : data_(data) {
  device_ = rtcNewDevice(nullptr);
  if (!device_) fail_on_embree_error(nullptr, RTC_ERROR_UNKNOWN, "rtcNewDevice");
  rtcSetDeviceErrorFunction(device_, fail_on_embree_error, nullptr);
  scene_ = rtcNewScene(device_);
  obbs_ = obbs_of(data.obbs);
  attach_shapes(device_, scene_, data.spheres.data(), data.spheres.size(), kSpheres, intersect_sphere);
  attach_shapes(device_, scene_, data.aabbs.data(), data.aabbs.size(), kAabbs, intersect_aabb);
  attach_shapes(device_, scene_, obbs_.data(), obbs_.size(), kObbs, intersect_obb);
  for (size_t i = 0; i < data.meshes.size(); ++i)
    attach_mesh(device_, scene_, data.meshes[i].grid, kFirstMesh + unsigned(i));
  first_instance_ = kFirstMesh + unsigned(data.meshes.size());
  const InstancedMesh& instances = data.instances;
  if (!instances.transforms.empty()) {
    prototype_ = rtcNewScene(device_);
    attach_mesh(device_, prototype_, instances.grid, 0);
    rtcCommitScene(prototype_);
    for (size_t i = 0; i < instances.transforms.size(); ++i) {
      RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_INSTANCE);
      rtcSetGeometryInstancedScene(geometry, prototype_);
      rtcSetGeometryTransform(geometry, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, glm::value_ptr(instances.transforms[i]));
      rtcCommitGeometry(geometry);
      rtcAttachGeometryByID(scene_, geometry, first_instance_ + unsigned(i));
      rtcReleaseGeometry(geometry);
      instance_normals_.push_back(glm::transpose(glm::inverse(glm::mat3(instances.transforms[i]))));
    }
  }
  rtcCommitScene(scene_);
}

NaiveScene::~NaiveScene() {
  rtcReleaseScene(scene_);
  if (prototype_) rtcReleaseScene(prototype_);
  rtcReleaseDevice(device_);
}

void NaiveScene::trace(RTCIntersectContext& context, const float o[3], const float d[3], float tnear, float tfar,
                       rp_hit& hit) const {
  RTCRayHit rh;
  rh.ray.org_x = o[0];
  rh.ray.org_y = o[1];
  rh.ray.org_z = o[2];
  rh.ray.dir_x = d[0];
  rh.ray.dir_y = d[1];
  rh.ray.dir_z = d[2];
  rh.ray.tnear = tnear;
  rh.ray.tfar = tfar;
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene_, &context, &rh);
  hit = rp_hit{};
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
    hit.id = RP_INVALID_ID;
    hit.distance = INFINITY;
    return;
  }
  glm::vec3 n(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  const unsigned instance = rh.hit.instID[0];
  if (instance != RTC_INVALID_GEOMETRY_ID) {
    hit.id = data_.instances.first_id + (instance - first_instance_);
    n = instance_normals_[instance - first_instance_] * n;
    hit.primitive = rh.hit.primID;
  } else if (rh.hit.geomID == kSpheres) {
    hit.id = data_.spheres[rh.hit.primID].id;
  } else if (rh.hit.geomID == kAabbs) {
    hit.id = data_.aabbs[rh.hit.primID].id;
  } else if (rh.hit.geomID == kObbs) {
    hit.id = data_.obbs[rh.hit.primID].id;
  } else {
    hit.id = data_.meshes[rh.hit.geomID - kFirstMesh].id;
    hit.primitive = rh.hit.primID;
  }
  hit.distance = rh.ray.tfar;
  const glm::vec3 origin = glm::make_vec3(o), direction = glm::make_vec3(d);
  const glm::vec3 p = origin + rh.ray.tfar * direction;
  n = glm::normalize(n);
  if (glm::dot(n, direction) > 0) n = -n;
  for (int k = 0; k < 3; ++k) {
    hit.position[k] = p[k];
    hit.normal[k] = n[k];
  }
  hit.uv[0] = rh.hit.u;
  hit.uv[1] = rh.hit.v;
}

void NaiveScene::pick(const rp_camera& camera, const float* xy, size_t count, rp_hit* hits) const {
  const TutorialCamera tutorial(camera);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  for (size_t i = 0; i < count; ++i) {
    glm::vec3 o, d;
    float tfar;
    tutorial.ray(xy[2 * i], xy[2 * i + 1], o, d, tfar);
    trace(context, glm::value_ptr(o), glm::value_ptr(d), 0.0f, tfar, hits[i]);
  }
}

void NaiveScene::intersect(const rp_ray* rays, size_t count, rp_hit* hits) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  for (size_t i = 0; i < count; ++i) {
    const rp_ray& r = rays[i];
    const glm::vec3 d = glm::normalize(glm::make_vec3(r.direction));
    trace(context, r.origin, glm::value_ptr(d), r.tmin, r.tmax, hits[i]);
  }
}

void brute_force_spheres(const std::vector<rp_sphere>& spheres, const rp_camera& camera, const float* xy, size_t count,
                         rp_hit* hits) {
  const TutorialCamera tutorial(camera);
  for (size_t i = 0; i < count; ++i) {
    glm::vec3 o, d;
    float tfar;
    tutorial.ray(xy[2 * i], xy[2 * i + 1], o, d, tfar);
    float best = tfar;
    rp_id best_id = RP_INVALID_ID;
    for (const rp_sphere& s : spheres) {
      const glm::vec3 f = o - glm::vec3(s.center[0], s.center[1], s.center[2]);
      const float b = glm::dot(d, f), c = glm::dot(f, f) - s.radius * s.radius;
      const float disc = b * b - c;
      if (disc < 0) continue;
      const float root = std::sqrt(disc);
      float t = -b - root;
      if (t < 0) t = -b + root;
      if (t >= 0 && t < best) {
        best = t;
        best_id = s.id;
      }
    }
    hits[i] = rp_hit{};
    hits[i].id = best_id;
    hits[i].distance = best_id == RP_INVALID_ID ? INFINITY : best;
  }
}

}  // namespace bench
