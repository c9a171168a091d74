// The Irrlicht world the adapter's test and benchmark pick in (NULL driver, 800 x 600): a terrain,
// nodes sharing one cube mesh, spheres, a camera; every node with Irrlicht's own triangle selector,
// and a double-precision brute force over everything visible.
#pragma once

#include <irrlicht/irrlicht.h>

#include <cmath>
#include <random>
#include <vector>

namespace raypick_irrlicht_test {

using namespace irr;

struct World {
  IrrlichtDevice* device = nullptr;
  scene::ISceneManager* smgr = nullptr;
  scene::ICameraSceneNode* camera = nullptr;
  std::vector<scene::IMeshSceneNode*> cubes;

  // An n x n terrain (n <= 254: its indices are 16-bit), cube_count nodes sharing a cube mesh,
  // sphere_count spheres.
  explicit World(int n = 150, int cube_count = 1500, int sphere_count = 300) {
    device = createDevice(video::EDT_NULL, core::dimension2d<u32>(800, 600));
    smgr = device->getSceneManager();
    // The terrain: one mesh buffer with 16-bit indices.
    scene::SMeshBuffer* ground = new scene::SMeshBuffer;
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        const f32 x = -60.0f + 120.0f * f32(i) / f32(n), z = -60.0f + 120.0f * f32(j) / f32(n);
        ground->Vertices.push_back(video::S3DVertex(x, 2.0f * std::sin(0.2f * x) * std::cos(0.15f * z), z, 0, 1, 0,
                                                    video::SColor(255, 255, 255, 255), 0, 0));
      }
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const u16 a = u16(j * (n + 1) + i), b = u16(a + 1), c = u16(a + n + 1), d = u16(c + 1);
        for (u16 k : {a, c, b, b, c, d}) ground->Indices.push_back(k);
      }
    ground->recalculateBoundingBox();
    scene::SMesh* terrain = new scene::SMesh;
    terrain->addMeshBuffer(ground);
    ground->drop();
    terrain->recalculateBoundingBox();
    add_with_selector(smgr->addMeshSceneNode(terrain));
    terrain->drop();
    // One cube mesh shared by 1,500 nodes; 300 spheres of their own.
    scene::IMesh* cube = smgr->getGeometryCreator()->createCubeMesh(core::vector3df(2, 2, 2));
    std::mt19937 random(17);
    std::uniform_real_distribution<f32> across(-55.0f, 55.0f), up(3.0f, 14.0f), turn(0.0f, 360.0f), size(0.5f, 2.0f);
    for (int k = 0; k < cube_count; ++k) {
      scene::IMeshSceneNode* node = smgr->addMeshSceneNode(
          cube, nullptr, -1, core::vector3df(across(random), up(random), across(random)),
          core::vector3df(turn(random), turn(random), 0), core::vector3df(size(random), size(random), size(random)));
      add_with_selector(node);
      cubes.push_back(node);
    }
    cube->drop();
    for (int k = 0; k < sphere_count; ++k)
      add_with_selector(smgr->addSphereSceneNode(size(random), 16, nullptr, -1,
                                                 core::vector3df(across(random), up(random), across(random))));
    camera = smgr->addCameraSceneNode(nullptr, core::vector3df(10, 60, -90), core::vector3df(0, 0, 0));
    camera->setAspectRatio(800.0f / 600.0f);
    smgr->drawAll();  // absolute transformations and the camera's matrices
  }
  ~World() { device->drop(); }

  void add_with_selector(scene::IMeshSceneNode* node) {
    scene::ITriangleSelector* selector = smgr->createTriangleSelector(node->getMesh(), node);
    node->setTriangleSelector(selector);
    selector->drop();
  }

  // Irrlicht's pick at an integer mouse position: its ray, and the node it names.
  scene::ISceneNode* irrlicht_pick(core::position2di at, core::line3df& ray) const {
    scene::ISceneCollisionManager* collision = smgr->getSceneCollisionManager();
    ray = collision->getRayFromScreenCoordinates(at, camera);
    core::vector3df point;
    core::triangle3df triangle;
    return collision->getSceneNodeAndCollisionPointFromRay(ray, point, triangle);
  }

  // The double-precision reference: the node of the nearest triangle along a ray, every visible
  // mesh node's triangles tried (two-sided, as raypick's).
  const scene::ISceneNode* reference(const double o[3], const double d[3], double tmax) const {
    const scene::ISceneNode* best = nullptr;
    double nearest = tmax;
    for (scene::ISceneNode* node : smgr->getRootSceneNode()->getChildren()) {
      if (!node->isVisible() || node->getType() == scene::ESNT_CAMERA) continue;
      const scene::IMesh* mesh = static_cast<scene::IMeshSceneNode*>(node)->getMesh();
      const f32* m = node->getAbsoluteTransformation().pointer();
      for (u32 b = 0; b < mesh->getMeshBufferCount(); ++b) {
        const scene::IMeshBuffer* buffer = mesh->getMeshBuffer(b);
        const u32 pitch = video::getVertexPitchFromType(buffer->getVertexType());
        auto corner = [&](u32 index, double out[3]) {
          const f32* p = reinterpret_cast<const f32*>(static_cast<const u8*>(buffer->getVertices()) + index * pitch);
          for (int k = 0; k < 3; ++k) out[k] = double(p[0]) * m[k] + double(p[1]) * m[4 + k] + double(p[2]) * m[8 + k] + m[12 + k];
        };
        const u16* indices = buffer->getIndices();
        for (u32 t = 0; t + 2 < buffer->getIndexCount(); t += 3) {
          double a[3], b3[3], c[3];
          corner(indices[t], a);
          corner(indices[t + 1], b3);
          corner(indices[t + 2], c);
          double e1[3], e2[3], p[3], q[3], s[3];
          for (int k = 0; k < 3; ++k) e1[k] = b3[k] - a[k], e2[k] = c[k] - a[k], s[k] = o[k] - a[k];
          p[0] = d[1] * e2[2] - d[2] * e2[1], p[1] = d[2] * e2[0] - d[0] * e2[2], p[2] = d[0] * e2[1] - d[1] * e2[0];
          const double det = e1[0] * p[0] + e1[1] * p[1] + e1[2] * p[2];
          if (det == 0.0) continue;
          const double u = (s[0] * p[0] + s[1] * p[1] + s[2] * p[2]) / det;
          if (u < 0.0 || u > 1.0) continue;
          q[0] = s[1] * e1[2] - s[2] * e1[1], q[1] = s[2] * e1[0] - s[0] * e1[2], q[2] = s[0] * e1[1] - s[1] * e1[0];
          const double v = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) / det;
          if (v < 0.0 || u + v > 1.0) continue;
          const double t_hit = (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) / det;
          if (t_hit >= 0.0 && t_hit < nearest) nearest = t_hit, best = node;
        }
      }
    }
    return best;
  }
};

}  // namespace raypick_irrlicht_test
