// The OpenSceneGraph adapter (src/adapters/osg) against OSG's own picking: a terrain, 300 shared
// boxes and 100 shared spheres under MatrixTransforms, a Geode and a switched-off child, seen
// through an osg::Camera. Every definite click (OSG's answer the same at four points 0.01 px
// around it) must name the same node path through raypick as through OSG's
// LineSegmentIntersector, at the same point; raypick_osg::Intersector must answer as OSG's does
// inside an IntersectionVisitor; and after nodes move and go, sync() must follow.
#include "adapters/osg/raypick_osg.hpp"
#include "adapters/osg_world.hpp"
#include "support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace {

using raypick_osg_test::World;

// OSG's nearest intersection at window (x, y); its path without the camera.
struct OsgHit {
  bool hit = false;
  osg::NodePath path;
  osg::Vec3d point;
};
OsgHit osg_pick(osg::Camera& camera, double x, double y, osgUtil::LineSegmentIntersector* with = nullptr) {
  osg::ref_ptr<osgUtil::LineSegmentIntersector> picker =
      with ? with : new osgUtil::LineSegmentIntersector(osgUtil::Intersector::WINDOW, x, y);
  osgUtil::IntersectionVisitor visitor(picker.get());
  camera.accept(visitor);
  OsgHit out;
  if (!picker->containsIntersections()) return out;
  const auto first = picker->getFirstIntersection();
  out.hit = true;
  for (osg::Node* node : first.nodePath)
    if (!dynamic_cast<osg::Camera*>(node)) out.path.push_back(node);
  out.point = first.getWorldIntersectPoint();
  return out;
}

// OSG's answer is definite at (x, y) when it is the same 0.01 px to each side.
bool is_definite(osg::Camera& camera, double x, double y, const OsgHit& want) {
  static const double offsets[4][2] = {{0.01, 0}, {-0.01, 0}, {0, 0.01}, {0, -0.01}};
  for (const auto& d : offsets) {
    const OsgHit near = osg_pick(camera, x + d[0], y + d[1]);
    if (near.hit != want.hit || near.path != want.path) return false;
  }
  return true;
}

struct Tally {
  size_t clicks = 0, definite = 0, hits = 0, agree = 0, failed = 0;
  double worst_point = 0;
};

// Compares raypick's picks with OSG's at `clicks` random window positions.
Tally compare(World& world, raypick_osg::Scene& picking, size_t clicks, uint32_t seed) {
  const rp_camera camera = raypick_osg::camera_of(*world.camera);
  std::mt19937 random(seed);
  std::uniform_real_distribution<float> xs(0.0f, 800.0f), ys(0.0f, 600.0f);
  Tally t;
  for (size_t c = 0; c < clicks; ++c) {
    const float x = xs(random), y = ys(random);
    const OsgHit want = osg_pick(*world.camera, x, y);
    const bool definite = is_definite(*world.camera, x, y, want);
    ++t.clicks;
    if (!definite) continue;
    ++t.definite;
    rp_hit hit;
    const float xy[2] = {x, y};
    EXPECT_EQ(rp_pick(picking.handle(), &camera, xy, 1, &hit, nullptr), RP_OK) << rp_last_error();
    const bool same = want.hit ? hit.id != RP_INVALID_ID && picking.path_of(hit.id) == want.path : hit.id == RP_INVALID_ID;
    if (want.hit) ++t.hits;
    if (same && want.hit) {
      const osg::Vec3d got(hit.position[0], hit.position[1], hit.position[2]);
      const double off = (got - want.point).length() / std::max(1.0, (want.point - osg::Vec3d(10, 60, 90)).length());
      t.worst_point = std::max(t.worst_point, off);
      EXPECT_LT(off, 1e-5) << "click " << x << ", " << y;
    }
    t.agree += same;
    if (!same) {
      ++t.failed;
      auto describe = [](const osg::NodePath& path) {
        std::string text;
        for (const osg::Node* node : path) text += std::string(node->className()) + "/";
        return text;
      };
      ADD_FAILURE() << "click (" << x << ", " << y << "): OSG " << (want.hit ? "hits " + describe(want.path) : "misses")
                    << " at " << want.point.x() << " " << want.point.y() << " " << want.point.z() << ", raypick "
                    << (hit.id == RP_INVALID_ID ? "misses" : "hits " + describe(picking.path_of(hit.id))) << " at "
                    << hit.position[0] << " " << hit.position[1] << " " << hit.position[2];
    }
  }
  return t;
}

void report(const char* what, const Tally& t) {
  std::printf("[ osg        ] %s: %zu clicks, %zu definite (%zu on objects), %zu agree, %zu failed; worst point "
              "difference %.2e of the distance\n",
              what, t.clicks, t.definite, t.hits, t.agree, t.failed, t.worst_point);
}

}  // namespace

TEST(OsgAdapter, PicksAsLineSegmentIntersectorOnEveryDefiniteClick) {
  World world;
  rptest::Context context;
  raypick_osg::Scene picking(context.handle);
  EXPECT_EQ(picking.add(world.root), 402u);  // the terrain, 400 placements, the Geode's box
  EXPECT_EQ(picking.prototype_count(), 4u);   // shared drawables built once
  ASSERT_EQ(picking.commit(), RP_OK);
  const Tally t = compare(world, picking, 5000, 1);
  report("rp_pick against LineSegmentIntersector", t);
  EXPECT_EQ(t.failed, 0u);
  EXPECT_GT(t.definite, t.clicks * 95 / 100);
  EXPECT_GT(t.hits, t.definite / 2);
}

TEST(OsgAdapter, TheIntersectorAnswersInsideAnIntersectionVisitorAsOsgDoes) {
  World world;
  rptest::Context context;
  raypick_osg::Scene picking(context.handle);
  picking.add(world.root);
  ASSERT_EQ(picking.commit(), RP_OK);
  std::mt19937 random(2);
  std::uniform_real_distribution<float> xs(0.0f, 800.0f), ys(0.0f, 600.0f);
  size_t compared = 0, hits = 0;
  for (int c = 0; c < 600; ++c) {
    const double x = xs(random), y = ys(random);
    const OsgHit want = osg_pick(*world.camera, x, y);
    const OsgHit got =
        osg_pick(*world.camera, x, y, new raypick_osg::Intersector(picking, osgUtil::Intersector::WINDOW, x, y));
    // Only where OSG's answer is definite (see above).
    const bool definite = is_definite(*world.camera, x, y, want);
    if (!definite) continue;
    ++compared;
    hits += want.hit;
    EXPECT_EQ(got.hit, want.hit) << x << ", " << y;
    EXPECT_TRUE(got.path == want.path) << x << ", " << y;
    if (got.hit && want.hit) {
      EXPECT_LT((got.point - want.point).length(), 1e-3) << x << ", " << y;
    }
  }
  std::printf("[ osg        ] raypick_osg::Intersector in an IntersectionVisitor: %zu definite clicks (%zu on objects), "
              "answered as LineSegmentIntersector\n",
              compared, hits);
  EXPECT_GT(hits, 200u);
}

TEST(OsgAdapter, SyncFollowsMovedAndRemovedNodes) {
  World world;
  rptest::Context context;
  raypick_osg::Scene picking(context.handle);
  picking.add(world.root);
  ASSERT_EQ(picking.commit(), RP_OK);
  // Move 50 placements, remove 40, add a new one on the centre click's ray, above everything.
  const rp_camera camera = raypick_osg::camera_of(*world.camera);
  rp_ray ray;
  ASSERT_EQ(rp_camera_ray(&camera, 400, 300, &ray), RP_OK);
  const osg::Vec3d on_ray(ray.origin[0] + 30 * ray.direction[0], ray.origin[1] + 30 * ray.direction[1],
                          ray.origin[2] + 30 * ray.direction[2]);
  for (int k = 0; k < 50; ++k)
    world.placements[size_t(k)]->setMatrix(world.placements[size_t(k)]->getMatrix() *
                                           osg::Matrix::translate(3.0f, 1.0f, -2.0f));
  for (int k = 50; k < 90; ++k) world.root->removeChild(world.placements[size_t(k)]);
  osg::ref_ptr<osg::MatrixTransform> added = new osg::MatrixTransform(osg::Matrix::translate(on_ray));
  added->addChild(new osg::ShapeDrawable(new osg::Box(osg::Vec3(), 3.0f)));
  world.root->addChild(added);
  picking.sync();
  ASSERT_EQ(picking.commit(), RP_OK);
  EXPECT_EQ(picking.path_count(), 402u - 40u + 1u);
  const Tally t = compare(world, picking, 600, 3);
  report("after sync()", t);
  EXPECT_EQ(t.failed, 0u);
  // The new box is hit where the camera looks.
  rp_hit hit;
  const float xy[2] = {400, 300};
  ASSERT_EQ(rp_pick(picking.handle(), &camera, xy, 1, &hit, nullptr), RP_OK);
  ASSERT_NE(hit.id, RP_INVALID_ID);
  EXPECT_EQ(picking.path_of(hit.id).back(), added->getChild(0));
}
