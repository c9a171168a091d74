#include "scene/transform.hpp"

#include "core/error.hpp"
#include "core/ray.hpp"
#include "core/validate.hpp"

#include <glm/gtc/type_ptr.hpp>
#include <glm/common.hpp>
#include <glm/matrix.hpp>

#include <cmath>
#include <limits>
#include <string>

namespace rp {

namespace {

template <class Real>
glm::dmat4 checked_affine(const Real* m, const char* name) {
  for (int i = 0; i < 16; ++i)
    if (!std::isfinite(m[i]))
      fail(RP_ERROR_INVALID_ARGUMENT,
           std::string(name) + "[" + std::to_string(i) + "] is " + show(m[i]) + "; every element must be finite");
  const int last_row[4] = {3, 7, 11, 15};
  for (int k = 0; k < 4; ++k) {
    const Real expected = k == 3 ? Real(1) : Real(0);
    if (m[last_row[k]] != expected)
      fail(RP_ERROR_INVALID_ARGUMENT, std::string(name) + "[" + std::to_string(last_row[k]) + "] is " +
                                          show(m[last_row[k]]) +
                                          "; the last row must be 0 0 0 1 (an affine transform)");
  }
  glm::dmat4 transform;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) transform[c][r] = double(m[c * 4 + r]);
  const glm::dmat3 linear(transform);
  if (!invertible(linear))
    fail(RP_ERROR_INVALID_ARGUMENT,
         std::string(name) + " is not invertible (determinant " + show(glm::determinant(linear)) + ")");
  return transform;
}

}  // namespace

glm::dmat4 affine_transform(const float* m, const char* name) { return checked_affine(m, name); }
glm::dmat4 affine_transform(const double* m, const char* name) { return checked_affine(m, name); }

glm::dmat4 relative_to(const glm::dvec3& origin, const glm::dmat4& world_from_local) {
  glm::dmat4 relative = world_from_local;
  relative[3] = glm::dvec4(glm::dvec3(world_from_local[3]) - origin, 1.0);
  return relative;
}

bool invertible(const glm::dmat3& linear) {
  const double lengths = glm::length(linear[0]) * glm::length(linear[1]) * glm::length(linear[2]);
  if (!(std::fabs(glm::determinant(linear)) > 1e-12 * lengths)) return false;  // NaN too
  const glm::dmat3 inverse = glm::inverse(linear);
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r)
      if (!(std::fabs(inverse[c][r]) <= double(std::numeric_limits<float>::max()))) return false;
  return true;
}

void normal_matrix(const glm::dmat4& transform, float out[9]) {
  const glm::dmat3 normals = glm::transpose(glm::inverse(glm::dmat3(transform)));
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) out[c * 3 + r] = static_cast<float>(normals[c][r]);
}

double origin_limit(const glm::dmat4& transform) {
  const glm::dmat3 inverse = glm::inverse(glm::dmat3(transform));
  double norm = 0.0;  // the largest factor by which the inverse stretches a coordinate
  for (int r = 0; r < 3; ++r)
    norm = std::fmax(norm, std::fabs(inverse[0][r]) + std::fabs(inverse[1][r]) + std::fabs(inverse[2][r]));
  const glm::dvec3 world_origin = inverse * -glm::dvec3(transform[3]);  // where the world origin lands
  const double offset =
      std::fmax(std::fabs(world_origin.x), std::fmax(std::fabs(world_origin.y), std::fabs(world_origin.z)));
  const double limit = (double(kMaxCoordinate) - offset) / norm;
  return limit > 0.0 ? limit : 0.0;  // NaN too
}

void require_placed_in_range(const float lo[3], const float hi[3], const glm::dmat4& transform,
                             const std::string& what) {
  bool empty = false;
  for (int k = 0; k < 3; ++k) empty = empty || !(lo[k] <= hi[k]);
  if (!empty) {
    glm::dvec3 low(INFINITY), high(-INFINITY);
    for (int corner = 0; corner < 8; ++corner) {
      const glm::dvec4 local(corner & 1 ? hi[0] : lo[0], corner & 2 ? hi[1] : lo[1], corner & 4 ? hi[2] : lo[2], 1.0);
      const glm::dvec3 world(transform * local);
      low = glm::min(low, world);
      high = glm::max(high, world);
    }
    for (int k = 0; k < 3; ++k)
      if (!in_range(low[k], high[k])) fail_out_of_range(low[k], high[k], k, what);
  }
  const double limit = origin_limit(transform);
  if (!(limit >= kMinOriginLimit))
    fail(RP_ERROR_INVALID_ARGUMENT,
         what +
             " shrinks space so much (or lies so far out for its scale) that a ray taken into its local space "
             "leaves Embree's range unless it starts within " +
             show(limit) +
             " of the origin; a placement must "
             "allow rays from within " +
             kMinOriginLimitText);
}

void to_floats(const glm::dmat4& transform, float out[16]) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) out[c * 4 + r] = static_cast<float>(transform[c][r]);
}

}  // namespace rp
