#include "camera.hpp"

#include "error.hpp"

#include <glm/gtc/type_ptr.hpp>
#include <glm/matrix.hpp>

#include <cmath>
#include <cstdio>
#include <string>

namespace rp {

namespace {

void require_finite_matrix(const float* m, const char* name) {
  for (int i = 0; i < 16; ++i)
    if (!std::isfinite(m[i]))
      fail(RP_ERROR_INVALID_ARGUMENT, std::string("camera.") + name + "[" + std::to_string(i) + "] is " +
                                          show(m[i]) + "; every matrix element must be finite");
}

glm::dmat4 to_dmat4(const float* m) { return glm::dmat4(glm::make_mat4(m)); }

// True when inverse * matrix is the identity to within rounding: glm::inverse of a singular
// matrix returns garbage rather than failing.
bool is_inverse(const glm::dmat4& matrix, const glm::dmat4& inverse) {
  const glm::dmat4 product = inverse * matrix;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) {
      const double expected = c == r ? 1.0 : 0.0;
      if (!(std::fabs(product[c][r] - expected) <= 1e-6)) return false;
    }
  return true;
}

// Eye-space distance from the eye of the point at clip depth `depth` on the view axis; infinity
// for a point at w = 0 (an infinite far plane), which is never divided.
double eye_distance(const glm::dmat4& clip_to_eye, double depth) {
  const glm::dvec4 p = clip_to_eye * glm::dvec4(0.0, 0.0, depth, 1.0);
  const double scale = std::fabs(p.x) + std::fabs(p.y) + std::fabs(p.z);
  if (std::fabs(p.w) <= 1e-12 * scale) return INFINITY;
  return std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z) / std::fabs(p.w);
}

}  // namespace

Camera::Camera(const rp_camera& camera) {
  require_finite_matrix(camera.view, "view");
  require_finite_matrix(camera.projection, "projection");
  for (int i = 0; i < 4; ++i) {
    if (std::isfinite(camera.viewport[i])) continue;
    fail(RP_ERROR_INVALID_ARGUMENT, "camera.viewport[" + std::to_string(i) + "] is " + show(camera.viewport[i]) +
                                        "; the viewport must be finite");
  }
  if (!(camera.viewport[2] > 0.0f) || !(camera.viewport[3] > 0.0f))
    fail(RP_ERROR_INVALID_ARGUMENT, "camera.viewport is " + show(camera.viewport[2]) + " x " +
                                        show(camera.viewport[3]) + " pixels; width and height must be > 0");
  const uint32_t known = RP_CAMERA_DEPTH_ZERO_TO_ONE | RP_CAMERA_Y_UP;
  if (camera.flags & ~known)
    fail(RP_ERROR_INVALID_ARGUMENT, "camera.flags has unknown bits 0x" + [&] {
      char text[16];
      std::snprintf(text, sizeof text, "%x", camera.flags & ~known);
      return std::string(text);
    }() + "; only RP_CAMERA_DEPTH_ZERO_TO_ONE and RP_CAMERA_Y_UP are defined");

  const glm::dmat4 view = to_dmat4(camera.view), projection = to_dmat4(camera.projection);
  const glm::dmat4 view_inverse = glm::inverse(view), projection_inverse = glm::inverse(projection);
  if (!is_inverse(view, view_inverse))
    fail(RP_ERROR_INVALID_ARGUMENT, "camera.view is not invertible");
  if (!is_inverse(projection, projection_inverse))
    fail(RP_ERROR_INVALID_ARGUMENT, "camera.projection is not invertible");
  const glm::dmat4 clip_to_world = view_inverse * projection_inverse;
  const glm::dmat4 world_to_clip = projection * view;
  if (!is_inverse(world_to_clip, clip_to_world))
    fail(RP_ERROR_INVALID_ARGUMENT, "camera.projection * camera.view is too close to singular to invert");
  clip_to_world_ = clip_to_world;
  for (int i = 0; i < 4; ++i) viewport_[i] = camera.viewport[i];
  y_up_ = (camera.flags & RP_CAMERA_Y_UP) != 0;

  // Which depth end is near comes from the matrix, so reversed-Z needs no flag.
  const double low = (camera.flags & RP_CAMERA_DEPTH_ZERO_TO_ONE) ? 0.0 : -1.0, high = 1.0;
  const double low_distance = eye_distance(projection_inverse, low);
  const double high_distance = eye_distance(projection_inverse, high);
  const bool high_is_near = high_distance < low_distance * (1.0 - 1e-9);
  near_depth_ = high_is_near ? high : low;
  far_depth_ = high_is_near ? low : high;
  mid_depth_ = 0.5 * (low + high);
}

glm::dvec4 Camera::unproject(double ndc_x, double ndc_y, double depth) const {
  return clip_to_world_ * glm::dvec4(ndc_x, ndc_y, depth, 1.0);
}

bool Camera::ray(float x, float y, Ray& out) const {
  if (!std::isfinite(x) || !std::isfinite(y)) return false;
  const double ndc_x = 2.0 * (double(x) - viewport_[0]) / viewport_[2] - 1.0;
  const double down = 2.0 * (double(y) - viewport_[1]) / viewport_[3];
  const double ndc_y = y_up_ ? down - 1.0 : 1.0 - down;

  // The direction comes from the near point and a point between near and far, both at w != 0
  // for any pixel of a proper projection; the far point is used only for tfar, and only when it
  // is not at infinity.
  const glm::dvec4 near_h = unproject(ndc_x, ndc_y, near_depth_);
  const glm::dvec4 mid_h = unproject(ndc_x, ndc_y, mid_depth_);
  const glm::dvec4 far_h = unproject(ndc_x, ndc_y, far_depth_);
  if (near_h.w == 0.0 || mid_h.w == 0.0 || (near_h.w > 0) != (mid_h.w > 0)) return false;
  const glm::dvec3 origin = glm::dvec3(near_h) / near_h.w;
  const glm::dvec3 toward = glm::dvec3(mid_h) / mid_h.w - origin;
  const double length = glm::length(toward);
  if (!(length > 0.0) || !std::isfinite(length) || !std::isfinite(origin.x + origin.y + origin.z)) return false;
  const glm::dvec3 direction = toward / length;

  double tfar = INFINITY;
  const double w_scale = std::fabs(near_h.w) + std::fabs(mid_h.w);
  if ((far_h.w > 0) == (near_h.w > 0) && std::fabs(far_h.w) > 1e-12 * w_scale) {
    const double distance = glm::dot(glm::dvec3(far_h) / far_h.w - origin, direction);
    if (std::isfinite(distance) && distance >= 0.0) tfar = distance;
  }
  for (int k = 0; k < 3; ++k) {
    out.origin[k] = static_cast<float>(origin[k]);
    out.direction[k] = static_cast<float>(direction[k]);
  }
  out.tnear = 0.0f;
  out.tfar = static_cast<float>(tfar);
  return true;
}

}  // namespace rp
