// OpenSceneGraph's own picking against raypick through the adapter (src/adapters/osg), on one
// world and the same clicks, on one thread: LineSegmentIntersector without and with OSG's
// KdTree, raypick_osg::Intersector inside the same IntersectionVisitor, and rp_pick one click
// at a time; the answers cross-checked (nearest node path). Built when OSG's package is found.
#include "bench.hpp"

#include "adapters/osg/raypick_osg.hpp"
#include "../tests/adapters/osg_world.hpp"

#include <osg/KdTree>

#include <random>

namespace bench {

void Bench::osg_picking() {
  progress_.step("OpenSceneGraph: LineSegmentIntersector against raypick");
  raypick_osg_test::World world(options_.quick ? 100 : 400, options_.quick ? 400 : 4000);
  raypick_osg::Scene picking(one_thread_);
  picking.add(world.root);
  check(picking.commit(), "committing the OSG world");
  const rp_camera camera = raypick_osg::camera_of(*world.camera);
  const size_t count = options_.quick ? 200 : 2000;
  std::vector<float> xy;
  std::mt19937 random(4);
  std::uniform_real_distribution<float> xs(0.0f, 800.0f), ys(0.0f, 600.0f);
  for (size_t i = 0; i < count; ++i) xy.insert(xy.end(), {xs(random), ys(random)});

  // Each way's nearest path per click, and its clicks per second over three rounds (medians).
  auto osg_paths = [&](bool raypick_intersector, std::vector<osg::NodePath>& paths) {
    paths.assign(count, {});
    const Clock::time_point start = Clock::now();
    for (size_t i = 0; i < count; ++i) {
      const double x = xy[2 * i], y = xy[2 * i + 1];
      osg::ref_ptr<osgUtil::LineSegmentIntersector> picker =
          raypick_intersector ? new raypick_osg::Intersector(picking, osgUtil::Intersector::WINDOW, x, y)
                              : new osgUtil::LineSegmentIntersector(osgUtil::Intersector::WINDOW, x, y);
      osgUtil::IntersectionVisitor visitor(picker.get());
      world.camera->accept(visitor);
      if (!picker->containsIntersections()) continue;
      for (osg::Node* node : picker->getFirstIntersection().nodePath)
        if (!dynamic_cast<osg::Camera*>(node)) paths[i].push_back(node);
    }
    return double(count) / seconds_since(start);
  };
  std::vector<double> plain, kd, adapter, single;
  std::vector<osg::NodePath> want, got;
  for (int round = 0; round < 3; ++round) plain.push_back(osg_paths(false, want));
  for (int round = 0; round < 3; ++round) adapter.push_back(osg_paths(true, got));
  size_t same_intersector = 0;
  for (size_t i = 0; i < count; ++i) same_intersector += got[i] == want[i];
  std::vector<rp_hit> hits(count);
  for (int round = 0; round < 3; ++round) {
    const Clock::time_point start = Clock::now();
    for (size_t i = 0; i < count; ++i) check(rp_pick(picking.handle(), &camera, &xy[2 * i], 1, &hits[i], nullptr), "picking");
    single.push_back(double(count) / seconds_since(start));
  }
  size_t same_pick = 0;
  for (size_t i = 0; i < count; ++i)
    same_pick += hits[i].id == RP_INVALID_ID ? want[i].empty() : picking.path_of(hits[i].id) == want[i];
  // OSG's KdTree over every geometry, as an application that asks for it has.
  osg::ref_ptr<osg::KdTreeBuilder> builder = new osg::KdTreeBuilder;
  world.root->accept(*builder);
  std::vector<osg::NodePath> with_kd;
  for (int round = 0; round < 3; ++round) kd.push_back(osg_paths(false, with_kd));
  size_t same_kd = 0;
  for (size_t i = 0; i < count; ++i) same_kd += with_kd[i] == want[i];
  std::printf("osg: %zu clicks; nearest paths agree with LineSegmentIntersector's: rp_pick %zu, "
              "raypick_osg::Intersector %zu, LineSegmentIntersector with a KdTree %zu\n",
              count, same_pick, same_intersector, same_kd);
  report_.figures.push_back({"OSG world, rp_pick one click at a time (1 thread)", median(single) / 1e3, "kclk/s",
                             "LineSegmentIntersector with KdTree", median(kd) / 1e3});
  report_.figures.push_back({"OSG world, raypick_osg::Intersector in an IntersectionVisitor", median(adapter) / 1e3,
                             "kclk/s", "LineSegmentIntersector with KdTree", median(kd) / 1e3});
  report_.figures.push_back({"OSG world, LineSegmentIntersector with KdTree", median(kd) / 1e3, "kclk/s",
                             "LineSegmentIntersector without", median(plain) / 1e3});
}

}  // namespace bench
