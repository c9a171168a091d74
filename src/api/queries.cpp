// The C entry points of queries: camera rays, picks, world rays, click-through, marquees and the
// ground drag, with the checks of rp_query (see objects.cpp for the rest of the boundary).
#include <raypick/raypick.h>

#include "api/guard.hpp"
#include "api/handles.hpp"
#include "query/batch.hpp"
#include "query/camera.hpp"
#include "query/closest_points.hpp"
#include "query/pixel_grid.hpp"
#include "query/plane_pick.hpp"
#include "query/rays.hpp"
#include "query/select_rect.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

namespace {

using rp::api::c_enum_value;
using rp::api::guarded;
using rp::api::require;
using rp::api::require_array;
using rp::api::slot_of;

// The query as raypick uses it; NULL is the defaults.
rp::QueryOptions options_of(const rp_query* query) {
  rp::QueryOptions options;
  if (!query) return options;
  const uint32_t known = RP_QUERY_CULL_BACK_FACES;
  if (query->flags & ~known)
    rp::fail(RP_ERROR_INVALID_ARGUMENT,
             "query->flags is " + std::to_string(query->flags) + "; only RP_QUERY_CULL_BACK_FACES (1) is defined");
  if (std::isnan(query->max_distance) || query->max_distance < 0.0f)
    rp::fail(RP_ERROR_INVALID_ARGUMENT,
             "query->max_distance is " + rp::show(query->max_distance) + "; it must be >= 0 (0 = no limit)");
  if (!(query->pick_radius >= 0.0f && query->pick_radius <= rp::kMaxPickRadius))
    rp::fail(RP_ERROR_INVALID_ARGUMENT, "query->pick_radius is " + rp::show(query->pick_radius) +
                                            "; it must be within [0, 64] pixels (0 = the exact ray)");
  if (!query->ignore && query->ignore_count > 0)
    rp::fail(RP_ERROR_INVALID_ARGUMENT,
             "query->ignore is NULL but ignore_count is " + std::to_string(query->ignore_count));
  require_array(query->ignore, query->ignore_count, sizeof(rp_id), "query->ignore");
  if (!(std::isfinite(query->pixel_width) && query->pixel_width >= 0.0f))
    rp::fail(RP_ERROR_INVALID_ARGUMENT,
             "query->pixel_width is " + rp::show(query->pixel_width) + "; it must be finite and >= 0");
  if (!(std::isfinite(query->pixel_spread) && query->pixel_spread >= 0.0f))
    rp::fail(RP_ERROR_INVALID_ARGUMENT,
             "query->pixel_spread is " + rp::show(query->pixel_spread) + "; it must be finite and >= 0");
  options.limit = rp::distance_limit(query->max_distance);
  options.mask = query->mask;
  options.cull_back_faces = (query->flags & RP_QUERY_CULL_BACK_FACES) != 0;
  options.pick_radius = query->pick_radius;
  options.ignore = rp::IdSet(query->ignore, query->ignore_count);
  options.traced_origin = query->traced_origin;
  options.pixel_width = query->pixel_width;
  options.pixel_spread = query->pixel_spread;
  return options;
}

// The slots of count queries of max_hits each.
void require_all_hits(const rp_hit* hits, size_t count, size_t max_hits) {
  if (max_hits == 0) rp::fail(RP_ERROR_INVALID_ARGUMENT, "max_hits is 0; it must be at least 1");
  if (count > SIZE_MAX / max_hits)
    rp::fail(RP_ERROR_INVALID_ARGUMENT, "count " + std::to_string(count) + " times max_hits " +
                                            std::to_string(max_hits) + " overflows the address space");
  require_array(hits, count * max_hits, sizeof(rp_hit), "hits");
}

template <class Out>
void pick_grid_checked(rp_scene scene, const rp_camera* camera, int32_t x, int32_t y, uint32_t columns, uint32_t rows,
                       Out* out, const rp_query* query, const char* out_name) {
  require(scene, "scene");
  require(camera, "camera");
  const uint64_t count = uint64_t(columns) * rows;
  if (count > (uint64_t(1) << 32))
    rp::fail(RP_ERROR_INVALID_ARGUMENT, "columns " + std::to_string(columns) + " x rows " + std::to_string(rows) +
                                            " is more than 2^32 pixels");
  require_array(out, static_cast<size_t>(count), sizeof(Out), out_name);
  const rp::QueryOptions options = options_of(query);
  const rp::Camera checked_camera(*camera);
  rp::pick_grid(scene->scene, checked_camera, rp::PixelGrid{double(x), double(y), columns, rows}, out, options);
}

}  // namespace

extern "C" {

rp_result rp_camera_get_info(const rp_camera* camera, rp_camera_info* info) {
  return guarded(__func__, [&] {
    require(camera, "camera");
    require(info, "info");
    const rp::Camera checked_camera(*camera);
    const rp::Camera::Info& derived = checked_camera.info();
    rp_camera_info out = {};
    out.near_distance = static_cast<float>(derived.near_distance);
    out.far_distance = static_cast<float>(derived.far_distance);
    out.orthographic = derived.orthographic;
    out.reversed_z = derived.reversed_z;
    out.infinite_far = derived.infinite_far;
    for (int k = 0; k < 3; ++k) {
      out.eye[k] = static_cast<float>(derived.eye[k]);
      out.forward[k] = static_cast<float>(derived.forward[k]);
    }
    *info = out;
  });
}

rp_result rp_camera_eye_distance(const rp_camera* camera, const rp_hit* hit, float* distance) {
  return guarded(__func__, [&] {
    require(camera, "camera");
    require(hit, "hit");
    require(distance, "distance");
    const rp::Camera checked_camera(*camera);
    if (hit->id == RP_INVALID_ID) {
      *distance = INFINITY;
      return;
    }
    const double point[3] = {hit->position[0], hit->position[1], hit->position[2]};
    *distance = static_cast<float>(checked_camera.distance_from_eye(point));
  });
}

rp_result rp_camera_eye_distances(const rp_camera* camera, const rp_hit* hits, size_t count, float* distances) {
  return guarded(__func__, [&] {
    require(camera, "camera");
    if (count > 0) {
      require(hits, "hits");
      require(distances, "distances");
    }
    const rp::Camera checked_camera(*camera);
    for (size_t i = 0; i < count; ++i) {
      const rp_hit& hit = hits[i];
      const double point[3] = {hit.position[0], hit.position[1], hit.position[2]};
      distances[i] =
          hit.id == RP_INVALID_ID ? float(INFINITY) : static_cast<float>(checked_camera.distance_from_eye(point));
    }
  });
}

rp_result rp_camera_ray(const rp_camera* camera, float x, float y, rp_ray* out) {
  return guarded(__func__, [&] {
    require(camera, "camera");
    require(out, "out");
    if (!std::isfinite(x) || !std::isfinite(y))
      rp::fail(RP_ERROR_INVALID_ARGUMENT,
               "the pixel position (" + rp::show(x) + ", " + rp::show(y) + ") is not finite");
    const rp::Camera checked_camera(*camera);
    rp::Ray ray;
    if (!checked_camera.ray(x, y, ray)) {
      const std::string at = "the camera maps pixel position (" + rp::show(x) + ", " + rp::show(y) + ")";
      const bool finite = std::isfinite(ray.origin[0]) && std::isfinite(ray.origin[1]) && std::isfinite(ray.origin[2]);
      if (finite && !rp::traceable_origin(ray.origin))
        rp::fail(RP_ERROR_INVALID_ARGUMENT, at + " to a point on the near plane farther out than rays can start (" +
                                                "a coordinate beyond +-" + rp::kMaxCoordinateText + ")");
      rp::fail(RP_ERROR_INVALID_ARGUMENT, at + " to no finite point on the near plane");
    }
    for (int k = 0; k < 3; ++k) {
      out->origin[k] = ray.origin[k];
      out->direction[k] = ray.direction[k];
    }
    out->tmin = ray.tnear;
    out->tmax = ray.tfar;
  });
}

rp_result rp_pick(rp_scene scene, const rp_camera* camera, const float* xy, size_t count, rp_hit* hits,
                  const rp_query* query) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require(camera, "camera");
    require_array(xy, count, 2 * sizeof(float), "xy");
    require_array(hits, count, sizeof(rp_hit), "hits");
    const rp::QueryOptions options = options_of(query);
    const rp::Camera checked_camera(*camera);
    rp::pick(scene->scene, checked_camera, xy, count, hits, options);
  });
}

rp_result rp_pick_ids(rp_scene scene, const rp_camera* camera, const float* xy, size_t count, rp_id* ids,
                      const rp_query* query) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require(camera, "camera");
    require_array(xy, count, 2 * sizeof(float), "xy");
    require_array(ids, count, sizeof(rp_id), "ids");
    const rp::QueryOptions options = options_of(query);
    const rp::Camera checked_camera(*camera);
    rp::pick(scene->scene, checked_camera, xy, count, ids, options);
  });
}

rp_result rp_pick_grid(rp_scene scene, const rp_camera* camera, int32_t x, int32_t y, uint32_t columns, uint32_t rows,
                       rp_hit* hits, const rp_query* query) {
  return guarded(__func__, slot_of(scene),
                 [&] { pick_grid_checked(scene, camera, x, y, columns, rows, hits, query, "hits"); });
}

rp_result rp_pick_grid_ids(rp_scene scene, const rp_camera* camera, int32_t x, int32_t y, uint32_t columns,
                           uint32_t rows, rp_id* ids, const rp_query* query) {
  return guarded(__func__, slot_of(scene),
                 [&] { pick_grid_checked(scene, camera, x, y, columns, rows, ids, query, "ids"); });
}

rp_result rp_intersect(rp_scene scene, const rp_ray* rays, size_t count, rp_hit* hits, const rp_query* query) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require_array(rays, count, sizeof(rp_ray), "rays");
    require_array(hits, count, sizeof(rp_hit), "hits");
    const rp::QueryOptions options = options_of(query);
    rp::intersect(scene->scene, rays, count, hits, options);
  });
}

rp_result rp_closest_points(rp_scene scene, const float* points, size_t count, float max_distance, rp_hit* hits,
                            const rp_query* query) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require_array(points, count, 3 * sizeof(float), "points");
    require_array(hits, count, sizeof(rp_hit), "hits");
    if (!(max_distance > 0.0f))
      rp::fail(RP_ERROR_INVALID_ARGUMENT,
               "max_distance is " + rp::show(max_distance) + "; it must be > 0 (INFINITY: no limit)");
    const rp::QueryOptions options = options_of(query);
    rp::closest_points(scene->scene, points, count, max_distance, hits, options);
  });
}

rp_result rp_pick_all(rp_scene scene, const rp_camera* camera, const float* xy, size_t count, size_t max_hits,
                      rp_hit* hits, const rp_query* query) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require(camera, "camera");
    require_array(xy, count, 2 * sizeof(float), "xy");
    require_all_hits(hits, count, max_hits);
    const rp::QueryOptions options = options_of(query);
    const rp::Camera checked_camera(*camera);
    rp::pick_all(scene->scene, checked_camera, xy, count, max_hits, hits, options);
  });
}

rp_result rp_intersect_all(rp_scene scene, const rp_ray* rays, size_t count, size_t max_hits, rp_hit* hits,
                           const rp_query* query) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require_array(rays, count, sizeof(rp_ray), "rays");
    require_all_hits(hits, count, max_hits);
    const rp::QueryOptions options = options_of(query);
    rp::intersect_all(scene->scene, rays, count, max_hits, hits, options);
  });
}

rp_result rp_select_rect(rp_scene scene, const rp_camera* camera, const float rect[4], rp_select_mode mode,
                         const rp_query* query, rp_id* ids, size_t capacity, size_t* count) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require(camera, "camera");
    require(rect, "rect");
    require(count, "count");
    require_array(ids, capacity, sizeof(rp_id), "ids");
    for (int k = 0; k < 4; ++k)
      if (!std::isfinite(rect[k]))
        rp::fail(RP_ERROR_INVALID_ARGUMENT, "rect[" + std::to_string(k) + "] is " + rp::show(rect[k]));
    const long long value = c_enum_value(mode);
    if (value != RP_SELECT_TOUCHING && value != RP_SELECT_ENCLOSED && value != RP_SELECT_VISIBLE)
      rp::fail(RP_ERROR_INVALID_ARGUMENT, "mode is " + std::to_string(value) +
                                              "; it must be RP_SELECT_TOUCHING, _ENCLOSED or _VISIBLE");
    const rp::QueryOptions options = options_of(query);
    const rp::Camera checked_camera(*camera);
    const std::vector<rp_id> found = rp::select_rect(scene->scene, checked_camera, rect, mode, options);
    std::copy_n(found.begin(), std::min(capacity, found.size()), ids);
    *count = found.size();
  });
}

rp_result rp_pick_plane(const rp_camera* camera, const float plane[4], const float* xy, size_t count, float* points,
                        uint32_t* flags) {
  return guarded(__func__, [&] {
    require(camera, "camera");
    require(plane, "plane");
    require_array(xy, count, 2 * sizeof(float), "xy");
    require_array(points, count, 3 * sizeof(float), "points");
    if (flags) require_array(flags, count, sizeof(uint32_t), "flags");
    double equation[4];
    for (int k = 0; k < 4; ++k) {
      if (!std::isfinite(plane[k]))
        rp::fail(RP_ERROR_INVALID_ARGUMENT, "plane[" + std::to_string(k) + "] is " + rp::show(plane[k]));
      equation[k] = plane[k];
    }
    if (plane[0] == 0.0f && plane[1] == 0.0f && plane[2] == 0.0f)
      rp::fail(RP_ERROR_INVALID_ARGUMENT, "the plane's normal (plane[0..2]) is zero");
    const rp::Camera checked_camera(*camera);
    rp::pick_plane(checked_camera, equation, xy, count, points, flags);
  });
}

}  // extern "C"
