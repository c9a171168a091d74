// Checks on caller data that name the element and the field in their message.
#pragma once

#include "error.hpp"

#include <cmath>
#include <string>

namespace rp {

// "spheres[17].radius"
inline std::string element_field(const char* array, size_t index, const char* field) {
  return std::string(array) + "[" + std::to_string(index) + "]." + field;
}

// Every value of field[0..n) must be finite: "boxes[2].min[1] is nan".
inline void require_finite(const float* values, int n, const char* array, size_t index,
                           const char* field) {
  for (int k = 0; k < n; ++k) {
    if (std::isfinite(values[k])) continue;
    std::string where = element_field(array, index, field);
    if (n > 1) where += "[" + std::to_string(k) + "]";
    fail(RP_ERROR_INVALID_ARGUMENT, where + " is " + show(values[k]) + "; every value must be finite");
  }
}

}  // namespace rp
