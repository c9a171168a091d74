// Meshes as engines hold them: 16-bit indices (Irrlicht, OpenSceneGraph, glTF) taken directly, and
// RP_MESH_SHARED meshes read in the engine's memory through Embree's shared buffers, with
// interleaved vertices (Irrlicht's S3DVertex: position, normal, colour, uv). Each answers bit for bit
// what the same mesh copied with 32-bit indices answers, in scenes and prototypes, for every query.
#include "support.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

namespace {

using testing::HasSubstr;

// A bumpy grid of n x n quads, as an engine's vertex layout: stride_floats floats per vertex,
// the position first; one float of padding after the last vertex (RP_MESH_SHARED's rule).
struct EngineMesh {
  size_t stride_floats;
  std::vector<float> vertices;
  std::vector<uint32_t> indices32;
  std::vector<uint16_t> indices16;
  size_t vertex_count = 0, triangle_count = 0;

  EngineMesh(int n, size_t stride, float height) : stride_floats(stride) {
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        const float x = -5.0f + 10.0f * float(i) / float(n), z = -5.0f + 10.0f * float(j) / float(n);
        vertices.insert(vertices.end(), {x, height + 0.3f * std::sin(1.7f * x) * std::cos(1.3f * z), z});
        for (size_t extra = 3; extra < stride; ++extra) vertices.push_back(float(extra) * 7.0f);  // normal, uv...
        ++vertex_count;
      }
    vertices.push_back(0.0f);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const uint32_t a = uint32_t(j * (n + 1) + i), b = a + 1, c = a + uint32_t(n + 1), d = c + 1;
        indices32.insert(indices32.end(), {a, c, b, b, c, d});
      }
    indices16.assign(indices32.begin(), indices32.end());
    triangle_count = indices32.size() / 3;
  }
  rp_mesh copied(rp_id id) const {
    return {vertices.data(), vertex_count, 4 * stride_floats, indices32.data(), triangle_count, id, nullptr, 0};
  }
  rp_mesh narrow(rp_id id, uint32_t flags = 0) const {
    return {vertices.data(), vertex_count, 4 * stride_floats, nullptr, triangle_count, id, indices16.data(), flags};
  }
  rp_mesh shared(rp_id id) const {
    return {vertices.data(), vertex_count, 4 * stride_floats, indices32.data(), triangle_count, id, nullptr,
            RP_MESH_SHARED};
  }
};

std::vector<float> grid_clicks(int step) {
  std::vector<float> xy;
  for (int y = 0; y < 240; y += step)
    for (int x = 0; x < 320; x += step) xy.insert(xy.end(), {x + 0.5f, y + 0.5f});
  return xy;
}

const rp_camera& camera() {
  static const rp_camera c = rptest::look_at_camera({3, 9, 11}, {0, 0, 0}, 320, 240);
  return c;
}

// Every query's answers of a scene, as bytes: picks, world rays, marquee, closest points, bounds.
std::vector<unsigned char> answers(rp_scene scene, const std::vector<rp_id>& ids) {
  std::vector<unsigned char> out;
  auto append = [&out](const void* data, size_t bytes) {
    const unsigned char* p = static_cast<const unsigned char*>(data);
    out.insert(out.end(), p, p + bytes);
  };
  const std::vector<rp_hit> picks = rptest::pick_batch(scene, camera(), grid_clicks(3));
  append(picks.data(), picks.size() * sizeof(rp_hit));
  std::vector<rp_ray> rays;
  std::mt19937 random(5);
  std::uniform_real_distribution<float> spread(-6.0f, 6.0f);
  for (int i = 0; i < 2000; ++i) rays.push_back({{spread(random), 20, spread(random)}, {0.05f, -1, 0.02f}, 0, INFINITY});
  const std::vector<rp_hit> down = rptest::intersect_batch(scene, rays);
  append(down.data(), down.size() * sizeof(rp_hit));
  const float rect[4] = {40, 30, 280, 200};
  rp_id selected[64];
  size_t count = 0;
  EXPECT_EQ(rp_select_rect(scene, &camera(), rect, RP_SELECT_TOUCHING, nullptr, selected, 64, &count), RP_OK);
  append(selected, count * sizeof(rp_id));
  std::vector<float> points;
  for (int i = 0; i < 500; ++i) points.insert(points.end(), {spread(random), spread(random) * 0.3f, spread(random)});
  std::vector<rp_hit> nearest(points.size() / 3);
  EXPECT_EQ(rp_closest_points(scene, points.data(), nearest.size(), 100.0f, nearest.data(), nullptr), RP_OK)
      << rp_last_error();
  append(nearest.data(), nearest.size() * sizeof(rp_hit));
  for (rp_id id : ids) {
    float lo[3], hi[3];
    EXPECT_EQ(rp_scene_bounds(scene, id, lo, hi), RP_OK) << id;
    append(lo, sizeof lo);
    append(hi, sizeof hi);
  }
  size_t hit_count = 0;
  for (const rp_hit& h : picks) hit_count += h.id != RP_INVALID_ID;
  EXPECT_GT(hit_count, picks.size() / 4);
  return out;
}

// Two meshes (ids 1 and 2) and an instance (3) of a prototype holding a third (part 0).
std::vector<unsigned char> scene_answers(rp_context context, const EngineMesh& ground, const EngineMesh& lid,
                                         int layout /* 0 copied, 1 16-bit, 2 shared, 3 shared 16-bit */) {
  auto as = [layout](const EngineMesh& m, rp_id id) {
    return layout == 0 ? m.copied(id) : layout == 1 ? m.narrow(id) : layout == 2 ? m.shared(id) : m.narrow(id, RP_MESH_SHARED);
  };
  rptest::Scene scene(context);
  rptest::Prototype prototype(context);
  const rp_mesh a = as(ground, 1), b = as(lid, 2), c = as(lid, 0);
  EXPECT_EQ(rp_scene_add_mesh(scene, &a), RP_OK) << rp_last_error();
  EXPECT_EQ(rp_scene_add_mesh(scene, &b), RP_OK) << rp_last_error();
  EXPECT_EQ(rp_prototype_add_mesh(prototype, &c), RP_OK) << rp_last_error();
  EXPECT_EQ(rp_prototype_commit(prototype), RP_OK);
  const glm::mat4 placed = glm::scale(glm::translate(glm::mat4(1), glm::vec3(1, 2.5f, -1)), glm::vec3(0.3f, 1, 0.4f));
  EXPECT_EQ(rp_scene_add_instance(scene, prototype, &placed[0][0], 3), RP_OK) << rp_last_error();
  EXPECT_EQ(rp_scene_commit(scene), RP_OK);
  return answers(scene, {1, 2, 3});
}

}  // namespace

TEST(EngineMeshes, SixteenBitAndSharedMeshesAnswerAsCopiedOnesBitForBit) {
  rptest::Context context;
  for (size_t stride : {size_t(3), size_t(9)}) {  // packed, and Irrlicht's 36-byte S3DVertex
    const EngineMesh ground(40, stride, 0.0f), lid(12, stride, 1.5f);
    const std::vector<unsigned char> copied = scene_answers(context, ground, lid, 0);
    for (int layout = 1; layout < 4; ++layout)
      EXPECT_TRUE(scene_answers(context, ground, lid, layout) == copied) << "layout " << layout << ", stride " << stride;
  }
}

// A shared mesh costs the context its acceleration structure alone: the copy it saves is the
// vertices and indices (12 bytes a vertex, 12 a triangle); 16-bit indices are widened into a copy.
TEST(EngineMeshes, ASharedMeshHoldsNoCopyOfTheEnginesArrays) {
  rptest::Context context(1);  // one thread: Embree's allocations come out the same every time
  const EngineMesh ground(100, 9, 0.0f);
  auto usage_of = [&](const rp_mesh& mesh) {
    rptest::Scene scene(context);
    size_t before = 0, after = 0;
    EXPECT_EQ(rp_context_memory_usage(context, &before), RP_OK);
    EXPECT_EQ(rp_scene_add_mesh(scene, &mesh), RP_OK) << rp_last_error();
    EXPECT_EQ(rp_scene_commit(scene), RP_OK);
    EXPECT_EQ(rp_context_memory_usage(context, &after), RP_OK);
    return after - before;
  };
  const size_t copied = usage_of(ground.copied(1)), shared = usage_of(ground.shared(1));
  const size_t shared16 = usage_of(ground.narrow(1, RP_MESH_SHARED));
  const size_t arrays = (3 * ground.vertex_count + 1) * sizeof(float) + 3 * ground.triangle_count * sizeof(uint32_t);
  EXPECT_EQ(copied - shared, arrays);
  EXPECT_EQ(shared16 - shared, 3 * ground.triangle_count * sizeof(uint32_t));
}

// The lifetime rule, kept to the letter: once the removal is committed (and no query runs), the
// engine may free its arrays; a vertex update copies, so the engine's old array is free after it.
TEST(EngineMeshes, TheEnginesArraysAreFreeOnceTheRemovalOrUpdateIsCommitted) {
  rptest::Context context;
  rptest::Scene scene(context);
  auto engine = std::make_unique<EngineMesh>(20, 9, 0.0f);
  const rp_mesh mesh = engine->shared(1);
  ASSERT_EQ(rp_scene_add_mesh(scene, &mesh), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(rptest::intersect_one(scene, {0.1f, 10, 0.2f}, {0, -1, 0}).id, 1u);

  // Update: raised by 2, from a new array; the first one is then overwritten and freed.
  std::vector<float> raised(engine->vertices);
  for (size_t v = 0; v < engine->vertex_count; ++v) raised[v * 9 + 1] += 2.0f;
  ASSERT_EQ(rp_scene_update_mesh_vertices(scene, 1, raised.data(), engine->vertex_count, 36), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  std::fill(engine->vertices.begin(), engine->vertices.end(), NAN);
  std::fill(engine->indices32.begin(), engine->indices32.end(), 0xFFFFFFFFu);
  engine.reset();
  raised.assign(raised.size(), NAN);
  const rp_hit hit = rptest::intersect_one(scene, {0.1f, 10, 0.2f}, {0, -1, 0});
  ASSERT_EQ(hit.id, 1u);
  EXPECT_GT(hit.position[1], 1.6f);
  float lo[3], hi[3];
  ASSERT_EQ(rp_scene_bounds(scene, 1, lo, hi), RP_OK);
  EXPECT_GT(lo[1], 1.6f);

  // Removal: a second shared mesh, removed and committed, then its arrays freed.
  auto second = std::make_unique<EngineMesh>(10, 3, 5.0f);
  const rp_mesh other = second->shared(2);
  ASSERT_EQ(rp_scene_add_mesh(scene, &other), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(rptest::intersect_one(scene, {0.1f, 10, 0.2f}, {0, -1, 0}).id, 2u);
  ASSERT_EQ(rp_scene_remove(scene, 2), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  std::fill(second->vertices.begin(), second->vertices.end(), NAN);
  second.reset();
  EXPECT_EQ(rptest::intersect_one(scene, {0.1f, 10, 0.2f}, {0, -1, 0}).id, 1u);
}

TEST(EngineMeshes, BadLayoutsAreRefusedNamingTheFieldAndAddNothing) {
  rptest::Context context;
  rptest::Scene scene(context);
  const EngineMesh m(2, 3, 0.0f);
  std::vector<uint16_t> out_of_range = m.indices16;
  out_of_range[5] = 9;
  std::vector<unsigned char> unaligned_bytes(m.vertices.size() * 4 + 8);
  std::memcpy(unaligned_bytes.data() + 1, m.vertices.data(), m.vertices.size() * 4);
  const float* unaligned = reinterpret_cast<const float*>(unaligned_bytes.data() + 1);
  struct Bad {
    const char* name;
    rp_mesh mesh;
    const char* words;
  };
  const Bad cases[] = {
      {"both index arrays", {m.vertices.data(), m.vertex_count, 0, m.indices32.data(), m.triangle_count, 10,
                             m.indices16.data(), 0},
       "mesh.indices and mesh.indices16 are both set"},
      {"no index array", {m.vertices.data(), m.vertex_count, 0, nullptr, m.triangle_count, 10, nullptr, 0},
       "mesh.indices is NULL but triangle_count is 8 (and mesh.indices16 is NULL too)"},
      {"16-bit index out of range", {m.vertices.data(), m.vertex_count, 0, nullptr, m.triangle_count, 10,
                                      out_of_range.data(), 0},
       "mesh.indices16[5] (triangle 1) is 9 but vertex_count is 9"},
      {"unknown flags", {m.vertices.data(), m.vertex_count, 0, m.indices32.data(), m.triangle_count, 10, nullptr, 6},
       "mesh.flags has unknown bits 0x6"},
      {"shared and unaligned", {unaligned, m.vertex_count, 0, m.indices32.data(), m.triangle_count, 10, nullptr,
                                RP_MESH_SHARED},
       "mesh.vertices is not 4-byte aligned"},
  };
  for (const Bad& bad : cases) {
    EXPECT_EQ(rp_scene_add_mesh(scene, &bad.mesh), RP_ERROR_INVALID_ARGUMENT) << bad.name;
    EXPECT_THAT(rp_last_error(), HasSubstr(bad.words)) << bad.name;
    EXPECT_EQ(rp_scene_contains(scene, 10), 0) << bad.name;
    rptest::Prototype prototype(context);
    EXPECT_EQ(rp_prototype_add_mesh(prototype, &bad.mesh), RP_ERROR_INVALID_ARGUMENT) << bad.name;
    EXPECT_THAT(rp_last_error(), HasSubstr(bad.words)) << bad.name;
  }
  // A shared mesh with a NaN is refused at the add, as a copied one.
  std::vector<float> with_nan = m.vertices;
  with_nan[4] = NAN;
  const rp_mesh nan_mesh = {with_nan.data(), m.vertex_count, 0, m.indices32.data(), m.triangle_count, 10, nullptr,
                            RP_MESH_SHARED};
  EXPECT_EQ(rp_scene_add_mesh(scene, &nan_mesh), RP_ERROR_INVALID_ARGUMENT);
  EXPECT_THAT(rp_last_error(), HasSubstr("mesh.vertices[1][1] is nan"));
  EXPECT_EQ(rp_scene_contains(scene, 10), 0);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(rptest::intersect_one(scene, {0.1f, 10, 0.2f}, {0, -1, 0}).id, RP_INVALID_ID);
}
