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

Grid make_grid(int columns, float size, float height, uint64_t seed) {
  Grid g;
  g.vertices.reserve(size_t(columns) * columns * 3);
  const float phase = float(seed % 97);
  for (int j = 0; j < columns; ++j)
    for (int i = 0; i < columns; ++i) {
      const float x = size * (2.0f * i / (columns - 1) - 1), z = size * (2.0f * j / (columns - 1) - 1);
      const float u = x * 1000 / size, w = z * 1000 / size;  // the terrain's shape at any size
      const float y = height * (-1 + 0.6f * std::sin(u * 0.013f + phase) * std::cos(w * 0.017f) +
                                0.2f * std::sin(u * 0.07f + w * 0.05f));
      g.vertices.insert(g.vertices.end(), {x, y, z});
    }
  g.indices.reserve(size_t(columns - 1) * (columns - 1) * 6);
  for (int j = 0; j + 1 < columns; ++j)
    for (int i = 0; i + 1 < columns; ++i) {
      const uint32_t a = uint32_t(j * columns + i), b = a + 1, c = a + uint32_t(columns), d = c + 1;
      g.indices.insert(g.indices.end(), {a, c, b, b, c, d});
    }
  return g;
}

Grid make_terrain(int grid) { return make_grid(grid, 1000, 20, 0); }

size_t SceneData::primitives() const {
  size_t n =
      spheres.size() + aabbs.size() + obbs.size() + instances.transforms.size() * instances.grid.indices.size() / 3;
  for (const MeshObject& mesh : meshes) n += mesh.grid.indices.size() / 3;
  return n;
}

void add_to(const SceneData& data, rp_context context, rp_scene scene) {
  check(rp_scene_add_spheres(scene, data.spheres.data(), data.spheres.size()), "adding spheres");
  check(rp_scene_add_aabbs(scene, data.aabbs.data(), data.aabbs.size()), "adding AABBs");
  check(rp_scene_add_obbs(scene, data.obbs.data(), data.obbs.size()), "adding OBBs");
  for (const MeshObject& object : data.meshes) {
    const Grid& g = object.grid;
    const rp_mesh mesh = {g.vertices.data(), g.vertices.size() / 3, 0,
                          g.indices.data(),  g.indices.size() / 3,  object.id, nullptr, 0};
    check(rp_scene_add_mesh(scene, &mesh), "adding a mesh");
  }
  const InstancedMesh& instances = data.instances;
  if (instances.transforms.empty()) return;
  rp_prototype prototype = make_prototype(context, instances.grid);
  add_instances(scene, prototype, instances);
  rp_prototype_destroy(prototype);  // the instances keep it alive
}

rp_prototype make_prototype(rp_context context, const Grid& grid) {
  rp_prototype prototype;
  check(rp_prototype_create(context, &prototype), "creating a prototype");
  const rp_mesh mesh = {grid.vertices.data(), grid.vertices.size() / 3, 0,
                        grid.indices.data(),  grid.indices.size() / 3,  0, nullptr, 0};
  check(rp_prototype_add_mesh(prototype, &mesh), "adding the prototype's mesh");
  check(rp_prototype_commit(prototype), "committing the prototype");
  return prototype;
}

void add_instances(rp_scene scene, rp_prototype prototype, const InstancedMesh& instances) {
  for (size_t i = 0; i < instances.transforms.size(); ++i)
    check(rp_scene_add_instance(scene, prototype, glm::value_ptr(instances.transforms[i]), instances.first_id + i),
          "adding an instance");
}

std::vector<glm::mat4> random_placements(size_t count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> xz(-kSpread, kSpread), y(0, kTop), angle(0, 6.2831853f), scale(0.5f, 1.5f);
  std::vector<glm::mat4> placements(count);
  for (glm::mat4& m : placements)
    m = glm::scale(glm::rotate(glm::translate(glm::mat4(1), glm::vec3(xz(rng), y(rng), xz(rng))), angle(rng),
                               glm::normalize(glm::vec3(0.3f, 1, 0.2f))),
                   glm::vec3(scale(rng)));
  return placements;
}

std::string make_glb(const Grid& grid) {
  const size_t vertex_bytes = grid.vertices.size() * sizeof(float),
               index_bytes = grid.indices.size() * sizeof(uint32_t);
  float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < grid.vertices.size(); ++i) {
    lo[i % 3] = std::fmin(lo[i % 3], grid.vertices[i]);
    hi[i % 3] = std::fmax(hi[i % 3], grid.vertices[i]);
  }
  char json[2048];
  std::snprintf(json, sizeof json,
                "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":%zu}],"
                "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":%zu},"
                "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%zu}],"
                "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":%zu,\"type\":\"VEC3\","
                "\"min\":[%g,%g,%g],\"max\":[%g,%g,%g]},"
                "{\"bufferView\":1,\"componentType\":5125,\"count\":%zu,\"type\":\"SCALAR\"}],"
                "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1}]}],"
                "\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}],\"scene\":0}",
                vertex_bytes + index_bytes, vertex_bytes, vertex_bytes, index_bytes, grid.vertices.size() / 3, lo[0],
                lo[1], lo[2], hi[0], hi[1], hi[2], grid.indices.size());
  std::string chunk_json = json;
  while (chunk_json.size() % 4) chunk_json += ' ';
  std::string bin(vertex_bytes + index_bytes, '\0');
  std::memcpy(&bin[0], grid.vertices.data(), vertex_bytes);
  std::memcpy(&bin[vertex_bytes], grid.indices.data(), index_bytes);
  auto u32 = [](std::string& out, uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  std::string glb = "glTF";
  u32(glb, 2);
  u32(glb, uint32_t(12 + 8 + chunk_json.size() + 8 + bin.size()));
  u32(glb, uint32_t(chunk_json.size()));
  glb += "JSON";
  glb += chunk_json;
  u32(glb, uint32_t(bin.size()));
  glb.append("BIN\0", 4);
  glb += bin;
  return glb;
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
    boxes[i] = rp_obb{{xz(rng), y(rng), xz(rng)},
                      {size * e(rng), size * e(rng), size * e(rng)},
                      {q(rng), q(rng), q(rng), q(rng) + 1.5f},
                      first_id + i};
  return boxes;
}

rp_camera camera() { return camera_from(0, 450, 650); }

namespace {

rp_camera full_hd(const glm::mat4& view, const glm::mat4& projection) {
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

}  // namespace

rp_camera camera_from(float eye_x, float eye_y, float eye_z) {
  return full_hd(glm::lookAt(glm::vec3(eye_x, eye_y, eye_z), glm::vec3(0, 0, -50), glm::vec3(0, 1, 0)),
                 glm::perspective(glm::radians(60.0f), kWidth / kHeight, 0.5f, 5000.0f));
}

rp_camera camera_from_above() {
  const float half_height = 500.0f * kHeight / kWidth;
  return full_hd(glm::lookAt(glm::vec3(0, 400, 0), glm::vec3(0, 0, 0), glm::vec3(0, 0, -1)),
                 glm::ortho(-500.0f, 500.0f, -half_height, half_height, 1.0f, 1000.0f));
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
