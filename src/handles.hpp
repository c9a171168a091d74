// What the C API's opaque handles are. Only api.cpp looks inside.
#pragma once

#include "context.hpp"
#include "prototype.hpp"
#include "scene.hpp"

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
