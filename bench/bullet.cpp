// Bullet's btCollisionWorld::rayTest (Debian's libbullet-dev, single precision) against
// rp_intersect on the same rays: the terrain as one btBvhTriangleMeshShape, 100k spheres as
// btSphereShapes in a btDbvtBroadphase world, the uniform clicks' camera rays to the far plane.
// rayTest is serial, so raypick runs on one thread too, and on all of them beside. Every ray's
// answer is compared: hit or miss, the object, the distance; on spheres, a double-precision test
// judges where they differ (Bullet's convex cast reports hits beside spheres on long rays).
#include "bench.hpp"

#include <btBulletCollisionCommon.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>

namespace bench {

namespace {

double length(const float v[3]) { return std::sqrt(double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2]); }

struct BulletWorld {
  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher{&configuration};
  btDbvtBroadphase broadphase;
  btCollisionWorld world{&dispatcher, &broadphase, &configuration};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btCollisionObject>> objects;
  std::unique_ptr<btTriangleIndexVertexArray> triangles;
  std::vector<int> indices;
  std::vector<btScalar> vertices;

  explicit BulletWorld(const SceneData& data) {
    for (const MeshObject& placed : data.meshes) {
      const Grid& g = placed.grid;
      vertices.assign(g.vertices.begin(), g.vertices.end());
      indices.assign(g.indices.begin(), g.indices.end());
      triangles = std::make_unique<btTriangleIndexVertexArray>(int(indices.size() / 3), indices.data(),
                                                               int(3 * sizeof(int)), int(vertices.size() / 3),
                                                               vertices.data(), int(3 * sizeof(btScalar)));
      add(std::make_unique<btBvhTriangleMeshShape>(triangles.get(), true), btVector3(0, 0, 0), placed.id);
    }
    for (const rp_sphere& s : data.spheres)
      add(std::make_unique<btSphereShape>(s.radius), btVector3(s.center[0], s.center[1], s.center[2]), s.id);
    world.updateAabbs();
  }

  // The world lets go of its objects before they are freed (its destructor reads them).
  ~BulletWorld() {
    for (const auto& object : objects) world.removeCollisionObject(object.get());
  }
  BulletWorld(const BulletWorld&) = delete;
  BulletWorld& operator=(const BulletWorld&) = delete;

  void add(std::unique_ptr<btCollisionShape> shape, const btVector3& at, rp_id id) {
    auto object = std::make_unique<btCollisionObject>();
    object->setCollisionShape(shape.get());
    object->setWorldTransform(btTransform(btQuaternion::getIdentity(), at));
    object->setUserIndex(int(id));
    world.addCollisionObject(object.get());
    shapes.push_back(std::move(shape));
    objects.push_back(std::move(object));
  }

  // The nearest hit's id (RP_INVALID_ID on a miss) and distance along the ray.
  rp_id cast(const rp_ray& ray, float& distance) const {
    // tmax and distances are along the unit direction, as raypick measures them.
    const float reach = std::isfinite(ray.tmax) ? ray.tmax : 1e5f, unit = float(length(ray.direction));
    const btVector3 from(ray.origin[0], ray.origin[1], ray.origin[2]);
    const btVector3 to = from + (reach / unit) * btVector3(ray.direction[0], ray.direction[1], ray.direction[2]);
    btCollisionWorld::ClosestRayResultCallback result(from, to);
    world.rayTest(from, to, result);
    if (!result.hasHit()) return RP_INVALID_ID;
    distance = result.m_closestHitFraction * reach;
    return rp_id(result.m_collisionObject->getUserIndex());
  }
};

// Where the ray meets the sphere, in double, along its unit direction; INFINITY where it passes by.
double sphere_distance(const rp_ray& ray, const rp_sphere& s) {
  const double unit = length(ray.direction);
  double b = 0, c = -double(s.radius) * s.radius;
  for (int k = 0; k < 3; ++k) {
    const double oc = double(ray.origin[k]) - s.center[k];
    b += oc * ray.direction[k] / unit;
    c += oc * oc;
  }
  const double disc = b * b - c;
  if (disc < 0) return INFINITY;
  const double t = -b - std::sqrt(disc);
  return t >= 0 && t <= ray.tmax ? t : INFINITY;
}

}  // namespace

void Bench::bullet_rays() {
  const size_t n = options_.quick ? 4000 : 100000;
  std::vector<rp_ray> rays(n);
  for (size_t i = 0; i < n; ++i)
    check(rp_camera_ray(&camera_, clicks_[0][2 * i], clicks_[0][2 * i + 1], &rays[i]), "making a world ray");
  const NamedScene cases[] = {{"terrain", terrain_scene()},
                              {std::to_string(settings_.shapes) + " spheres", sphere_scene(settings_.shapes)}};
  std::vector<rp_hit> hits(n), one_thread_hits(n);
  std::vector<rp_id> bullet_ids(n);
  std::vector<float> bullet_distances(n);
  for (const NamedScene& c : cases) {
    progress_.step("Bullet's rayTest on " + c.name);
    rp_scene scene = build(context_, c.data), one = build(one_thread_, c.data);
    const BulletWorld bullet(c.data);
    const auto ours = [&] { check(rp_intersect(scene, rays.data(), n, hits.data(), nullptr), "rp_intersect"); };
    const auto ours_alone = [&] {
      check(rp_intersect(one, rays.data(), n, one_thread_hits.data(), nullptr), "rp_intersect");
    };
    const auto theirs = [&] {
      for (size_t i = 0; i < n; ++i) bullet_ids[i] = bullet.cast(rays[i], bullet_distances[i]);
    };
    const std::vector<double> seconds = alternate(options_.quick ? 1 : 3, {ours, ours_alone, theirs});
    // Where the two differ on spheres, a double-precision test of both answers' spheres says who
    // is right; on the terrain they must agree.
    std::vector<const rp_sphere*> sphere_of(c.data.spheres.size() + 1, nullptr);
    for (const rp_sphere& sp : c.data.spheres) sphere_of[sp.id] = &sp;
    const auto distance_to = [&](size_t i, rp_id id) {
      return id == RP_INVALID_ID ? INFINITY : sphere_distance(rays[i], *sphere_of[id]);
    };
    size_t agree = 0, both = 0, close = 0, bullet_wrong = 0, raypick_wrong = 0, undecided = 0;
    for (size_t i = 0; i < n; ++i) {
      const rp_id ours_id = hits[i].id, their_id = bullet_ids[i];
      if (ours_id == their_id) {
        ++agree;
        if (ours_id != RP_INVALID_ID) {
          ++both;
          close += std::fabs(hits[i].distance - bullet_distances[i]) <= 1e-3f * (1.0f + hits[i].distance);
        }
        continue;
      }
      if (c.data.spheres.empty()) {
        ++undecided;
        continue;
      }
      const double ours_t = distance_to(i, ours_id), their_t = distance_to(i, their_id);
      // An answer is right when its sphere is met (or, for a miss, the other's is not), no farther than the other's.
      const bool ours_right =
          ours_id == RP_INVALID_ID ? their_t == INFINITY : ours_t < INFINITY && ours_t <= their_t * (1 + 1e-5);
      const bool theirs_right =
          their_id == RP_INVALID_ID ? ours_t == INFINITY : their_t < INFINITY && their_t <= ours_t * (1 + 1e-5);
      bullet_wrong += ours_right && !theirs_right;
      raypick_wrong += theirs_right && !ours_right;
      undecided += ours_right == theirs_right;
    }
    std::printf(
        "Bullet's rayTest on %s, %zu rays: the same answer on %.3f%% (distances within 1e-3 relative on "
        "%.3f%% of the %zu both hit); where they differ, a double-precision test finds Bullet wrong on %zu, "
        "raypick on %zu, %zu undecided\n",
        c.name.c_str(), n, 100.0 * double(agree) / double(n), 100.0 * double(close) / double(both), both, bullet_wrong,
        raypick_wrong, undecided);
    if (raypick_wrong > 0 || double(undecided) > 1e-3 * double(n)) {
      std::fprintf(stderr, "bench: raypick's answers against Bullet's on %s are not all explained\n", c.name.c_str());
      std::exit(1);
    }
    const std::string rays_of = ", " + c.name + ", the uniform clicks' rays";
    report_.figures.push_back({"rp_intersect, 1 thread" + rays_of, double(n) / seconds[1] / 1e6, "Mray/s",
                               "Bullet 3.24 btCollisionWorld::rayTest (1 thread)", double(n) / seconds[2] / 1e6});
    report_.figures.push_back({"rp_intersect, all threads" + rays_of, double(n) / seconds[0] / 1e6, "Mray/s",
                               "Bullet 3.24 btCollisionWorld::rayTest (1 thread)", double(n) / seconds[2] / 1e6});
    rp_scene_destroy(scene);
    rp_scene_destroy(one);
  }
}

}  // namespace bench
