// libFuzzer target: rp_scene_add_gltf_memory over arbitrary .gltf and .glb bytes. A load that
// succeeds must give a scene whose hits are finite and name its nodes; a load that fails must
// leave the scene exactly as it was (a sphere at the origin, hit and missed bit for bit as before).
#include <raypick/raypick.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace {

constexpr rp_id kBaseId = 1000;
constexpr int kProbes = 64;

void require(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "gltf fuzzer: %s (last error: %s)\n", what, rp_last_error());
  std::abort();
}

rp_context shared_context() {
  static rp_context context = [] {
    rp_context_desc desc = {1, nullptr, 0};  // one thread: the fuzzer's own is enough
    rp_context made = nullptr;
    require(rp_context_create(&desc, &made) == RP_OK, "rp_context_create failed");
    return made;
  }();
  return context;
}

// Rays from a shell of radius 50 towards points near the origin: half hit the unit sphere.
std::vector<rp_ray> probes() {
  std::vector<rp_ray> rays;
  for (int i = 0; i < kProbes; ++i) {
    const float a = 0.7f * float(i), b = 0.3f * float(i % 11);
    const float o[3] = {50.0f * std::cos(a) * std::cos(b), 50.0f * std::sin(b), 50.0f * std::sin(a) * std::cos(b)};
    const float aim = i % 2 ? 0.0f : 3.0f;  // odd rays at the center, even ones past it
    rays.push_back(rp_ray{{o[0], o[1], o[2]}, {aim - o[0], -o[1], -o[2]}, 0.0f, INFINITY});
  }
  return rays;
}

void trace(rp_scene scene, const std::vector<rp_ray>& rays, std::vector<rp_hit>& hits) {
  hits.resize(rays.size());
  require(rp_intersect(scene, rays.data(), rays.size(), hits.data(), nullptr) == RP_OK, "rp_intersect failed");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  rp_scene scene = nullptr;
  require(rp_scene_create(shared_context(), &scene) == RP_OK, "rp_scene_create failed");
  const rp_sphere ball = {{0, 0, 0}, 1.0f, 1};
  require(rp_scene_add_spheres(scene, &ball, 1) == RP_OK, "adding the sphere failed");
  require(rp_scene_commit(scene) == RP_OK, "the first commit failed");
  const std::vector<rp_ray> rays = probes();
  std::vector<rp_hit> before, after;
  trace(scene, rays, before);

  rp_gltf_desc desc = {kBaseId, 0, nullptr, nullptr, nullptr};
  rp_gltf_info info = {};
  const rp_result result = rp_scene_add_gltf_memory(scene, data, size, "/nonexistent", &desc, &info);
  require(result >= RP_OK && result <= RP_ERROR_INTERNAL, "an unknown result code");
  require(result != RP_ERROR_INTERNAL, "RP_ERROR_INTERNAL: a bug, not bad input");
  require(result == RP_OK || std::strlen(rp_last_error()) > 0, "a failure without a message");
  require(rp_scene_commit(scene) == RP_OK, "the commit after the load failed");
  trace(scene, rays, after);
  if (result != RP_OK) {
    require(std::memcmp(before.data(), after.data(), before.size() * sizeof(rp_hit)) == 0,
            "a failed load changed the scene");
  } else {
    for (const rp_hit& hit : after) {
      if (hit.id == RP_INVALID_ID) continue;
      require(hit.id == 1 || (hit.id >= kBaseId && hit.id - kBaseId < (1u << 30)), "a hit on an id nobody added");
      const float fields[] = {hit.distance,  hit.position[0], hit.position[1], hit.position[2], hit.normal[0],
                              hit.normal[1], hit.normal[2],   hit.uv[0],       hit.uv[1]};
      for (float field : fields) require(std::isfinite(field), "a hit field is not finite");
      const double length = std::sqrt(double(hit.normal[0]) * hit.normal[0] + double(hit.normal[1]) * hit.normal[1] +
                                      double(hit.normal[2]) * hit.normal[2]);
      require(std::fabs(length - 1.0) < 1e-3, "a hit normal is not unit length");
    }
  }
  rp_scene_destroy(scene);
  return 0;
}
