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
  for (int i = 0; i < 4; ++i) viewport_[i] = camera.viewport[i];

  // Which depth end is near comes from the matrix, so reversed-Z needs no flag.
  const double low = (camera.flags & RP_CAMERA_DEPTH_ZERO_TO_ONE) ? 0.0 : -1.0, high = 1.0;
  const double low_distance = eye_distance(projection_inverse, low);
  const double high_distance = eye_distance(projection_inverse, high);
  const bool high_is_near = high_distance < low_distance * (1.0 - 1e-9);
  const double near_depth = high_is_near ? high : low, far_depth = high_is_near ? low : high;
  const double mid_depth = 0.5 * (low + high);

  // ndc_x = scale_x * x + offset_x, and likewise y (downward pixels flip the sign).
  const double scale_x = 2.0 / camera.viewport[2], offset_x = -2.0 * camera.viewport[0] / camera.viewport[2] - 1.0;
  const bool y_up = (camera.flags & RP_CAMERA_Y_UP) != 0;
  const double scale_y = (y_up ? 2.0 : -2.0) / camera.viewport[3];
  const double offset_y = y_up ? -2.0 * camera.viewport[1] / camera.viewport[3] - 1.0
                               : 2.0 * camera.viewport[1] / camera.viewport[3] + 1.0;
  for (int k = 0; k < 4; ++k) {
    per_x_[k] = scale_x * clip_to_world[0][k];
    per_y_[k] = scale_y * clip_to_world[1][k];
    const double fixed = offset_x * clip_to_world[0][k] + offset_y * clip_to_world[1][k] + clip_to_world[3][k];
    at_near_[k] = fixed + near_depth * clip_to_world[2][k];
    at_mid_[k] = fixed + mid_depth * clip_to_world[2][k];
    at_far_[k] = fixed + far_depth * clip_to_world[2][k];
  }
}

bool Camera::ray(float x, float y, Ray& out) const {
  const float xy[2] = {x, y};
  bool ok;
  rays(xy, 1, &out, &ok);
  return ok;
}

// The direction comes from the near point and a point between near and far, both at w != 0 for
// any pixel of a proper projection; the far point is used only for tfar, and only when it is not
// at infinity. Every lane does the same operations, so the compiler can vectorise the loop; the
// clones for wider vector units give the same bits, as nothing is fused or reordered.
__attribute__((target_clones("default", "avx2", "arch=skylake-avx512")))
void Camera::rays(const float* xy, int n, Ray* out, bool* ok) const {
  double ox[kLanes], oy[kLanes], oz[kLanes], dx[kLanes], dy[kLanes], dz[kLanes], tf[kLanes];
  bool good[kLanes];
  // Local copies: the compiler need not fear that writing the outputs changes the coefficients.
  const double ax = per_x_[0], ay = per_x_[1], az = per_x_[2], aw = per_x_[3];
  const double bx = per_y_[0], by = per_y_[1], bz = per_y_[2], bw = per_y_[3];
  const double nx = at_near_[0], ny = at_near_[1], nz = at_near_[2], nw = at_near_[3];
  const double mx = at_mid_[0], my = at_mid_[1], mz = at_mid_[2], mw = at_mid_[3];
  const double fx = at_far_[0], fy = at_far_[1], fz = at_far_[2], fw = at_far_[3];
  for (int i = 0; i < n; ++i) {
    const double x = xy[2 * i], y = xy[2 * i + 1];
    const double hx = x * ax + y * bx, hy = x * ay + y * by, hz = x * az + y * bz, hw = x * aw + y * bw;
    const double near_w = hw + nw, mid_w = hw + mw, far_w = hw + fw;
    const double to_near = 1.0 / near_w, to_mid = 1.0 / mid_w, to_far = 1.0 / far_w;
    const double px = (hx + nx) * to_near, py = (hy + ny) * to_near, pz = (hz + nz) * to_near;
    const double vx = (hx + mx) * to_mid - px, vy = (hy + my) * to_mid - py, vz = (hz + mz) * to_mid - pz;
    const double length = std::sqrt(vx * vx + vy * vy + vz * vz);
    const double to_unit = 1.0 / length;
    const double ux = vx * to_unit, uy = vy * to_unit, uz = vz * to_unit;
    const double distance =
        ((hx + fx) * to_far - px) * ux + ((hy + fy) * to_far - py) * uy + ((hz + fz) * to_far - pz) * uz;
    // Bitwise & rather than &&: no branches, so the loop vectorises.
    const bool far_finite = ((far_w > 0.0) == (near_w > 0.0)) &
                            (std::fabs(far_w) > 1e-12 * (std::fabs(near_w) + std::fabs(mid_w))) &
                            (distance >= 0.0) & (distance < INFINITY);
    // A finite sum of finite terms: the click, the origin and the direction are all finite.
    const double check = x + y + px + py + pz + ux + uy + uz;
    good[i] = ((near_w > 0.0) == (mid_w > 0.0)) & (near_w != 0.0) & (mid_w != 0.0) & (length > 0.0) &
              (check - check == 0.0);
    ox[i] = px;
    oy[i] = py;
    oz[i] = pz;
    dx[i] = ux;
    dy[i] = uy;
    dz[i] = uz;
    tf[i] = far_finite ? distance : INFINITY;
  }
  for (int i = 0; i < n; ++i) {
    ok[i] = good[i];
    out[i].origin[0] = static_cast<float>(ox[i]);
    out[i].origin[1] = static_cast<float>(oy[i]);
    out[i].origin[2] = static_cast<float>(oz[i]);
    out[i].direction[0] = static_cast<float>(dx[i]);
    out[i].direction[1] = static_cast<float>(dy[i]);
    out[i].direction[2] = static_cast<float>(dz[i]);
    out[i].tnear = 0.0f;
    out[i].tfar = static_cast<float>(tf[i]);
  }
}

}  // namespace rp
