#include "query/wire_pick.hpp"

#include "core/compiler.hpp"

#include <tbb/blocked_range.h>

#include <algorithm>
#include <cmath>

namespace rp {

PixelWidth PixelWidth::of_camera(const Camera& camera) {
  PixelWidth w;
  const Camera::Info& info = camera.info();
  const float* viewport = camera.viewport();
  const float cx = viewport[0] + 0.5f * viewport[2], cy = viewport[1] + 0.5f * viewport[3];
  double o0[3], o1[3], d[3], tfar;
  if (!camera.ray_in_double(cx, cy, o0, d, tfar) || !camera.ray_in_double(cx + 1.0f, cy, o1, d, tfar)) return w;
  double step = 0.0;
  for (int k = 0; k < 3; ++k) step += (o1[k] - o0[k]) * (o1[k] - o0[k]);
  step = std::sqrt(step) / double((cx + 1.0f) - cx);  // the float step may not be exactly 1
  if (info.orthographic) {
    w.base = step;
    return w;
  }
  // The near-plane points lie at one depth from the eye; whichever way the view axis was found.
  double depth = 0.0;
  for (int k = 0; k < 3; ++k) depth += (o0[k] - info.eye[k]) * info.forward[k];
  const double sign = depth < 0.0 ? -1.0 : 1.0;
  depth = std::fabs(depth);
  if (!(depth > 0.0)) return w;
  const double per_depth = step / depth;
  for (int k = 0; k < 3; ++k) w.slope[k] = sign * per_depth * info.forward[k];
  w.base = 0.0;
  for (int k = 0; k < 3; ++k) w.base -= w.slope[k] * info.eye[k];
  return w;
}

PixelWidth PixelWidth::of_cone(const Ray& ray, double width, double spread) {
  PixelWidth w;
  w.base = width;
  for (int k = 0; k < 3; ++k) {
    w.slope[k] = spread * ray.direction[k];
    w.base -= w.slope[k] * ray.origin[k];
  }
  return w;
}

namespace {

inline double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// The ray in world space (the query's frame), in double.
struct WorldRay {
  double o[3], d[3];
  double tnear, tfar;
  PixelWidth width;

  double width_at(double t) const {
    double w = width.base;
    for (int k = 0; k < 3; ++k) w += width.slope[k] * (o[k] + t * d[k]);
    return w > 0.0 ? w : 0.0;
  }
};

// A point p: the ray's nearest approach at t, within its radius there.
bool point_met(const WorldRay& r, const double p[3], double world_radius, double pixel_radius, double& t,
               double& key) {
  double v[3];
  for (int k = 0; k < 3; ++k) v[k] = p[k] - r.o[k];
  t = dot3(v, r.d);
  if (!(t >= r.tnear && t <= r.tfar)) return false;
  double gap = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double e = v[k] - t * r.d[k];
    gap += e * e;
  }
  const double radius = world_radius + pixel_radius * r.width_at(t);
  if (std::sqrt(gap) > radius) return false;
  key = t - radius;
  return true;
}

// A segment a-b: the point q of it that comes deepest within its radius of the ray (the minimum
// of the convex gap(s) - radius(s) over the part of it the ray's t range sees), met at t.
bool segment_met(const WorldRay& r, const double a[3], const double b[3], double world_radius, double pixel_radius,
                 double& t, double& key, double q[3]) {
  double e[3], from[3];
  for (int k = 0; k < 3; ++k) {
    e[k] = b[k] - a[k];
    from[k] = a[k] - r.o[k];
  }
  const double ta = dot3(from, r.d), te = dot3(e, r.d);  // t(s) = ta + s te
  double s_lo = 0.0, s_hi = 1.0;
  if (te != 0.0) {
    double s1 = (r.tnear - ta) / te, s2 = (r.tfar - ta) / te;
    if (te < 0.0) std::swap(s1, s2);
    s_lo = std::max(s_lo, s1);
    s_hi = std::min(s_hi, s2);
  } else if (!(ta >= r.tnear && ta <= r.tfar)) {
    return false;
  }
  if (!(s_lo <= s_hi)) return false;
  double v0[3], ve[3];  // the gap vector at s: v0 + s ve
  for (int k = 0; k < 3; ++k) {
    v0[k] = from[k] - ta * r.d[k];
    ve[k] = e[k] - te * r.d[k];
  }
  // radius(s) = world_radius + pixel_radius * (w0 + s w1), while the width is positive.
  const double w_a = r.width_at(ta), w_b = r.width_at(ta + te);
  const double m = pixel_radius * (w_b - w_a);
  const double aa = dot3(ve, ve);
  double s;
  if (!(aa > 0.0)) {
    // Parallel to the ray: the gap is constant; the larger radius, or on a tie the nearer end.
    s = m > 0.0 ? s_hi : m < 0.0 ? s_lo : (te >= 0.0 ? s_lo : s_hi);
  } else {
    // gap(s) = sqrt(aa) * sqrt((s - s0)^2 + h^2), less m s: zero slope where (s - s0) / sqrt(...) = mu.
    const double s0 = -dot3(v0, ve) / aa;
    const double h2 = std::max(0.0, dot3(v0, v0) - dot3(v0, ve) * dot3(v0, ve) / aa);
    const double mu = m / std::sqrt(aa);
    if (mu >= 1.0)
      s = s_hi;
    else if (mu <= -1.0)
      s = s_lo;
    else
      s = s0 + mu * std::sqrt(h2 / aa) / std::sqrt(1.0 - mu * mu);
    s = std::min(std::max(s, s_lo), s_hi);
  }
  double gap = 0.0;
  for (int k = 0; k < 3; ++k) q[k] = a[k] + s * e[k];
  double v[3];
  for (int k = 0; k < 3; ++k) v[k] = q[k] - r.o[k];
  t = std::min(std::max(dot3(v, r.d), r.tnear), r.tfar);
  for (int k = 0; k < 3; ++k) {
    const double g = v[k] - t * r.d[k];
    gap += g * g;
  }
  const double radius = world_radius + pixel_radius * r.width_at(t);
  if (std::sqrt(gap) > radius) return false;
  key = t - radius;
  return true;
}

// The ray in a tree's space: local origin and direction (not unit), the same t, and the pixel
// width as a function of local points.
struct TreeRay {
  double o[3], d[3];
  double tnear, tfar;
  double base, slope[3];
  double inverse[3];  // 1 / d, infinite on an axis d is square to
  void finish() {
    for (int k = 0; k < 3; ++k) inverse[k] = 1.0 / d[k];
  }
};

// Whether any point of the box could be met with key <= best_key, within radii of at most
// world_radius + pixel_radius * width (in world units, `stretch` to local ones); least_key: the
// least key it could be met at.
inline bool box_reached(const TreeRay& r, const float lo[3], const float hi[3], double world_radius,
                        double pixel_radius, double stretch, double best_key, double& least_key) {
  double width = r.base;
  for (int k = 0; k < 3; ++k) width += std::max(r.slope[k] * lo[k], r.slope[k] * hi[k]);
  const double radius = world_radius + pixel_radius * std::max(width, 0.0);
  const double grow = radius * stretch;
  double t0 = r.tnear, t1 = r.tfar;
  for (int k = 0; k < 3; ++k) {
    const double l = double(lo[k]) - grow, h = double(hi[k]) + grow;
    if (r.d[k] == 0.0) {
      if (r.o[k] < l || r.o[k] > h) return false;
      continue;
    }
    double ta = (l - r.o[k]) * r.inverse[k], tb = (h - r.o[k]) * r.inverse[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  least_key = t0 - radius;
  return t0 <= t1 && least_key <= best_key;
}

// A quick test in float, in the tree's space, that passes every point or segment the exact test
// in double could meet (and some it will not): the gap to the ray's line against the radius,
// stretched to local units, with margins far above float's rounding.
struct FloatCone {
  float o[3], d[3], inverse_dd, base, slope[3], stretch;
  FloatCone() = default;
  FloatCone(const TreeRay& r, double stretch_) : stretch(float(stretch_ * (1.0 + 1e-4))) {
    double dd = 0.0;
    for (int k = 0; k < 3; ++k) {
      o[k] = float(r.o[k]);
      d[k] = float(r.d[k]);
      slope[k] = float(r.slope[k]);
      dd += r.d[k] * r.d[k];
    }
    inverse_dd = float(1.0 / dd);
    base = float(r.base);
  }
  float radius_at(const float* x, float world_radius, float pixel_radius) const {
    const float width = base + slope[0] * x[0] + slope[1] * x[1] + slope[2] * x[2];
    return (world_radius + pixel_radius * (width > 0.0f ? width : 0.0f)) * stretch;
  }
  // The squared gap to the ray's line of v (from the origin), and v's squared length.
  void gap(const float v[3], float& gap2, float& vv) const {
    const float vd = v[0] * d[0] + v[1] * d[1] + v[2] * d[2];
    vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    gap2 = vv - vd * vd * inverse_dd;
  }
  static bool within(float gap2, float radius, float scale2) {
    return gap2 <= radius * radius * 1.001f + 1e-5f * scale2 + 1e-30f;
  }
  bool may_meet_point(const float* x, float world_radius, float pixel_radius) const {
    const float v[3] = {x[0] - o[0], x[1] - o[1], x[2] - o[2]};
    float gap2, vv;
    gap(v, gap2, vv);
    return within(gap2, radius_at(x, world_radius, pixel_radius), vv);
  }
  bool may_meet_segment(const float* a, const float* b, float world_radius, float pixel_radius) const {
    // The gaps of a + s (b - a) are those of p0 + s pe, each vector less its part along d.
    float p0[3], pe[3];
    const float v0[3] = {a[0] - o[0], a[1] - o[1], a[2] - o[2]}, e[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const float v0d = (v0[0] * d[0] + v0[1] * d[1] + v0[2] * d[2]) * inverse_dd;
    const float ed = (e[0] * d[0] + e[1] * d[1] + e[2] * d[2]) * inverse_dd;
    for (int k = 0; k < 3; ++k) {
      p0[k] = v0[k] - v0d * d[k];
      pe[k] = e[k] - ed * d[k];
    }
    const float pp = pe[0] * pe[0] + pe[1] * pe[1] + pe[2] * pe[2];
    float s = pp > 0.0f ? -(p0[0] * pe[0] + p0[1] * pe[1] + p0[2] * pe[2]) / pp : 0.0f;
    s = s < 0.0f ? 0.0f : s > 1.0f ? 1.0f : s;
    float gap2 = 0.0f;
    for (int k = 0; k < 3; ++k) gap2 += (p0[k] + s * pe[k]) * (p0[k] + s * pe[k]);
    const float ra = radius_at(a, world_radius, pixel_radius), rb = radius_at(b, world_radius, pixel_radius);
    const float scale2 = v0[0] * v0[0] + v0[1] * v0[1] + v0[2] * v0[2] + e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    return within(gap2, ra > rb ? ra : rb, scale2);
  }
};

// A node waiting on a traversal's stack, with the least key it could give.
struct Pending {
  uint32_t node;
  double least_key;
};

// What a traversal keeps: the nearest wire (Nearest) or every object met (Every).
struct Nearest {
  double best_key = INFINITY;
  bool found = false;
  WireHit hit{};
  double limit() const { return best_key; }
  void offer(const WireHit& h) {
    if (found && (h.key > hit.key || (h.key == hit.key && (h.id > hit.id || (h.id == hit.id &&
                                                                             h.primitive >= hit.primitive)))))
      return;
    if (!found && h.key > best_key) return;
    hit = h;
    found = true;
    best_key = h.key;
  }
};
struct Every {
  std::vector<WireHit>& hits;
  double limit() const { return INFINITY; }
  void offer(const WireHit& h) {
    for (WireHit& kept : hits)
      if (kept.id == h.id) {
        if (h.key < kept.key || (h.key == kept.key && h.primitive < kept.primitive)) kept = h;
        return;
      }
    hits.push_back(h);
  }
};

bool wanted(const QueryOptions& options, rp_id id, uint32_t mask) {
  if (options.mask != 0 && (mask & options.mask) == 0) return false;
  return options.ignore.empty() || !options.ignore.contains(id);
}

inline void to_world(const glm::dmat4& m, const float* x, double out[3]) {
  for (int k = 0; k < 3; ++k) out[k] = m[0][k] * x[0] + m[1][k] * x[1] + m[2][k] * x[2] + m[3][k];
}

// The world ray in a placement's tree space: the same t, and the pixel width of local points.
TreeRay local_ray(const WirePlacement& placement, const WorldRay& world) {
  const glm::dmat4& to_local = placement.local_from_world;
  const glm::dmat4& to_world_m = placement.world_from_local;
  TreeRay r;
  for (int k = 0; k < 3; ++k) {
    r.o[k] = to_local[0][k] * world.o[0] + to_local[1][k] * world.o[1] + to_local[2][k] * world.o[2] + to_local[3][k];
    r.d[k] = to_local[0][k] * world.d[0] + to_local[1][k] * world.d[1] + to_local[2][k] * world.d[2];
  }
  r.tnear = world.tnear;
  r.tfar = world.tfar;
  // width(world(x)) = base + slope . (M x + T) = (base + slope . T) + (M^T slope) . x
  r.base = world.width.base;
  for (int k = 0; k < 3; ++k) {
    r.base += world.width.slope[k] * to_world_m[3][k];
    r.slope[k] = 0.0;
    for (int j = 0; j < 3; ++j) r.slope[k] += to_world_m[k][j] * world.width.slope[j];
  }
  r.finish();
  return r;
}

// A leaf's points or segments for one ray: a quick test in float, then the exact one in double.
template <class Keep>
void leaf_items(const WirePlacement& placement, const BoxNode& node, const WorldRay& world, const FloatCone& cone,
                const QueryOptions& options, Keep& keep) {
  const WireSet& set = *placement.blas->wires;
  const BlasContents& contents = placement.blas->contents;
  const glm::dmat4& to_world_m = placement.world_from_local;
  for (uint32_t i = node.first; i < node.first + node.count; ++i) {
    const uint32_t item = set.tree.items[i];
    const auto [e, primitive] = set.locate(item);
    const MeshEntry& entry = contents.meshes[set.entries[e]];
    if (placement.world_geometry && !wanted(options, entry.id, entry.mask)) continue;
    const MeshData& m = *entry.data;
    WireHit h;
    bool met;
    if (m.kind == MeshKind::points) {
      if (!cone.may_meet_point(m.wire_end(primitive, 0), m.world_radius, m.pixel_radius)) continue;
      to_world(to_world_m, m.wire_end(primitive, 0), h.position);
      met = point_met(world, h.position, m.world_radius, m.pixel_radius, h.t, h.key);
    } else {
      const float *a_local = m.wire_end(primitive, 0), *b_local = m.wire_end(primitive, 1);
      if (!cone.may_meet_segment(a_local, b_local, m.world_radius, m.pixel_radius)) continue;
      double a[3], b[3];
      to_world(to_world_m, a_local, a);
      to_world(to_world_m, b_local, b);
      met = segment_met(world, a, b, m.world_radius, m.pixel_radius, h.t, h.key, h.position);
    }
    if (!met) continue;
    h.id = placement.world_geometry ? entry.id : placement.id;
    h.part = placement.world_geometry ? primitive : static_cast<uint32_t>(entry.id);
    h.primitive = primitive;
    keep.offer(h);
  }
}

template <class Keep>
void traverse_placement(const WirePlacement& placement, const WorldRay& world, const QueryOptions& options,
                        Keep& keep) {
  const WireSet& set = *placement.blas->wires;
  const TreeRay r = local_ray(placement, world);
  const double max_world = set.max_world_radius, max_pixel = set.max_pixel_radius, stretch = placement.stretch;
  const std::vector<BoxNode>& nodes = set.tree.nodes;
  double least;
  if (!box_reached(r, nodes[0].lo, nodes[0].hi, max_world, max_pixel, stretch, keep.limit(), least)) return;
  const FloatCone cone(r, stretch);
  Pending stack[96];
  int top = 0;
  stack[top++] = Pending{0, least};
  while (top > 0) {
    const Pending at = stack[--top];
    if (at.least_key > keep.limit()) continue;  // a nearer hit was found since it was pushed
    const BoxNode& node = nodes[at.node];
    if (node.count == 0) {
      double key_a = 0.0, key_b = 0.0;
      const uint32_t a = node.first, b = node.first + 1;
      const bool hit_a = box_reached(r, nodes[a].lo, nodes[a].hi, max_world, max_pixel, stretch, keep.limit(), key_a);
      const bool hit_b = box_reached(r, nodes[b].lo, nodes[b].hi, max_world, max_pixel, stretch, keep.limit(), key_b);
      if (hit_a && hit_b) {  // the nearer one on top
        stack[top++] = key_a <= key_b ? Pending{b, key_b} : Pending{a, key_a};
        stack[top++] = key_a <= key_b ? Pending{a, key_a} : Pending{b, key_b};
      } else if (hit_a) {
        stack[top++] = Pending{a, key_a};
      } else if (hit_b) {
        stack[top++] = Pending{b, key_b};
      }
      continue;
    }
    leaf_items(placement, node, world, cone, options, keep);
  }
}

// Up to 16 neighbouring rays through one placement's tree at once: each node is tested for every
// lane in one pass (in float, with margins that keep it conservative), and a leaf's items are
// tested exactly for the lanes that reach it. Every lane gets what traverse_placement would give
// it alone: all that culling ever drops is what cannot beat a lane's best.
constexpr int kWireLanes = 16;
struct LanePacket {
  alignas(64) float o[3][kWireLanes], inverse[3][kWireLanes], tnear[kWireLanes], tfar[kWireLanes];
  alignas(64) float base[kWireLanes], slope[3][kWireLanes], best[kWireLanes];
  alignas(64) float d[3][kWireLanes], inverse_dd[kWireLanes];  // for FloatCone's tests, lane by lane
  float cone_stretch;
};

// FloatCone's quick tests of one point or segment for every lane that reaches its leaf (pass[j]
// 1 where the exact test must look); lane loops the compiler vectorises.
RAYPICK_TARGET_CLONES bool lanes_near_point(const LanePacket& p, const float* x, float world_radius,
                                            float pixel_radius, const int* reach, int* pass) {
  int any = 0;
  for (int j = 0; j < kWireLanes; ++j) {
    const float v0 = x[0] - p.o[0][j], v1 = x[1] - p.o[1][j], v2 = x[2] - p.o[2][j];
    const float vd = v0 * p.d[0][j] + v1 * p.d[1][j] + v2 * p.d[2][j];
    const float vv = v0 * v0 + v1 * v1 + v2 * v2;
    const float gap2 = vv - vd * vd * p.inverse_dd[j];
    const float width = p.base[j] + p.slope[0][j] * x[0] + p.slope[1][j] * x[1] + p.slope[2][j] * x[2];
    const float radius = (world_radius + pixel_radius * (width > 0.0f ? width : 0.0f)) * p.cone_stretch;
    pass[j] = reach[j] & (gap2 <= radius * radius * 1.001f + 1e-5f * vv + 1e-30f);
    any |= pass[j];
  }
  return any != 0;
}

RAYPICK_TARGET_CLONES bool lanes_near_segment(const LanePacket& p, const float* a, const float* b, float world_radius,
                                              float pixel_radius, const int* reach, int* pass) {
  const float e0 = b[0] - a[0], e1 = b[1] - a[1], e2 = b[2] - a[2];
  int any = 0;
  for (int j = 0; j < kWireLanes; ++j) {
    const float v0 = a[0] - p.o[0][j], v1 = a[1] - p.o[1][j], v2 = a[2] - p.o[2][j];
    const float v0d = (v0 * p.d[0][j] + v1 * p.d[1][j] + v2 * p.d[2][j]) * p.inverse_dd[j];
    const float ed = (e0 * p.d[0][j] + e1 * p.d[1][j] + e2 * p.d[2][j]) * p.inverse_dd[j];
    const float p0 = v0 - v0d * p.d[0][j], p1 = v1 - v0d * p.d[1][j], p2 = v2 - v0d * p.d[2][j];
    const float q0 = e0 - ed * p.d[0][j], q1 = e1 - ed * p.d[1][j], q2 = e2 - ed * p.d[2][j];
    const float qq = q0 * q0 + q1 * q1 + q2 * q2;
    float s = qq > 0.0f ? -(p0 * q0 + p1 * q1 + p2 * q2) / (qq > 0.0f ? qq : 1.0f) : 0.0f;
    s = s < 0.0f ? 0.0f : s > 1.0f ? 1.0f : s;
    const float g0 = p0 + s * q0, g1 = p1 + s * q1, g2 = p2 + s * q2;
    const float gap2 = g0 * g0 + g1 * g1 + g2 * g2;
    const float wa = p.base[j] + p.slope[0][j] * a[0] + p.slope[1][j] * a[1] + p.slope[2][j] * a[2];
    const float wb = p.base[j] + p.slope[0][j] * b[0] + p.slope[1][j] * b[1] + p.slope[2][j] * b[2];
    const float width = wa > wb ? wa : wb;
    const float radius = (world_radius + pixel_radius * (width > 0.0f ? width : 0.0f)) * p.cone_stretch;
    const float scale2 = v0 * v0 + v1 * v1 + v2 * v2 + e0 * e0 + e1 * e1 + e2 * e2;
    pass[j] = reach[j] & (gap2 <= radius * radius * 1.001f + 1e-5f * scale2 + 1e-30f);
    any |= pass[j];
  }
  return any != 0;
}

// Which lanes reach the node's box (reach[j] 1), and whether any does: a lane loop the compiler
// vectorises, for the widest instruction set the CPU has.
RAYPICK_TARGET_CLONES bool reaching_lanes(const LanePacket& p, const BoxNode& node, float max_world, float max_pixel,
                                          float stretch, int* reach) {
  const float lo[3] = {node.lo[0], node.lo[1], node.lo[2]}, hi[3] = {node.hi[0], node.hi[1], node.hi[2]};
  for (int j = 0; j < kWireLanes; ++j) {
    float width = p.base[j];
    for (int k = 0; k < 3; ++k) {
      const float a = p.slope[k][j] * lo[k], b = p.slope[k][j] * hi[k];
      width += a > b ? a : b;
    }
    width = width * 1.0001f + 1e-30f;
    const float radius = max_world + max_pixel * (width > 0.0f ? width : 0.0f);
    float t0 = p.tnear[j], t1 = p.tfar[j];
    for (int k = 0; k < 3; ++k) {
      // Float's rounding, covered with room to spare: a margin of the coordinates' size.
      const float margin = 1e-5f * (std::fabs(lo[k]) + std::fabs(hi[k]) + std::fabs(p.o[k][j])) + 1e-30f;
      const float grow = radius * stretch + margin;
      const float ta = (lo[k] - grow - p.o[k][j]) * p.inverse[k][j], tb = (hi[k] + grow - p.o[k][j]) * p.inverse[k][j];
      const float near_k = ta < tb ? ta : tb, far_k = ta < tb ? tb : ta;
      t0 = near_k > t0 ? near_k : t0;
      t1 = far_k < t1 ? far_k : t1;
    }
    const float slack = 1e-5f * (std::fabs(t0) + std::fabs(t1)) + 1e-30f;
    reach[j] = (t0 <= t1 + slack) & (t0 - radius <= p.best[j] + slack + 1e-5f * std::fabs(p.best[j]));
  }
  int any = 0;
  for (int j = 0; j < kWireLanes; ++j) any |= reach[j];
  return any != 0;
}

void traverse_packet(const WirePlacement& placement, const WorldRay* world, int lanes, const QueryOptions& options,
                     Nearest* keep) {
  const WireSet& set = *placement.blas->wires;
  const std::vector<BoxNode>& nodes = set.tree.nodes;
  const float max_world = set.max_world_radius, max_pixel = set.max_pixel_radius;
  const float stretch = float(placement.stretch * (1.0 + 1e-4));
  LanePacket p;
  TreeRay local[kWireLanes];
  for (int j = 0; j < kWireLanes; ++j) {
    const bool live = j < lanes;
    if (live) local[j] = local_ray(placement, world[j]);
    for (int k = 0; k < 3; ++k) {
      p.o[k][j] = live ? float(local[j].o[k]) : 0.0f;
      // A direction square to an axis: a huge inverse, which the box's bounds turn into +-inf.
      const double d = live ? local[j].d[k] : 1.0;
      p.inverse[k][j] = float(1.0 / (d == 0.0 ? 1e-30 : d));
      p.slope[k][j] = live ? float(local[j].slope[k]) : 0.0f;
    }
    p.tnear[j] = live ? float(local[j].tnear) : 1.0f;
    p.tfar[j] = live ? float(local[j].tfar) : 0.0f;  // an empty range: never reaches a node
    p.base[j] = live ? float(local[j].base) : 0.0f;
    p.best[j] = live ? float(keep[j].limit()) : -INFINITY;
    double dd = 0.0;
    for (int k = 0; k < 3; ++k) {
      p.d[k][j] = live ? float(local[j].d[k]) : 1.0f;
      dd += double(p.d[k][j]) * p.d[k][j];
    }
    p.inverse_dd[j] = float(1.0 / dd);
  }
  p.cone_stretch = float(placement.stretch * (1.0 + 1e-4));
  const BlasContents& contents = placement.blas->contents;
  uint32_t stack[96];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const BoxNode& node = nodes[stack[--top]];
    alignas(64) int reach[kWireLanes];
    if (!reaching_lanes(p, node, max_world, max_pixel, stretch, reach)) continue;
    if (node.count == 0) {
      // The child nearer the first reaching lane's origin on top.
      int first = 0;
      while (!reach[first]) ++first;
      const BoxNode &a = nodes[node.first], &b = nodes[node.first + 1];
      double da = 0.0, db = 0.0;
      for (int k = 0; k < 3; ++k) {
        const double ca = 0.5 * (double(a.lo[k]) + a.hi[k]) - local[first].o[k];
        const double cb = 0.5 * (double(b.lo[k]) + b.hi[k]) - local[first].o[k];
        da += ca * ca;
        db += cb * cb;
      }
      stack[top++] = da <= db ? node.first + 1 : node.first;
      stack[top++] = da <= db ? node.first : node.first + 1;
      continue;
    }
    // Each item once for all the lanes: its entry and filter, the quick test lane by lane, and the
    // exact one, in world space, for the lanes that pass.
    for (uint32_t i = node.first; i < node.first + node.count; ++i) {
      const uint32_t item = set.tree.items[i];
      const auto [e, primitive] = set.locate(item);
      const MeshEntry& entry = contents.meshes[set.entries[e]];
      if (placement.world_geometry && !wanted(options, entry.id, entry.mask)) continue;
      const MeshData& m = *entry.data;
      alignas(64) int pass[kWireLanes];
      const bool points = m.kind == MeshKind::points;
      const float *a_local = m.wire_end(primitive, 0), *b_local = m.wire_end(primitive, 1);
      if (points ? !lanes_near_point(p, a_local, m.world_radius, m.pixel_radius, reach, pass)
                 : !lanes_near_segment(p, a_local, b_local, m.world_radius, m.pixel_radius, reach, pass))
        continue;
      double a[3], b[3];
      to_world(placement.world_from_local, a_local, a);
      if (!points) to_world(placement.world_from_local, b_local, b);
      for (int j = 0; j < lanes; ++j) {
        if (!pass[j]) continue;
        WireHit h;
        bool met;
        if (points) {
          for (int k = 0; k < 3; ++k) h.position[k] = a[k];
          met = point_met(world[j], h.position, m.world_radius, m.pixel_radius, h.t, h.key);
        } else {
          met = segment_met(world[j], a, b, m.world_radius, m.pixel_radius, h.t, h.key, h.position);
        }
        if (!met) continue;
        h.id = placement.world_geometry ? entry.id : placement.id;
        h.part = placement.world_geometry ? primitive : static_cast<uint32_t>(entry.id);
        h.primitive = primitive;
        keep[j].offer(h);
        p.best[j] = float(keep[j].limit());
        if (double(p.best[j]) < keep[j].limit()) p.best[j] = std::nextafter(p.best[j], INFINITY);  // never below it
      }
    }
  }
}

WorldRay world_ray(const Ray& ray, const PixelWidth& width) {
  WorldRay world;
  for (int k = 0; k < 3; ++k) {
    world.o[k] = ray.origin[k];
    world.d[k] = ray.direction[k];
  }
  world.tnear = ray.tnear;
  world.tfar = ray.tfar;
  world.width = width;
  return world;
}

template <class Keep>
void traverse(const Snapshot& snapshot, const Ray& ray, const PixelWidth& width, const QueryOptions& options,
              Keep& keep) {
  const WorldRay world = world_ray(ray, width);
  if (snapshot.wire_placements.size() == 1) {
    const WirePlacement& only = snapshot.wire_placements[0];
    if (only.world_geometry || wanted(options, only.id, only.mask)) traverse_placement(only, world, options, keep);
    return;
  }
  // The top tree over the placements' world boxes, with the largest radii of any.
  TreeRay r;
  for (int k = 0; k < 3; ++k) {
    r.o[k] = world.o[k];
    r.d[k] = world.d[k];
    r.slope[k] = width.slope[k];
  }
  r.tnear = world.tnear;
  r.tfar = world.tfar;
  r.base = width.base;
  r.finish();
  const double max_world = snapshot.wire_max_world_radius, max_pixel = snapshot.wire_max_pixel_radius;
  const std::vector<BoxNode>& nodes = snapshot.wire_top.nodes;
  double least;
  if (!box_reached(r, nodes[0].lo, nodes[0].hi, max_world, max_pixel, 1.0, keep.limit(), least)) return;
  Pending stack[96];
  int top = 0;
  stack[top++] = Pending{0, least};
  while (top > 0) {
    const Pending at = stack[--top];
    if (at.least_key > keep.limit()) continue;
    const BoxNode& node = nodes[at.node];
    if (node.count == 0) {
      for (uint32_t child = node.first; child < node.first + 2; ++child)
        if (box_reached(r, nodes[child].lo, nodes[child].hi, max_world, max_pixel, 1.0, keep.limit(), least))
          stack[top++] = Pending{child, least};
      continue;
    }
    for (uint32_t i = node.first; i < node.first + node.count; ++i) {
      const WirePlacement& placement = snapshot.wire_placements[snapshot.wire_top.items[i]];
      if (!placement.world_geometry && !wanted(options, placement.id, placement.mask)) continue;
      traverse_placement(placement, world, options, keep);
    }
  }
}

// The distance from q to the box, at least (in the box's space).
inline double box_distance(const double q[3], const float lo[3], const float hi[3]) {
  double d2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double below = double(lo[k]) - q[k], above = q[k] - double(hi[k]);
    const double out = std::max({below, above, 0.0});
    d2 += out * out;
  }
  return std::sqrt(d2);
}

struct NearestPoint {
  double best;
  bool found = false;
  WireHit hit{};
  void offer(const WireHit& h) {
    if (h.t > best) return;
    if (found && (h.t == hit.t) && (h.id > hit.id || (h.id == hit.id && h.primitive >= hit.primitive))) return;
    hit = h;
    found = true;
    best = h.t;
  }
};

void nearest_point_in(const WirePlacement& placement, const double q[3], const QueryOptions& options,
                      NearestPoint& keep) {
  const WireSet& set = *placement.blas->wires;
  const BlasContents& contents = placement.blas->contents;
  const glm::dmat4& to_local = placement.local_from_world;
  double local[3];
  for (int k = 0; k < 3; ++k) local[k] = to_local[0][k] * q[0] + to_local[1][k] * q[1] + to_local[2][k] * q[2] + to_local[3][k];
  const std::vector<BoxNode>& nodes = set.tree.nodes;
  // A world distance d is at most d * stretch locally: a box farther than best * stretch is out.
  auto reached = [&](const BoxNode& node) { return box_distance(local, node.lo, node.hi) <= keep.best * placement.stretch; };
  if (!reached(nodes[0])) return;
  uint32_t stack[96];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const BoxNode& node = nodes[stack[--top]];
    if (!reached(node)) continue;  // best may have shrunk since it was pushed
    if (node.count == 0) {
      const uint32_t a = node.first, b = node.first + 1;
      const bool a_first = box_distance(local, nodes[a].lo, nodes[a].hi) <= box_distance(local, nodes[b].lo, nodes[b].hi);
      stack[top++] = a_first ? b : a;
      stack[top++] = a_first ? a : b;
      continue;
    }
    for (uint32_t i = node.first; i < node.first + node.count; ++i) {
      const uint32_t item = set.tree.items[i];
      const auto [e, primitive] = set.locate(item);
      const MeshEntry& entry = contents.meshes[set.entries[e]];
      if (placement.world_geometry && !wanted(options, entry.id, entry.mask)) continue;
      const MeshData& m = *entry.data;
      WireHit h;
      if (m.kind == MeshKind::points) {
        to_world(placement.world_from_local, m.wire_end(primitive, 0), h.position);
      } else {
        double a[3], b[3], e3[3], ee = 0.0, along = 0.0;
        to_world(placement.world_from_local, m.wire_end(primitive, 0), a);
        to_world(placement.world_from_local, m.wire_end(primitive, 1), b);
        for (int k = 0; k < 3; ++k) {
          e3[k] = b[k] - a[k];
          ee += e3[k] * e3[k];
          along += (q[k] - a[k]) * e3[k];
        }
        const double s = ee > 0.0 ? std::min(std::max(along / ee, 0.0), 1.0) : 0.0;
        for (int k = 0; k < 3; ++k) h.position[k] = a[k] + s * e3[k];
      }
      double d2 = 0.0;
      for (int k = 0; k < 3; ++k) d2 += (h.position[k] - q[k]) * (h.position[k] - q[k]);
      h.t = std::sqrt(d2);
      h.key = h.t;
      h.id = placement.world_geometry ? entry.id : placement.id;
      h.part = placement.world_geometry ? primitive : static_cast<uint32_t>(entry.id);
      h.primitive = primitive;
      keep.offer(h);
    }
  }
}

}  // namespace

bool nearest_wire_point(const Snapshot& snapshot, const double q[3], const QueryOptions& options,
                        double best_distance, WireHit& out) {
  if (!snapshot.has_wires()) return false;
  NearestPoint keep{best_distance};
  const std::vector<BoxNode>& nodes = snapshot.wire_top.nodes;
  uint32_t stack[96];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const BoxNode& node = nodes[stack[--top]];
    if (box_distance(q, node.lo, node.hi) > keep.best) continue;
    if (node.count == 0) {
      stack[top++] = node.first + 1;
      stack[top++] = node.first;
      continue;
    }
    for (uint32_t i = node.first; i < node.first + node.count; ++i) {
      const WirePlacement& placement = snapshot.wire_placements[snapshot.wire_top.items[i]];
      if (!placement.world_geometry && !wanted(options, placement.id, placement.mask)) continue;
      nearest_point_in(placement, q, options, keep);
    }
  }
  if (keep.found) out = keep.hit;
  return keep.found;
}

bool nearest_wire(const Snapshot& snapshot, const Ray& ray, const PixelWidth& width, const QueryOptions& options,
                  double best_key, WireHit& out) {
  if (!snapshot.has_wires()) return false;
  Nearest keep;
  keep.best_key = best_key;
  traverse(snapshot, ray, width, options, keep);
  if (keep.found) out = keep.hit;
  return keep.found;
}

void all_wires(const Snapshot& snapshot, const Ray& ray, const PixelWidth& width, const QueryOptions& options,
               std::vector<WireHit>& out) {
  out.clear();
  if (!snapshot.has_wires()) return;
  Every keep{out};
  traverse(snapshot, ray, width, options, keep);
}

void write_wire_hit(const WireHit& wire, const Ray& ray, rp_hit& hit) {
  hit = rp_hit{};
  hit.id = wire.id;
  hit.part = wire.part;
  hit.primitive = wire.primitive;
  hit.distance = static_cast<float>(wire.t);
  double toward[3], length = 0.0;
  for (int k = 0; k < 3; ++k) {
    hit.position[k] = static_cast<float>(wire.position[k]);
    toward[k] = double(ray.origin[k]) - wire.position[k];
    length += toward[k] * toward[k];
  }
  length = std::sqrt(length);
  for (int k = 0; k < 3; ++k)
    hit.normal[k] = length > 0.0 ? static_cast<float>(toward[k] / length) : -ray.direction[k];
}

namespace {

constexpr size_t kWireSmallBatch = 256;
constexpr size_t kWireQueriesPerTask = 64;

template <class Body>
void for_queries(Context& context, size_t count, const Body& body) {
  if (count <= kWireSmallBatch) {
    body(0, count);
    return;
  }
  context.parallel_for(tbb::blocked_range<size_t>(0, count, kWireQueriesPerTask),
                       [&](const tbb::blocked_range<size_t>& r) { body(r.begin(), r.end()); });
}

}  // namespace

template <class Rays>
void pick_wires(Context& context, const Snapshot& snapshot, const Rays& rays, const WidthSource& widths, size_t count,
                rp_hit* hits, const QueryOptions& options, const uint32_t* order) {
  if (order && snapshot.wire_placements.size() == 1) {
    // Neighbouring queries through the one tree, in packets.
    const WirePlacement& only = snapshot.wire_placements[0];
    if (!only.world_geometry && !wanted(options, only.id, only.mask)) return;
    for_queries(context, count, [&](size_t begin, size_t end) {
      for (size_t first = begin; first < end; first += kWireLanes) {
        WorldRay world[kWireLanes];
        Ray ray[kWireLanes];
        size_t index[kWireLanes];
        Nearest keep[kWireLanes];
        int lanes = 0;
        for (size_t j = first; j < std::min(end, first + kWireLanes); ++j) {
          const size_t i = order[j];
          if (rays.make(i, ray[lanes]) != RayStatus::ok) continue;
          world[lanes] = world_ray(ray[lanes], widths.of(ray[lanes]));
          keep[lanes].best_key = hits[i].id == RP_INVALID_ID ? INFINITY : double(hits[i].distance);
          index[lanes++] = i;
        }
        if (lanes == 0) continue;
        traverse_packet(only, world, lanes, options, keep);
        for (int j = 0; j < lanes; ++j)
          if (keep[j].found) write_wire_hit(keep[j].hit, ray[j], hits[index[j]]);
      }
    });
    return;
  }
  for_queries(context, count, [&](size_t begin, size_t end) {
    for (size_t j = begin; j < end; ++j) {
      const size_t i = order ? order[j] : j;
      Ray ray;
      if (rays.make(i, ray) != RayStatus::ok) continue;
      rp_hit& hit = hits[i];
      const double best = hit.id == RP_INVALID_ID ? INFINITY : double(hit.distance);
      WireHit wire;
      if (nearest_wire(snapshot, ray, widths.of(ray), options, best, wire)) write_wire_hit(wire, ray, hit);
    }
  });
}
template void pick_wires(Context&, const Snapshot&, const ClickRays&, const WidthSource&, size_t, rp_hit*,
                         const QueryOptions&, const uint32_t*);
template void pick_wires(Context&, const Snapshot&, const WorldRays&, const WidthSource&, size_t, rp_hit*,
                         const QueryOptions&, const uint32_t*);

template <class Rays>
void all_wires_into(Context& context, const Snapshot& snapshot, const Rays& rays, const WidthSource& widths,
                    size_t count, size_t max_hits, rp_hit* hits, const QueryOptions& options) {
  for_queries(context, count, [&](size_t begin, size_t end) {
    std::vector<WireHit> wires;
    struct Entry {
      double key;
      bool wire;
      rp_hit hit;
    };
    std::vector<Entry> merged;
    for (size_t i = begin; i < end; ++i) {
      Ray ray;
      if (rays.make(i, ray) != RayStatus::ok) continue;
      all_wires(snapshot, ray, widths.of(ray), options, wires);
      if (wires.empty()) continue;
      rp_hit* slots = hits + i * max_hits;
      merged.clear();
      for (size_t j = 0; j < max_hits && slots[j].id != RP_INVALID_ID; ++j)
        merged.push_back(Entry{double(slots[j].distance), false, slots[j]});
      for (const WireHit& w : wires) {
        Entry entry{w.key, true, {}};
        write_wire_hit(w, ray, entry.hit);
        merged.push_back(entry);
      }
      // By where each is met; a point or line first on a tie, then the smaller id.
      std::stable_sort(merged.begin(), merged.end(), [](const Entry& a, const Entry& b) {
        if (a.key != b.key) return a.key < b.key;
        if (a.wire != b.wire) return a.wire;
        return a.hit.id < b.hit.id;
      });
      size_t kept = 0;
      for (const Entry& entry : merged) {
        if (kept == max_hits) break;
        bool seen = false;
        for (size_t j = 0; j < kept && !seen; ++j) seen = slots[j].id == entry.hit.id;
        if (!seen) slots[kept++] = entry.hit;
      }
      for (size_t j = kept; j < max_hits; ++j) {
        slots[j] = rp_hit{};
        slots[j].id = RP_INVALID_ID;
        slots[j].distance = INFINITY;
      }
    }
  });
}
template void all_wires_into(Context&, const Snapshot&, const ClickRays&, const WidthSource&, size_t, size_t,
                             rp_hit*, const QueryOptions&);
template void all_wires_into(Context&, const Snapshot&, const WorldRays&, const WidthSource&, size_t, size_t,
                             rp_hit*, const QueryOptions&);

}  // namespace rp
