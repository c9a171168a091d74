#include "query/camera.hpp"

#include "core/error.hpp"
#include "core/compiler.hpp"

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
      fail(RP_ERROR_INVALID_ARGUMENT, std::string("camera.") + name + "[" + std::to_string(i) + "] is " + show(m[i]) +
                                          "; every matrix element must be finite");
}

glm::dmat4 to_dmat4(const float* m) { return glm::dmat4(glm::make_mat4(m)); }

// A view matrix maps world to eye rigidly or with a scale: affine. Anything else in its last row
// is a mistake, most often a row-major (transposed) matrix, whose translation lands there.
void require_affine_view(const float* m) {
  for (int column = 0; column < 4; ++column) {
    const float value = m[column * 4 + 3], expected = column == 3 ? 1.0f : 0.0f;
    if (std::fabs(value - expected) <= 1e-6f) continue;
    fail(RP_ERROR_INVALID_ARGUMENT, "camera.view[" + std::to_string(column * 4 + 3) + "] (row 3, column " +
                                        std::to_string(column) + ") is " + show(value) +
                                        "; a view matrix is affine, its last row 0 0 0 1 (elements 3, 7, 11 and 15 "
                                        "of the column-major array): is it transposed (row-major)?");
  }
}

// True when inverse * matrix is the identity to within rounding: glm::inverse of a singular
// matrix returns garbage rather than failing. Each element's tolerance scales with the terms of
// its dot product, so that a camera far from the origin (a view translation of 1e6 times a
// projection's 1e4) is not mistaken for a singular one; a condition number beyond about 1e9
// still fails. Elements within 1e-7 of the identity pass at once (every pick makes a camera).
bool is_inverse(const glm::dmat4& matrix, const glm::dmat4& inverse) {
  const glm::dmat4 product = inverse * matrix;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) {
      const double error = std::fabs(product[c][r] - (c == r ? 1.0 : 0.0));
      if (error <= 1e-7) continue;
      double magnitude = 0.0;
      for (int k = 0; k < 4; ++k) magnitude += std::fabs(inverse[k][r]) * std::fabs(matrix[c][k]);
      if (!(error <= 1e-7 * magnitude)) return false;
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
  require_affine_view(camera.view);
  for (int i = 0; i < 4; ++i) {
    if (std::isfinite(camera.viewport[i])) continue;
    fail(RP_ERROR_INVALID_ARGUMENT,
         "camera.viewport[" + std::to_string(i) + "] is " + show(camera.viewport[i]) + "; the viewport must be finite");
  }
  if (!(camera.viewport[2] > 0.0f) || !(camera.viewport[3] > 0.0f))
    fail(RP_ERROR_INVALID_ARGUMENT, "camera.viewport is " + show(camera.viewport[2]) + " x " +
                                        show(camera.viewport[3]) + " pixels; width and height must be > 0");
  const uint32_t known = RP_CAMERA_DEPTH_ZERO_TO_ONE | RP_CAMERA_Y_UP;
  if (camera.flags & ~known)
    fail(
        RP_ERROR_INVALID_ARGUMENT, "camera.flags has unknown bits 0x" + [&] {
          char text[16];
          std::snprintf(text, sizeof text, "%x", camera.flags & ~known);
          return std::string(text);
        }() + "; only RP_CAMERA_DEPTH_ZERO_TO_ONE and RP_CAMERA_Y_UP are defined");

  const glm::dmat4 view = to_dmat4(camera.view), projection = to_dmat4(camera.projection);
  const glm::dmat4 view_inverse = glm::inverse(view), projection_inverse = glm::inverse(projection);
  if (!is_inverse(view, view_inverse)) fail(RP_ERROR_INVALID_ARGUMENT, "camera.view is not invertible");
  if (!is_inverse(projection, projection_inverse))
    fail(RP_ERROR_INVALID_ARGUMENT, "camera.projection is not invertible");
  const glm::dmat4 clip_to_world = view_inverse * projection_inverse;
  const glm::dmat4 world_to_clip = projection * view;
  if (!is_inverse(world_to_clip, clip_to_world))
    fail(RP_ERROR_INVALID_ARGUMENT, "camera.projection * camera.view is too close to singular to invert");
  for (int i = 0; i < 4; ++i) viewport_[i] = camera.viewport[i];

  // Which way the camera looks, in eye space, comes from the projection alone, so that right- and
  // left-handed eye spaces (OpenGL's -z, Direct3D's and Irrlicht's +z) both work: a perspective
  // camera sees where clip w grows (w > 0 in front of it); an orthographic one from its near plane
  // toward its far one.
  const double low = (camera.flags & RP_CAMERA_DEPTH_ZERO_TO_ONE) ? 0.0 : -1.0, high = 1.0;
  const double mid_depth = 0.5 * (low + high);
  const bool orthographic =
      camera.projection[3] == 0.0f && camera.projection[7] == 0.0f && camera.projection[11] == 0.0f;
  auto eye_point = [&](double depth, bool& at_infinity) {
    const glm::dvec4 p = projection_inverse * glm::dvec4(0.0, 0.0, depth, 1.0);
    at_infinity = std::fabs(p.w) <= 1e-12 * (std::fabs(p.x) + std::fabs(p.y) + std::fabs(p.z));
    return at_infinity ? glm::dvec3(p) : glm::dvec3(p) / p.w;
  };
  bool low_infinite = false, high_infinite = false, mid_infinite = false;
  const glm::dvec3 low_point = eye_point(low, low_infinite), high_point = eye_point(high, high_infinite);
  const glm::dvec3 mid_point = eye_point(mid_depth, mid_infinite);
  glm::dvec3 axis;  // unit, in eye space
  double low_along, high_along;  // each depth end's signed distance along the axis (eye units)
  bool high_is_near;
  if (orthographic) {
    // Which depth end is near comes from the matrix, so reversed-Z needs no flag.
    high_is_near = eye_distance(projection_inverse, high) < eye_distance(projection_inverse, low) * (1.0 - 1e-9);
    const glm::dvec3 toward_far = high_is_near ? low_point - high_point : high_point - low_point;
    axis = glm::length(toward_far) > 0.0 ? glm::normalize(toward_far) : glm::dvec3(0, 0, -1);
    low_along = glm::dot(low_point, axis);
    high_along = glm::dot(high_point, axis);
  } else {
    const glm::dvec3 w_row(camera.projection[3], camera.projection[7], camera.projection[11]);
    axis = glm::normalize(w_row);
    auto along = [&](const glm::dvec3& point, bool infinite) { return infinite ? double(INFINITY) : glm::dot(point, axis); };
    low_along = along(low_point, low_infinite);
    high_along = along(high_point, high_infinite);
    const double mid_along = along(mid_point, mid_infinite);
    // A depth range mapped behind the eye is a projection read with the wrong clip-depth
    // convention: a [0, 1] reversed-Z one passed without the flag puts clip depth -1 there.
    const double depths[3] = {low, mid_depth, high}, alongs[3] = {low_along, mid_along, high_along};
    for (int i = 0; i < 3; ++i) {
      if (alongs[i] > 0.0) continue;
      const bool zero_to_one = (camera.flags & RP_CAMERA_DEPTH_ZERO_TO_ONE) != 0;
      char depth[16];
      std::snprintf(depth, sizeof depth, "%g", depths[i]);
      fail(RP_ERROR_INVALID_ARGUMENT,
           std::string("camera.projection puts clip depth ") + depth + " at " + show(float(alongs[i])) +
               " along its view axis, behind the eye; " +
               (zero_to_one ? "RP_CAMERA_DEPTH_ZERO_TO_ONE is set: is the projection's clip depth [-1, 1] (OpenGL)?"
                            : "a projection whose clip depth is [0, 1] (Direct3D, Vulkan, reversed-Z) needs "
                              "RP_CAMERA_DEPTH_ZERO_TO_ONE in camera.flags"));
    }
    high_is_near = high_along < low_along * (1.0 - 1e-9);
  }
  const double near_depth = high_is_near ? high : low, far_depth = high_is_near ? low : high;

  // What the engine can assert on: the eye, the view axis, the planes' distances along it.
  const glm::dvec4 eye = view_inverse * glm::dvec4(0, 0, 0, 1);
  const glm::dvec3 forward_unscaled = glm::dvec3(view_inverse * glm::dvec4(axis, 0.0));
  const glm::dvec3 forward = glm::normalize(forward_unscaled);
  const double world_per_eye_unit = glm::length(forward_unscaled);
  for (int k = 0; k < 3; ++k) {
    info_.eye[k] = eye[k] / eye.w;
    info_.forward[k] = forward[k];
  }
  info_.orthographic = orthographic;
  info_.reversed_z = high_is_near;
  info_.near_distance = (high_is_near ? high_along : low_along) * world_per_eye_unit;
  info_.far_distance = (high_is_near ? low_along : high_along) * world_per_eye_unit;
  info_.infinite_far = std::isinf(info_.far_distance);
  if (info_.infinite_far) info_.far_distance = INFINITY;

  // ndc_x = scale_x * x + offset_x, and likewise y (downward pixels flip the sign).
  const double scale_x = 2.0 / camera.viewport[2], offset_x = -2.0 * camera.viewport[0] / camera.viewport[2] - 1.0;
  const bool y_up = (camera.flags & RP_CAMERA_Y_UP) != 0;
  const double scale_y = (y_up ? 2.0 : -2.0) / camera.viewport[3];
  const double offset_y =
      y_up ? -2.0 * camera.viewport[1] / camera.viewport[3] - 1.0 : 2.0 * camera.viewport[1] / camera.viewport[3] + 1.0;
  for (int k = 0; k < 4; ++k) {
    maps_.per_x[k] = scale_x * clip_to_world[0][k];
    maps_.per_y[k] = scale_y * clip_to_world[1][k];
    const double fixed = offset_x * clip_to_world[0][k] + offset_y * clip_to_world[1][k] + clip_to_world[3][k];
    maps_.at_near[k] = fixed + near_depth * clip_to_world[2][k];
    maps_.at_mid[k] = fixed + mid_depth * clip_to_world[2][k];
    maps_.at_far[k] = fixed + far_depth * clip_to_world[2][k];
  }
  require_precise_rays(clip_to_world, near_depth, mid_depth, scale_x, offset_x, scale_y, offset_y);
}

namespace {

// One pixel's ray, in double: the body of both the scalar and the 16-lane path, so that a single
// click and the same click in a packet give the same bits (nothing is fused or reordered).
// The direction comes from the near point and a point between near and far, both at w != 0 for
// any pixel of a proper projection; the far point is used only for tfar, and only when it is not
// at infinity. Branch-free, so that the 16-lane loop vectorises.
struct PixelRay {
  double ox, oy, oz, dx, dy, dz, tfar;
  bool good;
};

RP_ALWAYS_INLINE PixelRay unproject(const Camera::Maps& m, double x, double y) {
  const double hx = x * m.per_x[0] + y * m.per_y[0], hy = x * m.per_x[1] + y * m.per_y[1];
  const double hz = x * m.per_x[2] + y * m.per_y[2], hw = x * m.per_x[3] + y * m.per_y[3];
  const double near_w = hw + m.at_near[3], mid_w = hw + m.at_mid[3], far_w = hw + m.at_far[3];
  const double to_near = 1.0 / near_w, to_mid = 1.0 / mid_w, to_far = 1.0 / far_w;
  const double px = (hx + m.at_near[0]) * to_near, py = (hy + m.at_near[1]) * to_near;
  const double pz = (hz + m.at_near[2]) * to_near;
  const double vx = (hx + m.at_mid[0]) * to_mid - px, vy = (hy + m.at_mid[1]) * to_mid - py;
  const double vz = (hz + m.at_mid[2]) * to_mid - pz;
  const double length = std::sqrt(vx * vx + vy * vy + vz * vz);
  const double to_unit = 1.0 / length;
  const double ux = vx * to_unit, uy = vy * to_unit, uz = vz * to_unit;
  const double distance = ((hx + m.at_far[0]) * to_far - px) * ux + ((hy + m.at_far[1]) * to_far - py) * uy +
                          ((hz + m.at_far[2]) * to_far - pz) * uz;
  // Bitwise & rather than &&: no branches.
  const bool far_finite = ((far_w > 0.0) == (near_w > 0.0)) &
                          (std::fabs(far_w) > 1e-12 * (std::fabs(near_w) + std::fabs(mid_w))) & (distance >= 0.0) &
                          (distance < INFINITY);
  // A finite sum of finite terms: the click, the origin and the direction are all finite.
  const double check = x + y + px + py + pz + ux + uy + uz;
  const double farthest = kMaxCoordinate;
  const bool traceable = (std::fabs(px) <= farthest) & (std::fabs(py) <= farthest) & (std::fabs(pz) <= farthest);
  const bool good = ((near_w > 0.0) == (mid_w > 0.0)) & (near_w != 0.0) & (mid_w != 0.0) & (length > 0.0) &
                    (check - check == 0.0) & traceable;
  return PixelRay{px, py, pz, ux, uy, uz, far_finite ? distance : INFINITY, good};
}

}  // namespace

double Camera::distance_from_eye(const double point[3]) const {
  const double d[3] = {point[0] - info_.eye[0], point[1] - info_.eye[1], point[2] - info_.eye[2]};
  if (info_.orthographic) return d[0] * info_.forward[0] + d[1] * info_.forward[1] + d[2] * info_.forward[2];
  return std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

// The pixel maps fold the viewport into clip_to_world: where a projection scales x or y by almost
// nothing (1e-18), its inverse's huge terms cancel in them and swamp the view's, and rays come out
// turned or moved. Each ray of the viewport's centre and corners must match the one found through
// normalised device coordinates first.
void Camera::require_precise_rays(const glm::dmat4& clip_to_world, double near_depth, double mid_depth, double scale_x,
                                  double offset_x, double scale_y, double offset_y) const {
  const double xs[5] = {0.5, 0, 1, 0, 1}, ys[5] = {0.5, 0, 0, 1, 1};
  for (int k = 0; k < 5; ++k) {
    const double x = viewport_[0] + xs[k] * viewport_[2], y = viewport_[1] + ys[k] * viewport_[3];
    const double ndc_x = scale_x * x + offset_x, ndc_y = scale_y * y + offset_y;
    const glm::dvec4 near = clip_to_world * glm::dvec4(ndc_x, ndc_y, near_depth, 1.0);
    const glm::dvec4 mid = clip_to_world * glm::dvec4(ndc_x, ndc_y, mid_depth, 1.0);
    const glm::dvec3 origin = glm::dvec3(near) / near.w, toward = glm::dvec3(mid) / mid.w - origin;
    const PixelRay got = unproject(maps_, x, y);
    // The direction to 1e-6 radians, the origin to 1e-6 of its size and of the ray's length to mid,
    // beyond what doubles hold of a ray that far out (a camera 1e15 from the origin keeps its rays).
    const double turned = glm::length(glm::dvec3(got.dx, got.dy, got.dz) - glm::normalize(toward));
    const double moved = glm::length(glm::dvec3(got.ox, got.oy, got.oz) - origin) /
                         (glm::length(origin) + glm::length(toward));
    const double error = std::fmax(turned, moved);
    if (!(error <= 1e-6 + 1e-15 * glm::length(origin) / glm::length(toward)))
      fail(RP_ERROR_INVALID_ARGUMENT, "camera.projection cannot be unprojected precisely: the ray through pixel (" +
                                          show(x) + ", " + show(y) + ") is off by " + show(error) +
                                          " of its size (a projection scaling x or y by almost nothing?)");
  }
}

bool Camera::ray(float x, float y, Ray& out) const {
  const PixelRay r = unproject(maps_, x, y);
  out.origin[0] = static_cast<float>(r.ox);
  out.origin[1] = static_cast<float>(r.oy);
  out.origin[2] = static_cast<float>(r.oz);
  out.direction[0] = static_cast<float>(r.dx);
  out.direction[1] = static_cast<float>(r.dy);
  out.direction[2] = static_cast<float>(r.dz);
  out.tnear = 0.0f;
  out.tfar = static_cast<float>(r.tfar);
  return r.good;
}

bool Camera::ray_in_double(float x, float y, double origin[3], double direction[3], double& tfar) const {
  const PixelRay r = unproject(maps_, x, y);
  origin[0] = r.ox, origin[1] = r.oy, origin[2] = r.oz;
  direction[0] = r.dx, direction[1] = r.dy, direction[2] = r.dz;
  tfar = r.tfar;
  return r.good;
}

// Always all 16 lanes (unused ones from pixel 0, 0), so the loop has no remainder; the clones for
// wider vector units give the same bits as the scalar path.
RAYPICK_TARGET_CLONES
void Camera::rays(const float* xy, int n, RayPacket& __restrict out, int* __restrict valid) const {
  constexpr int kLanes = RayPacket::kLanes;
  alignas(64) float x[kLanes], y[kLanes];
  for (int i = 0; i < kLanes; ++i) x[i] = y[i] = 0.0f;
  for (int i = 0; i < n; ++i) {
    x[i] = xy[2 * i];
    y[i] = xy[2 * i + 1];
  }
  const Maps maps = maps_;  // a local copy: writing the outputs cannot change it
  for (int i = 0; i < kLanes; ++i) {
    const PixelRay r = unproject(maps, x[i], y[i]);
    out.org_x[i] = static_cast<float>(r.ox);
    out.org_y[i] = static_cast<float>(r.oy);
    out.org_z[i] = static_cast<float>(r.oz);
    out.dir_x[i] = static_cast<float>(r.dx);
    out.dir_y[i] = static_cast<float>(r.dy);
    out.dir_z[i] = static_cast<float>(r.dz);
    out.tfar[i] = static_cast<float>(r.tfar);
    valid[i] = -int(r.good & (i < n));
  }
}

}  // namespace rp
