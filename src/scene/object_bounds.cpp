#include "scene/object_bounds.hpp"

#include <algorithm>

namespace rp {

void Bounds::add(const glm::dvec3& point) {
  for (int k = 0; k < 3; ++k) {
    lo[k] = std::min(lo[k], point[k]);
    hi[k] = std::max(hi[k], point[k]);
  }
}

namespace {

glm::dvec3 placed(const glm::dmat4& transform, double x, double y, double z) {
  return glm::dvec3(transform * glm::dvec4(x, y, z, 1.0));
}

}  // namespace

void add_bounds(Bounds& bounds, const SpherePrim& sphere, const glm::dmat4& transform) {
  // The ellipsoid's half extent along world axis k is the radius times the length of row k of
  // the linear part.
  const glm::dvec3 center = placed(transform, sphere.center[0], sphere.center[1], sphere.center[2]);
  for (int k = 0; k < 3; ++k) {
    const double row = std::sqrt(transform[0][k] * transform[0][k] + transform[1][k] * transform[1][k] +
                                 transform[2][k] * transform[2][k]);
    bounds.lo[k] = std::min(bounds.lo[k], center[k] - sphere.radius * row);
    bounds.hi[k] = std::max(bounds.hi[k], center[k] + sphere.radius * row);
  }
}

void add_bounds(Bounds& bounds, const AabbPrim& box, const glm::dmat4& transform) {
  for (int corner = 0; corner < 8; ++corner)
    bounds.add(placed(transform, (corner & 1) ? box.max[0] : box.min[0], (corner & 2) ? box.max[1] : box.min[1],
                      (corner & 4) ? box.max[2] : box.min[2]));
}

void add_bounds(Bounds& bounds, const ObbPrim& box, const glm::dmat4& transform) {
  for (int corner = 0; corner < 8; ++corner) {
    double p[3] = {box.center[0], box.center[1], box.center[2]};
    for (int axis = 0; axis < 3; ++axis) {
      const double side = ((corner >> axis) & 1) ? box.half_extents[axis] : -double(box.half_extents[axis]);
      for (int k = 0; k < 3; ++k) p[k] += side * box.axes[axis][k];
    }
    bounds.add(placed(transform, p[0], p[1], p[2]));
  }
}

void add_bounds(Bounds& bounds, const CapsulePrim& capsule, const glm::dmat4& transform) {
  add_bounds(bounds, SpherePrim{{capsule.a[0], capsule.a[1], capsule.a[2]}, capsule.radius}, transform);
  add_bounds(bounds, SpherePrim{{capsule.b[0], capsule.b[1], capsule.b[2]}, capsule.radius}, transform);
}

namespace {

// The discs of radius ra at a and rb at b across their common axis: the disc of radius r across
// unit axis u, mapped by the linear part M, reaches r sqrt(|M_k|^2 - (M_k . u)^2) along world
// axis k (M_k: row k of M).
void add_discs(Bounds& bounds, const float fa[3], const float fb[3], double ra, double rb,
               const glm::dmat4& transform) {
  glm::dvec3 u = glm::dvec3(fb[0], fb[1], fb[2]) - glm::dvec3(fa[0], fa[1], fa[2]);
  u /= std::sqrt(u.x * u.x + u.y * u.y + u.z * u.z);
  const glm::dvec3 a = placed(transform, fa[0], fa[1], fa[2]), b = placed(transform, fb[0], fb[1], fb[2]);
  for (int k = 0; k < 3; ++k) {
    const glm::dvec3 row(transform[0][k], transform[1][k], transform[2][k]);
    const double along = row.x * u.x + row.y * u.y + row.z * u.z;
    const double across = std::sqrt(std::max(0.0, row.x * row.x + row.y * row.y + row.z * row.z - along * along));
    bounds.lo[k] = std::min(bounds.lo[k], std::min(a[k] - ra * across, b[k] - rb * across));
    bounds.hi[k] = std::max(bounds.hi[k], std::max(a[k] + ra * across, b[k] + rb * across));
  }
}

}  // namespace

void add_bounds(Bounds& bounds, const CylinderPrim& cylinder, const glm::dmat4& transform) {
  add_discs(bounds, cylinder.a, cylinder.b, cylinder.radius, cylinder.radius, transform);
}

void add_bounds(Bounds& bounds, const TaperedCylinderPrim& cylinder, const glm::dmat4& transform) {
  add_discs(bounds, cylinder.a, cylinder.b, cylinder.radius_a, cylinder.radius_b, transform);
}

// The hull of two spheres is bounded by their boxes together, through any affine map.
void add_bounds(Bounds& bounds, const TaperedCapsulePrim& capsule, const glm::dmat4& transform) {
  add_bounds(bounds, SpherePrim{{capsule.a[0], capsule.a[1], capsule.a[2]}, capsule.radius_a}, transform);
  add_bounds(bounds, SpherePrim{{capsule.b[0], capsule.b[1], capsule.b[2]}, capsule.radius_b}, transform);
}

void add_bounds(Bounds& bounds, const CustomPrim& custom, const glm::dmat4& transform) {
  add_bounds(bounds, AabbPrim{{custom.lo[0], custom.lo[1], custom.lo[2]}, {custom.hi[0], custom.hi[1], custom.hi[2]}},
             transform);
}

void add_bounds(Bounds& bounds, const MeshData& mesh, const glm::dmat4& transform) {
  if (!mesh.is_wire()) {
    const uint32_t* indices = mesh.index_data();
    for (size_t i = 0; i < 3 * mesh.triangle_count; ++i) {
      const float* v = mesh.vertex(indices[i]);
      bounds.add(placed(transform, v[0], v[1], v[2]));
    }
    return;
  }
  // Points and lines: what they reach in world units, which no placement scales.
  Bounds own;
  auto add_vertex = [&](size_t v) {
    own.add(placed(transform, mesh.vertices[3 * v], mesh.vertices[3 * v + 1], mesh.vertices[3 * v + 2]));
  };
  if (mesh.kind == MeshKind::points)
    for (size_t v = 0; v < mesh.vertex_count; ++v) add_vertex(v);
  else
    for (uint32_t v : mesh.indices) add_vertex(v);
  for (int k = 0; k < 3; ++k) {
    if (own.lo[k] > own.hi[k]) return;
    bounds.lo[k] = std::min(bounds.lo[k], own.lo[k] - mesh.world_radius);
    bounds.hi[k] = std::max(bounds.hi[k], own.hi[k] + mesh.world_radius);
  }
}

void add_bounds(Bounds& bounds, const BlasContents& contents, const glm::dmat4& transform) {
  contents.each_shape_set([&](const auto& set, unsigned) {
    for (const auto& prim : set.prims) add_bounds(bounds, prim, transform);
  });
  for (const MeshEntry& mesh : contents.meshes) add_bounds(bounds, *mesh.data, transform);
}

void to_floats(const Bounds& bounds, float lo[3], float hi[3]) {
  for (int k = 0; k < 3; ++k) {
    lo[k] = static_cast<float>(bounds.lo[k]);
    if (double(lo[k]) > bounds.lo[k]) lo[k] = std::nextafter(lo[k], -INFINITY);
    hi[k] = static_cast<float>(bounds.hi[k]);
    if (double(hi[k]) < bounds.hi[k]) hi[k] = std::nextafter(hi[k], INFINITY);
  }
}

}  // namespace rp
