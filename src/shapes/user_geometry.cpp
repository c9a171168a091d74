#include "shapes/user_geometry.hpp"

#include "core/context.hpp"

namespace rp {

RTCGeometry new_user_geometry(RTCDevice device, const void* prims, size_t count, RTCBoundsFunction bounds,
                              RTCIntersectFunctionN intersect) {
  RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
  check_embree("creating a user geometry");
  rtcSetGeometryUserPrimitiveCount(geometry, static_cast<unsigned>(count));
  rtcSetGeometryUserData(geometry, const_cast<void*>(prims));
  rtcSetGeometryBoundsFunction(geometry, bounds, nullptr);
  rtcSetGeometryIntersectFunction(geometry, intersect);
  rtcCommitGeometry(geometry);
  try {
    check_embree("setting up a user geometry");
  } catch (...) {
    rtcReleaseGeometry(geometry);
    throw;
  }
  return geometry;
}

}  // namespace rp
