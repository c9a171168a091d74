// What the C API's opaque handles are. Only src/api/ looks inside.
#pragma once

#include "core/context.hpp"
#include "scene/prototype.hpp"
#include "scene/scene.hpp"

#include <raypick/raypick.h>

#include <memory>

struct rp_context_s {
  std::shared_ptr<rp::Context> context;
};

struct rp_scene_s {
  rp::Scene scene;
};

struct rp_prototype_s {
  rp::Prototype prototype;
};

namespace rp::api {

// Where a failing call on a handle reports besides the process-wide callback; null for a NULL handle.
inline ErrorCallbackSlot* slot_of(const rp_context_s* context) {
  return context ? &context->context->error_callbacks() : nullptr;
}
inline ErrorCallbackSlot* slot_of(const rp_scene_s* scene) {
  return scene ? &scene->scene.context().error_callbacks() : nullptr;
}
inline ErrorCallbackSlot* slot_of(const rp_prototype_s* prototype) {
  return prototype ? &prototype->prototype.context()->error_callbacks() : nullptr;
}

}  // namespace rp::api
