// A query's ray in raypick's terms: from a click through the camera, or from the caller's world
// ray, checked and clipped to the query's distance limit.
#pragma once

#include "core/ray.hpp"
#include "query/camera.hpp"

#include <raypick/raypick.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace rp {

enum class RayStatus {
  ok,       // traced
  invalid,  // not finite or not traceable: a miss flagged RP_HIT_INVALID_INPUT
  empty,    // tmin > tmax: a plain miss
};

inline uint32_t miss_flags(RayStatus status) { return status == RayStatus::invalid ? RP_HIT_INVALID_INPUT : 0u; }

// rp_query.max_distance as the farthest a hit may be.
inline float distance_limit(float max_distance) { return max_distance > 0.0f ? max_distance : INFINITY; }

// The caller's world rays: direction normalised (in double, which neither overflows nor
// underflows), t range clipped to the limit.
struct WorldRays {
  const rp_ray* rays;
  float limit;
  float origin_limit;  // Snapshot::origin_limit

  RayStatus make(size_t i, Ray& ray) const {
    const rp_ray& in = rays[i];
    if (!traceable_origin(in.origin, origin_limit)) return RayStatus::invalid;
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(in.direction[k])) return RayStatus::invalid;
    if (std::isnan(in.tmin) || in.tmin < 0.0f || std::isnan(in.tmax)) return RayStatus::invalid;
    const double dx = in.direction[0], dy = in.direction[1], dz = in.direction[2];
    const double length = std::sqrt(dx * dx + dy * dy + dz * dz);
    if (length == 0.0) return RayStatus::invalid;
    for (int k = 0; k < 3; ++k) {
      ray.origin[k] = in.origin[k];
      ray.direction[k] = static_cast<float>(in.direction[k] / length);
    }
    ray.tnear = in.tmin;
    ray.tfar = std::min(in.tmax, limit);
    return ray.tnear <= ray.tfar ? RayStatus::ok : RayStatus::empty;
  }
};

// Clicks through a camera, one at a time.
struct ClickRays {
  const Camera& camera;
  const float* xy;
  float limit;
  float origin_limit;  // Snapshot::origin_limit

  RayStatus make(size_t i, Ray& ray) const {
    if (!camera.ray(xy[2 * i], xy[2 * i + 1], ray) || !traceable_origin(ray.origin, origin_limit))
      return RayStatus::invalid;
    ray.tfar = std::min(ray.tfar, limit);
    return RayStatus::ok;
  }
};

}  // namespace rp
