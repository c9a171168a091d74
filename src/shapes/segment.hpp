// What capsules, cylinders and their tapered kinds share: their checks, a ray seen from the middle
// of their segment, and the intervals in which it lies within their pieces.
#pragma once

#include "shapes/user_geometry.hpp"

#include "core/validate.hpp"
#include "core/compiler.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>

namespace rp {

// Both endpoints and the radius must be finite, the radius > 0, and the swept box in range.
template <class Given>
void check_swept(const Given& s, size_t i, const char* name) {
  require_finite(s.a, 3, name, i, "a");
  require_finite(s.b, 3, name, i, "b");
  require_finite(&s.radius, 1, name, i, "radius");
  if (!(s.radius > 0.0f))
    fail(RP_ERROR_INVALID_ARGUMENT,
         element_field(name, i, "radius") + " is " + show(s.radius) + "; a radius must be > 0");
  for (int k = 0; k < 3; ++k) {
    const double lo = std::min(s.a[k], s.b[k]) - double(s.radius), hi = std::max(s.a[k], s.b[k]) + double(s.radius);
    if (!in_range(lo, hi)) fail_out_of_range(lo, hi, k, element(name, i));
  }
}

// The same for a tapered shape: radii finite and >= 0, not both 0, the swept box in range.
template <class Given>
void check_tapered(const Given& s, size_t i, const char* name) {
  require_finite(s.a, 3, name, i, "a");
  require_finite(s.b, 3, name, i, "b");
  require_finite(&s.radius_a, 1, name, i, "radius_a");
  require_finite(&s.radius_b, 1, name, i, "radius_b");
  for (const auto& [r, field] : {std::pair<float, const char*>{s.radius_a, "radius_a"}, {s.radius_b, "radius_b"}})
    if (!(r >= 0.0f))
      fail(RP_ERROR_INVALID_ARGUMENT, element_field(name, i, field) + " is " + show(r) + "; a radius must be >= 0");
  if (!(s.radius_a > 0.0f || s.radius_b > 0.0f))
    fail(RP_ERROR_INVALID_ARGUMENT, element(name, i) + " has both radii 0; one must be > 0");
  const double reach = std::max(s.radius_a, s.radius_b);
  for (int k = 0; k < 3; ++k) {
    const double lo = std::min(s.a[k], s.b[k]) - reach, hi = std::max(s.a[k], s.b[k]) + reach;
    if (!in_range(lo, hi)) fail_out_of_range(lo, hi, k, element(name, i));
  }
}

// A cylinder's (of either kind) axis: the intersection divides by the squared half axis, in float,
// so it must be a normal float.
template <class Given>
void check_axis(const Given& c, size_t i, const char* name) {
  float hh = 0.0f;
  for (int k = 0; k < 3; ++k) {
    const float h = 0.5f * c.b[k] - 0.5f * c.a[k];
    hh += h * h;
  }
  if (!(hh >= FLT_MIN))
    fail(RP_ERROR_INVALID_ARGUMENT, element(name, i) + ".a " + (hh == 0.0f ? "equals" : "lies too close to") +
                                        " .b; a cylinder needs an axis longer than 2.2e-19");
}

// The box of a disc of radius ra at a and one of rb at b across their common axis: a disc across
// unit direction u spans r sqrt(1 - u_k^2) along axis k (in double, rounded outward, so that no
// rim is cut off).
inline void disc_bounds(const float a[3], const float b[3], float ra, float rb, float lo[3], float hi[3]) {
  double u[3], length2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    u[k] = double(b[k]) - double(a[k]);
    length2 += u[k] * u[k];
  }
  for (int k = 0; k < 3; ++k) {
    const double across = std::sqrt(std::max(0.0, 1.0 - u[k] * u[k] / length2)) * (1.0 + 1e-6);
    const float ea = static_cast<float>(ra * across), eb = static_cast<float>(rb * across);
    lo[k] = std::min(a[k] - ea, b[k] - eb);
    hi[k] = std::max(a[k] + ea, b[k] + eb);
  }
}

// sphere.cpp's lane test: a capsule whose ends coincide is hit as that sphere.
struct SpherePrim;
bool sphere_lane_hit(const SpherePrim& s, const LaneRay& r, bool early_out, LaneHit& hit);

// The ray re-based at the point of its line nearest the segment's middle m: point(s) = m + p + s d,
// t = t0 + s. Working from there keeps the roots well conditioned however far the ray's origin is
// (as sphere_hit does); h is half the segment, a = m - h and b = m + h.
struct AxisRay {
  float h[3], hh;  // half axis and its squared length
  float p[3], d[3], dd, t0;

  RP_ALWAYS_INLINE AxisRay(const float a[3], const float b[3], const LaneRay& r) {
    float f[3];
    for (int k = 0; k < 3; ++k) {
      h[k] = 0.5f * b[k] - 0.5f * a[k];
      f[k] = r.origin[k] - (0.5f * a[k] + 0.5f * b[k]);
      d[k] = r.direction[k];
    }
    hh = dot(h, h);
    dd = dot(d, d);
    t0 = -dot(f, d) / dd;
    for (int k = 0; k < 3; ++k) p[k] = f[k] + t0 * d[k];
  }

  static float dot(const float x[3], const float y[3]) { return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]; }

  // Where the ray is within `radius` of the axis line, as [mid - half, mid + half]; false when it
  // never is, or when it runs parallel to the axis (then `parallel_inside` says whether it is
  // within the radius all along). On success, q is the foot of the perpendicular from the line to
  // the ray (relative to the axis) and e the part of d across the axis: the outward normal at s is
  // q + (s - mid) e, a sum of small terms (no cancellation near the surface).
  RP_ALWAYS_INLINE bool body(float radius, float& mid, float& half, float q[3], float e[3],
                                           bool& parallel_inside) const {
    const float ph = dot(p, h) / hh, dh = dot(d, h) / hh;
    float pp[3];
    for (int k = 0; k < 3; ++k) {
      pp[k] = p[k] - ph * h[k];
      e[k] = d[k] - dh * h[k];
    }
    const float ee = dot(e, e), r2 = radius * radius;
    parallel_inside = dot(pp, pp) <= r2;
    if (!(ee > 0.0f)) return false;
    mid = -dot(pp, e) / ee;
    for (int k = 0; k < 3; ++k) q[k] = pp[k] + mid * e[k];
    const float g2 = r2 - dot(q, q);
    if (!(g2 >= 0.0f)) return false;
    half = std::sqrt(g2 / ee);
    return true;
  }

  // Where the ray lies between the planes through a and b across the axis, as [s0, s1]; false
  // when never. Parallel to them, it lies between for every s or for none.
  RP_ALWAYS_INLINE bool slab(float& s0, float& s1) const {
    const float ph = dot(p, h), dh = dot(d, h);
    if (dh == 0.0f) {
      s0 = -INFINITY;
      s1 = INFINITY;
      return std::fabs(ph) <= hh;
    }
    const float x = (-hh - ph) / dh, y = (hh - ph) / dh;
    s0 = x < y ? x : y;
    s1 = x < y ? y : x;
    return true;
  }

  // Where the ray lies inside the cone frustum of radius c + k y (y = -1 at a, 1 at b) between the
  // planes y = y0 and y = y1, where that radius is >= 0: [s0, s1], with the outward normals at
  // both ends (of the side, or of the end plane crossed there, of any length). False if nowhere.
  RP_ALWAYS_INLINE bool frustum(float c, float k, float y0, float y1, float& s0, float& s1, float n0[3],
                                              float n1[3]) const {
    const float ph = dot(p, h) / hh, dh = dot(d, h) / hh;
    float pp[3], e[3];
    for (int i = 0; i < 3; ++i) {
      pp[i] = p[i] - ph * h[i];
      e[i] = d[i] - dh * h[i];
    }
    // |pp + s e|^2 = (c0 + c1 s)^2, as differences of squares written as products (no cancellation).
    const float c0 = c + k * ph, c1 = k * dh;
    const float lp = std::sqrt(dot(pp, pp)), le = std::sqrt(dot(e, e));
    const float A = (le - std::fabs(c1)) * (le + std::fabs(c1)), B = dot(pp, e) - c0 * c1, C = (lp - c0) * (lp + c0);
    // The end planes.
    float e0 = -INFINITY, e1 = INFINITY;
    // Which plane a plane-bound end lies on: the ray enters by y0's (and leaves by y1's) when y
    // grows along it; from_plane0 / from_plane1: the entry / exit plane is y0's.
    bool from_plane0 = false, from_plane1 = false;
    if (dh == 0.0f) {
      if (!(ph >= y0 && ph <= y1)) return false;
    } else {
      const float sa = (y0 - ph) / dh, sb = (y1 - ph) / dh;
      e0 = dh > 0.0f ? sa : sb;
      e1 = dh > 0.0f ? sb : sa;
      from_plane0 = dh > 0.0f;
      from_plane1 = !from_plane0;
    }
    // Inside the (double) cone: g(s) = A s^2 + 2 B s + C <= 0; within the planes the radius is >= 0,
    // so the mirrored nappe falls outside them.
    float lo[2] = {-INFINITY, 0.0f}, hi[2] = {INFINITY, -1.0f};  // up to two pieces
    const float disc = B * B - A * C;
    if (A == 0.0f) {
      if (B > 0.0f)
        hi[0] = -C / (2.0f * B);
      else if (B < 0.0f)
        lo[0] = -C / (2.0f * B);
      else if (C > 0.0f)
        return false;
    } else if (disc < 0.0f) {
      if (A > 0.0f) return false;  // else inside everywhere
    } else {
      const float q = -(B + std::copysign(std::sqrt(disc), B));
      const float r0 = q == 0.0f ? 0.0f : C / q, r1 = q == 0.0f ? 0.0f : q / A;
      const float first = r0 < r1 ? r0 : r1, second = r0 < r1 ? r1 : r0;
      if (A > 0.0f) {
        lo[0] = first, hi[0] = second;
      } else {
        hi[0] = first, lo[1] = second, hi[1] = INFINITY;
      }
    }
    s0 = INFINITY, s1 = -INFINITY;
    bool enter_plane = false, leave_plane = false;
    for (int piece = 0; piece < 2; ++piece) {
      const float a0 = lo[piece] > e0 ? lo[piece] : e0, a1 = hi[piece] < e1 ? hi[piece] : e1;
      if (!(a0 <= a1)) continue;
      if (a0 < s0) s0 = a0, enter_plane = !(lo[piece] > e0);
      if (a1 > s1) s1 = a1, leave_plane = !(hi[piece] < e1);
    }
    if (!(s0 <= s1)) return false;
    // The side's outward normal at s: the part of x across the axis less k R h / hh (the gradient
    // of |x_perp| - R(y), times |x_perp|, which is R on the surface).
    auto side = [&](float s, float n[3]) {
      const float r = c0 + c1 * s;
      for (int i = 0; i < 3; ++i) n[i] = pp[i] + s * e[i] - k * r * h[i] / hh;
    };
    auto plane = [&](bool lower, float n[3]) {
      for (int i = 0; i < 3; ++i) n[i] = lower ? -h[i] : h[i];
    };
    if (enter_plane)
      plane(from_plane0, n0);
    else
      side(s0, n0);
    if (leave_plane)
      plane(from_plane1, n1);
    else
      side(s1, n1);
    return true;
  }

  // Where the ray lies within the sphere of `radius` at m + side * h (side -1 or 1), as
  // [mid - half, mid + half], with the perpendicular foot q from its centre: the outward normal at
  // s is q + (s - mid) d.
  RP_ALWAYS_INLINE bool sphere(float side, float radius, float& mid, float& half, float q[3]) const {
    float g[3];
    for (int k = 0; k < 3; ++k) g[k] = p[k] - side * h[k];
    mid = -dot(g, d) / dd;
    for (int k = 0; k < 3; ++k) q[k] = g[k] + mid * d[k];
    const float g2 = radius * radius - dot(q, q);
    if (!(g2 >= 0.0f)) return false;
    half = std::sqrt(g2 / dd);
    return true;
  }
};

// The interval of a convex union of pieces, each given as [s0, s1] with the outward normals at
// its ends: the first entry and the last exit, and their normals.
struct ConvexUnion {
  float enter = INFINITY, leave = -INFINITY, n_enter[3] = {0, 0, 0}, n_leave[3] = {0, 0, 0};
  void take(float s0, float s1, const float n0[3], const float n1[3]) {
    if (s0 < enter) {
      enter = s0;
      for (int k = 0; k < 3; ++k) n_enter[k] = n0[k];
    }
    if (s1 > leave) {
      leave = s1;
      for (int k = 0; k < 3; ++k) n_leave[k] = n1[k];
    }
  }
  void take_sphere(const AxisRay& ray, float side, float radius) {
    float mid, half, q[3], n0[3], n1[3];
    if (!ray.sphere(side, radius, mid, half, q)) return;
    for (int k = 0; k < 3; ++k) n0[k] = q[k] - half * ray.d[k], n1[k] = q[k] + half * ray.d[k];
    take(mid - half, mid + half, n0, n1);
  }
};

// The hit of a ray that lies inside a convex shape for s in [enter, leave] (t = t0 + s): the entry
// when it is in [tnear, tfar], else the exit (from inside); n_enter and n_leave are the outward
// normals there, of any length. Returns false when neither is in range.
RP_ALWAYS_INLINE bool convex_hit(const AxisRay& ray, const LaneRay& r, float enter, float leave,
                                                      const float n_enter[3], const float n_leave[3], LaneHit& hit) {
  const float t_enter = ray.t0 + enter, t_leave = ray.t0 + leave;
  const bool first = (t_enter >= r.tnear) & (t_enter <= r.tfar), second = (t_leave >= r.tnear) & (t_leave <= r.tfar);
  if (!(first || second)) return false;
  const float* n = first ? n_enter : n_leave;
  const float len = std::sqrt(AxisRay::dot(n, n));
  const float facing = AxisRay::dot(n, r.direction) > 0.0f ? -1.0f : 1.0f;
  const float scale = len > 0.0f ? facing / len : 0.0f;
  hit.t = first ? t_enter : t_leave;
  hit.from_inside = !first;
  for (int k = 0; k < 3; ++k) hit.normal[k] = n[k] * scale;
  return true;
}

}  // namespace rp
