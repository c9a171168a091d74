// The double-precision brute-force reference that the differential and cross-ISA tests hold
// raypick against, with the random scenes and cameras they draw.
//
// The reference classifies each object for each ray as a definite hit, a definite miss or
// ambiguous (the ray grazes its silhouette or an edge within a margin computed from float
// rounding at that scale). Every raypick answer must either agree with the reference's nearest
// definite hit, or be explained: a near-tie between objects, or a graze. Anything else fails.
#pragma once

#include "support.hpp"

#include <glm/ext/matrix_clip_space.hpp>
#include <glm/gtc/quaternion.hpp>

#include <algorithm>
#include <cstdio>
#include <random>
#include <type_traits>

namespace rptest {

using dvec3 = glm::dvec3;

// Relative size of float rounding at the scales of these scenes, with room for a few operations.
constexpr double kRelative = 1e-5;

struct Scenery {
  std::vector<rp_sphere> spheres;
  std::vector<rp_aabb> aabbs;
  std::vector<rp_obb> obbs;
  std::vector<glm::dmat3> obb_axes;  // reference rotation of each OBB, from its normalised quaternion
  std::vector<rp_capsule> capsules;
  std::vector<rp_cylinder> cylinders;
  std::vector<rp_tapered_capsule> tapered_capsules;
  std::vector<rp_tapered_cylinder> tapered_cylinders;
  struct Mesh {
    std::vector<float> vertices;
    std::vector<uint32_t> indices;
    rp_id id;
  };
  std::vector<Mesh> meshes;
};

struct Candidate {
  rp_id id = RP_INVALID_ID;
  uint32_t primitive = 0;
  double t = INFINITY;
  dvec3 normal{0};
  bool ambiguous = false;         // a graze: raypick may hit or miss this object
  bool normal_ambiguous = false;  // on an edge between two faces
};

inline double length_scale(const dvec3& origin, const dvec3& where) {
  return 1.0 + glm::length(origin) + glm::length(where);
}

// Nearest root in [tmin, tmax] of the ray against the sphere of radius r; false if none.
inline bool sphere_root(const dvec3& o, const dvec3& d, const dvec3& c, double r, double tmin, double tmax, double& t) {
  const dvec3 f = o - c;
  const double b = glm::dot(f, d);
  const dvec3 perpendicular = f - b * d;
  const double h2 = r * r - glm::dot(perpendicular, perpendicular);
  if (h2 < 0) return false;
  const double h = std::sqrt(h2);
  if (-b - h >= tmin && -b - h <= tmax)
    t = -b - h;
  else if (-b + h >= tmin && -b + h <= tmax)
    t = -b + h;
  else
    return false;
  return true;
}

// Slab test in double; returns the face axis in `axis` and whether the entry/exit was nearly tied
// between two axes.
inline bool box_hit(const dvec3& o, const dvec3& d, const dvec3& lo, const dvec3& hi, double tmin, double tmax,
                    double& t, int& axis, double& tie) {
  double enter = -INFINITY, leave = INFINITY, enter2 = -INFINITY, leave2 = INFINITY;
  int enter_axis = 0, leave_axis = 0;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0) {
      if (o[k] < lo[k] || o[k] > hi[k]) return false;
      continue;
    }
    double a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
    if (a > b) std::swap(a, b);
    if (a > enter) {
      enter2 = enter;
      enter = a;
      enter_axis = k;
    } else
      enter2 = std::max(enter2, a);
    if (b < leave) {
      leave2 = leave;
      leave = b;
      leave_axis = k;
    } else
      leave2 = std::min(leave2, b);
  }
  if (enter > leave) return false;
  if (enter >= tmin) {
    t = enter;
    axis = enter_axis;
    tie = enter - enter2;
  } else {
    t = leave;
    axis = leave_axis;
    tie = leave2 - leave;
  }
  return t >= tmin && t <= tmax;
}

// Where the ray (d unit) lies inside the capsule or capped cylinder of axis a-b and radius r, with
// the ends pushed out by `extend` along the axis (a cylinder's): [enter, leave]; false if nowhere.
inline bool swept_interval(const dvec3& o, const dvec3& d, const dvec3& a, const dvec3& b, double r, bool capsule,
                           double extend, double& enter, double& leave) {
  const dvec3 axis = b - a;
  const double length = glm::length(axis);
  enter = INFINITY;
  leave = -INFINITY;
  if (length == 0) {  // a capsule that is a sphere
    const dvec3 f = o - a;
    const double along = -glm::dot(f, d), h2 = r * r - glm::dot(f + along * d, f + along * d);
    if (h2 < 0) return false;
    enter = along - std::sqrt(h2);
    leave = along + std::sqrt(h2);
    return true;
  }
  const dvec3 u = axis / length;
  const dvec3 f = o - a;
  const double fu = glm::dot(f, u), du = glm::dot(d, u);
  const dvec3 fp = f - fu * u, dp = d - du * u;
  const double A = glm::dot(dp, dp);
  // The infinite cylinder.
  double c0 = -INFINITY, c1 = INFINITY;
  if (A > 1e-300) {
    const double mid = -glm::dot(fp, dp) / A;
    const dvec3 q = fp + mid * dp;
    const double g2 = r * r - glm::dot(q, q);
    if (g2 < 0) {
      c0 = INFINITY;
      c1 = -INFINITY;
    } else {
      c0 = mid - std::sqrt(g2 / A);
      c1 = mid + std::sqrt(g2 / A);
    }
  } else if (glm::dot(fp, fp) > r * r) {
    c0 = INFINITY;
    c1 = -INFINITY;
  }
  // Between the end planes.
  double s0 = -INFINITY, s1 = INFINITY;
  const double lo = -extend, hi = length + extend;
  if (du != 0) {
    s0 = std::min((lo - fu) / du, (hi - fu) / du);
    s1 = std::max((lo - fu) / du, (hi - fu) / du);
  } else if (fu < lo || fu > hi) {
    s0 = INFINITY;
    s1 = -INFINITY;
  }
  const double b0 = std::max(c0, s0), b1 = std::min(c1, s1);
  if (b0 <= b1) {
    enter = b0;
    leave = b1;
  }
  if (capsule)
    for (const dvec3& c : {a, b}) {
      const dvec3 g = o - c;
      const double along = -glm::dot(g, d), h2 = r * r - glm::dot(g + along * d, g + along * d);
      if (h2 < 0) continue;
      enter = std::min(enter, along - std::sqrt(h2));
      leave = std::max(leave, along + std::sqrt(h2));
    }
  return enter <= leave;
}

// Where along the ray (d unit) a convex function g of the point is <= level, searched within
// [lo, hi]: its minimum by golden section, then each crossing by bisection. A second way to the
// tapered shapes' intervals, independent of raypick's: g is only "how far outside".
template <class G>
bool convex_interval(const dvec3& o, const dvec3& d, double lo, double hi, const G& g, double level, double& enter,
                     double& leave) {
  auto f = [&](double s) { return g(o + s * d) - level; };
  const double ratio = 0.6180339887498949;
  double a = lo, b = hi, x1 = b - ratio * (b - a), x2 = a + ratio * (b - a), f1 = f(x1), f2 = f(x2);
  for (int i = 0; i < 120 && b - a > 1e-13 * (1 + std::fabs(a)); ++i) {
    if (f1 <= f2) {
      b = x2, x2 = x1, f2 = f1, x1 = b - ratio * (b - a), f1 = f(x1);
    } else {
      a = x1, x1 = x2, f1 = f2, x2 = a + ratio * (b - a), f2 = f(x2);
    }
  }
  const double best = f1 <= f2 ? x1 : x2;
  if (f(best) > 0) return false;
  auto crossing = [&](double inside, double outside) {
    if (f(outside) <= 0) return outside;
    for (int i = 0; i < 64; ++i) {
      const double mid = 0.5 * (inside + outside);
      (f(mid) <= 0 ? inside : outside) = mid;
    }
    return inside;
  };
  enter = crossing(best, lo);
  leave = crossing(best, hi);
  return true;
}

// How far outside the hull of the sphere (a, ra) and the sphere (b, rb) p is: the least, over the
// spheres along a-b whose radius runs from ra to rb, of the distance beyond them. With x along the
// axis and y across it, that distance is least where (x - x*) / y = tan of the tangent cone's half
// angle, x* clamped to the segment.
inline double outside_tapered_capsule(const dvec3& p, const dvec3& a, const dvec3& b, double ra, double rb) {
  const double length = glm::length(b - a);
  if (length == 0) return glm::length(p - a) - std::max(ra, rb);
  const dvec3 u = (b - a) / length;
  const double x = glm::dot(p - a, u), y = glm::length((p - a) - x * u);
  auto gap = [&](double at) { return std::hypot(x - at, y) - (ra + (rb - ra) * at / length); };
  double best = std::min(gap(0), gap(length));
  const double sine = (ra - rb) / length;
  if (std::fabs(sine) < 1)
    best = std::min(best, gap(std::clamp(x - y * sine / std::sqrt(1 - sine * sine), 0.0, length)));
  return best;
}

// The same for the capped cone frustum: beyond its side (across the axis), or beyond a disc's plane.
inline double outside_tapered_cylinder(const dvec3& p, const dvec3& a, const dvec3& b, double ra, double rb) {
  const double length = glm::length(b - a);
  const dvec3 u = (b - a) / length;
  const double s = glm::dot(p - a, u);
  const double across = glm::length((p - a) - s * u) - (ra + (rb - ra) * s / length);
  return std::max({across, -s, s - length});
}

// The entry when in [tmin, tmax], else the exit (a ray from inside).
inline bool convex_root(double enter, double leave, double tmin, double tmax, double& t) {
  if (enter >= tmin && enter <= tmax)
    t = enter;
  else if (leave >= tmin && leave <= tmax)
    t = leave;
  else
    return false;
  return true;
}

// Classifies one object from its exact, inflated and deflated tests.
inline void classify(bool exact, bool inflated, bool deflated, Candidate& c) {
  c.ambiguous = inflated != deflated || exact != deflated;
}

class Reference {
 public:
  explicit Reference(const Scenery& scenery) : scenery_(scenery) {}

  // All objects the ray may hit, nearest definite first.
  std::vector<Candidate> trace(dvec3 o, dvec3 d, double tmin, double tmax) const {
    d = glm::normalize(d);
    std::vector<Candidate> out;
    for (const rp_sphere& sp : scenery_.spheres) {
      const dvec3 c(sp.center[0], sp.center[1], sp.center[2]);
      const double eps = kRelative * length_scale(o, c);
      double t = 0, t_in = 0, t_out = 0;
      const bool exact = sphere_root(o, d, c, sp.radius, tmin, tmax, t);
      const bool inflated = sphere_root(o, d, c, sp.radius + eps, tmin - eps, tmax + eps, t_in);
      const bool deflated = sp.radius > eps && sphere_root(o, d, c, sp.radius - eps, tmin + eps, tmax - eps, t_out);
      if (!exact && !inflated) continue;
      Candidate cand;
      cand.id = sp.id;
      cand.t = exact ? t : t_in;
      classify(exact, inflated, deflated, cand);
      // An origin on the surface makes near and far root ambiguous.
      if (std::fabs(glm::length(o - c) - sp.radius) <= eps) cand.ambiguous = true;
      const dvec3 n = glm::normalize(o + cand.t * d - c);
      cand.normal = glm::dot(n, d) > 0 ? -n : n;
      out.push_back(cand);
    }
    for (const rp_aabb& b : scenery_.aabbs)
      add_box(out, b.id, o, d, tmin, tmax, dvec3(b.min[0], b.min[1], b.min[2]), dvec3(b.max[0], b.max[1], b.max[2]),
              glm::dmat3(1.0), dvec3(0));
    for (size_t i = 0; i < scenery_.obbs.size(); ++i) {
      const rp_obb& b = scenery_.obbs[i];
      const dvec3 h(b.half_extents[0], b.half_extents[1], b.half_extents[2]);
      add_box(out, b.id, o, d, tmin, tmax, -h, h, scenery_.obb_axes[i], dvec3(b.center[0], b.center[1], b.center[2]));
    }
    for (const rp_capsule& c : scenery_.capsules) add_swept(out, c.id, o, d, tmin, tmax, c.a, c.b, c.radius, true);
    for (const rp_cylinder& c : scenery_.cylinders) add_swept(out, c.id, o, d, tmin, tmax, c.a, c.b, c.radius, false);
    for (const rp_tapered_capsule& c : scenery_.tapered_capsules)
      add_tapered(out, c.id, o, d, tmin, tmax, c.a, c.b, c.radius_a, c.radius_b, true);
    for (const rp_tapered_cylinder& c : scenery_.tapered_cylinders)
      add_tapered(out, c.id, o, d, tmin, tmax, c.a, c.b, c.radius_a, c.radius_b, false);
    for (const Scenery::Mesh& m : scenery_.meshes) add_mesh(out, m, o, d, tmin, tmax);
    return out;
  }

  // A tapered capsule or cylinder through its "how far outside" function: exact (level 0),
  // inflated and deflated by the rounding at its distance.
  static void add_tapered(std::vector<Candidate>& out, rp_id id, const dvec3& o, const dvec3& d, double tmin,
                          double tmax, const float* fa, const float* fb, double ra, double rb, bool capsule) {
    const dvec3 a(fa[0], fa[1], fa[2]), b(fb[0], fb[1], fb[2]);
    auto g = [&](const dvec3& p) {
      return capsule ? outside_tapered_capsule(p, a, b, ra, rb) : outside_tapered_cylinder(p, a, b, ra, rb);
    };
    // Only within the ball around the middle that holds the shape.
    const dvec3 middle = 0.5 * (a + b);
    const double reach = 0.5 * glm::length(b - a) + std::max(ra, rb);
    const double along = glm::dot(middle - o, d);
    const double miss2 = glm::dot(middle - o - along * d, middle - o - along * d);
    const double eps = kRelative * length_scale(o, middle) + 1e-6 * glm::length(b - a);
    if (miss2 > (reach + 2 * eps) * (reach + 2 * eps)) return;
    const double chord = std::sqrt((reach + 2 * eps) * (reach + 2 * eps) - miss2);
    const double lo = along - chord, hi = along + chord;
    double e = 0, l = 0, t = 0, t_in = 0, t_out = 0;
    const bool exact = convex_interval(o, d, lo, hi, g, 0.0, e, l) && convex_root(e, l, tmin, tmax, t);
    const bool inflated =
        convex_interval(o, d, lo, hi, g, eps, e, l) && convex_root(e, l, tmin - eps, tmax + eps, t_in);
    const bool deflated = std::max(ra, rb) > 2 * eps && convex_interval(o, d, lo, hi, g, -eps, e, l) &&
                          convex_root(e, l, tmin + eps, tmax - eps, t_out);
    if (!exact && !inflated) return;
    Candidate cand;
    cand.id = id;
    cand.t = exact ? t : t_in;
    classify(exact, inflated, deflated, cand);
    // An origin on the surface, or a rim or apex where the normal turns.
    if (std::fabs(g(o)) <= eps) cand.ambiguous = true;
    const dvec3 x = o + cand.t * d;
    const double step = 1e-6 * (1 + glm::length(b - a) + std::max(ra, rb));
    dvec3 n;
    for (int k = 0; k < 3; ++k) {
      dvec3 dx(0);
      dx[k] = step;
      n[k] = g(x + dx) - g(x - dx);
    }
    const double length_n = glm::length(n);
    n = length_n > 0 ? n / length_n : dvec3(0, 0, 1);
    if (!capsule) {
      const double length = glm::length(b - a);
      const dvec3 u = (b - a) / length;
      const double s = glm::dot(x - a, u);
      const double side = glm::length((x - a) - s * u) - (ra + (rb - ra) * s / length);
      const double to_disc = std::min(std::fabs(s), std::fabs(s - length));
      cand.normal_ambiguous = std::fabs(side) <= 1e3 * eps && to_disc <= 1e3 * eps;
    }
    cand.normal_ambiguous |= length_n < 1e-3 * step;
    cand.normal = glm::dot(n, d) > 0 ? -n : n;
    out.push_back(cand);
  }

  // A capsule or a capped cylinder, as exact, inflated and deflated (radius and ends) by the
  // rounding at its distance.
  static void add_swept(std::vector<Candidate>& out, rp_id id, const dvec3& o, const dvec3& d, double tmin, double tmax,
                        const float* fa, const float* fb, double r, bool capsule) {
    const dvec3 a(fa[0], fa[1], fa[2]), b(fb[0], fb[1], fb[2]);
    const double eps = kRelative * length_scale(o, 0.5 * (a + b)) + 1e-6 * glm::length(b - a);
    const double shrink = std::min(eps, 0.5 * r);
    const double end_shrink = capsule ? 0.0 : -std::min(eps, 0.25 * glm::length(b - a));
    double e = 0, l = 0, t = 0, t_in = 0, t_out = 0;
    const bool exact = swept_interval(o, d, a, b, r, capsule, 0.0, e, l) && convex_root(e, l, tmin, tmax, t);
    const bool inflated = swept_interval(o, d, a, b, r + eps, capsule, capsule ? 0.0 : eps, e, l) &&
                          convex_root(e, l, tmin - eps, tmax + eps, t_in);
    const bool deflated = swept_interval(o, d, a, b, r - shrink, capsule, end_shrink, e, l) &&
                          convex_root(e, l, tmin + eps, tmax - eps, t_out);
    if (!exact && !inflated) return;
    Candidate cand;
    cand.id = id;
    cand.t = exact ? t : t_in;
    classify(exact, inflated, deflated, cand);
    // An origin on the surface: entry and exit are both near 0.
    const bool near_inflated =
        swept_interval(o, d, a, b, r + eps, capsule, capsule ? 0.0 : eps, e, l) && e <= eps && l >= -eps;
    const bool well_inside = swept_interval(o, d, a, b, r - shrink, capsule, end_shrink, e, l) && e < -eps && l > eps;
    if (near_inflated && !well_inside) cand.ambiguous = true;
    const dvec3 x = o + cand.t * d, axis = b - a;
    const double length2 = glm::dot(axis, axis);
    const double y = length2 > 0 ? glm::dot(x - a, axis) / length2 : 0.0;
    dvec3 n;
    if (capsule) {
      n = x - (a + std::clamp(y, 0.0, 1.0) * axis);
    } else {
      const dvec3 radial = x - (a + y * axis);
      const double to_side = std::fabs(glm::length(radial) - r);
      const double to_cap = std::min(std::fabs(y), std::fabs(1 - y)) * std::sqrt(length2);
      n = to_cap < to_side ? (y < 0.5 ? -axis : axis) : radial;
      cand.normal_ambiguous = std::fabs(to_cap - to_side) <= 10 * eps;
    }
    n = glm::normalize(n);
    cand.normal = glm::dot(n, d) > 0 ? -n : n;
    out.push_back(cand);
  }

 private:
  // A box [lo, hi] in a frame with the given axes (columns) and center.
  static void add_box(std::vector<Candidate>& out, rp_id id, const dvec3& o, const dvec3& d, double tmin, double tmax,
                      const dvec3& lo, const dvec3& hi, const glm::dmat3& axes, const dvec3& center) {
    const glm::dmat3 to_local = glm::transpose(axes);
    const dvec3 ol = to_local * (o - center), dl = to_local * d;
    const double eps = kRelative * length_scale(o, center + hi);
    dvec3 shrink;
    for (int k = 0; k < 3; ++k) shrink[k] = std::min(eps, 0.5 * (hi[k] - lo[k]));
    double t = 0, t_in = 0, t_out = 0, tie = 0, tie_in = 0, tie_out = 0;
    int axis = 0, axis_in = 0, axis_out = 0;
    const bool exact = box_hit(ol, dl, lo, hi, tmin, tmax, t, axis, tie);
    const bool inflated = box_hit(ol, dl, lo - eps, hi + eps, tmin - eps, tmax + eps, t_in, axis_in, tie_in);
    const bool deflated = box_hit(ol, dl, lo + shrink, hi - shrink, tmin + eps, tmax - eps, t_out, axis_out, tie_out);
    if (!exact && !inflated) return;
    Candidate cand;
    cand.id = id;
    cand.t = exact ? t : t_in;
    classify(exact, inflated, deflated, cand);
    const int face = exact ? axis : axis_in;
    dvec3 n(0);
    n[face] = dl[face] > 0 ? -1 : 1;
    cand.normal = axes * n;
    cand.normal_ambiguous = (exact ? tie : tie_in) <= 10 * eps;
    // An origin on the surface: the entry may count as behind or ahead.
    if (box_hit(ol, dl, lo - eps, hi + eps, -INFINITY, INFINITY, t_in, axis_in, tie_in) &&
        !box_hit(ol, dl, lo + shrink, hi - shrink, -eps, eps, t_out, axis_out, tie_out) &&
        box_hit(ol, dl, lo - eps, hi + eps, -eps, eps, t_in, axis_in, tie_in))
      cand.ambiguous = true;
    out.push_back(cand);
  }

  static void add_mesh(std::vector<Candidate>& out, const Scenery::Mesh& m, const dvec3& o, const dvec3& d, double tmin,
                       double tmax) {
    for (size_t tri = 0; tri * 3 < m.indices.size(); ++tri) {
      dvec3 p[3];
      for (int k = 0; k < 3; ++k) {
        const float* v = &m.vertices[3 * m.indices[3 * tri + k]];
        p[k] = dvec3(v[0], v[1], v[2]);
      }
      const dvec3 normal = glm::cross(p[1] - p[0], p[2] - p[0]);
      const double area2 = glm::length(normal);
      if (area2 == 0) continue;
      const dvec3 nhat = normal / area2;
      const double denominator = glm::dot(nhat, d);
      const double eps = kRelative * length_scale(o, p[0]);
      if (std::fabs(denominator) < 1e-9) continue;  // parallel to the plane
      const double t = glm::dot(nhat, p[0] - o) / denominator;
      const dvec3 x = o + t * d;
      // Signed distance of x from each edge, inside positive.
      double edge_distance[3];
      for (int k = 0; k < 3; ++k) {
        const dvec3 a = p[k], b = p[(k + 1) % 3];
        edge_distance[k] = glm::dot(glm::cross(b - a, x - a), nhat) / glm::length(b - a);
      }
      const double inside = std::min({edge_distance[0], edge_distance[1], edge_distance[2]});
      // A ray at a grazing angle turns a small position error into a large distance error.
      const double slack = eps / std::max(std::fabs(denominator), 1e-3);
      const bool exact = inside >= 0 && t >= tmin && t <= tmax;
      const bool inflated = inside >= -slack && t >= tmin - slack && t <= tmax + slack;
      const bool deflated = inside >= slack && t >= tmin + slack && t <= tmax - slack;
      if (!inflated) continue;
      Candidate cand;
      cand.id = m.id;
      cand.primitive = static_cast<uint32_t>(tri);
      cand.t = t;
      classify(exact, inflated, deflated, cand);
      cand.normal = denominator > 0 ? -nhat : nhat;
      out.push_back(cand);
    }
  }

  const Scenery& scenery_;
};

struct Tally {
  size_t rays = 0, hits = 0, agree = 0, explained = 0, failed = 0;
  double worst_distance = 0, worst_position = 0, worst_normal = 0;
};

// Checks one raypick answer against the reference candidates.
inline void judge(const std::vector<Candidate>& candidates, const rp_hit& hit, const dvec3& o, const dvec3& d_raw,
                  Tally& tally, const char* what) {
  const dvec3 d = glm::normalize(d_raw);
  ++tally.rays;
  const Candidate* nearest = nullptr;  // nearest definite hit
  for (const Candidate& c : candidates)
    if (!c.ambiguous && (!nearest || c.t < nearest->t)) nearest = &c;
  auto tolerance = [&](double t) { return 1e-4 * (t + 1.0 + glm::length(o) * 1e-1); };

  if (hit.id == RP_INVALID_ID) {
    if (!nearest) {
      ++tally.agree;
      return;
    }
    ++tally.failed;
    ADD_FAILURE() << what << ": raypick missed, reference hits id " << nearest->id << " at t=" << nearest->t;
    return;
  }
  ++tally.hits;
  // Among the candidates for the id raypick reports, the one whose t is closest to its distance.
  const Candidate* same = nullptr;
  for (const Candidate& c : candidates)
    if (c.id == hit.id && (!same || std::fabs(c.t - hit.distance) < std::fabs(same->t - hit.distance))) same = &c;
  // Along a graze the distance is ill-conditioned (a position error e moves it by about
  // sqrt(2 r e)): an ambiguous candidate allows more.
  auto allowed = [&](const Candidate& c) {
    return c.ambiguous ? std::max(tolerance(c.t), 1e-3 * (c.t + glm::length(o))) : tolerance(c.t);
  };
  if (!same || std::fabs(same->t - hit.distance) > allowed(*same)) {
    ++tally.failed;
    ADD_FAILURE() << what << ": raypick hit id " << hit.id << " at " << hit.distance
                  << ", which the reference does not hit there" << (same ? " (reference t " : "")
                  << (same ? std::to_string(same->t) + ")" : "");
    return;
  }
  const bool nearest_agrees =
      nearest && nearest->id == hit.id && std::fabs(nearest->t - hit.distance) <= tolerance(nearest->t);
  if (!nearest_agrees) {
    // Explained only if nothing definite lies clearly in front of what raypick reports.
    if (nearest && nearest->t < hit.distance - tolerance(nearest->t)) {
      ++tally.failed;
      ADD_FAILURE() << what << ": raypick hit id " << hit.id << " at " << hit.distance << " but id " << nearest->id
                    << " is definitely nearer at " << nearest->t;
      return;
    }
    ++tally.explained;
  } else {
    ++tally.agree;
  }
  // Values of the hit, against the candidate it matched.
  const double distance_error = std::fabs(same->t - hit.distance) / (same->t + 1.0);
  const dvec3 position = o + same->t * d;
  const double position_error =
      glm::length(dvec3(hit.position[0], hit.position[1], hit.position[2]) - position) / (glm::length(position) + 1.0);
  tally.worst_distance = std::max(tally.worst_distance, distance_error);
  tally.worst_position = std::max(tally.worst_position, position_error);
  EXPECT_LE(position_error, same->ambiguous ? 1e-2 : 1e-4) << what;  // a graze: see allowed()
  const dvec3 normal(hit.normal[0], hit.normal[1], hit.normal[2]);
  EXPECT_NEAR(glm::length(normal), 1.0, 1e-5) << what;
  if (!same->normal_ambiguous && !same->ambiguous) {
    const double normal_error = glm::length(normal - same->normal);
    tally.worst_normal = std::max(tally.worst_normal, normal_error);
    EXPECT_LE(normal_error, 1e-2) << what << " id " << hit.id;
  }
}

struct CameraCase {
  rp_camera camera;
  double near_depth, far_depth;
  bool infinite;
  const char* name;
};

// Where random cameras look from: a target within +-target of 0 in each coordinate, the eye
// distance from it. The defaults are the differential test's (and its vectors').
struct CameraSpan {
  float target = 10, nearest = 30, farthest = 120;
};

inline CameraCase random_camera(std::mt19937_64& rng, int kind, const CameraSpan& span = {}) {
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  auto uniform = [&](float a, float b) { return a + (b - a) * unit(rng); };
  const float width = uniform(200, 1920), height = uniform(200, 1080);
  const float aspect = width / height;
  const float distance = uniform(span.nearest, span.farthest), azimuth = uniform(0, 6.2831853f),
              elevation = uniform(-1.0f, 1.0f);
  const glm::vec3 target{uniform(-span.target, span.target), uniform(-span.target, span.target),
                         uniform(-span.target, span.target)};  // braces: in order
  const glm::vec3 eye = target + distance * glm::vec3(std::cos(elevation) * std::cos(azimuth), std::sin(elevation),
                                                      std::cos(elevation) * std::sin(azimuth));
  const float fov = glm::radians(uniform(30, 100));
  const float n = uniform(0.05f, 2.0f), f = uniform(150, 400);
  const float extent = uniform(20, 60);
  const glm::mat4 rh = glm::lookAt(eye, target, glm::vec3(0, 1, 0));
  CameraCase c;
  c.infinite = false;
  uint32_t flags = unit(rng) < 0.5f ? RP_CAMERA_Y_UP : 0;
  glm::mat4 view = rh, projection;
  switch (kind) {
    case 0:
      projection = glm::perspective(fov, aspect, n, f);
      c.near_depth = -1;
      c.far_depth = 1;
      c.name = "perspective";
      break;
    case 1:
      projection = glm::perspectiveZO(fov, aspect, n, f);
      c.near_depth = 0;
      c.far_depth = 1;
      flags |= RP_CAMERA_DEPTH_ZERO_TO_ONE;
      c.name = "perspective [0,1]";
      break;
    case 2:
      projection = glm::perspectiveZO(fov, aspect, f, n);
      c.near_depth = 1;
      c.far_depth = 0;
      flags |= RP_CAMERA_DEPTH_ZERO_TO_ONE;
      c.name = "reversed-Z";
      break;
    case 3:
      projection = glm::infinitePerspective(fov, aspect, n);
      c.near_depth = -1;
      c.far_depth = 1;
      c.infinite = true;
      c.name = "infinite far";
      break;
    case 4: {
      const float focal = 1.0f / std::tan(fov / 2);
      projection = glm::mat4(0.0f);
      projection[0][0] = focal / aspect;
      projection[1][1] = focal;
      projection[2][3] = -1;
      projection[3][2] = n;
      c.near_depth = 1;
      c.far_depth = 0;
      c.infinite = true;
      flags |= RP_CAMERA_DEPTH_ZERO_TO_ONE;
      c.name = "reversed-Z infinite";
      break;
    }
    case 5:
      projection = glm::ortho(-extent * aspect, extent * aspect, -extent, extent, n, f);
      c.near_depth = -1;
      c.far_depth = 1;
      c.name = "orthographic";
      break;
    case 6:
      projection = glm::orthoZO(-extent * aspect, extent * aspect, -extent, extent, f, n);
      c.near_depth = 1;
      c.far_depth = 0;
      flags |= RP_CAMERA_DEPTH_ZERO_TO_ONE;
      c.name = "orthographic reversed-Z";
      break;
    case 7: {
      const float top = n * std::tan(fov / 2), shift = uniform(-0.5f, 0.5f) * top;
      projection = glm::frustum(-top * aspect + shift, top * aspect + shift, -top - shift, top - shift, n, f);
      c.near_depth = -1;
      c.far_depth = 1;
      c.name = "off-axis";
      break;
    }
    default:
      view = glm::lookAtLH(eye, target, glm::vec3(0, 1, 0));
      projection = glm::perspectiveLH_ZO(fov, aspect, n, f);
      c.near_depth = 0;
      c.far_depth = 1;
      flags |= RP_CAMERA_DEPTH_ZERO_TO_ONE;
      c.name = "left-handed [0,1]";
      break;
  }
  const float x = std::floor(uniform(0, 200)), y = std::floor(uniform(0, 200));
  c.camera = make_camera(view, projection, width, height, flags, x, y);
  return c;
}
constexpr int kCameraKinds = 9;

// The camera ray computed the obvious way, in double, from conventions the test knows, through
// `view` (the camera's own, or an engine's view in double).
inline void reference_camera_ray(const CameraCase& c, const glm::dmat4& view, double x, double y, dvec3& origin,
                                 dvec3& direction, double& tmax) {
  const glm::dmat4 clip_to_world = glm::inverse(glm::dmat4(glm::make_mat4(c.camera.projection)) * view);
  const float* vp = c.camera.viewport;
  const double nx = 2 * (x - vp[0]) / vp[2] - 1;
  double ny = 2 * (y - vp[1]) / vp[3] - 1;
  if (!(c.camera.flags & RP_CAMERA_Y_UP)) ny = -ny;
  auto point = [&](double depth) {
    const glm::dvec4 h = clip_to_world * glm::dvec4(nx, ny, depth, 1);
    return dvec3(h) / h.w;
  };
  origin = point(c.near_depth);
  const double toward_far = c.far_depth > c.near_depth ? 1 : -1;
  const dvec3 far_point = c.infinite ? point(c.far_depth - toward_far * 1e-9) : point(c.far_depth);
  direction = glm::normalize(far_point - origin);
  tmax = c.infinite ? INFINITY : glm::length(far_point - origin);
}
inline void reference_camera_ray(const CameraCase& c, double x, double y, dvec3& origin, dvec3& direction,
                                 double& tmax) {
  reference_camera_ray(c, glm::dmat4(glm::make_mat4(c.camera.view)), x, y, origin, direction, tmax);
}

inline Scenery random_scenery(std::mt19937_64& rng) {
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  auto uniform = [&](float a, float b) { return a + (b - a) * unit(rng); };
  // Braced initialisers draw in order on every compiler (arguments in parentheses do not).
  auto point = [&](float r) { return glm::vec3{uniform(-r, r), uniform(-r, r), uniform(-r, r)}; };
  Scenery s;
  rp_id next = 1;
  for (int i = 0; i < 40; ++i) {
    const glm::vec3 c = point(40);
    s.spheres.push_back(rp_sphere{{c.x, c.y, c.z}, uniform(0.05f, 6.0f), next++});
  }
  for (int i = 0; i < 40; ++i) {
    const glm::vec3 c = point(40), h{uniform(0.05f, 5), uniform(0.05f, 5), uniform(0.05f, 5)};
    rp_aabb b = {{c.x - h.x, c.y - h.y, c.z - h.z}, {c.x + h.x, c.y + h.y, c.z + h.z}, next++};
    if (i % 8 == 0) b.max[i % 3] = b.min[i % 3];  // some flat boxes
    s.aabbs.push_back(b);
  }
  for (int i = 0; i < 40; ++i) {
    const glm::vec3 c = point(40);
    glm::vec4 q{uniform(-1, 1), uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)};
    if (glm::length(q) < 0.1f) q = glm::vec4(0, 0, 0, 1);
    q *= uniform(0.5f, 3.0f);  // raypick normalises; the reference does the same in double
    rp_obb b = {
        {c.x, c.y, c.z}, {uniform(0.05f, 5), uniform(0.05f, 5), uniform(0.05f, 5)}, {q.x, q.y, q.z, q.w}, next++};
    s.obbs.push_back(b);
    const glm::dquat dq(q.w, q.x, q.y, q.z);
    s.obb_axes.push_back(glm::mat3_cast(dq / glm::length(dq)));
  }
  for (int m = 0; m < 3; ++m) {
    Scenery::Mesh mesh;
    mesh.id = next++;
    if (m == 0) {  // a bumpy terrain grid under everything
      const int n = 8;
      for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
          mesh.vertices.push_back(-60 + 120.0f * i / n);
          mesh.vertices.push_back(-45 + uniform(-3, 3));
          mesh.vertices.push_back(-60 + 120.0f * j / n);
        }
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
          mesh.indices.insert(mesh.indices.end(), {a, b, d, a, d, c});
        }
    } else {  // a random triangle soup
      for (int t = 0; t < 30; ++t) {
        const glm::vec3 c = point(40);
        for (int k = 0; k < 3; ++k) {
          const glm::vec3 v = c + point(6);
          mesh.vertices.insert(mesh.vertices.end(), {v.x, v.y, v.z});
          mesh.indices.push_back(static_cast<uint32_t>(3 * t + k));
        }
      }
    }
    s.meshes.push_back(mesh);
  }
  return s;
}

// Appends 40 capsules (a few of them spheres: a = b) and 40 cylinders to s, with ids after its own.
inline void add_swept_shapes(std::mt19937_64& rng, Scenery& s) {
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  auto uniform = [&](float a, float b) { return a + (b - a) * unit(rng); };
  auto point = [&](float r) { return glm::vec3{uniform(-r, r), uniform(-r, r), uniform(-r, r)}; };
  rp_id next = 1 + static_cast<rp_id>(s.spheres.size() + s.aabbs.size() + s.obbs.size() + s.meshes.size() +
                                      s.capsules.size() + s.cylinders.size());
  for (int i = 0; i < 40; ++i) {
    const glm::vec3 c = point(40), h = i % 10 == 0 ? glm::vec3(0) : point(8);
    const float radius = uniform(0.05f, 3.0f);
    s.capsules.push_back(
        rp_capsule{{c.x - h.x, c.y - h.y, c.z - h.z}, {c.x + h.x, c.y + h.y, c.z + h.z}, radius, next++});
  }
  for (int i = 0; i < 40; ++i) {
    const glm::vec3 c = point(40);
    glm::vec3 h = point(8);
    if (i % 8 == 0) h = glm::vec3(0, 0, uniform(0.05f, 8.0f));  // some along an axis
    const float radius = uniform(0.05f, 4.0f);
    s.cylinders.push_back(
        rp_cylinder{{c.x - h.x, c.y - h.y, c.z - h.z}, {c.x + h.x, c.y + h.y, c.z + h.z}, radius, next++});
  }
}

// Appends 20 tapered capsules (some whose larger sphere holds the other, some a point at one end,
// some with a = b) and 20 tapered cylinders (some cones) to s, with ids after its own.
inline void add_tapered_shapes(std::mt19937_64& rng, Scenery& s) {
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  auto uniform = [&](float a, float b) { return a + (b - a) * unit(rng); };
  auto point = [&](float r) { return glm::vec3{uniform(-r, r), uniform(-r, r), uniform(-r, r)}; };
  rp_id next =
      1 + static_cast<rp_id>(s.spheres.size() + s.aabbs.size() + s.obbs.size() + s.meshes.size() + s.capsules.size() +
                             s.cylinders.size() + s.tapered_capsules.size() + s.tapered_cylinders.size());
  for (int i = 0; i < 20; ++i) {
    const glm::vec3 c = point(40), h = i % 10 == 9 ? glm::vec3(0) : point(6);
    float ra = uniform(0.05f, 4.0f), rb = uniform(0.05f, 4.0f);
    if (i % 7 == 3) rb = 0;                                  // a point at b
    if (i % 7 == 5) ra = rb + 2.2f * glm::length(h) + 0.1f;  // a holds b
    s.tapered_capsules.push_back(
        rp_tapered_capsule{{c.x - h.x, c.y - h.y, c.z - h.z}, {c.x + h.x, c.y + h.y, c.z + h.z}, ra, rb, next++});
  }
  for (int i = 0; i < 20; ++i) {
    const glm::vec3 c = point(40), h = i % 8 == 0 ? glm::vec3(0, uniform(0.5f, 6), 0) : point(6);
    float ra = uniform(0.05f, 4.0f), rb = uniform(0.05f, 4.0f);
    if (i % 5 == 2) ra = 0;  // a cone
    s.tapered_cylinders.push_back(
        rp_tapered_cylinder{{c.x - h.x, c.y - h.y, c.z - h.z}, {c.x + h.x, c.y + h.y, c.z + h.z}, ra, rb, next++});
  }
}

// Adds every object of s to a scene (rp_scene_add_*) or a prototype (rp_prototype_add_*), then commits.
template <class Target, class AddSpheres, class AddAabbs, class AddObbs, class AddMesh, class Commit>
void add_scenery(const Scenery& s, Target target, AddSpheres add_spheres, AddAabbs add_aabbs, AddObbs add_obbs,
                 AddMesh add_mesh, Commit commit) {
  EXPECT_EQ(add_spheres(target, s.spheres.data(), s.spheres.size()), RP_OK);
  EXPECT_EQ(add_aabbs(target, s.aabbs.data(), s.aabbs.size()), RP_OK);
  EXPECT_EQ(add_obbs(target, s.obbs.data(), s.obbs.size()), RP_OK);
  if constexpr (std::is_same_v<Target, rp_scene>) {
    EXPECT_EQ(rp_scene_add_capsules(target, s.capsules.data(), s.capsules.size()), RP_OK) << rp_last_error();
    EXPECT_EQ(rp_scene_add_cylinders(target, s.cylinders.data(), s.cylinders.size()), RP_OK) << rp_last_error();
    EXPECT_EQ(rp_scene_add_tapered_capsules(target, s.tapered_capsules.data(), s.tapered_capsules.size()), RP_OK)
        << rp_last_error();
    EXPECT_EQ(rp_scene_add_tapered_cylinders(target, s.tapered_cylinders.data(), s.tapered_cylinders.size()), RP_OK)
        << rp_last_error();
  } else {
    EXPECT_EQ(rp_prototype_add_capsules(target, s.capsules.data(), s.capsules.size()), RP_OK) << rp_last_error();
    EXPECT_EQ(rp_prototype_add_cylinders(target, s.cylinders.data(), s.cylinders.size()), RP_OK) << rp_last_error();
    EXPECT_EQ(rp_prototype_add_tapered_capsules(target, s.tapered_capsules.data(), s.tapered_capsules.size()), RP_OK)
        << rp_last_error();
    EXPECT_EQ(rp_prototype_add_tapered_cylinders(target, s.tapered_cylinders.data(), s.tapered_cylinders.size()), RP_OK)
        << rp_last_error();
  }
  for (const Scenery::Mesh& m : s.meshes) {
    const rp_mesh mesh = {m.vertices.data(), m.vertices.size() / 3, 0, m.indices.data(), m.indices.size() / 3, m.id, nullptr, 0};
    EXPECT_EQ(add_mesh(target, &mesh), RP_OK) << rp_last_error();
  }
  EXPECT_EQ(commit(target), RP_OK);
}

inline void add_scenery(const Scenery& s, rp_scene scene) {
  add_scenery(s, scene, rp_scene_add_spheres, rp_scene_add_aabbs, rp_scene_add_obbs, rp_scene_add_mesh,
              rp_scene_commit);
}

inline void add_scenery(const Scenery& s, rp_prototype prototype) {
  add_scenery(s, prototype, rp_prototype_add_spheres, rp_prototype_add_aabbs, rp_prototype_add_obbs,
              rp_prototype_add_mesh, rp_prototype_commit);
}

// A random scenery, added to scene and committed.
inline Scenery random_scenery(std::mt19937_64& rng, rp_scene scene) {
  Scenery s = random_scenery(rng);
  add_scenery(s, scene);
  return s;
}

inline void report(const char* what, const Tally& t) {
  std::printf(
      "[ differential ] %s: %zu rays, %zu hits; %zu agree (%.4f%%), %zu near-ties or grazes, %zu failed; "
      "worst relative error: distance %.2e, position %.2e; worst normal error %.2e\n",
      what, t.rays, t.hits, t.agree, 100.0 * t.agree / std::max<size_t>(t.rays, 1), t.explained, t.failed,
      t.worst_distance, t.worst_position, t.worst_normal);
}

}  // namespace rptest
