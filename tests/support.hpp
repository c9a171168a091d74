// Shared helpers for the C++ tests, one per job: RAII owners of raypick handles, camera builders,
// one query and a batch of queries, the context's stats, and thread and environment guards.
#pragma once

#include <raypick/raypick.h>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace rptest {

struct Context {
  rp_context handle = nullptr;
  explicit Context(uint32_t threads = 0) {
    rp_context_desc desc = {};
    desc.thread_count = threads;
    EXPECT_EQ(rp_context_create(&desc, &handle), RP_OK) << rp_last_error();
  }
  ~Context() { rp_context_destroy(handle); }
  operator rp_context() const { return handle; }
};

struct Scene {
  rp_scene handle = nullptr;
  explicit Scene(rp_context context) { EXPECT_EQ(rp_scene_create(context, &handle), RP_OK) << rp_last_error(); }
  ~Scene() { rp_scene_destroy(handle); }
  operator rp_scene() const { return handle; }
};

struct Prototype {
  rp_prototype handle = nullptr;
  explicit Prototype(rp_context context) { EXPECT_EQ(rp_prototype_create(context, &handle), RP_OK) << rp_last_error(); }
  ~Prototype() { rp_prototype_destroy(handle); }
  Prototype(const Prototype&) = delete;
  Prototype& operator=(const Prototype&) = delete;
  operator rp_prototype() const { return handle; }
};

inline rp_camera make_camera(const glm::mat4& view, const glm::mat4& projection, float width, float height,
                             uint32_t flags = 0, float x = 0.0f, float y = 0.0f) {
  rp_camera camera;
  std::memcpy(camera.view, glm::value_ptr(view), sizeof camera.view);
  std::memcpy(camera.projection, glm::value_ptr(projection), sizeof camera.projection);
  camera.viewport[0] = x;
  camera.viewport[1] = y;
  camera.viewport[2] = width;
  camera.viewport[3] = height;
  camera.flags = flags;
  return camera;
}

// A camera at `eye` looking at `target`, 60 degrees vertical field of view, OpenGL depth.
inline rp_camera look_at_camera(glm::vec3 eye, glm::vec3 target, float width = 800.0f, float height = 600.0f) {
  return make_camera(glm::lookAt(eye, target, glm::vec3(0, 1, 0)),
                     glm::perspective(glm::radians(60.0f), width / height, 0.1f, 1000.0f), width, height);
}

// Gives a prototype one sphere of `radius` at its origin (part 0) and commits it.
inline void commit_sphere_prototype(rp_prototype prototype, float radius = 1.0f) {
  const rp_sphere ball = {{0, 0, 0}, radius, 0};
  ASSERT_EQ(rp_prototype_add_spheres(prototype, &ball, 1), RP_OK);
  ASSERT_EQ(rp_prototype_commit(prototype), RP_OK);
}

inline rp_hit pick_one(rp_scene scene, const rp_camera& camera, float x, float y, const rp_query* query = nullptr) {
  rp_hit hit;
  const float xy[2] = {x, y};
  EXPECT_EQ(rp_pick(scene, &camera, xy, 1, &hit, query), RP_OK) << rp_last_error();
  return hit;
}

inline rp_hit intersect_one(rp_scene scene, glm::vec3 origin, glm::vec3 direction, float tmin = 0.0f,
                            float tmax = INFINITY, const rp_query* query = nullptr) {
  rp_ray ray = {{origin.x, origin.y, origin.z}, {direction.x, direction.y, direction.z}, tmin, tmax};
  rp_hit hit;
  EXPECT_EQ(rp_intersect(scene, &ray, 1, &hit, query), RP_OK) << rp_last_error();
  return hit;
}

// A batch of clicks (xy interleaved) or world rays, answered in one call.
inline std::vector<rp_hit> pick_batch(rp_scene scene, const rp_camera& camera, const std::vector<float>& xy,
                                      const rp_query* query = nullptr) {
  std::vector<rp_hit> hits(xy.size() / 2);
  EXPECT_EQ(rp_pick(scene, &camera, xy.data(), hits.size(), hits.data(), query), RP_OK) << rp_last_error();
  return hits;
}

inline std::vector<rp_hit> intersect_batch(rp_scene scene, const std::vector<rp_ray>& rays,
                                           const rp_query* query = nullptr) {
  std::vector<rp_hit> hits(rays.size());
  EXPECT_EQ(rp_intersect(scene, rays.data(), rays.size(), hits.data(), query), RP_OK) << rp_last_error();
  return hits;
}

// The context's counters from zero for the scope: what the tests' batches and commits did.
class CountStats {
 public:
  explicit CountStats(rp_context context) : context_(context) { EXPECT_EQ(rp_context_enable_stats(context, 1), RP_OK); }
  ~CountStats() { rp_context_enable_stats(context_, 0); }
  CountStats(const CountStats&) = delete;
  CountStats& operator=(const CountStats&) = delete;
  rp_stats now() const {
    rp_stats stats = {};
    EXPECT_EQ(rp_context_get_stats(context_, &stats, sizeof stats), RP_OK);
    return stats;
  }
  void restart() const { EXPECT_EQ(rp_context_enable_stats(context_, 1), RP_OK); }

 private:
  rp_context context_;
};

// Waits, yielding, until another thread has made `condition` true.
template <class Condition>
void wait_until(const Condition& condition) {
  while (!condition()) std::this_thread::yield();
}

// RAYPICK_EMBREE_CONFIG unset for the scope, and as it was afterwards: tests that choose
// Embree's config themselves run inside tests/run's per-ISA passes, which set it.
class WithoutConfigVariable {
 public:
  WithoutConfigVariable() {
    if (const char* value = std::getenv("RAYPICK_EMBREE_CONFIG")) saved_ = std::make_unique<std::string>(value);
    unsetenv("RAYPICK_EMBREE_CONFIG");
  }
  ~WithoutConfigVariable() {
    if (saved_)
      setenv("RAYPICK_EMBREE_CONFIG", saved_->c_str(), 1);
    else
      unsetenv("RAYPICK_EMBREE_CONFIG");
  }
  WithoutConfigVariable(const WithoutConfigVariable&) = delete;
  WithoutConfigVariable& operator=(const WithoutConfigVariable&) = delete;

 private:
  std::unique_ptr<std::string> saved_;
};

// Joins a thread however the scope is left, first raising its stop flag if it has one: an
// ASSERT_* that returns while a std::thread is still joinable would end in std::terminate, and a
// test failure would look like a crash (or, without the flag, hang).
class JoinOnExit {
 public:
  explicit JoinOnExit(std::thread& thread, std::atomic<bool>* stop = nullptr) : thread_(thread), stop_(stop) {}
  ~JoinOnExit() {
    if (stop_) *stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  JoinOnExit(const JoinOnExit&) = delete;
  JoinOnExit& operator=(const JoinOnExit&) = delete;

 private:
  std::thread& thread_;
  std::atomic<bool>* stop_;
};

// A matrix as the 16 floats (column-major) raypick takes.
inline std::vector<float> floats(const glm::mat4& m) {
  return std::vector<float>(glm::value_ptr(m), glm::value_ptr(m) + 16);
}

inline glm::vec3 vec(const float* v) { return glm::vec3(v[0], v[1], v[2]); }

inline bool same_hit_bits(const rp_hit& a, const rp_hit& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace rptest
