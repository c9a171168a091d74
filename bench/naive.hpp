// What raypick is measured against, in the same run: the loop an engine writes by hand over an
// Embree scene of its own, and the tutorial's brute force.
#pragma once

#include "scenes.hpp"

#include <raypick/raypick.h>

#include <embree3/rtcore.h>

#include <glm/mat3x3.hpp>

#include <vector>

namespace bench {

struct NaiveObb;

// The scene as an engine would hand it to Embree itself: its own device, spheres and boxes as
// user geometry with the tutorial's intersection code, meshes as triangle geometry, instances
// of a scene of the prototype's mesh; one build at Embree's default quality.
class NaiveScene {
 public:
  explicit NaiveScene(const SceneData& data);
  ~NaiveScene();
  NaiveScene(const NaiveScene&) = delete;
  NaiveScene& operator=(const NaiveScene&) = delete;

  // Clicks in input order on one thread, each unprojected in float with GLM as the tutorial does
  // and traced with one rtcIntersect1; hits written as raypick writes them.
  void pick(const rp_camera& camera, const float* xy, size_t count, rp_hit* hits) const;
  // World rays in input order on one thread, each normalised and traced with one rtcIntersect1.
  void intersect(const rp_ray* rays, size_t count, rp_hit* hits) const;

 private:
  void trace(RTCIntersectContext& context, const float o[3], const float d[3], float tnear, float tfar,
             rp_hit& hit) const;

  const SceneData& data_;
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr, prototype_ = nullptr;
  unsigned first_instance_ = 0;              // geometry id of instance 0
  std::vector<NaiveObb> obbs_;               // the OBBs as frames, which Embree's user geometry reads
  std::vector<glm::mat3> instance_normals_;  // local -> world for normals
};

// Tests every sphere with the textbook float formula (b^2 - c, nearest positive root), as the
// tutorial does; only the id and distance are written.
void brute_force_spheres(const std::vector<rp_sphere>& spheres, const rp_camera& camera, const float* xy, size_t count,
                         rp_hit* hits);

}  // namespace bench
