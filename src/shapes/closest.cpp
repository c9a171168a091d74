#include "shapes/closest.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace rp {

namespace {

glm::dvec3 vec(const float v[3]) { return glm::dvec3(v[0], v[1], v[2]); }

// Any unit vector square to `axis` (unit).
glm::dvec3 across(const glm::dvec3& axis) {
  const glm::dvec3 other = std::fabs(axis.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  return glm::normalize(glm::cross(axis, other));
}

// The box [lo, hi] in its own frame.
Nearest3 nearest_on_box(const glm::dvec3& lo, const glm::dvec3& hi, const glm::dvec3& q) {
  Nearest3 out;
  const glm::dvec3 clamped = glm::clamp(q, lo, hi);
  out.inside = clamped == q;
  if (!out.inside) {
    out.point = clamped;
    const glm::dvec3 away = q - clamped;
    // Outward: along the axes q lies beyond (on an edge or corner, their blend).
    out.normal = glm::normalize(away);
    return out;
  }
  // Inside: the nearest face, the lower axis and side first on a tie.
  double best = INFINITY;
  int axis = 0;
  bool upper = false;
  for (int k = 0; k < 3; ++k) {
    if (q[k] - lo[k] < best) best = q[k] - lo[k], axis = k, upper = false;
    if (hi[k] - q[k] < best) best = hi[k] - q[k], axis = k, upper = true;
  }
  out.point = q;
  out.point[axis] = upper ? hi[axis] : lo[axis];
  out.normal = glm::dvec3(0.0);
  out.normal[axis] = upper ? 1.0 : -1.0;
  return out;
}

Nearest3 nearest_on_ball(const glm::dvec3& center, double radius, const glm::dvec3& q, const glm::dvec3& fallback) {
  Nearest3 out;
  const glm::dvec3 v = q - center;
  const double length = glm::length(v);
  out.normal = length > 0.0 ? v / length : fallback;
  out.point = center + radius * out.normal;
  out.inside = length < radius;
  return out;
}

// A point of a 2D meridian half-plane (a along the axis, r >= 0 from it) and the nearest point of
// a boundary piece to it.
struct Meridian {
  double a, r;
};
struct Piece {
  double distance;
  Meridian at, normal;
};
Piece on_segment_2d(Meridian p, Meridian s0, Meridian s1, Meridian outward) {
  const double ea = s1.a - s0.a, er = s1.r - s0.r, ee = ea * ea + er * er;
  const double s = ee > 0.0 ? std::clamp(((p.a - s0.a) * ea + (p.r - s0.r) * er) / ee, 0.0, 1.0) : 0.0;
  const Meridian at{s0.a + s * ea, s0.r + s * er};
  return Piece{std::hypot(p.a - at.a, p.r - at.r), at, outward};
}

// The solid of revolution whose meridian section's boundary (off the axis) is `pieces`: the
// nearest of them in the half-plane through q, back in 3D.
template <class Pieces>
Nearest3 revolve(const glm::dvec3& a3, const glm::dvec3& axis, const glm::dvec3& q, const Pieces& pieces,
                 bool inside) {
  const glm::dvec3 v = q - a3;
  const double along = glm::dot(v, axis);
  const glm::dvec3 radial = v - along * axis;
  const double r = glm::length(radial);
  const glm::dvec3 out_dir = r > 0.0 ? radial / r : across(axis);
  const Piece best = pieces(Meridian{along, r});
  Nearest3 out;
  out.point = a3 + best.at.a * axis + best.at.r * out_dir;
  out.normal = glm::normalize(best.normal.a * axis + best.normal.r * out_dir);
  out.inside = inside;
  // From outside, toward the point: the surface's normal where it is smooth, and at a rim or a
  // tip the one direction that means anything.
  const glm::dvec3 away = q - out.point;
  if (!inside && glm::length(away) > 0.0) out.normal = glm::normalize(away);
  return out;
}

}  // namespace

Nearest3 nearest_on(const SpherePrim& s, const glm::dvec3& q) {
  return nearest_on_ball(vec(s.center), s.radius, q, glm::dvec3(0, 1, 0));
}

Nearest3 nearest_on(const AabbPrim& b, const glm::dvec3& q) { return nearest_on_box(vec(b.min), vec(b.max), q); }

Nearest3 nearest_on(const ObbPrim& b, const glm::dvec3& q) {
  const glm::dvec3 c = vec(b.center), h = vec(b.half_extents);
  const glm::dvec3 axes[3] = {vec(b.axes[0]), vec(b.axes[1]), vec(b.axes[2])};
  glm::dvec3 local;
  for (int k = 0; k < 3; ++k) local[k] = glm::dot(q - c, axes[k]);
  Nearest3 n = nearest_on_box(-h, h, local);
  glm::dvec3 point = c, normal(0.0);
  for (int k = 0; k < 3; ++k) {
    point += n.point[k] * axes[k];
    normal += n.normal[k] * axes[k];
  }
  n.point = point;
  n.normal = glm::normalize(normal);
  return n;
}

Nearest3 nearest_on(const CapsulePrim& c, const glm::dvec3& q) {
  const glm::dvec3 a = vec(c.a), b = vec(c.b);
  const double s = nearest_on_segment(q, a, b);
  const glm::dvec3 axis = a == b ? glm::dvec3(0, 1, 0) : glm::normalize(b - a);
  return nearest_on_ball(a + s * (b - a), c.radius, q, across(axis));
}

Nearest3 nearest_on(const CylinderPrim& c, const glm::dvec3& q) {
  const glm::dvec3 a = vec(c.a), b = vec(c.b);
  const double length = glm::length(b - a), radius = c.radius;
  const glm::dvec3 axis = (b - a) / length;
  const double along = glm::dot(q - a, axis);
  const double r = glm::length((q - a) - along * axis);
  const bool inside = along > 0.0 && along < length && r < radius;
  return revolve(a, axis, q,
                 [&](Meridian p) {
                   const Piece pieces[3] = {on_segment_2d(p, {0, 0}, {0, radius}, {-1, 0}),
                                            on_segment_2d(p, {0, radius}, {length, radius}, {0, 1}),
                                            on_segment_2d(p, {length, radius}, {length, 0}, {1, 0})};
                   return *std::min_element(pieces, pieces + 3, [](const Piece& x, const Piece& y) {
                     return x.distance < y.distance;
                   });
                 },
                 inside);
}

Nearest3 nearest_on(const TaperedCylinderPrim& c, const glm::dvec3& q) {
  const glm::dvec3 a = vec(c.a), b = vec(c.b);
  const double length = glm::length(b - a), ra = c.radius_a, rb = c.radius_b;
  const glm::dvec3 axis = (b - a) / length;
  const double along = glm::dot(q - a, axis);
  const double r = glm::length((q - a) - along * axis);
  const bool inside = along > 0.0 && along < length && r < ra + (rb - ra) * (along / length);
  // The side's outward normal in the meridian plane.
  const double side = std::hypot(length, rb - ra);
  const Meridian side_normal{-(rb - ra) / side, length / side};
  return revolve(a, axis, q,
                 [&](Meridian p) {
                   const Piece pieces[3] = {on_segment_2d(p, {0, 0}, {0, ra}, {-1, 0}),
                                            on_segment_2d(p, {0, ra}, {length, rb}, side_normal),
                                            on_segment_2d(p, {length, rb}, {length, 0}, {1, 0})};
                   return *std::min_element(pieces, pieces + 3, [](const Piece& x, const Piece& y) {
                     return x.distance < y.distance;
                   });
                 },
                 inside);
}

Nearest3 nearest_on(const TaperedCapsulePrim& c, const glm::dvec3& q) {
  const glm::dvec3 a = vec(c.a), b = vec(c.b);
  const double length = glm::length(b - a), ra = c.radius_a, rb = c.radius_b;
  // One sphere holds the other: the hull is the larger.
  if (!(length > std::fabs(ra - rb))) {
    const glm::dvec3 axis = length > 0.0 ? (b - a) / length : glm::dvec3(0, 1, 0);
    return ra >= rb ? nearest_on_ball(a, ra, q, across(axis)) : nearest_on_ball(b, rb, q, across(axis));
  }
  const glm::dvec3 axis = (b - a) / length;
  // The side touches both spheres where their outward normal is n = (sin, cos) in the meridian
  // plane: sin = (ra - rb) / length.
  const double sine = (ra - rb) / length, cosine = std::sqrt(1.0 - sine * sine);
  const Meridian ta{ra * sine, ra * cosine}, tb{length + rb * sine, rb * cosine};
  const double along = glm::dot(q - a, axis);
  const double r = glm::length((q - a) - along * axis);
  // Inside: within either sphere, or below the side between the tangent circles.
  const double side_height = (along - ta.a) * (tb.a - ta.a) + (r - ta.r) * (tb.r - ta.r);
  const bool in_band = side_height >= 0.0 && side_height <= (tb.a - ta.a) * (tb.a - ta.a) + (tb.r - ta.r) * (tb.r - ta.r);
  const bool inside = std::hypot(along, r) < ra || std::hypot(along - length, r) < rb ||
                      (in_band && (along - ta.a) * sine + (r - ta.r) * cosine < 0.0);
  return revolve(a, axis, q,
                 [&](Meridian p) {
                   // Each sphere's arc runs from its tangent point away from the other sphere.
                   auto arc = [&](Meridian center, double radius, bool first) {
                     const double da = p.a - center.a, dr = p.r - center.r, d = std::hypot(da, dr);
                     Meridian dir = d > 0.0 ? Meridian{da / d, dr / d} : Meridian{first ? -1.0 : 1.0, 0.0};
                     // On the arc when the direction lies on the far side of the tangent normal.
                     const double past = dir.a * cosine - dir.r * sine;  // along the side, from a to b
                     if (first ? past > 0.0 : past < 0.0) dir = Meridian{sine, cosine};
                     const Meridian at{center.a + radius * dir.a, center.r + radius * dir.r};
                     return Piece{std::hypot(p.a - at.a, p.r - at.r), at, dir};
                   };
                   const Piece pieces[3] = {arc({0, 0}, ra, true), on_segment_2d(p, ta, tb, {sine, cosine}),
                                            arc({length, 0}, rb, false)};
                   return *std::min_element(pieces, pieces + 3, [](const Piece& x, const Piece& y) {
                     return x.distance < y.distance;
                   });
                 },
                 inside);
}

double nearest_on_segment(const glm::dvec3& q, const glm::dvec3& a, const glm::dvec3& b) {
  const glm::dvec3 e = b - a;
  const double ee = glm::dot(e, e);
  return ee > 0.0 ? std::clamp(glm::dot(q - a, e) / ee, 0.0, 1.0) : 0.0;
}

namespace {

// The nearest point of a triangle's three edges: for one with no area (its corners on a line, or
// on one point), where the regions of the general case would divide by zero.
glm::dvec3 nearest_on_edges(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
                            double& u, double& v) {
  const double t_ab = nearest_on_segment(p, a, b), t_ac = nearest_on_segment(p, a, c),
               t_bc = nearest_on_segment(p, b, c);
  const glm::dvec3 on_ab = a + t_ab * (b - a), on_ac = a + t_ac * (c - a), on_bc = b + t_bc * (c - b);
  const double d_ab = glm::length(p - on_ab), d_ac = glm::length(p - on_ac), d_bc = glm::length(p - on_bc);
  if (d_ab <= d_ac && d_ab <= d_bc) return u = t_ab, v = 0, on_ab;
  if (d_ac <= d_bc) return u = 0, v = t_ac, on_ac;
  return u = 1 - t_bc, v = t_bc, on_bc;
}

}  // namespace

glm::dvec3 nearest_on_triangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
                               double& u, double& v) {
  const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return u = 0, v = 0, a;
  const glm::dvec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return u = 1, v = 0, b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    if (!(d1 - d3 > 0)) return nearest_on_edges(p, a, b, c, u, v);
    const double s = d1 / (d1 - d3);
    return u = s, v = 0, a + s * ab;
  }
  const glm::dvec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return u = 0, v = 1, c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    if (!(d2 - d6 > 0)) return nearest_on_edges(p, a, b, c, u, v);
    const double s = d2 / (d2 - d6);
    return u = 0, v = s, a + s * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    if (!((d4 - d3) + (d5 - d6) > 0)) return nearest_on_edges(p, a, b, c, u, v);
    const double s = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return u = 1 - s, v = s, b + s * (c - b);
  }
  if (!(va + vb + vc > 0)) return nearest_on_edges(p, a, b, c, u, v);
  const double denominator = 1.0 / (va + vb + vc);
  v = vb * denominator;
  const double w = vc * denominator;
  // Ericson's v (toward b) and w (toward c) are Embree's u and v.
  u = v;
  v = w;
  return a + ab * u + ac * v;
}

}  // namespace rp
