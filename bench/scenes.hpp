// The benchmark's built-in scenes and click distributions, generated deterministically.
#pragma once

#include <raypick/raypick.h>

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
void add_terrain(rp_scene scene, int grid, rp_id id);
// The grid as a one-mesh, one-node .glb file.
std::string make_glb(const Grid& grid);
// Shapes scattered through the volume above the terrain, ids from first_id, sized so that any
// count fills the volume about equally.
std::vector<rp_sphere> make_spheres(size_t count, uint64_t seed, rp_id first_id);
std::vector<rp_aabb> make_aabbs(size_t count, uint64_t seed, rp_id first_id);
std::vector<rp_obb> make_obbs(size_t count, uint64_t seed, rp_id first_id);
void check(rp_result result, const char* what);  // exits with the message on failure

// 1920 x 1080, 60 degree perspective, looking down over the scene: from (0, 450, 650), or from
// another eye at the middle of the scene.
rp_camera camera();
rp_camera camera_from(float eye_x, float eye_y, float eye_z);

enum class Distribution { uniform, clustered, scanline };
const char* name(Distribution d);
// count clicks: uniform over the screen; gaussian blobs (as UI traffic is); or every pixel of the
// central 1024-pixel-wide window in scanline order.
std::vector<float> clicks(Distribution d, size_t count, uint64_t seed);

}  // namespace bench
