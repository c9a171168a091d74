// The C entry points for contexts, scenes, prototypes and glTF files (queries are in
// queries.cpp): the only places that know about rp_result, NULL checks and exceptions. Every
// function validates its arguments, calls into rp::, and turns whatever is thrown into a result
// code and a thread-local message (guard.hpp). No exception crosses this boundary.
#include <raypick/raypick.h>

#include "api/guard.hpp"
#include "api/handles.hpp"
#include "core/error.hpp"
#include "gltf/loader.hpp"
#include "scene/wires.hpp"
#include "scene/transform.hpp"

#include <algorithm>
#include <cstring>
#include <string>

using rp::api::c_enum_value;
using rp::api::guarded;
using rp::api::require;
using rp::api::require_array;
using rp::api::slot_of;

extern "C" {

uint32_t rp_version(void) {
  return RAYPICK_VERSION_MAJOR * 10000 + RAYPICK_VERSION_MINOR * 100 + RAYPICK_VERSION_PATCH;
}

const char* rp_result_string(rp_result result) {
  switch (c_enum_value(result)) {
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
    rp::Threading threading;
    if (desc) {
      const long long mode = c_enum_value(desc->threading);
      if (mode < RP_THREADS_POOL || mode > RP_THREADS_TASKS)
        rp::fail(RP_ERROR_INVALID_ARGUMENT, "desc.threading is " + std::to_string(mode) +
                                                "; it must be RP_THREADS_POOL, RP_THREADS_CALLER or RP_THREADS_TASKS");
      if (mode == RP_THREADS_TASKS && !desc->run_tasks)
        rp::fail(RP_ERROR_INVALID_ARGUMENT, "desc.run_tasks is NULL but desc.threading is RP_THREADS_TASKS");
      if (mode != RP_THREADS_TASKS && desc->run_tasks)
        rp::fail(RP_ERROR_INVALID_ARGUMENT,
                 "desc.run_tasks is set but desc.threading is not RP_THREADS_TASKS; the engine's tasks would not run");
      if (mode != RP_THREADS_CALLER && threads > RP_MAX_THREAD_COUNT)
        rp::fail(RP_ERROR_INVALID_ARGUMENT,
                 "desc.thread_count is " + std::to_string(threads) + "; it must be at most RP_MAX_THREAD_COUNT (" +
                     std::to_string(RP_MAX_THREAD_COUNT) + "), or 0 for every hardware thread");
      threading = rp::Threading{static_cast<rp_threading>(mode), desc->run_tasks, desc->run_tasks_user_data};
    }
    auto handle = std::make_unique<rp_context_s>();
    handle->context = std::make_shared<rp::Context>(threads, rp::embree_config(desc ? desc->embree_config : nullptr),
                                                    desc ? desc->memory_limit : 0, threading);
    *out = handle.release();
  });
}

void rp_context_destroy(rp_context context) { delete context; }

rp_result rp_context_set_error_callback(rp_context context, rp_error_callback callback, void* user_data) {
  return guarded(__func__, [&] {
    require(context, "context");
    context->context->error_callbacks().set(callback, user_data);
  });
}

rp_result rp_context_memory_usage(rp_context context, size_t* bytes) {
  return guarded(__func__, slot_of(context), [&] {
    require(context, "context");
    require(bytes, "bytes");
    *bytes = context->context->budget()->used();
  });
}

rp_result rp_context_get_info(rp_context context, rp_context_info* info) {
  return guarded(__func__, slot_of(context), [&] {
    require(context, "context");
    require(info, "info");
    const rp::Context& inside = *context->context;
    *info = rp_context_info{inside.thread_count(), inside.isa().c_str(), inside.budget()->limit()};
  });
}

rp_result rp_context_enable_stats(rp_context context, int enabled) {
  return guarded(__func__, slot_of(context), [&] {
    require(context, "context");
    context->context->stats().enable(enabled != 0);
  });
}

rp_result rp_context_get_stats(rp_context context, rp_stats* stats, size_t stats_size) {
  return guarded(__func__, slot_of(context), [&] {
    require(context, "context");
    require(stats, "stats");
    if (stats_size == 0) rp::fail(RP_ERROR_INVALID_ARGUMENT, "stats_size is 0; pass sizeof(rp_stats)");
    const rp_stats now = context->context->stats().read();
    std::memcpy(stats, &now, std::min(stats_size, sizeof now));  // an older, smaller rp_stats gets its prefix
  });
}

rp_result rp_scene_create(rp_context context, rp_scene* out) {
  return guarded(__func__, slot_of(context), [&] {
    require(context, "context");
    require(out, "out");
    *out = new rp_scene_s{rp::Scene(context->context)};
  });
}

void rp_scene_destroy(rp_scene scene) { delete scene; }

rp_result rp_scene_add_spheres(rp_scene scene, const rp_sphere* spheres, size_t count) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require_array(spheres, count, sizeof(rp_sphere), "spheres");
    scene->scene.add_spheres(spheres, count);
  });
}

rp_result rp_scene_add_aabbs(rp_scene scene, const rp_aabb* aabbs, size_t count) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require_array(aabbs, count, sizeof(rp_aabb), "aabbs");
    scene->scene.add_aabbs(aabbs, count);
  });
}

rp_result rp_scene_add_obbs(rp_scene scene, const rp_obb* obbs, size_t count) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require_array(obbs, count, sizeof(rp_obb), "obbs");
    scene->scene.add_obbs(obbs, count);
  });
}

rp_result rp_scene_add_capsules(rp_scene scene, const rp_capsule* capsules, size_t count) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require_array(capsules, count, sizeof(rp_capsule), "capsules");
    scene->scene.add_capsules(capsules, count);
  });
}

rp_result rp_scene_add_cylinders(rp_scene scene, const rp_cylinder* cylinders, size_t count) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require_array(cylinders, count, sizeof(rp_cylinder), "cylinders");
    scene->scene.add_cylinders(cylinders, count);
  });
}

rp_result rp_scene_add_tapered_capsules(rp_scene scene, const rp_tapered_capsule* capsules, size_t count) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require_array(capsules, count, sizeof(rp_tapered_capsule), "capsules");
    scene->scene.add_tapered_capsules(capsules, count);
  });
}

rp_result rp_scene_add_tapered_cylinders(rp_scene scene, const rp_tapered_cylinder* cylinders, size_t count) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require_array(cylinders, count, sizeof(rp_tapered_cylinder), "cylinders");
    scene->scene.add_tapered_cylinders(cylinders, count);
  });
}

rp_result rp_scene_add_custom(rp_scene scene, const rp_custom_desc* desc) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require(desc, "desc");
    scene->scene.add_custom(*desc);
  });
}

rp_result rp_scene_add_mesh(rp_scene scene, const rp_mesh* mesh) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require(mesh, "mesh");
    scene->scene.add_mesh(*mesh);
  });
}

rp_result rp_scene_add_points(rp_scene scene, const rp_points* points) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require(points, "points");
    scene->scene.add_points(*points);
  });
}

rp_result rp_scene_add_lines(rp_scene scene, const rp_lines* lines) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require(lines, "lines");
    scene->scene.add_lines(*lines);
  });
}

rp_result rp_scene_update_points(rp_scene scene, const rp_points* points) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require(points, "points");
    scene->scene.update_points(*points);
  });
}

rp_result rp_scene_update_lines(rp_scene scene, const rp_lines* lines) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require(lines, "lines");
    scene->scene.update_lines(*lines);
  });
}

rp_result rp_scene_commit(rp_scene scene) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    scene->scene.commit();
  });
}

rp_result rp_prototype_create(rp_context context, rp_prototype* out) {
  return guarded(__func__, slot_of(context), [&] {
    require(context, "context");
    require(out, "out");
    *out = new rp_prototype_s{rp::Prototype(context->context)};
  });
}

void rp_prototype_destroy(rp_prototype prototype) { delete prototype; }

rp_result rp_prototype_add_spheres(rp_prototype prototype, const rp_sphere* spheres, size_t count) {
  return guarded(__func__, slot_of(prototype), [&] {
    require(prototype, "prototype");
    require_array(spheres, count, sizeof(rp_sphere), "spheres");
    prototype->prototype.add_spheres(spheres, count);
  });
}

rp_result rp_prototype_add_aabbs(rp_prototype prototype, const rp_aabb* aabbs, size_t count) {
  return guarded(__func__, slot_of(prototype), [&] {
    require(prototype, "prototype");
    require_array(aabbs, count, sizeof(rp_aabb), "aabbs");
    prototype->prototype.add_aabbs(aabbs, count);
  });
}

rp_result rp_prototype_add_obbs(rp_prototype prototype, const rp_obb* obbs, size_t count) {
  return guarded(__func__, slot_of(prototype), [&] {
    require(prototype, "prototype");
    require_array(obbs, count, sizeof(rp_obb), "obbs");
    prototype->prototype.add_obbs(obbs, count);
  });
}

rp_result rp_prototype_add_capsules(rp_prototype prototype, const rp_capsule* capsules, size_t count) {
  return guarded(__func__, slot_of(prototype), [&] {
    require(prototype, "prototype");
    require_array(capsules, count, sizeof(rp_capsule), "capsules");
    prototype->prototype.add_capsules(capsules, count);
  });
}

rp_result rp_prototype_add_cylinders(rp_prototype prototype, const rp_cylinder* cylinders, size_t count) {
  return guarded(__func__, slot_of(prototype), [&] {
    require(prototype, "prototype");
    require_array(cylinders, count, sizeof(rp_cylinder), "cylinders");
    prototype->prototype.add_cylinders(cylinders, count);
  });
}

rp_result rp_prototype_add_tapered_capsules(rp_prototype prototype, const rp_tapered_capsule* capsules, size_t count) {
  return guarded(__func__, slot_of(prototype), [&] {
    require(prototype, "prototype");
    require_array(capsules, count, sizeof(rp_tapered_capsule), "capsules");
    prototype->prototype.add_tapered_capsules(capsules, count);
  });
}

rp_result rp_prototype_add_tapered_cylinders(rp_prototype prototype, const rp_tapered_cylinder* cylinders,
                                             size_t count) {
  return guarded(__func__, slot_of(prototype), [&] {
    require(prototype, "prototype");
    require_array(cylinders, count, sizeof(rp_tapered_cylinder), "cylinders");
    prototype->prototype.add_tapered_cylinders(cylinders, count);
  });
}

rp_result rp_prototype_add_custom(rp_prototype prototype, const rp_custom_desc* desc) {
  return guarded(__func__, slot_of(prototype), [&] {
    require(prototype, "prototype");
    require(desc, "desc");
    prototype->prototype.add_custom(*desc);
  });
}

rp_result rp_prototype_add_mesh(rp_prototype prototype, const rp_mesh* mesh) {
  return guarded(__func__, slot_of(prototype), [&] {
    require(prototype, "prototype");
    require(mesh, "mesh");
    prototype->prototype.add_mesh(*mesh);
  });
}

rp_result rp_prototype_add_points(rp_prototype prototype, const rp_points* points) {
  return guarded(__func__, slot_of(prototype), [&] {
    require(prototype, "prototype");
    require(points, "points");
    prototype->prototype.add_points(*points);
  });
}

rp_result rp_prototype_add_lines(rp_prototype prototype, const rp_lines* lines) {
  return guarded(__func__, slot_of(prototype), [&] {
    require(prototype, "prototype");
    require(lines, "lines");
    prototype->prototype.add_lines(*lines);
  });
}

rp_result rp_prototype_commit(rp_prototype prototype) {
  return guarded(__func__, slot_of(prototype), [&] {
    require(prototype, "prototype");
    prototype->prototype.commit();
  });
}

namespace {

void add_instance(rp_scene scene, rp_prototype prototype, const glm::dmat4& placed, rp_id id) {
  std::shared_ptr<const rp::Blas> blas = prototype->prototype.committed();
  if (!blas) rp::fail(RP_ERROR_INVALID_OPERATION, "the prototype was never committed; call rp_prototype_commit first");
  if (prototype->prototype.context() != scene->scene.shared_context())
    rp::fail(RP_ERROR_INVALID_OPERATION, "the prototype belongs to another context than the scene");
  scene->scene.add_instances({rp::NewInstance{std::move(blas), placed, id}}, "instance");
}

}  // namespace

rp_result rp_scene_add_instance(rp_scene scene, rp_prototype prototype, const float transform[16], rp_id id) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require(prototype, "prototype");
    require(transform, "transform");
    add_instance(scene, prototype, rp::affine_transform(transform, "transform"), id);
  });
}

rp_result rp_scene_add_instance_d(rp_scene scene, rp_prototype prototype, const double transform[16], rp_id id) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require(prototype, "prototype");
    require(transform, "transform");
    add_instance(scene, prototype, rp::affine_transform(transform, "transform"), id);
  });
}

rp_result rp_scene_set_transform_d(rp_scene scene, rp_id id, const double transform[16]) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require(transform, "transform");
    scene->scene.set_transform(id, rp::affine_transform(transform, "transform"));
  });
}

rp_result rp_scene_set_origin(rp_scene scene, const double origin[3]) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require(origin, "origin");
    scene->scene.set_origin(glm::dvec3(origin[0], origin[1], origin[2]));
  });
}

rp_result rp_scene_set_transform(rp_scene scene, rp_id id, const float transform[16]) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require(transform, "transform");
    scene->scene.set_transform(id, rp::affine_transform(transform, "transform"));
  });
}

rp_result rp_scene_update_mesh_vertices(rp_scene scene, rp_id id, const float* vertices, size_t vertex_count,
                                        size_t vertex_stride) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    scene->scene.update_mesh_vertices(id, vertices, vertex_count, vertex_stride);
  });
}

rp_result rp_scene_update_spheres(rp_scene scene, const rp_sphere* spheres, size_t count) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require_array(spheres, count, sizeof(rp_sphere), "spheres");
    scene->scene.update_spheres(spheres, count);
  });
}

rp_result rp_scene_update_aabbs(rp_scene scene, const rp_aabb* aabbs, size_t count) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require_array(aabbs, count, sizeof(rp_aabb), "aabbs");
    scene->scene.update_aabbs(aabbs, count);
  });
}

rp_result rp_scene_update_obbs(rp_scene scene, const rp_obb* obbs, size_t count) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require_array(obbs, count, sizeof(rp_obb), "obbs");
    scene->scene.update_obbs(obbs, count);
  });
}

rp_result rp_scene_update_capsules(rp_scene scene, const rp_capsule* capsules, size_t count) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require_array(capsules, count, sizeof(rp_capsule), "capsules");
    scene->scene.update_capsules(capsules, count);
  });
}

rp_result rp_scene_update_cylinders(rp_scene scene, const rp_cylinder* cylinders, size_t count) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require_array(cylinders, count, sizeof(rp_cylinder), "cylinders");
    scene->scene.update_cylinders(cylinders, count);
  });
}

rp_result rp_scene_update_tapered_capsules(rp_scene scene, const rp_tapered_capsule* capsules, size_t count) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require_array(capsules, count, sizeof(rp_tapered_capsule), "capsules");
    scene->scene.update_tapered_capsules(capsules, count);
  });
}

rp_result rp_scene_update_tapered_cylinders(rp_scene scene, const rp_tapered_cylinder* cylinders, size_t count) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require_array(cylinders, count, sizeof(rp_tapered_cylinder), "cylinders");
    scene->scene.update_tapered_cylinders(cylinders, count);
  });
}

rp_result rp_scene_update_custom(rp_scene scene, const rp_id* ids, size_t count) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require_array(ids, count, sizeof(rp_id), "ids");
    scene->scene.update_custom(ids, count);
  });
}

rp_result rp_scene_set_enabled(rp_scene scene, rp_id id, int enabled) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    scene->scene.set_enabled(id, enabled != 0);
  });
}

rp_result rp_scene_set_mask(rp_scene scene, rp_id id, uint32_t mask) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    scene->scene.set_mask(id, mask);
  });
}

rp_result rp_scene_remove(rp_scene scene, rp_id id) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    scene->scene.remove(id);
  });
}

int rp_scene_contains(rp_scene scene, rp_id id) {
  int contains = 0;
  guarded(__func__, slot_of(scene), [&] {
    if (scene) contains = scene->scene.contains(id) ? 1 : 0;
  });
  return contains;
}

rp_result rp_scene_bounds(rp_scene scene, rp_id id, float min[3], float max[3]) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require(min, "min");
    require(max, "max");
    float lo[3], hi[3];
    scene->scene.bounds(id, lo, hi);
    std::memcpy(min, lo, sizeof lo);
    std::memcpy(max, hi, sizeof hi);
  });
}

rp_result rp_scene_bounds_d(rp_scene scene, rp_id id, double min[3], double max[3]) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require(min, "min");
    require(max, "max");
    double lo[3], hi[3];
    scene->scene.bounds_world(id, lo, hi);
    std::memcpy(min, lo, sizeof lo);
    std::memcpy(max, hi, sizeof hi);
  });
}

rp_result rp_scene_stats(rp_scene scene, rp_scene_info* info, size_t info_size) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require(info, "info");
    if (info_size == 0) rp::fail(RP_ERROR_INVALID_ARGUMENT, "info_size is 0; pass sizeof(rp_scene_info)");
    const rp_scene_info now = scene->scene.info();
    std::memcpy(info, &now, std::min(info_size, sizeof now));  // an older, smaller struct gets its prefix
  });
}

namespace {

// An out parameter: a function in extern "C" cannot return a C++ type.
void read_gltf_desc(const rp_gltf_desc* desc, rp::GltfPlacement& placement) {
  if (!desc) return;
  if (desc->flags & ~(RP_GLTF_CHILDREN_FOLLOW | RP_GLTF_COLLIDERS | RP_GLTF_SKIP_POINTS_LINES))
    rp::fail(RP_ERROR_INVALID_ARGUMENT, "desc->flags is " + std::to_string(desc->flags) +
                                            "; only RP_GLTF_CHILDREN_FOLLOW (1), RP_GLTF_COLLIDERS (2) and "
                                            "RP_GLTF_SKIP_POINTS_LINES (4) are defined");
  placement.base_id = desc->base_id;
  placement.children_follow = (desc->flags & RP_GLTF_CHILDREN_FOLLOW) != 0;
  placement.colliders = (desc->flags & RP_GLTF_COLLIDERS) != 0;
  placement.skip_points_and_lines = (desc->flags & RP_GLTF_SKIP_POINTS_LINES) != 0;
  if (desc->pixel_radius != 0.0f || desc->world_radius != 0.0f) {
    rp::check_wire_radii(desc->pixel_radius, desc->world_radius, "desc->");  // as rp_points checks them
    placement.pixel_radius = desc->pixel_radius;
    placement.world_radius = desc->world_radius;
  }
  if (desc->root_transform && desc->root_transform_d)
    rp::fail(RP_ERROR_INVALID_ARGUMENT,
             "desc->root_transform and desc->root_transform_d are both given; pass one (or neither: identity)");
  if (desc->root_transform) placement.root = rp::affine_transform(desc->root_transform, "desc->root_transform");
  if (desc->root_transform_d) placement.root = rp::affine_transform(desc->root_transform_d, "desc->root_transform_d");
  placement.on_node = desc->on_node;
  placement.user_data = desc->user_data;
}

}  // namespace

rp_result rp_scene_add_gltf(rp_scene scene, const char* path, const rp_gltf_desc* desc, rp_gltf_info* info) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require(path, "path");
    rp::GltfSource source;
    source.path = path;
    rp::GltfPlacement placement;
    read_gltf_desc(desc, placement);
    const rp_gltf_info loaded = rp::add_gltf(scene->scene, source, placement);
    if (info) *info = loaded;
  });
}

rp_result rp_scene_add_gltf_memory(rp_scene scene, const void* data, size_t size, const char* base_dir,
                                   const rp_gltf_desc* desc, rp_gltf_info* info) {
  return guarded(__func__, slot_of(scene), [&] {
    require(scene, "scene");
    require_array(data, size, 1, "data");
    if (size == 0) rp::fail(RP_ERROR_PARSE, "glTF in memory: the data is empty");
    rp::GltfSource source;
    source.data = data;
    source.size = size;
    source.base_dir = base_dir ? base_dir : ".";
    rp::GltfPlacement placement;
    read_gltf_desc(desc, placement);
    const rp_gltf_info loaded = rp::add_gltf(scene->scene, source, placement);
    if (info) *info = loaded;
  });
}

}  // extern "C"
