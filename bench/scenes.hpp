// The benchmark's built-in scenes and click distributions, generated deterministically.
#pragma once

#include <raypick/raypick.h>

#include <glm/mat4x4.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace bench {

// A height field of 2 * (columns - 1)^2 triangles over [-size, size]^2, heights about +-height.
struct Grid {
  std::vector<float> vertices;
  std::vector<uint32_t> indices;
};
Grid make_grid(int columns, float size, float height, uint64_t seed);
// Terrain: the grid over [-1000, 1000]^2.
Grid make_terrain(int grid);
// The grid as a one-mesh, one-node .glb file.
std::string make_glb(const Grid& grid);
// Shapes scattered through the volume above the terrain, ids from first_id, sized so that any
// count fills the volume about equally.
std::vector<rp_sphere> make_spheres(size_t count, uint64_t seed, rp_id first_id);
std::vector<rp_aabb> make_aabbs(size_t count, uint64_t seed, rp_id first_id);
std::vector<rp_obb> make_obbs(size_t count, uint64_t seed, rp_id first_id);
void check(rp_result result, const char* what);  // exits with the message on failure

// A benchmark scene as data, so that raypick and the naive loop's own Embree scene are built from
// the same values.
struct MeshObject {
  Grid grid;
  rp_id id;
};
struct InstancedMesh {
  Grid grid;                          // the prototype's one mesh
  std::vector<glm::mat4> transforms;  // world from local; instance i has id first_id + i
  rp_id first_id = 1;
};
struct SceneData {
  std::vector<rp_sphere> spheres;
  std::vector<rp_aabb> aabbs;
  std::vector<rp_obb> obbs;
  std::vector<MeshObject> meshes;
  InstancedMesh instances;    // none when transforms is empty
  size_t primitives() const;  // shapes and triangles, an instanced one counted per instance
};
// Adds the scene's objects to `scene` (a prototype on `context` for the instances); no commit.
void add_to(const SceneData& data, rp_context context, rp_scene scene);
// A committed prototype of the grid as its one mesh; the caller destroys it.
rp_prototype make_prototype(rp_context context, const Grid& grid);
// Instances of prototype at instances.transforms (its grid is not read).
void add_instances(rp_scene scene, rp_prototype prototype, const InstancedMesh& instances);
// count random placements (rotated, scaled 0.5-1.5) over the scene's volume.
std::vector<glm::mat4> random_placements(size_t count, uint64_t seed);

// 1920 x 1080, 60 degree perspective, looking down over the scene: from (0, 450, 650), or from
// another eye at the middle of the scene.
rp_camera camera();
rp_camera camera_from(float eye_x, float eye_y, float eye_z);
rp_camera camera_from_above();  // orthographic, straight down over the 1000 x 1000 square around the origin

enum class Distribution { uniform, clustered, scanline };
const char* name(Distribution d);
// count clicks: uniform over the screen; gaussian blobs (as UI traffic is); or every pixel of the
// central 1024-pixel-wide window in scanline order.
std::vector<float> clicks(Distribution d, size_t count, uint64_t seed);

}  // namespace bench
