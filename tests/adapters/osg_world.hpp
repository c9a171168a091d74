// The OpenSceneGraph world the adapter's test and benchmark pick in: a terrain, shared boxes and
// spheres under MatrixTransforms, a Geode with a geometry of its own and a switched-off child, and
// a camera looking at them (800 x 600).
#pragma once

#include <osg/Camera>
#include <osg/Geode>
#include <osg/Geometry>
#include <osg/MatrixTransform>
#include <osg/ShapeDrawable>
#include <osg/Switch>

#include <cmath>
#include <random>
#include <vector>

namespace raypick_osg_test {

struct World {
  osg::ref_ptr<osg::Camera> camera = new osg::Camera;
  osg::ref_ptr<osg::Group> root = new osg::Group;
  std::vector<osg::ref_ptr<osg::MatrixTransform>> placements;

  // n x n terrain quads; placements of the shared drawables (three quarters boxes).
  explicit World(int n = 100, int placement_count = 400) {
    // The terrain: a height field of n x n quads over [-50, 50]^2, as two triangles each.
    osg::ref_ptr<osg::Geometry> terrain = new osg::Geometry;
    osg::ref_ptr<osg::Vec3Array> v = new osg::Vec3Array;
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        const float x = -50.0f + 100.0f * float(i) / float(n), z = -50.0f + 100.0f * float(j) / float(n);
        v->push_back(osg::Vec3(x, 2.0f * std::sin(0.2f * x) * std::cos(0.15f * z), z));
      }
    osg::ref_ptr<osg::DrawElementsUInt> quads = new osg::DrawElementsUInt(GL_TRIANGLES);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const unsigned a = unsigned(j * (n + 1) + i), b = a + 1, c = a + unsigned(n + 1), d = c + 1;
        for (unsigned k : {a, c, b, b, c, d}) quads->push_back(k);
      }
    terrain->setVertexArray(v);
    terrain->addPrimitiveSet(quads);
    root->addChild(terrain);

    // Shared drawables, placed many times.
    osg::ref_ptr<osg::ShapeDrawable> box = new osg::ShapeDrawable(new osg::Box(osg::Vec3(), 2.0f));
    osg::ref_ptr<osg::ShapeDrawable> ball = new osg::ShapeDrawable(new osg::Sphere(osg::Vec3(), 1.5f));
    std::mt19937 random(11);
    std::uniform_real_distribution<float> across(-45.0f, 45.0f), up(3.0f, 12.0f), turn(0.0f, 6.2831853f),
        size(0.5f, 2.0f);
    for (int k = 0; k < placement_count; ++k) {
      osg::ref_ptr<osg::MatrixTransform> placed = new osg::MatrixTransform;
      placed->setMatrix(osg::Matrix::scale(size(random), size(random), size(random)) *
                        osg::Matrix::rotate(turn(random), osg::Vec3(0.3f, 1.0f, 0.2f)) *
                        osg::Matrix::translate(across(random), up(random), across(random)));
      placed->addChild(k < placement_count * 3 / 4 ? static_cast<osg::Node*>(box.get()) : ball.get());
      root->addChild(placed);
      placements.push_back(placed);
    }
    // A Geode holding a geometry of its own, and a switched-off child that nothing picks.
    osg::ref_ptr<osg::Geode> geode = new osg::Geode;
    geode->addDrawable(new osg::ShapeDrawable(new osg::Box(osg::Vec3(0, 20, 0), 6.0f, 1.0f, 6.0f)));
    root->addChild(geode);
    osg::ref_ptr<osg::Switch> off = new osg::Switch;
    off->addChild(new osg::ShapeDrawable(new osg::Box(osg::Vec3(0, 30, 0), 30.0f)), false);
    root->addChild(off);

    camera->setViewport(0, 0, 800, 600);
    camera->setProjectionMatrixAsPerspective(50.0, 800.0 / 600.0, 0.5, 1000.0);
    camera->setViewMatrixAsLookAt(osg::Vec3d(10, 60, 90), osg::Vec3d(0, 0, 0), osg::Vec3d(0, 1, 0));
    camera->addChild(root);
  }
};

}  // namespace raypick_osg_test
