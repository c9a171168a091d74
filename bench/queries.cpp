// Issue 13's calls against their naive equivalents, alternating in the same run: rp_pick_ids
// against rp_pick; click-through against repeated rp_intersect calls that ignore what each found;
// marquees against a bounds projection test (and VISIBLE against rp_pick at every pixel centre);
// pick_radius against rp_pick at every sample of the disc; masks and ignore lists against no filter.
#include "bench.hpp"

#include <glm/gtc/type_ptr.hpp>
#include <glm/mat4x4.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

namespace bench {

namespace {

// The naive marquee: an object is in when the screen positions of its bounding box's corners
// (or a triangle's vertices) fall in the rectangle, one (touching) or all (enclosed), as the
// engines' box selections test them.
struct Projector {
  glm::mat4 clip;
  float width, height;
  explicit Projector(const rp_camera& c)
      : clip(glm::make_mat4(c.projection) * glm::make_mat4(c.view)), width(c.viewport[2]), height(c.viewport[3]) {}
  bool in(const float rect[4], float x, float y, float z) const {
    const glm::vec4 h = clip * glm::vec4(x, y, z, 1);
    if (h.w <= 0) return false;
    const float px = (h.x / h.w * 0.5f + 0.5f) * width, py = (0.5f - h.y / h.w * 0.5f) * height;
    return px >= rect[0] && px <= rect[2] && py >= rect[1] && py <= rect[3] && std::fabs(h.z / h.w) <= 1;
  }
};

size_t naive_select(const SceneData& data, const Projector& p, const float rect[4], bool enclosed) {
  size_t selected = 0;
  for (const rp_sphere& s : data.spheres) {
    int inside = 0;
    for (int i = 0; i < 8; ++i)
      inside += p.in(rect, s.center[0] + (i & 1 ? s.radius : -s.radius), s.center[1] + (i & 2 ? s.radius : -s.radius),
                     s.center[2] + (i & 4 ? s.radius : -s.radius));
    selected += enclosed ? inside == 8 : inside > 0;
  }
  for (const MeshObject& m : data.meshes) {
    const std::vector<float>& v = m.grid.vertices;
    bool any = false, all = true;
    for (size_t t = 0; t < m.grid.indices.size() && (enclosed ? all : !any); ++t) {
      const uint32_t k = m.grid.indices[t];
      const bool in = p.in(rect, v[3 * k], v[3 * k + 1], v[3 * k + 2]);
      any |= in;
      all &= in;
    }
    selected += enclosed ? all : any;
  }
  return selected;
}

}  // namespace

void Bench::query_rows() {
  const Settings& s = settings_;
  const int batches = std::max(3, s.batches / 2);
  const std::vector<float>& xy = clicks_[0];
  const size_t n = xy.size() / 2;
  auto rate = [](size_t count, double seconds) { return double(count) / seconds / 1e6; };

  {  // rp_pick_ids on the instances, where writing 56 bytes a click costs most.
    progress_.step("rp_pick_ids");
    const size_t count = instance_count();
    rp_scene scene = build(context_, instance_scene());
    std::vector<rp_id> ids(n);
    const std::vector<double> t = alternate(
        s.batches, {[&] { check(rp_pick_ids(scene, &camera_, xy.data(), n, ids.data(), nullptr), "rp_pick_ids"); },
                    [&] { check(rp_pick(scene, &camera_, xy.data(), n, hits_.data(), nullptr), "rp_pick"); }});
    report_.figures.push_back({"rp_pick_ids, " + std::to_string(count) + " instances", rate(n, t[0]), "Mclick/s",
                               "rp_pick on the same clicks", rate(n, t[1])});
    rp_scene_destroy(scene);
  }

  SceneData spheres;
  spheres.spheres = make_spheres(s.shapes, 7, 1);
  const std::string spheres_name = std::to_string(s.shapes / (options_.quick ? 1 : 1000)) + (options_.quick ? "" : "k");
  rp_scene sphere_scene = build(context_, spheres);
  const size_t few = std::min<size_t>(n, 65536);

  {  // Click-through: four objects deep.
    progress_.step("rp_pick_all");
    constexpr size_t kDeep = 4;
    std::vector<rp_hit> all(few * kDeep);
    std::vector<rp_ray> rays(few);
    for (size_t i = 0; i < few; ++i) check(rp_camera_ray(&camera_, xy[2 * i], xy[2 * i + 1], &rays[i]), "a ray");
    const std::vector<double> t = alternate(
        batches,
        {[&] { check(rp_pick_all(sphere_scene, &camera_, xy.data(), few, kDeep, all.data(), nullptr), "rp_pick_all"); },
         [&] {
           // Without rp_pick_all: the ray again, ignoring each object found so far.
           for (size_t i = 0; i < few; ++i) {
             rp_id found[kDeep];
             rp_query query{};
             query.ignore = found;
             for (size_t j = 0; j < kDeep; ++j) {
               query.ignore_count = j;
               rp_hit hit;
               check(rp_intersect(sphere_scene, &rays[i], 1, &hit, &query), "rp_intersect");
               all[i * kDeep + j] = hit;
               if (hit.id == RP_INVALID_ID) break;
               found[j] = hit.id;
             }
           }
         }});
    report_.figures.push_back({"rp_pick_all, 4 deep, spheres " + spheres_name, rate(few, t[0]), "Mclick/s",
                               "rp_intersect again per object found", rate(few, t[1])});
  }

  {  // Marquees of 200 x 200 px in the middle of the screen.
    SceneData terrain = this->terrain_scene();
    rp_scene terrain_scene = build(context_, terrain);
    const float cx = camera_.viewport[2] / 2, cy = camera_.viewport[3] / 2;
    const float rect[4] = {cx - 100, cy - 100, cx + 100, cy + 100};
    const Projector projector(camera_);
    const std::pair<const char*, rp_select_mode> modes[3] = {
        {"TOUCHING", RP_SELECT_TOUCHING}, {"ENCLOSED", RP_SELECT_ENCLOSED}, {"VISIBLE", RP_SELECT_VISIBLE}};
    std::vector<float> centres;
    for (int j = 0; j < 200; ++j)
      for (int i = 0; i < 200; ++i) centres.insert(centres.end(), {rect[0] + i + 0.5f, rect[1] + j + 0.5f});
    std::vector<rp_id> picked(centres.size() / 2);
    for (const auto& [scene, data, name] : {std::make_tuple(sphere_scene, &spheres, "spheres " + spheres_name),
                                            std::make_tuple(terrain_scene, &terrain, std::string("terrain"))}) {
      for (const auto& [mode_name, mode] : modes) {
        progress_.step(std::string("rp_select_rect ") + mode_name + " on " + name);
        size_t ours = 0, theirs = 0;
        const std::vector<double> t = alternate(
            batches,
            {[&, scene = scene, mode = mode] {
               check(rp_select_rect(scene, &camera_, rect, mode, nullptr, nullptr, 0, &ours), "rp_select_rect");
             },
             [&, scene = scene, data = data, mode = mode] {
               if (mode == RP_SELECT_VISIBLE) {
                 check(rp_pick_ids(scene, &camera_, centres.data(), picked.size(), picked.data(), nullptr), "ids");
                 std::vector<rp_id> seen = picked;
                 std::sort(seen.begin(), seen.end());
                 seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
                 theirs = seen.size() - (!seen.empty() && seen.back() == RP_INVALID_ID);
               } else {
                 theirs = naive_select(*data, projector, rect, mode == RP_SELECT_ENCLOSED);
               }
             }});
        const std::string naive = mode == RP_SELECT_VISIBLE ? "rp_pick_ids at every pixel centre" : "bounds projected";
        report_.figures.push_back(
            {std::string("rp_select_rect 200x200 ") + mode_name + ", " + name, 1e3 * t[0], "ms", naive, 1e3 * t[1]});
        report_.figures.push_back(
            {std::string("  objects selected, ") + mode_name + ", " + name, double(ours), "", naive, double(theirs)});
      }
    }
    rp_scene_destroy(terrain_scene);
  }

  {  // pick_radius: the disc's samples, each an rp_pick, where the exact click missed.
    progress_.step("pick_radius");
    const float radius = 5;
    rp_query query{};
    query.pick_radius = radius;
    std::vector<rp_hit> near(few), exact(few);
    std::vector<float> offsets;
    for (int j = -10; j <= 10; ++j)
      for (int i = -10; i <= 10; ++i)
        if (i * i + j * j <= 100 && (i || j)) offsets.insert(offsets.end(), {0.5f * i, 0.5f * j});
    const size_t per_click = offsets.size() / 2;
    std::vector<float> samples;
    std::vector<rp_hit> sampled;
    size_t misses = 0;
    const std::vector<double> t = alternate(
        batches,
        {[&] { check(rp_pick(sphere_scene, &camera_, xy.data(), few, near.data(), &query), "rp_pick"); },
         [&] {
           check(rp_pick(sphere_scene, &camera_, xy.data(), few, exact.data(), nullptr), "rp_pick");
           samples.clear();
           for (size_t i = 0; i < few; ++i)
             if (exact[i].id == RP_INVALID_ID)
               for (size_t k = 0; k < per_click; ++k)
                 samples.insert(samples.end(), {xy[2 * i] + offsets[2 * k], xy[2 * i + 1] + offsets[2 * k + 1]});
           misses = samples.size() / 2 / per_click;
           sampled.resize(samples.size() / 2);
           check(rp_pick(sphere_scene, &camera_, samples.data(), sampled.size(), sampled.data(), nullptr), "rp_pick");
           // (choosing the nearest sample of each click costs little next to the picks)
         }});
    report_.figures.push_back({"pick_radius 5 px, spheres " + spheres_name + " (" +
                                   std::to_string(100 * misses / std::max<size_t>(few, 1)) + "% of clicks miss)",
                               rate(few, t[0]), "Mclick/s", "rp_pick at every sample of missed clicks",
                               rate(few, t[1])});
  }

  {  // Layers and ignore lists: the same batch with each filter.
    progress_.step("masks and ignore lists");
    for (const rp_sphere& sphere : spheres.spheres)
      check(rp_scene_set_mask(sphere_scene, sphere.id, sphere.id % 2 ? 1u : 2u), "rp_scene_set_mask");
    check(rp_scene_commit(sphere_scene), "committing the masks");
    std::vector<rp_id> ignore;
    std::mt19937_64 rng(41);
    for (int i = 0; i < 1000; ++i) ignore.push_back(1 + rng() % spheres.spheres.size());
    rp_query every{}, half{}, listed{};
    every.mask = 3;  // every layer: the filter runs and lets everything through
    half.mask = 1;
    listed.ignore = ignore.data();
    listed.ignore_count = ignore.size();
    const std::vector<double> t = alternate(
        s.batches, {[&] { check(rp_pick(sphere_scene, &camera_, xy.data(), n, hits_.data(), nullptr), "rp_pick"); },
                    [&] { check(rp_pick(sphere_scene, &camera_, xy.data(), n, hits_.data(), &every), "rp_pick"); },
                    [&] { check(rp_pick(sphere_scene, &camera_, xy.data(), n, hits_.data(), &half), "rp_pick"); },
                    [&] { check(rp_pick(sphere_scene, &camera_, xy.data(), n, hits_.data(), &listed), "rp_pick"); }});
    const std::string on = ", spheres " + spheres_name;
    report_.figures.push_back(
        {"rp_pick, mask of every layer" + on, rate(n, t[1]), "Mclick/s", "no filter", rate(n, t[0])});
    report_.figures.push_back(
        {"rp_pick, mask of half the objects" + on, rate(n, t[2]), "Mclick/s", "no filter", rate(n, t[0])});
    report_.figures.push_back(
        {"rp_pick, 1,000-id ignore list" + on, rate(n, t[3]), "Mclick/s", "mask of every layer", rate(n, t[1])});
  }
  rp_scene_destroy(sphere_scene);
}

}  // namespace bench
