// The Irrlicht adapter (src/adapters/irrlicht) against Irrlicht 1.8's own picking (NULL driver):
// a terrain, 1,500 nodes sharing one cube mesh and 300 spheres, seen by a left-handed camera with
// clip depth [0, 1]. Irrlicht's ray for an integer mouse position passes through that pixel
// corner; raypick is asked at the same point. The two must name the same node wherever
// Irrlicht's ray is the pixel's ray, and every disagreement is judged by a double-precision
// brute force along both rays: raypick must match it on the pixel's ray, and so must
// rp_intersect on Irrlicht's own ray. sync() must follow moved, hidden, removed and added nodes.
#include "adapters/irrlicht/raypick_irrlicht.hpp"
#include "adapters/irrlicht_world.hpp"
#include "support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

using namespace irr;

namespace {

using raypick_irrlicht_test::World;

struct Tally {
  size_t clicks = 0, agree = 0, irrlicht_ray_differs = 0, failed = 0;
};

Tally compare(const World& world, raypick_irrlicht::Scene& picking, size_t clicks, uint32_t seed) {
  const rp_camera camera = raypick_irrlicht::camera_of(world.camera, core::dimension2d<u32>(800, 600));
  std::mt19937 random(seed);
  std::uniform_int_distribution<int> xs(0, 799), ys(0, 599);
  Tally t;
  for (size_t c = 0; c < clicks; ++c) {
    const core::position2di at(xs(random), ys(random));
    core::line3df irr_ray;
    const scene::ISceneNode* want = world.irrlicht_pick(at, irr_ray);
    rp_hit hit;
    const float xy[2] = {float(at.X), float(at.Y)};  // Irrlicht's ray passes through the pixel's corner
    EXPECT_EQ(rp_pick(picking.handle(), &camera, xy, 1, &hit, nullptr), RP_OK) << rp_last_error();
    const scene::ISceneNode* got = picking.node_of(hit.id);
    ++t.clicks;
    if (got == want) {
      ++t.agree;
      continue;
    }
    // Judged in double along both rays.
    rp_ray ray;
    EXPECT_EQ(rp_camera_ray(&camera, xy[0], xy[1], &ray), RP_OK);
    const double o[3] = {ray.origin[0], ray.origin[1], ray.origin[2]};
    const double d[3] = {ray.direction[0], ray.direction[1], ray.direction[2]};
    const scene::ISceneNode* on_pixel = world.reference(o, d, ray.tmax);
    const core::vector3df irr_d = irr_ray.getVector();
    const double io[3] = {irr_ray.start.X, irr_ray.start.Y, irr_ray.start.Z};
    const double length = irr_d.getLength();
    const double id[3] = {irr_d.X / length, irr_d.Y / length, irr_d.Z / length};
    const scene::ISceneNode* on_irrlicht_ray = world.reference(io, id, length);
    rp_ray theirs = {{irr_ray.start.X, irr_ray.start.Y, irr_ray.start.Z},
                     {float(id[0]), float(id[1]), float(id[2])},
                     0.0f,
                     float(length)};
    rp_hit along_theirs;
    EXPECT_EQ(rp_intersect(picking.handle(), &theirs, 1, &along_theirs, nullptr), RP_OK);
    const bool raypick_right = got == on_pixel && picking.node_of(along_theirs.id) == on_irrlicht_ray;
    const bool rays_differ = on_pixel != on_irrlicht_ray && want == on_irrlicht_ray;
    if (raypick_right && rays_differ) {
      ++t.irrlicht_ray_differs;
    } else {
      ++t.failed;
      ADD_FAILURE() << "click (" << at.X << ", " << at.Y << "): raypick " << got << ", Irrlicht " << want
                    << ", reference on the pixel's ray " << on_pixel << ", on Irrlicht's ray " << on_irrlicht_ray
                    << ", rp_intersect on Irrlicht's ray " << picking.node_of(along_theirs.id);
    }
  }
  return t;
}

void report(const char* what, const Tally& t) {
  std::printf("[ irrlicht   ] %s: %zu clicks, %zu agree (%.2f%%); %zu where Irrlicht's ray is not the pixel's "
              "(raypick matches the double reference on both rays), %zu failed\n",
              what, t.clicks, t.agree, 100.0 * double(t.agree) / double(t.clicks), t.irrlicht_ray_differs, t.failed);
}

}  // namespace

TEST(IrrlichtAdapter, PicksAsIrrlichtWhereverItsRayIsThePixels) {
  World world;
  rptest::Context context;
  raypick_irrlicht::Scene picking(context.handle, world.smgr->getRootSceneNode());
  EXPECT_EQ(picking.node_count(), 1801u);
  EXPECT_EQ(picking.prototype_count(), 302u);  // the terrain, the shared cube, 300 spheres
  ASSERT_EQ(picking.commit(), RP_OK);
  // The camera as raypick reads it: left-handed, near 1, far 3000 (Irrlicht's defaults).
  rp_camera_info info;
  const rp_camera camera = raypick_irrlicht::camera_of(world.camera, core::dimension2d<u32>(800, 600));
  ASSERT_EQ(rp_camera_get_info(&camera, &info), RP_OK) << rp_last_error();
  EXPECT_NEAR(info.near_distance, world.camera->getNearValue(), 1e-5);
  EXPECT_NEAR(info.far_distance, world.camera->getFarValue(), 2.0);
  const core::vector3df look = (world.camera->getTarget() - world.camera->getAbsolutePosition()).normalize();
  EXPECT_NEAR(info.forward[0], look.X, 1e-5);
  EXPECT_NEAR(info.forward[1], look.Y, 1e-5);
  EXPECT_NEAR(info.forward[2], look.Z, 1e-5);
  const Tally t = compare(world, picking, 3000, 1);
  report("rp_pick against getSceneNodeAndCollisionPointFromRay", t);
  EXPECT_EQ(t.failed, 0u);
  EXPECT_GT(t.agree, t.clicks * 99 / 100);
}

TEST(IrrlichtAdapter, SyncFollowsMovedHiddenRemovedAndAddedNodes) {
  World world;
  rptest::Context context;
  raypick_irrlicht::Scene picking(context.handle, world.smgr->getRootSceneNode());
  ASSERT_EQ(picking.commit(), RP_OK);
  for (int k = 0; k < 40; ++k) world.cubes[size_t(k)]->setPosition(world.cubes[size_t(k)]->getPosition() + core::vector3df(3, 1, -2));
  for (int k = 40; k < 60; ++k) world.cubes[size_t(k)]->setVisible(false);
  for (int k = 60; k < 80; ++k) world.cubes[size_t(k)]->remove();
  scene::IMesh* big = world.smgr->getGeometryCreator()->createCubeMesh(core::vector3df(6, 6, 6));
  world.add_with_selector(world.smgr->addMeshSceneNode(big, nullptr, -1, core::vector3df(0, 20, 0)));
  big->drop();
  world.smgr->drawAll();
  picking.sync();
  ASSERT_EQ(picking.commit(), RP_OK);
  EXPECT_EQ(picking.node_count(), 1801u - 40u + 1u);
  const Tally t = compare(world, picking, 1000, 2);
  report("after sync()", t);
  EXPECT_EQ(t.failed, 0u);
}
