#include "query/frustum.hpp"

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <glm/vec2.hpp>

#include <algorithm>
#include <cmath>

namespace rp {

namespace {

constexpr int kFace[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};

// At most a triangle's or a quad's corners plus one per plane cut.
constexpr int kMaxClipped = 4 + 6;

double distance_to_segment(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b) {
  const glm::dvec3 ab = b - a;
  const double length2 = glm::dot(ab, ab);
  const double s = length2 > 0.0 ? std::clamp(glm::dot(p - a, ab) / length2, 0.0, 1.0) : 0.0;
  return glm::length(p - (a + s * ab));
}

// The distance between segments p0-p1 and q0-q1 (either may be a point): the closest points'
// parameters clamped in turn, as in Ericson's Real-Time Collision Detection, 5.1.9.
double segment_distance(const glm::dvec3& p0, const glm::dvec3& p1, const glm::dvec3& q0, const glm::dvec3& q1) {
  const glm::dvec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = glm::dot(d1, d1), e = glm::dot(d2, d2), f = glm::dot(d2, r);
  double s = 0.0, t = 0.0;
  if (a == 0.0 && e == 0.0) return glm::length(r);
  if (a == 0.0) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = glm::dot(d1, r);
    if (e == 0.0) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = glm::dot(d1, d2), denominator = a * e - b * b;
      s = denominator > 0.0 ? std::clamp((b * f - c * e) / denominator, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return glm::length((p0 + s * d1) - (q0 + t * d2));
}

constexpr int kEdge[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                              {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};

// The distance from 0 to the convex hull of the 2D points (monotone chain; n <= kMaxPoints).
double distance_to_hull(glm::dvec2* points, int n) {
  std::sort(points, points + n,
            [](const glm::dvec2& p, const glm::dvec2& q) { return p.x < q.x || (p.x == q.x && p.y < q.y); });
  auto cross = [](const glm::dvec2& o, const glm::dvec2& a, const glm::dvec2& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  glm::dvec2 hull[2 * 64];
  int k = 0;
  for (int i = 0; i < n; ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= 0.0) --k;
    hull[k++] = points[i];
  }
  for (int i = n - 2, lower = k + 1; i >= 0; --i) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], points[i]) <= 0.0) --k;
    hull[k++] = points[i];
  }
  const int m = k > 1 ? k - 1 : k;  // the last point repeats the first
  const glm::dvec2 zero(0.0);
  bool inside = m >= 3;
  for (int i = 0; i < m && inside; ++i) inside = cross(hull[i], hull[(i + 1) % m], zero) >= 0.0;
  if (inside) return 0.0;
  double nearest = INFINITY;
  for (int i = 0; i < m; ++i) {
    const glm::dvec2 a = hull[i], b = hull[(i + 1) % m], ab = b - a;
    const double length2 = glm::dot(ab, ab);
    const double s = length2 > 0.0 ? std::clamp(glm::dot(-a, ab) / length2, 0.0, 1.0) : 0.0;
    nearest = std::min(nearest, glm::length(a + s * ab));
  }
  return nearest;
}

}  // namespace

Polytope::Polytope(const glm::dvec3 corners[8]) {
  glm::dvec3 centroid(0.0);
  for (int i = 0; i < 8; ++i) {
    corner_[i] = corners[i];
    centroid += corners[i] / 8.0;
  }
  for (int f = 0; f < 6; ++f) {
    // Newell's normal: exact for a planar polygon, and the best fit of a nearly planar one.
    glm::dvec3 normal(0.0), middle(0.0);
    for (int k = 0; k < 4; ++k) {
      const glm::dvec3& p = corners[kFace[f][k]];
      const glm::dvec3& q = corners[kFace[f][(k + 1) % 4]];
      normal += glm::dvec3((p.y - q.y) * (p.z + q.z), (p.z - q.z) * (p.x + q.x), (p.x - q.x) * (p.y + q.y));
      middle += p / 4.0;
    }
    const double length = glm::length(normal);
    normal = length > 0.0 ? normal / length : glm::dvec3(0.0);
    if (glm::dot(normal, centroid - middle) < 0.0) normal = -normal;
    plane_[f] = glm::dvec4(normal, -glm::dot(normal, middle));
  }
}

Polytope Polytope::transformed(const glm::dmat4& transform) const {
  glm::dvec3 corners[8];
  for (int i = 0; i < 8; ++i) corners[i] = glm::dvec3(transform * glm::dvec4(corner_[i], 1.0));
  return Polytope(corners);
}

bool Polytope::contains(const glm::dvec3& p) const {
  for (const glm::dvec4& plane : plane_)
    if (glm::dot(glm::dvec3(plane), p) + plane.w < 0.0) return false;
  return true;
}

bool Polytope::sphere_inside(const glm::dvec3& center, double radius) const {
  for (const glm::dvec4& plane : plane_)
    if (glm::dot(glm::dvec3(plane), center) + plane.w < radius) return false;
  return true;
}

double Polytope::distance_to_face(int face, const glm::dvec3& p) const {
  const glm::dvec3 normal(plane_[face]);
  const double height = glm::dot(normal, p) + plane_[face].w;
  const glm::dvec3 foot = p - height * normal;
  // The foot is on the face when it is on the same side of all four edges.
  int positive = 0, negative = 0;
  for (int k = 0; k < 4; ++k) {
    const glm::dvec3& a = corner_[kFace[face][k]];
    const glm::dvec3& b = corner_[kFace[face][(k + 1) % 4]];
    const double side = glm::dot(glm::cross(b - a, foot - a), normal);
    positive += side > 0.0;
    negative += side < 0.0;
  }
  if (positive == 0 || negative == 0) return std::fabs(height);
  double nearest = INFINITY;
  for (int k = 0; k < 4; ++k)
    nearest = std::min(nearest, distance_to_segment(p, corner_[kFace[face][k]], corner_[kFace[face][(k + 1) % 4]]));
  return nearest;
}

bool Polytope::sphere_touches(const glm::dvec3& center, double radius) const {
  bool inside = true;
  for (const glm::dvec4& plane : plane_) {
    const double height = glm::dot(glm::dvec3(plane), center) + plane.w;
    if (height < -radius) return false;  // wholly beyond one plane
    inside &= height >= 0.0;
  }
  if (inside) return true;
  // Outside the polytope, the nearest point of it is on its boundary: on one of the faces.
  for (int f = 0; f < 6; ++f)
    if (distance_to_face(f, center) <= radius) return true;
  return false;
}

bool Polytope::polygon_touches(const glm::dvec3* points, int n) const {
  glm::dvec3 buffer[2][kMaxClipped];
  std::copy(points, points + n, buffer[0]);
  int count = n, from = 0;
  for (const glm::dvec4& plane : plane_) {
    const glm::dvec3 normal(plane);
    glm::dvec3* in = buffer[from];
    glm::dvec3* out = buffer[1 - from];
    int kept = 0;
    for (int k = 0; k < count; ++k) {
      const glm::dvec3& a = in[k];
      const glm::dvec3& b = in[(k + 1) % count];
      const double ha = glm::dot(normal, a) + plane.w, hb = glm::dot(normal, b) + plane.w;
      if (ha >= 0.0) out[kept++] = a;
      if ((ha >= 0.0) != (hb >= 0.0) && kept < kMaxClipped) out[kept++] = a + (ha / (ha - hb)) * (b - a);
    }
    if (kept == 0) return false;
    count = kept;
    from = 1 - from;
  }
  return true;
}

bool Polytope::segment_touches(const glm::dvec3& a, const glm::dvec3& b) const {
  double enter = 0.0, leave = 1.0;  // the part of a + s (b - a) on the inner side so far
  for (const glm::dvec4& plane : plane_) {
    const glm::dvec3 normal(plane);
    const double ha = glm::dot(normal, a) + plane.w, hb = glm::dot(normal, b) + plane.w;
    if (ha < 0.0 && hb < 0.0) return false;
    if (ha < 0.0) enter = std::max(enter, ha / (ha - hb));
    if (hb < 0.0) leave = std::min(leave, ha / (ha - hb));
    if (enter > leave) return false;
  }
  return true;
}

bool Polytope::triangle_touches(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) const {
  // The common cases first, from the corners' heights alone: wholly beyond one plane, or a corner inside.
  bool inside[3] = {true, true, true};
  for (const glm::dvec4& plane : plane_) {
    const glm::dvec3 normal(plane);
    const bool in_a = glm::dot(normal, a) + plane.w >= 0.0, in_b = glm::dot(normal, b) + plane.w >= 0.0,
               in_c = glm::dot(normal, c) + plane.w >= 0.0;
    if (!in_a && !in_b && !in_c) return false;
    inside[0] &= in_a;
    inside[1] &= in_b;
    inside[2] &= in_c;
  }
  if (inside[0] || inside[1] || inside[2]) return true;
  const glm::dvec3 points[3] = {a, b, c};
  return polygon_touches(points, 3);
}

bool Polytope::box_inside(const glm::dvec3 corners[8]) const {
  for (int i = 0; i < 8; ++i)
    if (!contains(corners[i])) return false;
  return true;
}

bool Polytope::box_touches(const glm::dvec3 corners[8]) const {
  for (const glm::dvec4& plane : plane_) {
    bool all_beyond = true;
    for (int i = 0; i < 8 && all_beyond; ++i) all_beyond = glm::dot(glm::dvec3(plane), corners[i]) + plane.w < 0.0;
    if (all_beyond) return false;
  }
  for (int i = 0; i < 8; ++i)
    if (contains(corners[i])) return true;
  // A face of the box meets the polytope, or the polytope lies inside the box.
  constexpr int kBoxFace[6][4] = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};
  for (const auto& face : kBoxFace) {
    const glm::dvec3 quad[4] = {corners[face[0]], corners[face[1]], corners[face[2]], corners[face[3]]};
    if (polygon_touches(quad, 4)) return true;
  }
  // Inside the box: then its corner 0 is, seen from the box's own axes.
  const glm::dvec3 origin = corners[0];
  const glm::dvec3 axes[3] = {corners[1] - origin, corners[2] - origin, corners[4] - origin};
  const glm::dvec3 p = corner_[0] - origin;
  for (const glm::dvec3& axis : axes) {
    const double length2 = glm::dot(axis, axis);
    const double s = glm::dot(p, axis);
    if (s < 0.0 || s > length2) return false;
  }
  return true;
}

bool Polytope::capsule_inside(const glm::dvec3& a, const glm::dvec3& b, double radius) const {
  return sphere_inside(a, radius) && sphere_inside(b, radius);  // heights along a segment are linear
}

bool Polytope::capsule_touches(const glm::dvec3& a, const glm::dvec3& b, double radius) const {
  for (const glm::dvec4& plane : plane_)
    if (glm::dot(glm::dvec3(plane), a) + plane.w < -radius && glm::dot(glm::dvec3(plane), b) + plane.w < -radius)
      return false;
  const glm::dvec3 segment[2] = {a, b};
  if (polygon_touches(segment, 2)) return true;  // the segment itself meets the polytope
  // Apart, the nearest points are an end of the segment and a face, or the segment and an edge.
  for (int f = 0; f < 6; ++f)
    if (distance_to_face(f, a) <= radius || distance_to_face(f, b) <= radius) return true;
  for (const auto& edge : kEdge)
    if (segment_distance(a, b, corner_[edge[0]], corner_[edge[1]]) <= radius) return true;
  return false;
}

namespace {

// How far a disc of the radius across unit axis u reaches along a plane's normal n.
double disc_reach(const glm::dvec3& n, const glm::dvec3& u, double radius) {
  const double along = glm::dot(n, u);
  return radius * std::sqrt(std::max(0.0, 1.0 - along * along));
}

}  // namespace

bool Polytope::cylinder_inside(const glm::dvec3& a, const glm::dvec3& b, double radius) const {
  const glm::dvec3 u = glm::normalize(b - a);
  for (const glm::dvec4& plane : plane_) {
    const glm::dvec3 n(plane);
    if (std::min(glm::dot(n, a), glm::dot(n, b)) + plane.w < disc_reach(n, u, radius)) return false;
  }
  return true;
}

bool Polytope::cylinder_touches(const glm::dvec3& a, const glm::dvec3& b, double radius) const {
  const glm::dvec3 axis = b - a;
  const double length = glm::length(axis);
  const glm::dvec3 u = axis / length;
  for (const glm::dvec4& plane : plane_) {
    const glm::dvec3 n(plane);
    if (std::max(glm::dot(n, a), glm::dot(n, b)) + plane.w + disc_reach(n, u, radius) < 0.0) return false;
  }
  // Between the discs' planes the cylinder is every point within the radius of the axis line: it
  // meets the polytope there when the polytope's part between those planes, seen along the axis,
  // comes within the radius of it. That part's corners are the polytope's corners between the
  // planes and its edges' crossings of them.
  const glm::dvec3 e1 =
      glm::normalize(std::fabs(u.x) < 0.6 ? glm::cross(u, glm::dvec3(1, 0, 0)) : glm::cross(u, glm::dvec3(0, 1, 0)));
  const glm::dvec3 e2 = glm::cross(u, e1);
  glm::dvec2 seen[8 + 12 * 2];
  int n = 0;
  auto see = [&](const glm::dvec3& p) { seen[n++] = glm::dvec2(glm::dot(p - a, e1), glm::dot(p - a, e2)); };
  double s[8];
  for (int i = 0; i < 8; ++i) {
    s[i] = glm::dot(corner_[i] - a, u);
    if (s[i] >= 0.0 && s[i] <= length) see(corner_[i]);
  }
  for (const auto& edge : kEdge) {
    const double s0 = s[edge[0]], s1 = s[edge[1]];
    for (const double cut : {0.0, length})
      if ((s0 - cut) * (s1 - cut) < 0.0) {
        const double x = (cut - s0) / (s1 - s0);
        see(corner_[edge[0]] + x * (corner_[edge[1]] - corner_[edge[0]]));
      }
  }
  return n > 0 && distance_to_hull(seen, n) <= radius;
}

double Polytope::distance(const glm::dvec3& p) const {
  if (contains(p)) return 0.0;
  double nearest = INFINITY;
  for (int f = 0; f < 6; ++f) nearest = std::min(nearest, distance_to_face(f, p));
  return nearest;
}

namespace {

// The minimum of a convex function on [lo, hi], by golden-section search to the last bits of
// double: what the tapered shapes' touching tests minimise is convex, so this is its minimum.
template <class F>
double convex_minimum(const F& f, double lo, double hi) {
  const double ratio = 0.6180339887498949;
  double x1 = hi - ratio * (hi - lo), x2 = lo + ratio * (hi - lo), f1 = f(x1), f2 = f(x2);
  for (int i = 0; i < 120 && hi - lo > 0.0; ++i) {
    if (f1 <= f2) {
      hi = x2, x2 = x1, f2 = f1;
      x1 = hi - ratio * (hi - lo), f1 = f(x1);
    } else {
      lo = x1, x1 = x2, f1 = f2;
      x2 = lo + ratio * (hi - lo), f2 = f(x2);
    }
  }
  return std::min({f1, f2, f(lo), f(hi)});
}

}  // namespace

bool Polytope::tapered_capsule_inside(const glm::dvec3& a, const glm::dvec3& b, double ra, double rb) const {
  return sphere_inside(a, ra) && sphere_inside(b, rb);  // a hull of two spheres: both inside
}

bool Polytope::tapered_capsule_touches(const glm::dvec3& a, const glm::dvec3& b, double ra, double rb) const {
  if (sphere_touches(a, ra) || sphere_touches(b, rb)) return true;
  // The hull is the union of the spheres along a-b whose radius goes linearly from ra to rb: it
  // touches where the distance to the polytope, less that radius (convex along the segment), is <= 0.
  auto gap = [&](double t) { return distance(a + t * (b - a)) - (ra + t * (rb - ra)); };
  return convex_minimum(gap, 0.0, 1.0) <= 0.0;
}

bool Polytope::tapered_cylinder_inside(const glm::dvec3& a, const glm::dvec3& b, double ra, double rb) const {
  const glm::dvec3 u = glm::normalize(b - a);
  for (const glm::dvec4& plane : plane_) {
    const glm::dvec3 n(plane);
    if (glm::dot(n, a) + plane.w < disc_reach(n, u, ra) || glm::dot(n, b) + plane.w < disc_reach(n, u, rb))
      return false;
  }
  return true;
}

bool Polytope::tapered_cylinder_touches(const glm::dvec3& a, const glm::dvec3& b, double ra, double rb) const {
  const glm::dvec3 axis = b - a;
  const double length = glm::length(axis);
  const glm::dvec3 u = axis / length;
  for (const glm::dvec4& plane : plane_) {
    const glm::dvec3 n(plane);
    if (std::max(glm::dot(n, a) + disc_reach(n, u, ra), glm::dot(n, b) + disc_reach(n, u, rb)) + plane.w < 0.0)
      return false;
  }
  // At axial position s the cone is the disc of radius r(s) about the axis; the polytope's slice
  // there, seen along the axis, lies d(s) from it. d is convex in s (the least distance to the axis
  // over a convex set's slices), so d - r is too: the shapes meet where its minimum is <= 0.
  const glm::dvec3 e1 =
      glm::normalize(std::fabs(u.x) < 0.6 ? glm::cross(u, glm::dvec3(1, 0, 0)) : glm::cross(u, glm::dvec3(0, 1, 0)));
  const glm::dvec3 e2 = glm::cross(u, e1);
  double s[8], lo = INFINITY, hi = -INFINITY;
  for (int i = 0; i < 8; ++i) {
    s[i] = glm::dot(corner_[i] - a, u);
    lo = std::min(lo, s[i]);
    hi = std::max(hi, s[i]);
  }
  lo = std::max(lo, 0.0);
  hi = std::min(hi, length);
  if (lo > hi) return false;
  auto gap = [&](double at) {
    glm::dvec2 seen[8 + 12];
    int n = 0;
    auto see = [&](const glm::dvec3& p) { seen[n++] = glm::dvec2(glm::dot(p - a, e1), glm::dot(p - a, e2)); };
    for (int i = 0; i < 8; ++i)
      if (s[i] == at) see(corner_[i]);
    for (const auto& edge : kEdge) {
      const double s0 = s[edge[0]], s1 = s[edge[1]];
      if ((s0 - at) * (s1 - at) < 0.0)
        see(corner_[edge[0]] + ((at - s0) / (s1 - s0)) * (corner_[edge[1]] - corner_[edge[0]]));
    }
    const double radius = ra + (rb - ra) * at / length;
    return n > 0 ? distance_to_hull(seen, n) - radius : INFINITY;
  };
  return convex_minimum(gap, lo, hi) <= 0.0;
}

}  // namespace rp
