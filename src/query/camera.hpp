// Pixel -> ray for every projection an engine uses: perspective, orthographic, off-axis,
// depth [-1,1] or [0,1], reversed-Z and infinite far planes.
#pragma once

#include "core/ray.hpp"

#include <raypick/raypick.h>

#include <glm/mat4x4.hpp>

namespace rp {

class Camera {
 public:
  // Validates the camera (finite, invertible, an affine view, a non-empty viewport, known flags);
  // throws rp::Error with RP_ERROR_INVALID_ARGUMENT naming what is wrong.
  explicit Camera(const rp_camera& camera);

  // The ray through pixel position (x, y): origin on the near plane, unit direction, tnear = 0,
  // tfar = distance to the far plane or infinity. False when x or y is not finite or the
  // camera maps this position to no finite near-plane point.
  bool ray(float x, float y, Ray& out) const;

  // The same for n <= 16 clicks at once (xy interleaved x0, y0, x1, ...), into the lanes of a
  // packet: lane i is what ray() would write, bit for bit, and valid[i] is -1 where ray() would
  // return true (0 for a bad click and for lanes i >= n). Written so that the compiler vectorises
  // it across lanes.
  void rays(const float* xy, int n, RayPacket& out, int* valid) const;

  // The same ray in double, as unprojected, before it is rounded to float: direction unit, tfar
  // the far plane's distance or infinity.
  bool ray_in_double(float x, float y, double origin[3], double direction[3], double& tfar) const;

  const float* viewport() const { return viewport_; }

  // What the camera is, as derived from its matrices (rp_camera_info).
  struct Info {
    double eye[3], forward[3];           // world space; forward unit
    double near_distance, far_distance;  // along the view axis from the eye, world units
    bool orthographic, reversed_z, infinite_far;
  };
  const Info& info() const { return info_; }
  // From the eye to a world point: straight for a perspective camera, along the view axis (from
  // the plane of the eye) for an orthographic one. In double.
  double distance_from_eye(const double point[3]) const;

  // The homogeneous world point of pixel (x, y) at a clip depth is x * per_x + y * per_y +
  // at_depth: inverse(projection * view) applied to the pixel's NDC, folded into three affine maps.
  struct Maps {
    double per_x[4], per_y[4], at_near[4], at_mid[4], at_far[4];
  };

 private:
  // Throws unless the maps give the viewport's centre and corners the rays that unprojecting
  // their normalised device coordinates gives.
  void require_precise_rays(const glm::dmat4& clip_to_world, double near_depth, double mid_depth, double scale_x,
                            double offset_x, double scale_y, double offset_y) const;

  float viewport_[4];
  Maps maps_;
  Info info_;
};

}  // namespace rp
