// rp_query's layers, ignore lists and back-face culling; rp_pick_ids; rp_pick_all and
// rp_intersect_all; pick_radius. Hand-worked cases first, then each against a reference.
#include "reference.hpp"
#include "support.hpp"

#include <algorithm>
#include <map>
#include <random>
#include <set>

using namespace rptest;

namespace {

// A quad (two triangles) in the plane z = z0, counter-clockwise seen from +z unless flipped.
struct Quad {
  float vertices[12];
  uint32_t indices[6];
  Quad(float half, float z0, bool flipped = false)
      : vertices{-half, -half, z0, half, -half, z0, half, half, z0, -half, half, z0}, indices{0, 1, 2, 0, 2, 3} {
    if (flipped) std::swap(indices[1], indices[2]), std::swap(indices[4], indices[5]);
  }
  rp_mesh mesh(rp_id id) const { return rp_mesh{vertices, 4, 0, indices, 2, id, nullptr, 0}; }
};

// A closed cube mesh around center with half size h, outward faces counter-clockwise.
struct Cube {
  std::vector<float> vertices;
  std::vector<uint32_t> indices;
  Cube(glm::vec3 c, float h) {
    for (int i = 0; i < 8; ++i)
      vertices.insert(vertices.end(), {c.x + (i & 1 ? h : -h), c.y + (i & 2 ? h : -h), c.z + (i & 4 ? h : -h)});
    const uint32_t faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& f : faces) indices.insert(indices.end(), {f[0], f[1], f[2], f[0], f[2], f[3]});
  }
  rp_mesh mesh(rp_id id) const { return rp_mesh{vertices.data(), 8, 0, indices.data(), 12, id, nullptr, 0}; }
};

// Down the -z axis from z = 5: a sphere (1), an AABB (2), a cube mesh (3), an instance of a
// prototype of a sphere and a box behind it (4).
struct Column {
  Context context;
  Scene scene{context};
  Prototype prototype{context};
  Cube cube{{0, 0, -10}, 1};
  rp_camera camera = look_at_camera({0, 0, 5}, {0, 0, 0});
  Column() {
    const rp_sphere sphere = {{0, 0, 0}, 1, 1};
    const rp_aabb box = {{-1, -1, -6}, {1, 1, -4}, 2};
    EXPECT_EQ(rp_scene_add_spheres(scene, &sphere, 1), RP_OK);
    EXPECT_EQ(rp_scene_add_aabbs(scene, &box, 1), RP_OK);
    const rp_mesh mesh = cube.mesh(3);
    EXPECT_EQ(rp_scene_add_mesh(scene, &mesh), RP_OK);
    const rp_sphere part0 = {{0, 0, 0}, 1, 0};
    const rp_aabb part1 = {{-1, -1, -3}, {1, 1, -2}, 0};
    EXPECT_EQ(rp_prototype_add_spheres(prototype, &part0, 1), RP_OK);
    EXPECT_EQ(rp_prototype_add_aabbs(prototype, &part1, 1), RP_OK);
    EXPECT_EQ(rp_prototype_commit(prototype), RP_OK);
    EXPECT_EQ(rp_scene_add_instance(scene, prototype, floats(glm::translate(glm::mat4(1), {0, 0, -15})).data(), 4),
              RP_OK);
    EXPECT_EQ(rp_scene_commit(scene), RP_OK);
  }
  rp_id pick_id(const rp_query* query, float x = 400, float y = 300) const {
    return pick_one(scene, camera, x, y, query).id;
  }
};

}  // namespace

TEST(Masks, SelectLayersFromTheNextCommitOn) {
  Column c;
  rp_query query{};
  EXPECT_EQ(c.pick_id(&query), 1u);
  for (rp_id id = 1; id <= 4; ++id) EXPECT_EQ(rp_scene_set_mask(c.scene, id, 1u << id), RP_OK);
  query.mask = 1u << 3;
  EXPECT_EQ(c.pick_id(&query), 1u) << "masks take effect at the next commit";
  ASSERT_EQ(rp_scene_commit(c.scene), RP_OK);
  const float expected[5] = {0, 3.9f, 8.9f, 13.9f, 18.9f};
  for (rp_id id = 1; id <= 4; ++id) {
    query.mask = 1u << id;
    const rp_hit hit = pick_one(c.scene, c.camera, 400, 300, &query);
    EXPECT_EQ(hit.id, id);
    EXPECT_NEAR(hit.distance, expected[id], 1e-4);
  }
  query.mask = (1u << 3) | (1u << 4);
  EXPECT_EQ(c.pick_id(&query), 3u);
  query.mask = 1u;  // no object in layer 0
  EXPECT_EQ(c.pick_id(&query), RP_INVALID_ID);
  query.mask = 0;  // every object, whatever its mask
  EXPECT_EQ(c.pick_id(&query), 1u);
  ASSERT_EQ(rp_scene_set_mask(c.scene, 1, 0), RP_OK);
  ASSERT_EQ(rp_scene_commit(c.scene), RP_OK);
  EXPECT_EQ(c.pick_id(&query), 1u) << "a mask-0 object is still hit by a query of mask 0";
  query.mask = 0xFFFFFFFFu;
  EXPECT_EQ(c.pick_id(&query), 2u);
  // The same through world rays and a large (sorted, packet-traced) batch.
  EXPECT_EQ(intersect_one(c.scene, {0, 0, 5}, {0, 0, -1}, 0, INFINITY, &query).id, 2u);
  std::vector<float> clicks;
  for (int i = 0; i < 1000; ++i) clicks.insert(clicks.end(), {400.0f + (i % 10) * 0.1f, 300.0f});
  for (const rp_hit& hit : pick_batch(c.scene, c.camera, clicks, &query)) EXPECT_EQ(hit.id, 2u);
  EXPECT_EQ(rp_scene_set_mask(c.scene, 99, 1), RP_ERROR_INVALID_OPERATION);
  EXPECT_NE(std::string(rp_last_error()).find("id 99 (0x63) is not in this scene"), std::string::npos)
      << rp_last_error();
  EXPECT_EQ(rp_scene_set_mask(nullptr, 1, 1), RP_ERROR_INVALID_ARGUMENT);
}

TEST(IgnoreLists, SkipTheObjectsListed) {
  Column c;
  rp_query query{};
  const rp_id first[] = {1};
  query.ignore = first;
  query.ignore_count = 1;
  EXPECT_EQ(c.pick_id(&query), 2u);
  const rp_id many[] = {2, 1, 3, 1};  // repeats are fine
  query.ignore = many;
  query.ignore_count = 4;
  EXPECT_EQ(c.pick_id(&query), 4u);
  // 1,000 ids, mostly not in the scene, RP_INVALID_ID among them.
  std::vector<rp_id> long_list;
  for (rp_id id = 1000; id < 1998; ++id) long_list.push_back(id);
  long_list.push_back(RP_INVALID_ID);
  long_list.push_back(4);
  query.ignore = long_list.data();
  query.ignore_count = long_list.size();
  EXPECT_EQ(c.pick_id(&query), 1u);
  long_list.insert(long_list.begin(), {1, 2, 3});
  query.ignore = long_list.data();
  query.ignore_count = long_list.size();
  EXPECT_EQ(c.pick_id(&query), RP_INVALID_ID);
  query.ignore_count = 2;  // {1, 2}
  EXPECT_EQ(intersect_one(c.scene, {0, 0, 5}, {0, 0, -1}, 0, INFINITY, &query).id, 3u);
  // Ignore and mask together.
  ASSERT_EQ(rp_scene_set_mask(c.scene, 3, 2), RP_OK);
  ASSERT_EQ(rp_scene_commit(c.scene), RP_OK);
  query.mask = 1;
  EXPECT_EQ(c.pick_id(&query), 4u);
}

TEST(CullBackFaces, TrianglesByWindingAndShapesFromInside) {
  Context context;
  Scene scene(context);
  const Quad front(1, 0), back(1, -5, true);
  const rp_mesh a = front.mesh(10), b = back.mesh(11);
  ASSERT_EQ(rp_scene_add_mesh(scene, &a), RP_OK);
  ASSERT_EQ(rp_scene_add_mesh(scene, &b), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_camera camera = look_at_camera({0, 0, 5}, {0, 0, 0});
  rp_query cull{};
  cull.flags = RP_QUERY_CULL_BACK_FACES;
  rp_hit hit = pick_one(scene, camera, 400, 300, &cull);
  EXPECT_EQ(hit.id, 10u);
  EXPECT_FLOAT_EQ(hit.normal[2], 1.0f);
  rp_query skip_front = cull;
  const rp_id ten = 10;
  skip_front.ignore = &ten;
  skip_front.ignore_count = 1;
  EXPECT_EQ(pick_one(scene, camera, 400, 300, &skip_front).id, RP_INVALID_ID) << "quad 11 is seen from behind";
  skip_front.flags = 0;
  EXPECT_EQ(pick_one(scene, camera, 400, 300, &skip_front).id, 11u);
  // From behind, the other way round.
  const rp_camera behind = look_at_camera({0, 0, -10}, {0, 0, 0});
  EXPECT_EQ(pick_one(scene, behind, 400, 300, &cull).id, 11u);
  EXPECT_EQ(pick_one(scene, behind, 400, 300, nullptr).id, 11u);
  const rp_id eleven = 11;
  rp_query cull_skip = cull;
  cull_skip.ignore = &eleven;
  cull_skip.ignore_count = 1;
  EXPECT_EQ(pick_one(scene, behind, 400, 300, &cull_skip).id, RP_INVALID_ID);
}

TEST(CullBackFaces, MirroredInstancesKeepTheirFrontFaces) {
  Context context;
  Scene scene(context);
  Prototype prototype(context);
  const Quad quad(1, 0);  // front faces +z in local space
  const rp_mesh mesh = quad.mesh(0);
  ASSERT_EQ(rp_prototype_add_mesh(prototype, &mesh), RP_OK);
  ASSERT_EQ(rp_prototype_commit(prototype), RP_OK);
  const glm::mat4 at = glm::translate(glm::mat4(1), {0, 0, -5});
  const glm::mat4 mirrored = glm::scale(at, {-1, 1, 1});  // determinant -1
  const glm::mat4 turned = glm::rotate(glm::translate(glm::mat4(1), {5, 0, -5}), glm::radians(180.0f), {0, 1, 0});
  ASSERT_EQ(rp_scene_add_instance(scene, prototype, floats(mirrored).data(), 1), RP_OK);
  ASSERT_EQ(rp_scene_add_instance(scene, prototype, floats(turned).data(), 2), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  rp_query cull{};
  cull.flags = RP_QUERY_CULL_BACK_FACES;
  // The mirror flips the winding seen in world space, and with it which side is front (glTF's
  // rule): its front still faces +z, toward the camera.
  EXPECT_EQ(intersect_one(scene, {0, 0, 5}, {0, 0, -1}, 0, INFINITY, &cull).id, 1u);
  // Turned half round, its back faces the camera.
  EXPECT_EQ(intersect_one(scene, {5, 0, 5}, {0, 0, -1}, 0, INFINITY, &cull).id, RP_INVALID_ID);
  EXPECT_EQ(intersect_one(scene, {5, 0, 5}, {0, 0, -1}, 0, INFINITY, nullptr).id, 2u);
  EXPECT_EQ(intersect_one(scene, {5, 0, -10}, {0, 0, 1}, 0, INFINITY, &cull).id, 2u);
}

TEST(CullBackFaces, NoShapeIsHitFromInside) {
  Context context;
  Scene scene(context);
  const rp_sphere spheres[] = {{{0, 0, 0}, 10, 1}, {{0, 0, -30}, 1, 2}};
  const rp_aabb box = {{-20, -20, -20}, {20, 20, 20}, 3};
  const rp_obb obb = {{0, 0, 0}, {25, 25, 25}, {0, 0, 0.3826834f, 0.9238795f}, 4};
  ASSERT_EQ(rp_scene_add_spheres(scene, spheres, 2), RP_OK);
  ASSERT_EQ(rp_scene_add_aabbs(scene, &box, 1), RP_OK);
  ASSERT_EQ(rp_scene_add_obbs(scene, &obb, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  rp_query cull{};
  cull.flags = RP_QUERY_CULL_BACK_FACES;
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}, 0, INFINITY, nullptr).id, 1u);
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}, 0, INFINITY, &cull).id, 2u);
  EXPECT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, 1}, 0, INFINITY, &cull).id, RP_INVALID_ID);
  // From outside everything, the big sphere's near side is a front face.
  EXPECT_EQ(intersect_one(scene, {0, 0, 100}, {0, 0, -1}, 0, INFINITY, &cull).id, 4u);
}

TEST(PickIds, AreTheIdsRpPickGives) {
  std::mt19937_64 rng(1301);
  Context context;
  Scene scene(context);
  random_scenery(rng, scene);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  for (int kind = 0; kind < kCameraKinds; ++kind) {
    const CameraCase camera = random_camera(rng, kind);
    const float* vp = camera.camera.viewport;
    std::vector<float> xy;
    for (int i = 0; i < 3000; ++i) xy.insert(xy.end(), {vp[0] + unit(rng) * vp[2], vp[1] + unit(rng) * vp[3]});
    xy.insert(xy.end(), {NAN, 3});
    const rp_id ignored[] = {3, 50, 90};
    for (int variant = 0; variant < 3; ++variant) {
      rp_query query{};
      if (variant == 1) query.ignore = ignored, query.ignore_count = 3, query.flags = RP_QUERY_CULL_BACK_FACES;
      if (variant == 2) query.pick_radius = 3;
      const size_t n = xy.size() / 2;
      for (size_t count : {n, size_t(100)}) {  // sorted path and one-by-one path
        std::vector<rp_hit> hits(count);
        std::vector<rp_id> ids(count, 12345);
        ASSERT_EQ(rp_pick(scene, &camera.camera, xy.data() + 2 * (n - count), count, hits.data(), &query), RP_OK);
        ASSERT_EQ(rp_pick_ids(scene, &camera.camera, xy.data() + 2 * (n - count), count, ids.data(), &query), RP_OK);
        for (size_t i = 0; i < count; ++i) ASSERT_EQ(ids[i], hits[i].id) << camera.name << " click " << i;
      }
    }
  }
}

namespace {

void expect_column(const rp_hit* hits, size_t max_hits, const std::vector<rp_id>& ids,
                   const std::vector<float>& distances, const std::vector<uint32_t>& parts) {
  for (size_t j = 0; j < max_hits; ++j) {
    if (j < ids.size()) {
      EXPECT_EQ(hits[j].id, ids[j]) << "slot " << j;
      EXPECT_NEAR(hits[j].distance, distances[j], 1e-4) << "slot " << j;
      EXPECT_EQ(hits[j].part, parts[j]) << "slot " << j;
      EXPECT_EQ(hits[j].flags, 0u);
    } else {
      EXPECT_EQ(hits[j].id, RP_INVALID_ID) << "slot " << j;
      EXPECT_EQ(hits[j].distance, INFINITY);
    }
  }
}

}  // namespace

TEST(PickAll, EveryObjectOnceNearestFirst) {
  Column c;
  const float xy[2] = {400, 300};
  std::vector<rp_hit> hits(10);
  ASSERT_EQ(rp_pick_all(c.scene, &c.camera, xy, 1, 10, hits.data(), nullptr), RP_OK) << rp_last_error();
  // The cube's front and back faces are one entry, as are the instance's sphere and box.
  expect_column(hits.data(), 10, {1, 2, 3, 4}, {3.9f, 8.9f, 13.9f, 18.9f}, {0, 0, 0, 0});
  const rp_hit exact = pick_one(c.scene, c.camera, 400, 300);
  EXPECT_TRUE(same_hit_bits(hits[0], exact)) << "the first entry is rp_pick's hit";
  ASSERT_EQ(rp_pick_all(c.scene, &c.camera, xy, 1, 2, hits.data(), nullptr), RP_OK);
  expect_column(hits.data(), 2, {1, 2}, {3.9f, 8.9f}, {0, 0});
  // World rays, with an ignore list and a distance limit.
  const rp_id ignored = 2;
  rp_query query{};
  query.ignore = &ignored;
  query.ignore_count = 1;
  query.max_distance = 20;
  const rp_ray ray = {{0, 0, 5}, {0, 0, -2}, 0, INFINITY};
  ASSERT_EQ(rp_intersect_all(c.scene, &ray, 1, 4, hits.data(), &query), RP_OK);
  expect_column(hits.data(), 4, {1, 3, 4}, {4, 14, 19}, {0, 0, 0});
  query.max_distance = 18.5f;  // the instance begins at 19
  ASSERT_EQ(rp_intersect_all(c.scene, &ray, 1, 4, hits.data(), &query), RP_OK);
  expect_column(hits.data(), 4, {1, 3}, {4, 14}, {0, 0});
  // Starting inside the sphere: its far side, unless back faces are culled.
  const rp_ray inside = {{0, 0, 0.5f}, {0, 0, -1}, 0, INFINITY};
  ASSERT_EQ(rp_intersect_all(c.scene, &inside, 1, 2, hits.data(), nullptr), RP_OK);
  expect_column(hits.data(), 2, {1, 2}, {1.5f, 4.5f}, {0, 0});
  query = rp_query{};
  query.flags = RP_QUERY_CULL_BACK_FACES;
  ASSERT_EQ(rp_intersect_all(c.scene, &inside, 1, 2, hits.data(), &query), RP_OK);
  expect_column(hits.data(), 2, {2, 3}, {4.5f, 9.5f}, {0, 0});
  // An invalid ray's slots are all flagged misses.
  const rp_ray bad = {{NAN, 0, 0}, {0, 0, -1}, 0, INFINITY};
  ASSERT_EQ(rp_intersect_all(c.scene, &bad, 1, 3, hits.data(), nullptr), RP_OK);
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(hits[j].id, RP_INVALID_ID);
    EXPECT_EQ(hits[j].flags, RP_HIT_INVALID_INPUT);
  }
}

// Against the double reference: every object raypick lists is hit there at that distance, in
// order, and no object the reference hits definitely nearer than the last one listed is left out.
TEST(PickAll, AgreesWithTheDoubleReference) {
  std::mt19937_64 rng(1302);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  size_t rays = 0, listed = 0, compared = 0;
  for (int s = 0; s < 3; ++s) {
    Context context;
    Scene scene(context);
    const Scenery scenery = random_scenery(rng, scene);
    const Reference reference(scenery);
    for (int kind = 0; kind < kCameraKinds; ++kind) {
      const CameraCase camera = random_camera(rng, kind);
      const float* vp = camera.camera.viewport;
      const size_t n = 300, k = 4;
      std::vector<float> xy;
      for (size_t i = 0; i < n; ++i) xy.insert(xy.end(), {vp[0] + unit(rng) * vp[2], vp[1] + unit(rng) * vp[3]});
      std::vector<rp_hit> hits(n * k);
      ASSERT_EQ(rp_pick_all(scene, &camera.camera, xy.data(), n, k, hits.data(), nullptr), RP_OK);
      for (size_t i = 0; i < n; ++i) {
        ++rays;
        dvec3 o, d;
        double tmax;
        reference_camera_ray(camera, xy[2 * i], xy[2 * i + 1], o, d, tmax);
        const std::vector<Candidate> candidates = reference.trace(o, d, 0, tmax);
        std::map<rp_id, const Candidate*> nearest;  // per object, its nearest candidate
        std::map<rp_id, bool> ambiguous;
        for (const Candidate& cand : candidates) {
          ambiguous[cand.id] = ambiguous[cand.id] || cand.ambiguous;
          if (!nearest.count(cand.id) || cand.t < nearest[cand.id]->t) nearest[cand.id] = &cand;
        }
        const rp_hit* row = &hits[i * k];
        auto tolerance = [&](double t) { return 1e-4 * (t + 1.0 + glm::length(o) * 1e-1); };
        size_t used = 0;
        for (; used < k && row[used].id != RP_INVALID_ID; ++used) {
          ++listed;
          ASSERT_TRUE(nearest.count(row[used].id)) << camera.name << ": id " << row[used].id << " is not on the ray";
          if (!ambiguous[row[used].id]) {
            EXPECT_NEAR(row[used].distance, nearest[row[used].id]->t, tolerance(nearest[row[used].id]->t))
                << camera.name;
          }
          if (used > 0) {
            EXPECT_LE(row[used - 1].distance, row[used].distance);
          }
          for (size_t j = 0; j < used; ++j) EXPECT_NE(row[j].id, row[used].id) << "an object listed twice";
        }
        for (size_t j = used; j < k; ++j) EXPECT_EQ(row[j].id, RP_INVALID_ID);
        const double last = used == k ? row[k - 1].distance : INFINITY;
        for (const auto& [id, cand] : nearest) {
          if (ambiguous[id] || cand->t >= last - tolerance(cand->t)) continue;
          ++compared;
          bool found = false;
          for (size_t j = 0; j < used; ++j) found |= row[j].id == id;
          EXPECT_TRUE(found) << camera.name << ": id " << id << " at " << cand->t << " is left out";
        }
      }
    }
  }
  std::printf("[ pick_all ] %zu rays, %zu entries listed, %zu definite reference objects all found\n", rays, listed,
              compared);
}

namespace {

// The answer pick_radius must give, from rp_pick at every sample position (the grid the header
// describes, in its order of distance): the nearest ring with a hit, then distance, then id.
rp_hit brute_force_near(rp_scene scene, const rp_camera& camera, float x, float y, float radius,
                        const rp_query& exact) {
  std::vector<float> xy;
  std::vector<int> ring;
  const int reach = static_cast<int>(std::floor(radius / 0.5f));
  const double limit = double(radius) / 0.5;
  for (int j = -reach; j <= reach; ++j)
    for (int i = -reach; i <= reach; ++i) {
      const int r = i * i + j * j;
      if (r == 0 || r > limit * limit) continue;
      xy.insert(xy.end(), {x + i * 0.5f, y + j * 0.5f});
      ring.push_back(r);
    }
  const std::vector<rp_hit> hits = pick_batch(scene, camera, xy, &exact);
  const rp_hit* best = nullptr;
  int best_ring = 0;
  for (size_t s = 0; s < hits.size(); ++s) {
    const rp_hit& h = hits[s];
    if (h.id == RP_INVALID_ID) continue;
    if (!best || ring[s] < best_ring ||
        (ring[s] == best_ring && (h.distance < best->distance || (h.distance == best->distance && h.id < best->id)))) {
      best = &h;
      best_ring = ring[s];
    }
  }
  rp_hit out;
  if (!best) {
    out = rp_hit{};
    out.id = RP_INVALID_ID;
    out.distance = INFINITY;
    return out;
  }
  out = *best;
  out.flags |= RP_HIT_NEAR;
  return out;
}

}  // namespace

TEST(PickRadius, FindsSmallThingsNearTheClick) {
  Context context;
  Scene scene(context);
  // 519.6 px per unit at distance 1 (60 degrees over 600 px): at distance 5, 0.02889 units = 3 px.
  const rp_sphere spheres[] = {{{0.02889f * 2, 0, 0}, 0.01f, 7}, {{-0.5f, 0, 0}, 0.2f, 8}};
  ASSERT_EQ(rp_scene_add_spheres(scene, spheres, 2), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_camera camera = look_at_camera({0, 0, 5}, {0, 0, 0});
  rp_query query{};
  EXPECT_EQ(pick_one(scene, camera, 400, 300, &query).id, RP_INVALID_ID);
  query.pick_radius = 5;
  const rp_hit hit = pick_one(scene, camera, 400, 300, &query);
  EXPECT_EQ(hit.id, 7u);
  EXPECT_EQ(hit.flags, RP_HIT_NEAR);
  EXPECT_NEAR(hit.distance, 4.9f, 0.02f);
  // The sphere's image spans 5 to 7 px right of the click: the first sample on it is at 5 px.
  rp_hit at5 = pick_one(scene, camera, 405, 300);
  at5.flags = RP_HIT_NEAR;
  EXPECT_TRUE(same_hit_bits(hit, at5)) << "its fields are the hit of the sample ray";
  query.pick_radius = 4.5f;
  EXPECT_EQ(pick_one(scene, camera, 400, 300, &query).id, RP_INVALID_ID);
  // An exact hit wins over a nearer-on-screen near one.
  query.pick_radius = 64;
  const rp_hit direct = pick_one(scene, camera, 400 - 0.5f * 103.92f, 300, &query);
  EXPECT_EQ(direct.id, 8u);
  EXPECT_EQ(direct.flags, 0u);
  // Ignored objects are not found near either.
  const rp_id seven = 7;
  query.pick_radius = 5;
  query.ignore = &seven;
  query.ignore_count = 1;
  EXPECT_EQ(pick_one(scene, camera, 400, 300, &query).id, RP_INVALID_ID);
  rp_id id = 0;
  const float xy[2] = {400, 300};
  query.ignore_count = 0;
  ASSERT_EQ(rp_pick_ids(scene, &camera, xy, 1, &id, &query), RP_OK);
  EXPECT_EQ(id, 7u);
}

TEST(PickRadius, TiesGoToTheNearerDistance) {
  Context context;
  Scene scene(context);
  // Orthographic: the same screen distance at any depth. Two spheres 0.25 px from the 2.5 px ring
  // on either side of the click, one nearer the camera.
  const float unit_px = 600.0f / 20.0f;  // 30 px per unit over a 20-unit-high view
  const float r = 10.0f / unit_px, edge = 2.25f / unit_px;
  const rp_sphere spheres[] = {{{edge + r, 0, -10}, r, 3}, {{-(edge + r), 0, -2}, r, 9}};
  ASSERT_EQ(rp_scene_add_spheres(scene, spheres, 2), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_camera camera = make_camera(glm::lookAt(glm::vec3(0, 0, 5), glm::vec3(0), glm::vec3(0, 1, 0)),
                                       glm::ortho(-13.3333f, 13.3333f, -10.0f, 10.0f, 0.1f, 100.0f), 800, 600);
  rp_query query{};
  query.pick_radius = 3;
  const rp_hit hit = pick_one(scene, camera, 400, 300, &query);
  EXPECT_EQ(hit.id, 9u) << "both at 2.5 px; 9 is nearer";
  EXPECT_EQ(hit.flags, RP_HIT_NEAR);
}

TEST(PickRadius, AgreesWithRpPickAtEverySample) {
  std::mt19937_64 rng(1303);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  Context context;
  Scene scene(context);
  random_scenery(rng, scene);
  size_t near = 0, clicks = 0;
  for (int kind = 0; kind < kCameraKinds; ++kind) {
    const CameraCase camera = random_camera(rng, kind);
    const float* vp = camera.camera.viewport;
    std::vector<float> xy;
    for (int i = 0; i < 400; ++i) xy.insert(xy.end(), {vp[0] + unit(rng) * vp[2], vp[1] + unit(rng) * vp[3]});
    rp_query query{};
    query.pick_radius = 2 + 6 * unit(rng);
    if (kind % 2) query.mask = 0x5, query.flags = RP_QUERY_CULL_BACK_FACES;
    rp_query exact = query;
    exact.pick_radius = 0;
    const std::vector<rp_hit> hits = pick_batch(scene, camera.camera, xy, &query);
    for (size_t i = 0; i < hits.size(); ++i) {
      ++clicks;
      const rp_hit plain = pick_one(scene, camera.camera, xy[2 * i], xy[2 * i + 1], &exact);
      const rp_hit expected = plain.id != RP_INVALID_ID ? plain
                                                        : brute_force_near(scene, camera.camera, xy[2 * i],
                                                                           xy[2 * i + 1], query.pick_radius, exact);
      near += expected.flags == RP_HIT_NEAR;
      ASSERT_TRUE(same_hit_bits(hits[i], expected))
          << camera.name << " click " << i << ": id " << hits[i].id << " vs " << expected.id;
    }
  }
  EXPECT_GT(near, 50u);
  std::printf("[ pick_radius ] %zu clicks, %zu found near, all bit-identical to the brute force\n", clicks, near);
}

TEST(NewQueries, GiveTheSameBitsOnAnyThreadCount) {
  std::mt19937_64 seed_rng(1304);
  const uint64_t seed = seed_rng();
  std::vector<std::vector<rp_hit>> runs;
  std::vector<std::vector<rp_id>> id_runs;
  for (uint32_t threads : {1u, 2u, 0u}) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    Context context(threads);
    Scene scene(context);
    random_scenery(rng, scene);
    const CameraCase camera = random_camera(rng, 0);
    const float* vp = camera.camera.viewport;
    std::vector<float> xy;
    for (int i = 0; i < 5000; ++i) xy.insert(xy.end(), {vp[0] + unit(rng) * vp[2], vp[1] + unit(rng) * vp[3]});
    rp_query query{};
    query.pick_radius = 4;
    query.mask = 0x7;
    std::vector<rp_hit> out = pick_batch(scene, camera.camera, xy, &query);
    std::vector<rp_hit> all(3 * 5000);
    EXPECT_EQ(rp_pick_all(scene, &camera.camera, xy.data(), 5000, 3, all.data(), &query), RP_OK);
    out.insert(out.end(), all.begin(), all.end());
    runs.push_back(out);
    std::vector<rp_id> ids(64);
    size_t count = 0;
    for (rp_select_mode mode : {RP_SELECT_TOUCHING, RP_SELECT_ENCLOSED, RP_SELECT_VISIBLE}) {
      const float rect[4] = {vp[0] + 0.2f * vp[2], vp[1] + 0.7f * vp[3], vp[0] + 0.6f * vp[2], vp[1] + 0.3f * vp[3]};
      EXPECT_EQ(rp_select_rect(scene, &camera.camera, rect, mode, &query, ids.data(), ids.size(), &count), RP_OK);
      ids.resize(std::min(count, ids.size()));
      id_runs.push_back(ids);
      ids.assign(64, 0);
    }
  }
  for (size_t r = 1; r < runs.size(); ++r) {
    ASSERT_EQ(runs[r].size(), runs[0].size());
    for (size_t i = 0; i < runs[0].size(); ++i) ASSERT_TRUE(same_hit_bits(runs[r][i], runs[0][i])) << "query " << i;
  }
  for (size_t r = 3; r < id_runs.size(); ++r) EXPECT_EQ(id_runs[r], id_runs[r % 3]);
}

// Masks and an ignore list against the reference over the scenery without the objects they leave
// out: the same judge as the differential test.
TEST(MasksAndIgnoreLists, AgreeWithTheReferenceOverWhatTheyLeave) {
  std::mt19937_64 rng(1305);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  Context context;
  Scene scene(context);
  const Scenery scenery = random_scenery(rng, scene);
  std::vector<rp_id> ignore;
  auto layer_of = [](rp_id id) { return 1u << (id % 3); };
  for (rp_id id = 1; id <= 123; ++id) {
    ASSERT_EQ(rp_scene_set_mask(scene, id, layer_of(id)), RP_OK);
    if (unit(rng) < 0.15f) ignore.push_back(id);
  }
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const uint32_t mask = 0x3;  // layers of id % 3 == 0 or 1
  auto kept = [&](rp_id id) {
    return (layer_of(id) & mask) != 0 && std::find(ignore.begin(), ignore.end(), id) == ignore.end();
  };
  Scenery left = scenery;
  auto prune = [&](auto& objects) {
    objects.erase(std::remove_if(objects.begin(), objects.end(), [&](const auto& o) { return !kept(o.id); }),
                  objects.end());
  };
  prune(left.spheres);
  prune(left.aabbs);
  left.obbs.clear();
  left.obb_axes.clear();
  for (size_t i = 0; i < scenery.obbs.size(); ++i)
    if (kept(scenery.obbs[i].id)) left.obbs.push_back(scenery.obbs[i]), left.obb_axes.push_back(scenery.obb_axes[i]);
  prune(left.meshes);
  const Reference reference(left);
  rp_query query{};
  query.mask = mask;
  query.ignore = ignore.data();
  query.ignore_count = ignore.size();
  Tally tally;
  for (int kind = 0; kind < kCameraKinds; ++kind) {
    const CameraCase camera = random_camera(rng, kind);
    const float* vp = camera.camera.viewport;
    std::vector<float> xy;
    for (int i = 0; i < 2000; ++i) xy.insert(xy.end(), {vp[0] + unit(rng) * vp[2], vp[1] + unit(rng) * vp[3]});
    const std::vector<rp_hit> hits = pick_batch(scene, camera.camera, xy, &query);
    for (size_t i = 0; i < hits.size(); ++i) {
      dvec3 o, d;
      double tmax;
      reference_camera_ray(camera, xy[2 * i], xy[2 * i + 1], o, d, tmax);
      judge(reference.trace(o, d, 0, tmax), hits[i], o, d, tally, camera.name);
    }
  }
  report("masks and ignore list", tally);
  EXPECT_EQ(tally.failed, 0u);
  EXPECT_GT(tally.hits, 3000u);
}

// Coincident triangles: at exactly the same distance, every query reports the same hit. Within
// one object the smaller primitive wins; between objects the smaller id (then part, then
// primitive), as rp_pick_all orders them. One ray, a sorted batch of packets, masked and
// click-through, on the world geometry and under an instance.
TEST(Queries, TiesAtExactlyTheSameDistanceGoToTheSmallerIdThenPrimitive) {
  Context context;
  Scene scene(context);
  Prototype prototype(context);
  std::vector<float> v;
  std::vector<uint32_t> t;
  for (uint32_t i = 0; i < 5; ++i) {  // five copies of one triangle around the z axis, at z = -5
    v.insert(v.end(), {-1, -1, -5, 1, -1, -5, 0, 1, -5});
    t.insert(t.end(), {3 * i, 3 * i + 1, 3 * i + 2});
  }
  for (rp_id id : {9, 4}) {  // two objects, the larger id added first
    const rp_mesh mesh = {v.data(), 15, 0, t.data(), 5, id, nullptr, 0};
    ASSERT_EQ(rp_scene_add_mesh(scene, &mesh), RP_OK);
  }
  const rp_mesh part = {v.data(), 15, 0, t.data(), 5, 70, nullptr, 0};
  ASSERT_EQ(rp_prototype_add_mesh(prototype, &part), RP_OK);
  ASSERT_EQ(rp_prototype_commit(prototype), RP_OK);
  const float beside[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 10, 0, 0, 1};
  ASSERT_EQ(rp_scene_add_instance(scene, prototype, beside, 30), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  rp_query masked = {};
  masked.mask = 0xFFFFFFFFu;  // a filtering query traces with the context filter
  for (const rp_query* query : {static_cast<const rp_query*>(nullptr), static_cast<const rp_query*>(&masked)})
    for (float x : {0.0f, 10.0f}) {
      SCOPED_TRACE(std::string(x == 0 ? "world" : "instance") + (query ? ", masked" : ""));
      const rp_id want = x == 0 ? 4 : 30;
      const rp_ray ray = {{x, 0, 0}, {0, 0, -1}, 0, INFINITY};
      std::vector<rp_ray> rays(5000, ray);
      for (size_t i = 0; i < rays.size(); ++i) rays[i].origin[1] = -0.5f + float(i % 100) * 0.01f;
      std::vector<rp_hit> hits(rays.size());
      for (size_t n : {size_t(1), rays.size()}) {  // one ray on the calling thread, and sorted packets
        ASSERT_EQ(rp_intersect(scene, rays.data(), n, hits.data(), query), RP_OK);
        for (size_t i = 0; i < n; ++i) {
          ASSERT_EQ(hits[i].id, want) << "ray " << i;
          ASSERT_EQ(hits[i].primitive, 0u) << "ray " << i;
        }
      }
      std::vector<rp_hit> all(4);
      ASSERT_EQ(rp_intersect_all(scene, &ray, 1, 4, all.data(), query), RP_OK);
      EXPECT_EQ(all[0].id, want);
      EXPECT_EQ(all[0].primitive, 0u);
      if (x == 0) {
        EXPECT_EQ(all[1].id, 9u);
        EXPECT_EQ(all[1].primitive, 0u);
      }
      ASSERT_EQ(rp_intersect(scene, &ray, 1, hits.data(), query), RP_OK);
      EXPECT_TRUE(same_hit_bits(all[0], hits[0])) << "rp_intersect_all's first entry is rp_intersect's hit";
    }
}

// Coincident shapes: Embree keeps whichever hit it meets last, and may skip a node that starts
// exactly where the hit kept so far lies, so which of two shapes at exactly the same distance a
// pick reports may depend on its batch. Every path reports one of the coincident objects, and
// rp_pick_all both at one distance, the smaller id first; RP_SELECT_VISIBLE holds at least one of
// each coincident group and nothing else.
TEST(Queries, CoincidentShapesReportOneOfThemOnEveryPath) {
  Context context;
  Scene scene(context);
  Prototype prototype(context);
  for (rp_id id : {9, 4}) {  // the larger id added first
    const rp_sphere sphere = {{0, 0, -5}, 1, id};
    ASSERT_EQ(rp_scene_add_spheres(scene, &sphere, 1), RP_OK);
  }
  for (rp_id id : {3, 8}) {  // the smaller id added first
    const rp_aabb box = {{2, -1, -6}, {4, 1, -4}, id};
    ASSERT_EQ(rp_scene_add_aabbs(scene, &box, 1), RP_OK);
  }
  commit_sphere_prototype(prototype);
  const float left[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -3, 0, -5, 1};
  for (rp_id id : {30, 20}) ASSERT_EQ(rp_scene_add_instance(scene, prototype, left, id), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const std::map<rp_id, rp_id> group_of = {{4, 4}, {9, 4}, {3, 3}, {8, 3}, {20, 20}, {30, 20}};

  const uint32_t width = 160, height = 120;
  const rp_camera camera = look_at_camera({0, 0, 5}, {0, 0, -5}, float(width), float(height));
  std::vector<float> xy;
  for (uint32_t y = 0; y < height; ++y)
    for (uint32_t x = 0; x < width; ++x) xy.insert(xy.end(), {float(x) + 0.5f, float(y) + 0.5f});
  const size_t count = xy.size() / 2;
  rp_query masked = {};
  masked.mask = 0xFFFFFFFFu;  // a filtering query takes the shapes' checked loop
  for (const rp_query* query : {static_cast<const rp_query*>(nullptr), static_cast<const rp_query*>(&masked)}) {
    SCOPED_TRACE(query ? "masked" : "plain");
    std::vector<rp_hit> batch(count), grid(count), all(2 * count);
    ASSERT_EQ(rp_pick(scene, &camera, xy.data(), count, batch.data(), query), RP_OK);
    ASSERT_EQ(rp_pick_grid(scene, &camera, 0, 0, width, height, grid.data(), query), RP_OK);
    ASSERT_EQ(rp_pick_all(scene, &camera, xy.data(), count, 2, all.data(), query), RP_OK);
    std::set<rp_id> groups_hit;
    for (size_t i = 0; i < count; ++i) {
      const rp_hit* both = &all[2 * i];
      if (both[0].id == RP_INVALID_ID) {
        ASSERT_EQ(batch[i].id, RP_INVALID_ID) << "pixel " << i;
        ASSERT_EQ(grid[i].id, RP_INVALID_ID) << "pixel " << i;
        continue;
      }
      ASSERT_TRUE(group_of.count(both[0].id)) << "pixel " << i;
      const rp_id group = group_of.at(both[0].id);
      groups_hit.insert(group);
      EXPECT_EQ(both[0].id, group) << "pixel " << i << ": the smaller id first";
      EXPECT_EQ(group_of.at(both[1].id), group) << "pixel " << i;
      EXPECT_EQ(both[1].distance, both[0].distance) << "pixel " << i;
      for (const rp_hit& hit : {batch[i], grid[i]}) {
        ASSERT_TRUE(group_of.count(hit.id)) << "pixel " << i;
        EXPECT_EQ(group_of.at(hit.id), group) << "pixel " << i;
        EXPECT_EQ(hit.distance, both[0].distance) << "pixel " << i;
      }
    }
    EXPECT_EQ(groups_hit, std::set<rp_id>({3, 4, 20}));
    const float rect[4] = {0, 0, float(width), float(height)};
    rp_id selected[8];
    size_t selected_count = 0;
    ASSERT_EQ(rp_select_rect(scene, &camera, rect, RP_SELECT_VISIBLE, query, selected, 8, &selected_count), RP_OK);
    ASSERT_LE(selected_count, 6u);
    std::set<rp_id> groups_selected;
    for (size_t j = 0; j < selected_count; ++j) {
      ASSERT_TRUE(group_of.count(selected[j])) << "selected id " << selected[j];
      groups_selected.insert(group_of.at(selected[j]));
    }
    EXPECT_EQ(groups_selected, groups_hit);
  }
}
