#include "query/select_rect.hpp"

#include "core/error.hpp"
#include "core/stats.hpp"
#include "query/batch.hpp"
#include "query/frustum.hpp"
#include "query/pixel_grid.hpp"
#include "query/visible_set.hpp"
#include "scene/transform.hpp"

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace rp {

namespace {

// How far a rectangle may reach beyond the viewport, in viewport widths and heights: within it,
// the frustum's corner rays stay finite and well conditioned in double.
constexpr double kMaxViewportsBeyond = 1048576.0;

// Pixel centres a VISIBLE rectangle may span.
constexpr double kMaxVisiblePixels = 67108864.0;

std::vector<rp_id> select_visible(const Scene& scene, const Camera& camera, double x0, double y0, double x1, double y1,
                                  const QueryOptions& options) {
  // Centres i + 0.5 within [x0, x1], edges included.
  const double first_i = std::ceil(x0 - 0.5), last_i = std::floor(x1 - 0.5);
  const double first_j = std::ceil(y0 - 0.5), last_j = std::floor(y1 - 0.5);
  if (last_i < first_i || last_j < first_j) return {};
  const double columns = last_i - first_i + 1, rows = last_j - first_j + 1;
  if (columns * rows > kMaxVisiblePixels)
    fail(RP_ERROR_INVALID_ARGUMENT, "the rectangle spans " + show(columns) + " x " + show(rows) +
                                        " pixel centres; RP_SELECT_VISIBLE takes at most 67108864");
  QueryOptions exact = options;  // the pixel centres' own hits, not what lies near them
  exact.pick_radius = 0.0f;
  return visible_ids(scene, camera,
                     PixelGrid{first_i, first_j, static_cast<size_t>(columns), static_cast<size_t>(rows)}, exact);
}

struct Selector {
  const Snapshot& snapshot;
  const QueryOptions& options;
  bool enclosed;  // RP_SELECT_ENCLOSED, else TOUCHING
  std::vector<rp_id>& out;

  bool wanted(rp_id id, uint32_t mask) const {
    if (options.mask != 0 && (mask & options.mask) == 0) return false;
    return options.ignore.empty() || !options.ignore.contains(id);
  }

  static void box_corners(const AabbPrim& b, glm::dvec3 c[8]) {
    for (int i = 0; i < 8; ++i)
      c[i] = glm::dvec3(i & 1 ? b.max[0] : b.min[0], i & 2 ? b.max[1] : b.min[1], i & 4 ? b.max[2] : b.min[2]);
  }
  static void box_corners(const ObbPrim& b, glm::dvec3 c[8]) {
    for (int i = 0; i < 8; ++i) {
      glm::dvec3 p(b.center[0], b.center[1], b.center[2]);
      for (int k = 0; k < 3; ++k) {
        const double s = (i >> k) & 1 ? b.half_extents[k] : -double(b.half_extents[k]);
        p += s * glm::dvec3(b.axes[k][0], b.axes[k][1], b.axes[k][2]);
      }
      c[i] = p;
    }
  }

  bool sphere(const Polytope& frustum, const SpherePrim& s) const {
    const glm::dvec3 c(s.center[0], s.center[1], s.center[2]);
    return enclosed ? frustum.sphere_inside(c, s.radius) : frustum.sphere_touches(c, s.radius);
  }
  static glm::dvec3 point(const float p[3]) { return glm::dvec3(p[0], p[1], p[2]); }
  bool capsule(const Polytope& frustum, const CapsulePrim& c) const {
    return enclosed ? frustum.capsule_inside(point(c.a), point(c.b), c.radius)
                    : frustum.capsule_touches(point(c.a), point(c.b), c.radius);
  }
  bool cylinder(const Polytope& frustum, const CylinderPrim& c) const {
    return enclosed ? frustum.cylinder_inside(point(c.a), point(c.b), c.radius)
                    : frustum.cylinder_touches(point(c.a), point(c.b), c.radius);
  }
  bool tapered_capsule(const Polytope& frustum, const TaperedCapsulePrim& c) const {
    return enclosed ? frustum.tapered_capsule_inside(point(c.a), point(c.b), c.radius_a, c.radius_b)
                    : frustum.tapered_capsule_touches(point(c.a), point(c.b), c.radius_a, c.radius_b);
  }
  bool tapered_cylinder(const Polytope& frustum, const TaperedCylinderPrim& c) const {
    return enclosed ? frustum.tapered_cylinder_inside(point(c.a), point(c.b), c.radius_a, c.radius_b)
                    : frustum.tapered_cylinder_touches(point(c.a), point(c.b), c.radius_a, c.radius_b);
  }
  // The engine's answer; a primitive without a select callback is never in a marquee.
  bool custom(const Polytope& frustum, const CustomPrim& c) const {
    const CustomKind& kind = *c.kind;
    double planes[6][4];
    for (int f = 0; f < 6; ++f)
      for (int k = 0; k < 4; ++k) planes[f][k] = frustum.planes()[f][k];
    try {
      return kind.select(kind.user, c.index, planes, enclosed ? 1 : 0) != 0;
    } catch (...) {
      if (kind.stats && kind.stats->enabled()) kind.stats->count_custom_failure();
      return false;
    }
  }
  static bool selectable(const CustomPrim& c) { return c.kind->select != nullptr; }
  template <class Box>
  bool box(const Polytope& frustum, const Box& b) const {
    glm::dvec3 c[8];
    box_corners(b, c);
    return enclosed ? frustum.box_inside(c) : frustum.box_touches(c);
  }
  static bool selectable(const MeshData& m) { return m.triangle_count > 0 || (m.is_wire() && m.wire_count > 0); }
  bool mesh(const Polytope& frustum, const MeshData& m) const {
    if (!selectable(m)) return false;
    // Its bounds decide when they are wholly inside or wholly outside.
    const AabbPrim bounds{{m.lo[0], m.lo[1], m.lo[2]}, {m.hi[0], m.hi[1], m.hi[2]}};
    glm::dvec3 c[8];
    box_corners(bounds, c);
    if (frustum.box_inside(c)) return true;
    if (!frustum.box_touches(c)) return false;
    auto vertex = [&m](uint32_t index) {
      const float* v = m.vertex(index);
      return glm::dvec3(v[0], v[1], v[2]);
    };
    if (m.kind == MeshKind::points) {  // a point is inside or not: its radius does not count
      for (size_t p = 0; p < m.vertex_count; ++p)
        if (frustum.contains(vertex(static_cast<uint32_t>(p))) != enclosed) return !enclosed;
      return enclosed;
    }
    if (m.kind == MeshKind::lines) {
      for (size_t s = 0; s < m.wire_count; ++s) {
        const glm::dvec3 a = vertex(m.indices[2 * s]), b = vertex(m.indices[2 * s + 1]);
        if (enclosed ? !(frustum.contains(a) && frustum.contains(b)) : frustum.segment_touches(a, b))
          return !enclosed;
      }
      return enclosed;
    }
    for (size_t t = 0; t < m.triangle_count; ++t) {
      const uint32_t* tri = m.triangle(t);
      if (enclosed) {
        for (int k = 0; k < 3; ++k)
          if (!frustum.contains(vertex(tri[k]))) return false;
      } else if (frustum.triangle_touches(vertex(tri[0]), vertex(tri[1]), vertex(tri[2]))) {
        return true;
      }
    }
    return enclosed;
  }

  // Every member of a BLAS, as one object: touching when one touches, enclosed when all are.
  bool whole(const Polytope& frustum, const Blas& blas) const {
    const BlasContents& c = blas.contents;
    auto decide = [this](bool member) { return enclosed ? !member : member; };  // true: the answer is known
    for (const SpherePrim& s : c.spheres.prims)
      if (decide(sphere(frustum, s))) return !enclosed;
    for (const AabbPrim& b : c.aabbs.prims)
      if (decide(box(frustum, b))) return !enclosed;
    for (const ObbPrim& b : c.obbs.prims)
      if (decide(box(frustum, b))) return !enclosed;
    for (const CapsulePrim& s : c.capsules.prims)
      if (decide(capsule(frustum, s))) return !enclosed;
    for (const CylinderPrim& s : c.cylinders.prims)
      if (decide(cylinder(frustum, s))) return !enclosed;
    for (const TaperedCapsulePrim& s : c.tapered_capsules.prims)
      if (decide(tapered_capsule(frustum, s))) return !enclosed;
    for (const TaperedCylinderPrim& s : c.tapered_cylinders.prims)
      if (decide(tapered_cylinder(frustum, s))) return !enclosed;
    bool any_custom = false;
    for (const CustomPrim& s : c.custom.prims) {
      if (!selectable(s)) continue;
      any_custom = true;
      if (decide(custom(frustum, s))) return !enclosed;
    }
    bool any_triangles = false;
    for (const MeshEntry& m : c.meshes) {
      if (!selectable(*m.data)) continue;
      any_triangles = true;
      if (decide(mesh(frustum, *m.data))) return !enclosed;
    }
    const bool any = !c.spheres.prims.empty() || !c.aabbs.prims.empty() || !c.obbs.prims.empty() ||
                     !c.capsules.prims.empty() || !c.cylinders.prims.empty() || !c.tapered_capsules.prims.empty() ||
                     !c.tapered_cylinders.prims.empty() || any_custom || any_triangles;
    return enclosed && any;
  }

  // The world geometry's objects one by one.
  void world(const Polytope& frustum, const Blas& blas) const {
    const BlasContents& c = blas.contents;
    auto each = [&](const auto& set, const auto& test) {
      for (size_t i = 0; i < set.prims.size(); ++i)
        if (wanted(set.ids[i], set.masks.empty() ? kAllLayers : set.masks[i]) && test(set.prims[i]))
          out.push_back(set.ids[i]);
    };
    each(c.spheres, [&](const SpherePrim& s) { return sphere(frustum, s); });
    each(c.aabbs, [&](const AabbPrim& b) { return box(frustum, b); });
    each(c.obbs, [&](const ObbPrim& b) { return box(frustum, b); });
    each(c.capsules, [&](const CapsulePrim& s) { return capsule(frustum, s); });
    each(c.cylinders, [&](const CylinderPrim& s) { return cylinder(frustum, s); });
    each(c.tapered_capsules, [&](const TaperedCapsulePrim& s) { return tapered_capsule(frustum, s); });
    each(c.tapered_cylinders, [&](const TaperedCylinderPrim& s) { return tapered_cylinder(frustum, s); });
    each(c.custom, [&](const CustomPrim& s) { return selectable(s) && custom(frustum, s); });
    for (const MeshEntry& m : c.meshes)
      if (wanted(m.id, m.mask) && mesh(frustum, *m.data)) out.push_back(m.id);
  }
};

// "rect {x0, y0, x1, y1}", for messages.
std::string shown(const float rect[4]) {
  return "rect {" + show(rect[0]) + ", " + show(rect[1]) + ", " + show(rect[2]) + ", " + show(rect[3]) + "}";
}

// World from local of the placement traced as top-level geometry `index`, as Embree holds it.
glm::dmat4 placement_transform(const Snapshot& snapshot, unsigned index) {
  float m[12];
  rtcGetGeometryTransform(rtcGetGeometry(snapshot.instance_top, index), 0.0f, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, m);
  glm::dmat4 t(1.0);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 3; ++r) t[c][r] = m[3 * c + r];
  return t;
}

}  // namespace

// The rectangle's frustum in world space. Without a far plane (or with one beyond everything)
// it is cut at a plane parallel to the near one behind the whole scene: that changes nothing
// it meets.
bool rect_frustum(const Camera& camera, const Snapshot& snapshot, double x0, double y0, double x1, double y1,
                  glm::dvec3 corners[8]) {
  const double xs[4] = {x0, x1, x1, x0}, ys[4] = {y0, y0, y1, y1};
  glm::dvec3 origin[4], direction[4];
  double tfar[4];
  for (int k = 0; k < 4; ++k) {
    double o[3], d[3];
    if (!camera.ray_in_double(static_cast<float>(xs[k]), static_cast<float>(ys[k]), o, d, tfar[k])) return false;
    origin[k] = glm::dvec3(o[0], o[1], o[2]);
    direction[k] = glm::dvec3(d[0], d[1], d[2]);
  }
  glm::dvec3 forward = glm::cross(origin[1] - origin[0], origin[3] - origin[0]);
  if (glm::dot(forward, direction[0]) < 0.0) forward = -forward;
  const double length = glm::length(forward);
  if (!(length > 0.0))
    forward = direction[0];  // a rectangle too small to span a plane in double
  else
    forward /= length;
  double lo[3], hi[3];
  snapshot.bounds(lo, hi);
  double depth = 1.0;  // how far beyond the near plane the scene reaches
  for (int i = 0; i < 8 && lo[0] <= hi[0]; ++i) {
    const glm::dvec3 p(i & 1 ? hi[0] : lo[0], i & 2 ? hi[1] : lo[1], i & 4 ? hi[2] : lo[2]);
    depth = std::max(depth, 2.0 * glm::dot(p - origin[0], forward) + 1.0);
  }
  for (int k = 0; k < 4; ++k) {
    const double along = glm::dot(direction[k], forward);
    const double cut = along > 0.0 ? depth / along : INFINITY;
    corners[k] = origin[k];
    corners[k + 4] = origin[k] + std::min(tfar[k], cut) * direction[k];
    if (!std::isfinite(corners[k + 4].x + corners[k + 4].y + corners[k + 4].z)) return false;
  }
  return true;
}

std::vector<rp_id> select_rect(const Scene& scene, const Camera& camera, const float rect[4], rp_select_mode mode,
                               const QueryOptions& options) {
  const double x0 = std::min(rect[0], rect[2]), x1 = std::max(rect[0], rect[2]);
  const double y0 = std::min(rect[1], rect[3]), y1 = std::max(rect[1], rect[3]);
  const float* viewport = camera.viewport();
  const double reach_x = kMaxViewportsBeyond * viewport[2], reach_y = kMaxViewportsBeyond * viewport[3];
  if (x0 < viewport[0] - reach_x || x1 > double(viewport[0]) + viewport[2] + reach_x || y0 < viewport[1] - reach_y ||
      y1 > double(viewport[1]) + viewport[3] + reach_y)
    fail(RP_ERROR_INVALID_ARGUMENT,
         shown(rect) + " reaches more than 1048576 viewport widths or heights beyond the viewport");
  if (!(x1 > x0) || !(y1 > y0)) return {};
  if (mode == RP_SELECT_VISIBLE) return select_visible(scene, camera, x0, y0, x1, y1, options);
  const QueryState state = scene.begin_query();
  const Snapshot* snapshot = state.snapshot.get();
  if (!snapshot || !snapshot->top) {
    report_origin(options, snapshot);
    return {};
  }
  glm::dvec3 corners[8];
  if (!rect_frustum(camera, *snapshot, x0, y0, x1, y1, corners))
    fail(RP_ERROR_INVALID_ARGUMENT, shown(rect) + ": a corner's ray leaves the range raypick traces in");
  const Polytope frustum(corners);
  std::vector<rp_id> out;
  const Selector selector{*snapshot, options, mode == RP_SELECT_ENCLOSED, out};
  // The world BLAS holds world coordinates; the frustum is relative to the origin.
  if (snapshot->world)
    selector.world(frustum.transformed(relative_to(-snapshot->origin, glm::dmat4(1.0))), *snapshot->world);
  for (size_t i = 0; i < snapshot->placements.size(); ++i) {
    const Placement& placement = snapshot->placements[i];
    if (placement.world_geometry || !selector.wanted(placement.id, placement.mask)) continue;
    const glm::dmat4 local_from_world = glm::inverse(placement_transform(*snapshot, static_cast<unsigned>(i)));
    if (selector.whole(frustum.transformed(local_from_world), *placement.blas)) out.push_back(placement.id);
  }
  std::sort(out.begin(), out.end());
  report_origin(options, snapshot);
  return out;
}

}  // namespace rp
