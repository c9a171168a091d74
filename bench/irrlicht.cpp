// Irrlicht's own picking (its collision manager over per-node triangle selectors) against raypick
// through the adapter (src/adapters/irrlicht), on one world and the same integer mouse
// positions, one click at a time on one thread; the answers cross-checked (the node). Built when
// Irrlicht's development package is found.
#include "bench.hpp"

#include "adapters/irrlicht/raypick_irrlicht.hpp"
#include "../tests/adapters/irrlicht_world.hpp"

#include <random>

namespace bench {

void Bench::irrlicht_picking() {
  progress_.step("Irrlicht: the collision manager against raypick");
  raypick_irrlicht_test::World world(options_.quick ? 100 : 250, options_.quick ? 300 : 2000, options_.quick ? 60 : 2000);
  raypick_irrlicht::Scene picking(one_thread_, world.smgr->getRootSceneNode());
  check(picking.commit(), "committing the Irrlicht world");
  const rp_camera camera = raypick_irrlicht::camera_of(world.camera, irr::core::dimension2d<irr::u32>(800, 600));
  const size_t count = options_.quick ? 100 : 500;
  std::vector<irr::core::position2di> at;
  std::mt19937 random(6);
  std::uniform_int_distribution<int> xs(0, 799), ys(0, 599);
  for (size_t i = 0; i < count; ++i) at.emplace_back(xs(random), ys(random));
  std::vector<const irr::scene::ISceneNode*> want(count), got(count);
  std::vector<double> irrlicht, raypick;
  for (int round = 0; round < 3; ++round) {
    Clock::time_point start = Clock::now();
    for (size_t i = 0; i < count; ++i) {
      irr::core::line3df ray;
      want[i] = world.irrlicht_pick(at[i], ray);
    }
    irrlicht.push_back(double(count) / seconds_since(start));
    start = Clock::now();
    for (size_t i = 0; i < count; ++i) {
      const float xy[2] = {float(at[i].X), float(at[i].Y)};  // the corner Irrlicht's ray aims at
      rp_hit hit;
      check(rp_pick(picking.handle(), &camera, xy, 1, &hit, nullptr), "picking");
      got[i] = picking.node_of(hit.id);
    }
    raypick.push_back(double(count) / seconds_since(start));
  }
  size_t same = 0;
  for (size_t i = 0; i < count; ++i) same += got[i] == want[i];
  std::printf("irrlicht: %zu clicks, %zu nodes; raypick names Irrlicht's node on %zu\n", count, picking.node_count(),
              same);
  report_.figures.push_back({"Irrlicht world, rp_pick one click at a time (1 thread)", median(raypick) / 1e3, "kclk/s",
                             "getSceneNodeAndCollisionPointFromRay", median(irrlicht) / 1e3});
}

}  // namespace bench
