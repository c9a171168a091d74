// libFuzzer target: rp_scene_add_gltf_memory over arbitrary .gltf and .glb bytes. A load that
// succeeds must give a scene whose hits are finite and name its nodes, report each node once to
// on_node, and take the same file again as a prefab (its meshes shared), a node moved with its
// children and a node removed, and a third placement in double 1e7 out, traced under an origin
// beside it; a load that fails must leave the scene exactly as it was (a sphere at the origin,
// hit and missed bit for bit as before). The same holds for a load of its colliders
// (RP_GLTF_COLLIDERS) into a scene of its own.
#include <raypick/raypick.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace {

constexpr rp_id kBaseId = 1000;
constexpr rp_id kPrefabBaseId = rp_id(1) << 40;  // the second placement's
constexpr rp_id kFarBaseId = rp_id(2) << 40;     // the third's, in double
constexpr int kProbes = 64;

void require(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "gltf fuzzer: %s (last error: %s)\n", what, rp_last_error());
  std::abort();
}

rp_context shared_context() {
  static rp_context context = [] {
    rp_context_desc desc = {};
    desc.thread_count = 1;  // one thread: the fuzzer's own is enough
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

struct NodesSeen {
  rp_id base_id;
  std::vector<rp_gltf_node> nodes;
};

void on_node(void* user_data, const rp_gltf_node* node) {
  NodesSeen& seen = *static_cast<NodesSeen*>(user_data);
  require(node->id == seen.base_id + node->index, "on_node: the id is not base_id + index");
  require(node->name != nullptr, "on_node: a NULL name");
  require(node->mesh >= -1 && node->parent >= -1, "on_node: a mesh or parent index below -1");
  seen.nodes.push_back(*node);
  seen.nodes.back().name = nullptr;  // valid during the callback only
}

bool is_finite_with_unit_normal(const rp_hit& hit) {
  const float fields[] = {hit.distance,  hit.position[0], hit.position[1], hit.position[2], hit.normal[0],
                          hit.normal[1], hit.normal[2],   hit.uv[0],       hit.uv[1]};
  for (float field : fields)
    if (!std::isfinite(field)) return false;
  const double length = std::sqrt(double(hit.normal[0]) * hit.normal[0] + double(hit.normal[1]) * hit.normal[1] +
                                  double(hit.normal[2]) * hit.normal[2]);
  return std::fabs(length - 1.0) < 1e-3;
}

// The loaded file placed again, a node moved with its descendants, one removed: each either
// works or is refused as bad input, and the scene still answers with finite hits.
void place_again_and_edit(rp_scene scene, const uint8_t* data, size_t size, const rp_gltf_info& first,
                          const NodesSeen& seen, const std::vector<rp_ray>& rays) {
  const float root[16] = {0, 0, -2, 0, 0, 2, 0, 0, 2, 0, 0, 0, 0.5f, -3, 1, 1};  // a turn, a scale of 2, a shift
  NodesSeen again{kPrefabBaseId, {}};
  rp_gltf_desc desc = {kPrefabBaseId, RP_GLTF_CHILDREN_FOLLOW, root, on_node, &again, nullptr, 0, 0};
  rp_gltf_info info = {};
  const rp_result placed = rp_scene_add_gltf_memory(scene, data, size, "/nonexistent", &desc, &info);
  // Scaled by 2, a mesh near Embree's range may leave it: bad input, nothing else.
  require(placed == RP_OK || placed == RP_ERROR_INVALID_ARGUMENT, "placing the file again failed");
  if (placed == RP_OK) {
    require(info.node_count == first.node_count && again.nodes.size() == info.node_count,
            "the second placement reached other nodes");
    require(info.mesh_count == first.mesh_count && info.shared_mesh_count == first.mesh_count,
            "the second placement did not share every mesh of the first");
  }
  if (!seen.nodes.empty()) {
    const rp_id moved = seen.nodes.front().id;  // a root, whose descendants follow
    const float shift[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0.25f, 0.5f, -0.75f, 1};
    const rp_result result = rp_scene_set_transform(scene, moved, shift);
    require(result == RP_OK || result == RP_ERROR_INVALID_ARGUMENT, "moving a node failed");
    require(rp_scene_commit(scene) == RP_OK, "the commit after moving a node failed");
    require(rp_scene_remove(scene, seen.nodes.back().id) == RP_OK, "removing a node failed");
    if (seen.nodes.size() > 1) {
      const rp_result again_moved = rp_scene_set_transform(scene, moved, root);
      require(again_moved == RP_OK || again_moved == RP_ERROR_INVALID_ARGUMENT, "moving a node again failed");
    }
  }
  require(rp_scene_commit(scene) == RP_OK, "the commit after editing the nodes failed");
  std::vector<rp_hit> hits;
  trace(scene, rays, hits);
  for (const rp_hit& hit : hits)
    require(hit.id == RP_INVALID_ID || is_finite_with_unit_normal(hit), "a hit after editing the nodes is not finite");
  // Placed once more 1e7 out in double, and traced under an origin beside it (large worlds): each
  // node's float world matrix is its double one rounded.
  const double far[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 1e7 + 0.5, -2.5e6, 1e7, 1};
  NodesSeen far_seen{kFarBaseId, {}};
  rp_gltf_desc far_desc = {kFarBaseId, 0, nullptr, on_node, &far_seen, far, 0, 0};
  const rp_result far_placed = rp_scene_add_gltf_memory(scene, data, size, "/nonexistent", &far_desc, nullptr);
  require(far_placed == RP_OK || far_placed == RP_ERROR_INVALID_ARGUMENT, "placing the file in double failed");
  for (const rp_gltf_node& node : far_seen.nodes)
    for (int i = 0; i < 16; ++i)
      require(node.world[i] == float(node.world_d[i]), "on_node: world is not world_d rounded to float");
  const double origin[3] = {1e7, -2.5e6, 1e7}, zero[3] = {0, 0, 0};
  const rp_result moved_origin = rp_scene_set_origin(scene, origin);
  // The sphere at 0 and the first placements stay in range from there unless they reach 1.8e18.
  require(moved_origin == RP_OK || moved_origin == RP_ERROR_INVALID_ARGUMENT, "setting the origin failed");
  require(rp_scene_commit(scene) == RP_OK, "the commit under a moved origin failed");
  trace(scene, rays, hits);
  for (const rp_hit& hit : hits)
    require(hit.id == RP_INVALID_ID || is_finite_with_unit_normal(hit), "a hit under a moved origin is not finite");
  require(rp_scene_set_origin(scene, zero) == RP_OK, "setting the origin back failed");
}

// The file's colliders in place of its meshes: a failure changes nothing, a success hits only
// finite points on its nodes.
void colliders_only(const uint8_t* data, size_t size, const std::vector<rp_ray>& rays) {
  rp_scene scene = nullptr;
  require(rp_scene_create(shared_context(), &scene) == RP_OK, "rp_scene_create failed");
  const rp_sphere ball = {{0, 0, 0}, 1.0f, 1};
  require(rp_scene_add_spheres(scene, &ball, 1) == RP_OK, "adding the sphere failed");
  require(rp_scene_commit(scene) == RP_OK, "the first commit failed");
  std::vector<rp_hit> before, after;
  trace(scene, rays, before);
  rp_gltf_desc desc = {kBaseId, RP_GLTF_COLLIDERS, nullptr, nullptr, nullptr, nullptr, 0, 0};
  const rp_result result = rp_scene_add_gltf_memory(scene, data, size, "/nonexistent", &desc, nullptr);
  require(result >= RP_OK && result < RP_ERROR_INTERNAL, "loading colliders: an unknown result or RP_ERROR_INTERNAL");
  require(rp_scene_commit(scene) == RP_OK, "the commit after loading colliders failed");
  trace(scene, rays, after);
  if (result != RP_OK)
    require(std::memcmp(before.data(), after.data(), before.size() * sizeof(rp_hit)) == 0,
            "a failed collider load changed the scene");
  for (const rp_hit& hit : after)
    require(hit.id == RP_INVALID_ID || ((hit.id == 1 || hit.id >= kBaseId) && is_finite_with_unit_normal(hit)),
            "a collider hit is not finite, or not on a node");
  rp_scene_destroy(scene);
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

  NodesSeen seen{kBaseId, {}};
  rp_gltf_desc desc = {kBaseId, RP_GLTF_CHILDREN_FOLLOW, nullptr, on_node, &seen, nullptr, 0, 0};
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
    require(seen.nodes.empty(), "on_node was called for a failed load");
  } else {
    require(seen.nodes.size() == info.node_count, "on_node was not called once per node added");
    for (const rp_hit& hit : after) {
      if (hit.id == RP_INVALID_ID) continue;
      require(hit.id == 1 || (hit.id >= kBaseId && hit.id - kBaseId < (1u << 30)), "a hit on an id nobody added");
      require(is_finite_with_unit_normal(hit), "a hit field is not finite, or its normal not unit length");
    }
    place_again_and_edit(scene, data, size, info, seen, rays);
  }
  rp_scene_destroy(scene);
  colliders_only(data, size, rays);
  return 0;
}
