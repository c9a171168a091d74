// What capsules and cylinders share: their checks, a ray seen from the middle of their segment,
// and the intervals in which it lies within their pieces.
#pragma once

#include "shapes/user_geometry.hpp"

#include "core/validate.hpp"

#include <algorithm>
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

// sphere.cpp's lane test: a capsule whose ends coincide is hit as that sphere.
struct SpherePrim;
bool sphere_lane_hit(const SpherePrim& s, const LaneRay& r, bool early_out, LaneHit& hit);

// The ray re-based at the point of its line nearest the segment's middle m: point(s) = m + p + s d,
// t = t0 + s. Working from there keeps the roots well conditioned however far the ray's origin is
// (as sphere_hit does); h is half the segment, a = m - h and b = m + h.
struct AxisRay {
  float h[3], hh;  // half axis and its squared length
  float p[3], d[3], dd, t0;

  __attribute__((always_inline)) AxisRay(const float a[3], const float b[3], const LaneRay& r) {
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
  __attribute__((always_inline)) bool body(float radius, float& mid, float& half, float q[3], float e[3],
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
  __attribute__((always_inline)) bool slab(float& s0, float& s1) const {
    const float ph = dot(p, h), dh = dot(d, h);
    if (dh == 0.0f) {
      s0 = -__builtin_inff();
      s1 = __builtin_inff();
      return std::fabs(ph) <= hh;
    }
    const float x = (-hh - ph) / dh, y = (hh - ph) / dh;
    s0 = x < y ? x : y;
    s1 = x < y ? y : x;
    return true;
  }

  // Where the ray lies within the sphere of `radius` at m + side * h (side -1 or 1), as
  // [mid - half, mid + half], with the perpendicular foot q from its centre: the outward normal at
  // s is q + (s - mid) d.
  __attribute__((always_inline)) bool sphere(float side, float radius, float& mid, float& half, float q[3]) const {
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

// The hit of a ray that lies inside a convex shape for s in [enter, leave] (t = t0 + s): the entry
// when it is in [tnear, tfar], else the exit (from inside); n_enter and n_leave are the outward
// normals there, of any length. Returns false when neither is in range.
__attribute__((always_inline)) inline bool convex_hit(const AxisRay& ray, const LaneRay& r, float enter, float leave,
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
