// The C entry points: the only place that knows about rp_result, NULL checks and exceptions.
// Every function validates its arguments, calls into rp::, and turns whatever is thrown into a
// result code and a thread-local message. No exception crosses this boundary.
#include <raypick/raypick.h>

#include "camera.hpp"
#include "error.hpp"
#include "gltf.hpp"
#include "handles.hpp"
#include "batch.hpp"
#include "plane_pick.hpp"
#include "query_rays.hpp"
#include "select_rect.hpp"
#include "transform.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <new>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace {

// Runs body; on any exception, reports it prefixed with the function's name.
template <class Body>
rp_result guarded(const char* function, Body&& body) noexcept {
  try {
    body();
    return RP_OK;
  } catch (const rp::Error& error) {
    try {
      rp::report_error(error.code, std::string(function) + ": " + error.message);
    } catch (...) {
    }
    return error.code;
  } catch (const std::bad_alloc&) {
    try {
      rp::report_error(RP_ERROR_OUT_OF_MEMORY, std::string(function) + ": out of memory");
    } catch (...) {
    }
    return RP_ERROR_OUT_OF_MEMORY;
  } catch (const std::length_error&) {  // a container asked for more than it can address
    try {
      rp::report_error(RP_ERROR_OUT_OF_MEMORY, std::string(function) + ": out of memory (more than can be addressed)");
    } catch (...) {
    }
    return RP_ERROR_OUT_OF_MEMORY;
  } catch (const std::exception& error) {
    try {
      rp::report_error(RP_ERROR_INTERNAL, std::string(function) + ": internal error: " + error.what());
    } catch (...) {
    }
    return RP_ERROR_INTERNAL;
  } catch (...) {
    try {
      rp::report_error(RP_ERROR_INTERNAL, std::string(function) + ": internal error");
    } catch (...) {
    }
    return RP_ERROR_INTERNAL;
  }
}

void require(const void* pointer, const char* name) {
  if (!pointer) rp::fail(RP_ERROR_INVALID_ARGUMENT, std::string(name) + " is NULL");
}

// An array may be NULL only when it is empty, and its size in bytes must fit a size_t.
void require_array(const void* pointer, size_t count, size_t element_size, const char* name) {
  if (!pointer && count > 0)
    rp::fail(RP_ERROR_INVALID_ARGUMENT, std::string(name) + " is NULL but count is " + std::to_string(count));
  if (count > SIZE_MAX / element_size)
    rp::fail(RP_ERROR_INVALID_ARGUMENT, std::string(name) + ": count " + std::to_string(count) + " of " +
                                            std::to_string(element_size) +
                                            "-byte elements overflows the address space");
}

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
  options.limit = rp::distance_limit(query->max_distance);
  options.mask = query->mask;
  options.cull_back_faces = (query->flags & RP_QUERY_CULL_BACK_FACES) != 0;
  options.pick_radius = query->pick_radius;
  options.ignore = rp::IdSet(query->ignore, query->ignore_count);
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

}  // namespace

extern "C" {

uint32_t rp_version(void) {
  return RAYPICK_VERSION_MAJOR * 10000 + RAYPICK_VERSION_MINOR * 100 + RAYPICK_VERSION_PATCH;
}

const char* rp_result_string(rp_result result) {
  switch (result) {
    case RP_OK: return "ok";
    case RP_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RP_ERROR_INVALID_OPERATION: return "invalid operation";
    case RP_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RP_ERROR_IO: return "input/output error";
    case RP_ERROR_PARSE: return "parse error";
    case RP_ERROR_UNSUPPORTED: return "unsupported";
    case RP_ERROR_INTERNAL: return "internal error";
  }
  return "unknown result";
}

const char* rp_last_error(void) { return rp::last_error(); }

void rp_set_error_callback(rp_error_callback callback, void* user_data) { rp::set_error_callback(callback, user_data); }

rp_result rp_context_create(const rp_context_desc* desc, rp_context* out) {
  return guarded(__func__, [&] {
    require(out, "out");
    const uint32_t threads = desc ? desc->thread_count : 0;
    auto handle = std::make_unique<rp_context_s>();
    handle->context = std::make_shared<rp::Context>(threads, rp::embree_config(desc ? desc->embree_config : nullptr),
                                                    desc ? desc->memory_limit : 0);
    *out = handle.release();
  });
}

void rp_context_destroy(rp_context context) { delete context; }

rp_result rp_context_memory_usage(rp_context context, size_t* bytes) {
  return guarded(__func__, [&] {
    require(context, "context");
    require(bytes, "bytes");
    *bytes = context->context->budget()->used();
  });
}

rp_result rp_context_get_info(rp_context context, rp_context_info* info) {
  return guarded(__func__, [&] {
    require(context, "context");
    require(info, "info");
    const rp::Context& inside = *context->context;
    *info = rp_context_info{inside.thread_count(), inside.isa().c_str(), inside.budget()->limit()};
  });
}

rp_result rp_context_enable_stats(rp_context context, int enabled) {
  return guarded(__func__, [&] {
    require(context, "context");
    context->context->stats().enable(enabled != 0);
  });
}

rp_result rp_context_get_stats(rp_context context, rp_stats* stats, size_t stats_size) {
  return guarded(__func__, [&] {
    require(context, "context");
    require(stats, "stats");
    if (stats_size == 0) rp::fail(RP_ERROR_INVALID_ARGUMENT, "stats_size is 0; pass sizeof(rp_stats)");
    const rp_stats now = context->context->stats().read();
    std::memcpy(stats, &now, std::min(stats_size, sizeof now));  // an older, smaller rp_stats gets its prefix
  });
}

rp_result rp_scene_create(rp_context context, rp_scene* out) {
  return guarded(__func__, [&] {
    require(context, "context");
    require(out, "out");
    *out = new rp_scene_s{rp::Scene(context->context)};
  });
}

void rp_scene_destroy(rp_scene scene) { delete scene; }

rp_result rp_scene_add_spheres(rp_scene scene, const rp_sphere* spheres, size_t count) {
  return guarded(__func__, [&] {
    require(scene, "scene");
    require_array(spheres, count, sizeof(rp_sphere), "spheres");
    scene->scene.add_spheres(spheres, count);
  });
}

rp_result rp_scene_add_aabbs(rp_scene scene, const rp_aabb* aabbs, size_t count) {
  return guarded(__func__, [&] {
    require(scene, "scene");
    require_array(aabbs, count, sizeof(rp_aabb), "aabbs");
    scene->scene.add_aabbs(aabbs, count);
  });
}

rp_result rp_scene_add_obbs(rp_scene scene, const rp_obb* obbs, size_t count) {
  return guarded(__func__, [&] {
    require(scene, "scene");
    require_array(obbs, count, sizeof(rp_obb), "obbs");
    scene->scene.add_obbs(obbs, count);
  });
}

rp_result rp_scene_add_mesh(rp_scene scene, const rp_mesh* mesh) {
  return guarded(__func__, [&] {
    require(scene, "scene");
    require(mesh, "mesh");
    scene->scene.add_mesh(*mesh);
  });
}

rp_result rp_scene_commit(rp_scene scene) {
  return guarded(__func__, [&] {
    require(scene, "scene");
    scene->scene.commit();
  });
}

rp_result rp_prototype_create(rp_context context, rp_prototype* out) {
  return guarded(__func__, [&] {
    require(context, "context");
    require(out, "out");
    *out = new rp_prototype_s{rp::Prototype(context->context)};
  });
}

void rp_prototype_destroy(rp_prototype prototype) { delete prototype; }

rp_result rp_prototype_add_spheres(rp_prototype prototype, const rp_sphere* spheres, size_t count) {
  return guarded(__func__, [&] {
    require(prototype, "prototype");
    require_array(spheres, count, sizeof(rp_sphere), "spheres");
    prototype->prototype.add_spheres(spheres, count);
  });
}

rp_result rp_prototype_add_aabbs(rp_prototype prototype, const rp_aabb* aabbs, size_t count) {
  return guarded(__func__, [&] {
    require(prototype, "prototype");
    require_array(aabbs, count, sizeof(rp_aabb), "aabbs");
    prototype->prototype.add_aabbs(aabbs, count);
  });
}

rp_result rp_prototype_add_obbs(rp_prototype prototype, const rp_obb* obbs, size_t count) {
  return guarded(__func__, [&] {
    require(prototype, "prototype");
    require_array(obbs, count, sizeof(rp_obb), "obbs");
    prototype->prototype.add_obbs(obbs, count);
  });
}

rp_result rp_prototype_add_mesh(rp_prototype prototype, const rp_mesh* mesh) {
  return guarded(__func__, [&] {
    require(prototype, "prototype");
    require(mesh, "mesh");
    prototype->prototype.add_mesh(*mesh);
  });
}

rp_result rp_prototype_commit(rp_prototype prototype) {
  return guarded(__func__, [&] {
    require(prototype, "prototype");
    prototype->prototype.commit();
  });
}

rp_result rp_scene_add_instance(rp_scene scene, rp_prototype prototype, const float transform[16], rp_id id) {
  return guarded(__func__, [&] {
    require(scene, "scene");
    require(prototype, "prototype");
    require(transform, "transform");
    const glm::dmat4 placed = rp::affine_transform(transform, "transform");
    std::shared_ptr<const rp::Blas> blas = prototype->prototype.committed();
    if (!blas)
      rp::fail(RP_ERROR_INVALID_OPERATION, "the prototype was never committed; call rp_prototype_commit first");
    if (prototype->prototype.context() != scene->scene.shared_context())
      rp::fail(RP_ERROR_INVALID_OPERATION, "the prototype belongs to another context than the scene");
    scene->scene.add_instances({rp::NewInstance{std::move(blas), placed, id}}, "instance");
  });
}

rp_result rp_scene_set_transform(rp_scene scene, rp_id id, const float transform[16]) {
  return guarded(__func__, [&] {
    require(scene, "scene");
    require(transform, "transform");
    scene->scene.set_transform(id, rp::affine_transform(transform, "transform"));
  });
}

rp_result rp_scene_update_spheres(rp_scene scene, const rp_sphere* spheres, size_t count) {
  return guarded(__func__, [&] {
    require(scene, "scene");
    require_array(spheres, count, sizeof(rp_sphere), "spheres");
    scene->scene.update_spheres(spheres, count);
  });
}

rp_result rp_scene_update_aabbs(rp_scene scene, const rp_aabb* aabbs, size_t count) {
  return guarded(__func__, [&] {
    require(scene, "scene");
    require_array(aabbs, count, sizeof(rp_aabb), "aabbs");
    scene->scene.update_aabbs(aabbs, count);
  });
}

rp_result rp_scene_update_obbs(rp_scene scene, const rp_obb* obbs, size_t count) {
  return guarded(__func__, [&] {
    require(scene, "scene");
    require_array(obbs, count, sizeof(rp_obb), "obbs");
    scene->scene.update_obbs(obbs, count);
  });
}

rp_result rp_scene_set_enabled(rp_scene scene, rp_id id, int enabled) {
  return guarded(__func__, [&] {
    require(scene, "scene");
    scene->scene.set_enabled(id, enabled != 0);
  });
}

rp_result rp_scene_set_mask(rp_scene scene, rp_id id, uint32_t mask) {
  return guarded(__func__, [&] {
    require(scene, "scene");
    scene->scene.set_mask(id, mask);
  });
}

rp_result rp_scene_remove(rp_scene scene, rp_id id) {
  return guarded(__func__, [&] {
    require(scene, "scene");
    scene->scene.remove(id);
  });
}

namespace {

rp_id gltf_base_id(const rp_gltf_desc* desc) {
  if (!desc) return 0;
  if (desc->flags != 0)
    rp::fail(RP_ERROR_INVALID_ARGUMENT,
             "desc->flags is " + std::to_string(desc->flags) + "; it is reserved and must be 0");
  return desc->base_id;
}

}  // namespace

rp_result rp_scene_add_gltf(rp_scene scene, const char* path, const rp_gltf_desc* desc, rp_gltf_info* info) {
  return guarded(__func__, [&] {
    require(scene, "scene");
    require(path, "path");
    rp::GltfSource source;
    source.path = path;
    const rp_gltf_info loaded = rp::add_gltf(scene->scene, source, gltf_base_id(desc));
    if (info) *info = loaded;
  });
}

rp_result rp_scene_add_gltf_memory(rp_scene scene, const void* data, size_t size, const char* base_dir,
                                   const rp_gltf_desc* desc, rp_gltf_info* info) {
  return guarded(__func__, [&] {
    require(scene, "scene");
    require_array(data, size, 1, "data");
    if (size == 0) rp::fail(RP_ERROR_PARSE, "glTF in memory: the data is empty");
    rp::GltfSource source;
    source.data = data;
    source.size = size;
    source.base_dir = base_dir ? base_dir : ".";
    const rp_gltf_info loaded = rp::add_gltf(scene->scene, source, gltf_base_id(desc));
    if (info) *info = loaded;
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
  return guarded(__func__, [&] {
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
  return guarded(__func__, [&] {
    require(scene, "scene");
    require(camera, "camera");
    require_array(xy, count, 2 * sizeof(float), "xy");
    require_array(ids, count, sizeof(rp_id), "ids");
    const rp::QueryOptions options = options_of(query);
    const rp::Camera checked_camera(*camera);
    rp::pick(scene->scene, checked_camera, xy, count, ids, options);
  });
}

rp_result rp_intersect(rp_scene scene, const rp_ray* rays, size_t count, rp_hit* hits, const rp_query* query) {
  return guarded(__func__, [&] {
    require(scene, "scene");
    require_array(rays, count, sizeof(rp_ray), "rays");
    require_array(hits, count, sizeof(rp_hit), "hits");
    const rp::QueryOptions options = options_of(query);
    rp::intersect(scene->scene, rays, count, hits, options);
  });
}

rp_result rp_pick_all(rp_scene scene, const rp_camera* camera, const float* xy, size_t count, size_t max_hits,
                      rp_hit* hits, const rp_query* query) {
  return guarded(__func__, [&] {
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
  return guarded(__func__, [&] {
    require(scene, "scene");
    require_array(rays, count, sizeof(rp_ray), "rays");
    require_all_hits(hits, count, max_hits);
    const rp::QueryOptions options = options_of(query);
    rp::intersect_all(scene->scene, rays, count, max_hits, hits, options);
  });
}

rp_result rp_select_rect(rp_scene scene, const rp_camera* camera, const float rect[4], rp_select_mode mode,
                         const rp_query* query, rp_id* ids, size_t capacity, size_t* count) {
  return guarded(__func__, [&] {
    require(scene, "scene");
    require(camera, "camera");
    require(rect, "rect");
    require(count, "count");
    require_array(ids, capacity, sizeof(rp_id), "ids");
    for (int k = 0; k < 4; ++k)
      if (!std::isfinite(rect[k]))
        rp::fail(RP_ERROR_INVALID_ARGUMENT, "rect[" + std::to_string(k) + "] is " + rp::show(rect[k]));
    // Read as the integer a C caller may have passed: an enum of C++ type holding 7 is undefined.
    std::underlying_type_t<rp_select_mode> value;
    std::memcpy(&value, &mode, sizeof value);
    if (value != RP_SELECT_TOUCHING && value != RP_SELECT_ENCLOSED && value != RP_SELECT_VISIBLE)
      rp::fail(RP_ERROR_INVALID_ARGUMENT, "mode is " + std::to_string(static_cast<long long>(value)) +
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
