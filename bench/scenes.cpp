#include "scenes.hpp"

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>

namespace bench {

namespace {

constexpr float kWidth = 1920, kHeight = 1080;
// Shapes live in this box: x, z in [-kSpread, kSpread], y in [0, kTop].
constexpr float kSpread = 400, kTop = 150;

// Radius such that the shapes fill the volume about equally densely whatever their count.
float shape_size(size_t count) { return 1.5f * std::cbrt(100000.0f / float(count)); }

}  // namespace

void check(rp_result result, const char* what) {
  if (result == RP_OK) return;
  std::fprintf(stderr, "bench: %s failed: %s\n", what, rp_last_error());
  std::exit(1);
}

void add_terrain(rp_scene scene, int grid, rp_id id) {
  std::vector<float> vertices;
  vertices.reserve(size_t(grid) * grid * 3);
  for (int j = 0; j < grid; ++j)
    for (int i = 0; i < grid; ++i) {
      const float x = -1000 + 2000.0f * i / (grid - 1), z = -1000 + 2000.0f * j / (grid - 1);
      const float y = -20 + 12 * std::sin(x * 0.013f) * std::cos(z * 0.017f) + 4 * std::sin(x * 0.07f + z * 0.05f);
      vertices.insert(vertices.end(), {x, y, z});
    }
  std::vector<uint32_t> indices;
  indices.reserve(size_t(grid - 1) * (grid - 1) * 6);
  for (int j = 0; j + 1 < grid; ++j)
    for (int i = 0; i + 1 < grid; ++i) {
      const uint32_t a = uint32_t(j * grid + i), b = a + 1, c = a + uint32_t(grid), d = c + 1;
      indices.insert(indices.end(), {a, c, b, b, c, d});
    }
  const rp_mesh mesh = {vertices.data(), vertices.size() / 3, 0, indices.data(), indices.size() / 3, id};
  check(rp_scene_add_mesh(scene, &mesh), "adding the terrain");
}

std::vector<rp_sphere> make_spheres(size_t count, uint64_t seed, rp_id first_id) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> xz(-kSpread, kSpread), y(0, kTop), r(0.5f, 1.5f);
  const float size = shape_size(count);
  std::vector<rp_sphere> spheres(count);
  for (size_t i = 0; i < count; ++i) spheres[i] = rp_sphere{{xz(rng), y(rng), xz(rng)}, size * r(rng), first_id + i};
  return spheres;
}

std::vector<rp_aabb> make_aabbs(size_t count, uint64_t seed, rp_id first_id) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> xz(-kSpread, kSpread), y(0, kTop), e(0.5f, 1.5f);
  const float size = shape_size(count);
  std::vector<rp_aabb> boxes(count);
  for (size_t i = 0; i < count; ++i) {
    const float cx = xz(rng), cy = y(rng), cz = xz(rng), hx = size * e(rng), hy = size * e(rng), hz = size * e(rng);
    boxes[i] = rp_aabb{{cx - hx, cy - hy, cz - hz}, {cx + hx, cy + hy, cz + hz}, first_id + i};
  }
  return boxes;
}

std::vector<rp_obb> make_obbs(size_t count, uint64_t seed, rp_id first_id) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> xz(-kSpread, kSpread), y(0, kTop), e(0.5f, 1.5f), q(-1, 1);
  const float size = shape_size(count);
  std::vector<rp_obb> boxes(count);
  for (size_t i = 0; i < count; ++i)
    boxes[i] = rp_obb{{xz(rng), y(rng), xz(rng)}, {size * e(rng), size * e(rng), size * e(rng)},
                      {q(rng), q(rng), q(rng), q(rng) + 1.5f}, first_id + i};
  return boxes;
}

rp_camera camera() {
  const glm::mat4 view = glm::lookAt(glm::vec3(0, 450, 650), glm::vec3(0, 0, -50), glm::vec3(0, 1, 0));
  const glm::mat4 projection = glm::perspective(glm::radians(60.0f), kWidth / kHeight, 0.5f, 5000.0f);
  rp_camera c;
  std::memcpy(c.view, glm::value_ptr(view), sizeof c.view);
  std::memcpy(c.projection, glm::value_ptr(projection), sizeof c.projection);
  c.viewport[0] = 0;
  c.viewport[1] = 0;
  c.viewport[2] = kWidth;
  c.viewport[3] = kHeight;
  c.flags = 0;
  return c;
}

const char* name(Distribution d) {
  switch (d) {
    case Distribution::uniform: return "uniform";
    case Distribution::clustered: return "clustered";
    case Distribution::scanline: return "scanline";
  }
  return "?";
}

std::vector<float> clicks(Distribution d, size_t count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<float> xy(2 * count);
  if (d == Distribution::uniform) {
    std::uniform_real_distribution<float> x(0, kWidth), y(0, kHeight);
    for (size_t i = 0; i < count; ++i) {
      xy[2 * i] = x(rng);
      xy[2 * i + 1] = y(rng);
    }
  } else if (d == Distribution::clustered) {
    // 64 blobs of 10 to 60 pixels; each click picks a blob at random.
    std::uniform_real_distribution<float> x(0, kWidth), y(0, kHeight), s(10, 60);
    std::vector<glm::vec3> blobs(64);
    for (glm::vec3& b : blobs) b = glm::vec3(x(rng), y(rng), s(rng));
    std::uniform_int_distribution<size_t> which(0, blobs.size() - 1);
    std::normal_distribution<float> g(0, 1);
    for (size_t i = 0; i < count; ++i) {
      const glm::vec3& b = blobs[which(rng)];
      xy[2 * i] = std::fmin(std::fmax(b.x + b.z * g(rng), 0.0f), kWidth);
      xy[2 * i + 1] = std::fmin(std::fmax(b.y + b.z * g(rng), 0.0f), kHeight);
    }
  } else {
    const size_t window = 1024, left = (size_t(kWidth) - window) / 2;
    for (size_t i = 0; i < count; ++i) {
      const size_t row = (i / window) % size_t(kHeight), column = i % window;
      xy[2 * i] = float(left + column) + 0.5f;
      xy[2 * i + 1] = float(row) + 0.5f;
    }
  }
  return xy;
}

}  // namespace bench
