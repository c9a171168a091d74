#include "query/plane_pick.hpp"

#include <raypick/raypick.h>

#include <cmath>

namespace rp {

void pick_plane(const Camera& camera, const double plane[4], const float* xy, size_t count, float* points,
                uint32_t* flags) {
  for (size_t i = 0; i < count; ++i) {
    float* point = points + 3 * i;
    uint32_t flag = RP_HIT_INVALID_INPUT;
    double o[3], d[3], tfar;
    if (std::isfinite(xy[2 * i]) && std::isfinite(xy[2 * i + 1]) &&
        camera.ray_in_double(xy[2 * i], xy[2 * i + 1], o, d, tfar)) {
      // In double along the unrounded ray: t = -(n.o + d) / (n.dir), kept within [0, tfar].
      const double toward = plane[0] * d[0] + plane[1] * d[1] + plane[2] * d[2];
      const double offset = plane[0] * o[0] + plane[1] * o[1] + plane[2] * o[2] + plane[3];
      const double t = -offset / toward;  // +-inf or NaN when parallel
      flag = RP_PLANE_MISS;
      if (toward != 0.0 && t >= 0.0 && t <= tfar) {
        const float p[3] = {static_cast<float>(o[0] + t * d[0]), static_cast<float>(o[1] + t * d[1]),
                            static_cast<float>(o[2] + t * d[2])};
        if (std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])) {
          point[0] = p[0], point[1] = p[1], point[2] = p[2];
          if (flags) flags[i] = 0;
          continue;
        }
      }
    }
    point[0] = point[1] = point[2] = NAN;
    if (flags) flags[i] = flag;
  }
}

}  // namespace rp
