// Pixel -> ray for every projection an engine uses: perspective, orthographic, off-axis,
// depth [-1,1] or [0,1], reversed-Z and infinite far planes.
#pragma once

#include "ray.hpp"

#include <raypick/raypick.h>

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

  // The same for n <= kLanes clicks at once (xy interleaved x0, y0, x1, ...): ok[i] is what
  // ray() would return and out[i] what it would write, bit for bit. Written so that the compiler
  // vectorises it across clicks.
  static constexpr int kLanes = 16;
  void rays(const float* xy, int n, Ray* out, bool* ok) const;

  const float* viewport() const { return viewport_; }

 private:
  float viewport_[4];
  // The homogeneous world point of pixel (x, y) at a clip depth is x * per_x_ + y * per_y_ +
  // at_depth: inverse(projection * view) applied to the pixel's NDC, folded into three affine maps.
  double per_x_[4], per_y_[4], at_near_[4], at_mid_[4], at_far_[4];
};

}  // namespace rp
