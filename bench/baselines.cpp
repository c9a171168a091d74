#include "baselines.hpp"

#include "scene.hpp"

#include <glm/glm.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <cmath>

namespace bench {

namespace {

// The tutorial's ray: NDC -> clip (z = -1) -> eye -> world, all in float, origin on the near plane.
struct TutorialCamera {
  glm::mat4 clip_to_world;
  float vx, vy, vw, vh;
  explicit TutorialCamera(const rp_camera& c)
      : clip_to_world(glm::inverse(glm::make_mat4(c.projection) * glm::make_mat4(c.view))),
        vx(c.viewport[0]), vy(c.viewport[1]), vw(c.viewport[2]), vh(c.viewport[3]) {}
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

// One rtcIntersect1 along a unit direction; the hit written as raypick writes it.
void trace_one(const NaiveTarget& target, RTCIntersectContext& context, const glm::vec3& o, const glm::vec3& d,
               float tnear, float tfar, rp_hit& hit) {
  const auto& snapshot = *static_cast<const rp::Snapshot*>(target.snapshot);
  RTCRayHit rh;
  rh.ray.org_x = o.x;
  rh.ray.org_y = o.y;
  rh.ray.org_z = o.z;
  rh.ray.dir_x = d.x;
  rh.ray.dir_y = d.y;
  rh.ray.dir_z = d.z;
  rh.ray.tnear = tnear;
  rh.ray.tfar = tfar;
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(target.scene, &context, &rh);
  hit = rp_hit{};
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
    hit.id = RP_INVALID_ID;
    hit.distance = INFINITY;
    return;
  }
  float ng[3] = {rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z};
  rp::ResolvedHit resolved;
  snapshot.resolve(rh.hit.instID[0], rh.hit.geomID, rh.hit.primID, ng, resolved);
  hit.id = resolved.id;
  hit.primitive = resolved.primitive;
  hit.part = resolved.part;
  hit.distance = rh.ray.tfar;
  const glm::vec3 p = o + rh.ray.tfar * d;
  glm::vec3 n = glm::normalize(glm::vec3(ng[0], ng[1], ng[2]));
  if (glm::dot(n, d) > 0) n = -n;
  for (int k = 0; k < 3; ++k) {
    hit.position[k] = p[k];
    hit.normal[k] = n[k];
  }
  hit.uv[0] = rh.hit.u;
  hit.uv[1] = rh.hit.v;
}

}  // namespace

void naive_pick(const NaiveTarget& target, const rp_camera& camera, const float* xy, size_t count, rp_hit* hits) {
  const TutorialCamera tutorial(camera);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  for (size_t i = 0; i < count; ++i) {
    glm::vec3 o, d;
    float tfar;
    tutorial.ray(xy[2 * i], xy[2 * i + 1], o, d, tfar);
    trace_one(target, context, o, d, 0.0f, tfar, hits[i]);
  }
}

void naive_intersect(const NaiveTarget& target, const rp_ray* rays, size_t count, rp_hit* hits) {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  for (size_t i = 0; i < count; ++i) {
    const rp_ray& r = rays[i];
    const glm::vec3 o(r.origin[0], r.origin[1], r.origin[2]);
    const glm::vec3 d = glm::normalize(glm::vec3(r.direction[0], r.direction[1], r.direction[2]));
    trace_one(target, context, o, d, r.tmin, r.tmax, hits[i]);
  }
}

void brute_force_spheres(const std::vector<rp_sphere>& spheres, const rp_camera& camera, const float* xy,
                         size_t count, rp_hit* hits) {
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
