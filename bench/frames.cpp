// Whole frames (issue 27): every pixel centre of a full-HD screen, on the terrain, 100k spheres
// and 1,000 instances. RP_SELECT_VISIBLE over the whole screen against 0.7's way of answering it
// (rp_pick_ids at every centre, a million at a time, then a sort), and rp_pick_grid /
// rp_pick_grid_ids against rp_pick / rp_pick_ids of the same centres, alternated; answers compared.
#include "bench.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace bench {

namespace {

void same_or_exit(bool same, const std::string& what) {
  if (same) return;
  std::fprintf(stderr, "bench: %s: the answers differ\n", what.c_str());
  std::exit(1);
}

}  // namespace

void Bench::frames() {
  const size_t width = options_.quick ? 480 : 1920, height = options_.quick ? 270 : 1080, pixels = width * height;
  rp_camera camera = camera_;
  // The benchmark's camera, its viewport the frame's.
  camera.viewport[2] = float(width);
  camera.viewport[3] = float(height);
  std::vector<float> xy(2 * pixels);
  for (size_t p = 0; p < pixels; ++p) {
    xy[2 * p] = float(p % width) + 0.5f;
    xy[2 * p + 1] = float(p / width) + 0.5f;
  }
  const NamedScene cases[] = {{"terrain", terrain_scene()},
                              {std::to_string(settings_.shapes) + " spheres", sphere_scene(settings_.shapes)},
                              {std::to_string(instance_count()) + " instances", instance_scene()}};
  std::vector<rp_id> ids(pixels), grid_ids(pixels), visible(pixels), old_visible;
  std::vector<rp_hit> hits(pixels), grid_hits(pixels);
  const float rect[4] = {0, 0, float(width), float(height)};
  const std::string frame = std::to_string(width) + " x " + std::to_string(height);
  for (const NamedScene& c : cases) {
    progress_.step("whole frames on " + c.name);
    rp_scene scene = build(context_, c.data);
    size_t visible_count = 0;
    const auto select_visible = [&] {
      check(rp_select_rect(scene, &camera, rect, RP_SELECT_VISIBLE, nullptr, visible.data(), visible.size(),
                           &visible_count),
            "rp_select_rect");
    };
    const auto as_in_0_7 = [&] {
      old_visible.clear();
      for (size_t base = 0; base < pixels; base += size_t(1) << 20) {
        const size_t n = std::min(size_t(1) << 20, pixels - base);
        check(rp_pick_ids(scene, &camera, xy.data() + 2 * base, n, ids.data() + base, nullptr), "rp_pick_ids");
        old_visible.insert(old_visible.end(), ids.begin() + long(base), ids.begin() + long(base + n));
        std::sort(old_visible.begin(), old_visible.end());
        old_visible.erase(std::unique(old_visible.begin(), old_visible.end()), old_visible.end());
      }
      if (!old_visible.empty() && old_visible.back() == RP_INVALID_ID) old_visible.pop_back();
    };
    std::vector<double> seconds = alternate(settings_.batches, {select_visible, as_in_0_7});
    same_or_exit(
        visible_count == old_visible.size() && std::equal(old_visible.begin(), old_visible.end(), visible.begin()),
        "RP_SELECT_VISIBLE on " + c.name);
    report_.figures.push_back(
        {"RP_SELECT_VISIBLE, " + frame + ", " + c.name + " (" + std::to_string(visible_count) + " ids)",
         1.0 / seconds[0], "frames/s", "0.7's: rp_pick_ids at every centre, then a sort", 1.0 / seconds[1]});

    const auto grid_of_ids = [&] {
      check(rp_pick_grid_ids(scene, &camera, 0, 0, uint32_t(width), uint32_t(height), grid_ids.data(), nullptr),
            "rp_pick_grid_ids");
    };
    const auto picked_ids = [&] {
      check(rp_pick_ids(scene, &camera, xy.data(), pixels, ids.data(), nullptr), "rp_pick_ids");
    };
    seconds = alternate(settings_.batches, {grid_of_ids, picked_ids});
    same_or_exit(grid_ids == ids, "rp_pick_grid_ids on " + c.name);
    report_.figures.push_back({"rp_pick_grid_ids (an ID buffer), " + frame + ", " + c.name, 1.0 / seconds[0],
                               "frames/s", "rp_pick_ids of every centre", 1.0 / seconds[1]});

    const auto grid_of_hits = [&] {
      check(rp_pick_grid(scene, &camera, 0, 0, uint32_t(width), uint32_t(height), grid_hits.data(), nullptr),
            "rp_pick_grid");
    };
    const auto picked = [&] { check(rp_pick(scene, &camera, xy.data(), pixels, hits.data(), nullptr), "rp_pick"); };
    seconds = alternate(settings_.batches, {grid_of_hits, picked});
    same_or_exit(std::memcmp(grid_hits.data(), hits.data(), pixels * sizeof(rp_hit)) == 0, "rp_pick_grid on " + c.name);
    report_.figures.push_back({"rp_pick_grid (raypick-render's trace), " + frame + ", " + c.name, 1.0 / seconds[0],
                               "frames/s", "rp_pick of every centre", 1.0 / seconds[1]});
    rp_scene_destroy(scene);
  }
}

}  // namespace bench
