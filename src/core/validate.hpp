// Checks on caller data that name the element and the field in their message.
#pragma once

#include "core/error.hpp"
#include "core/ray.hpp"

#include <cmath>
#include <cstdio>
#include <string>

namespace rp {

// "spheres[17]"
inline std::string element(const char* array, size_t index) {
  return std::string(array) + "[" + std::to_string(index) + "]";
}

// "spheres[17].radius"
inline std::string element_field(const char* array, size_t index, const char* field) {
  return element(array, index) + "." + field;
}

// Every value of field[0..n) must be finite: "boxes[2].min[1] is nan".
inline void require_finite(const float* values, int n, const char* array, size_t index, const char* field) {
  for (int k = 0; k < n; ++k) {
    if (std::isfinite(values[k])) continue;
    std::string where = element_field(array, index, field);
    if (n > 1) where += "[" + std::to_string(k) + "]";
    fail(RP_ERROR_INVALID_ARGUMENT, where + " is " + show(values[k]) + "; every value must be finite");
  }
}

// What a shape, vertex or placed object covers on one axis, [lo, hi], must lie within Embree's
// range. Checked per element, so the message is only made on failure:
//   if (!in_range(lo, hi)) fail_out_of_range(lo, hi, axis, element(name, i));
inline bool in_range(double lo, double hi) { return lo >= -double(kMaxCoordinate) && hi <= double(kMaxCoordinate); }

// "spheres[3] reaches 2e+18 on axis 0; geometry must lie within +-1.844e18, ..."
[[noreturn]] inline void fail_out_of_range(double lo, double hi, int axis, const std::string& what) {
  char reach[32];  // four digits say how far; more would show the floats' rounding
  std::snprintf(reach, sizeof reach, "%.4g", lo >= -double(kMaxCoordinate) ? hi : lo);
  fail(RP_ERROR_INVALID_ARGUMENT, what + " reaches " + reach + " on axis " + std::to_string(axis) +
                                      "; geometry must lie within +-" + kMaxCoordinateText +
                                      ", the range Embree traces in");
}

}  // namespace rp
