// Pixel -> ray for every projection an engine uses: perspective, orthographic, off-axis,
// depth [-1,1] or [0,1], reversed-Z and infinite far planes.
#pragma once

#include "ray.hpp"

#include <raypick/raypick.h>

#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>

namespace rp {

class Camera {
 public:
  // Validates the camera (finite, invertible, non-empty viewport, known flags); throws rp::Error
  // with RP_ERROR_INVALID_ARGUMENT naming what is wrong.
  explicit Camera(const rp_camera& camera);

  // The ray through pixel position (x, y): origin on the near plane, unit direction, tnear = 0,
  // tfar = distance to the far plane or infinity. False when x or y is not finite or the
  // camera maps this position to no finite near-plane point.
  bool ray(float x, float y, Ray& out) const;

  const float* viewport() const { return viewport_; }

 private:
  glm::dvec4 unproject(double ndc_x, double ndc_y, double depth) const;

  glm::dmat4 clip_to_world_;  // inverse(projection * view), in double
  float viewport_[4];
  bool y_up_;
  double near_depth_, far_depth_, mid_depth_;  // clip depths (after division by w)
};

}  // namespace rp
