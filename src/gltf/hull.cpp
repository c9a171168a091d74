// Incremental convex hull in double: a first tetrahedron from extreme points, then each point
// outside the hull replaces the faces it sees by a fan over their horizon. Points within a
// tolerance of the hull (relative to its size) count as on it, so that near-coplanar faces of a
// collider mesh do not split into slivers.
#include "gltf/hull.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <unordered_set>

namespace rp {

namespace {

struct Face {
  uint32_t v[3];
  glm::dvec3 normal;  // unit, outward
  double offset;      // dot(normal, p) for p on the face
};

}  // namespace

std::vector<uint32_t> convex_hull(const std::vector<double>& xyz) {
  const size_t n = xyz.size() / 3;
  if (n < 4) return {};
  auto at = [&](size_t i) { return glm::dvec3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]); };
  // Extreme points for the first tetrahedron.
  size_t i0 = 0;
  double extent = 0;
  for (size_t i = 1; i < n; ++i)
    if (at(i).x < at(i0).x) i0 = i;
  size_t i1 = i0;
  for (size_t i = 0; i < n; ++i)
    if (glm::length(at(i) - at(i0)) > glm::length(at(i1) - at(i0))) i1 = i;
  extent = glm::length(at(i1) - at(i0));
  if (!(extent > 0)) return {};
  const double eps = 1e-10 * extent;
  size_t i2 = i0;
  double best = 0;
  for (size_t i = 0; i < n; ++i) {
    const double d = glm::length(glm::cross(at(i) - at(i0), at(i1) - at(i0))) / extent;
    if (d > best) best = d, i2 = i;
  }
  if (best <= eps) return {};
  const glm::dvec3 base = glm::normalize(glm::cross(at(i1) - at(i0), at(i2) - at(i0)));
  size_t i3 = i0;
  best = 0;
  for (size_t i = 0; i < n; ++i) {
    const double d = std::fabs(glm::dot(at(i) - at(i0), base));
    if (d > best) best = d, i3 = i;
  }
  if (best <= eps) return {};
  const glm::dvec3 inside = (at(i0) + at(i1) + at(i2) + at(i3)) / 4.0;
  std::vector<Face> faces;
  auto add = [&](uint32_t a, uint32_t b, uint32_t c) {
    Face f{{a, b, c}, glm::normalize(glm::cross(at(b) - at(a), at(c) - at(a))), 0};
    if (glm::dot(f.normal, inside - at(a)) > 0) std::swap(f.v[1], f.v[2]), f.normal = -f.normal;
    f.offset = glm::dot(f.normal, at(f.v[0]));
    faces.push_back(f);
  };
  const uint32_t t[4] = {uint32_t(i0), uint32_t(i1), uint32_t(i2), uint32_t(i3)};
  add(t[0], t[1], t[2]), add(t[0], t[1], t[3]), add(t[0], t[2], t[3]), add(t[1], t[2], t[3]);
  auto edge = [](uint32_t a, uint32_t b) { return (uint64_t(a) << 32) | b; };
  for (size_t p = 0; p < n; ++p) {
    const glm::dvec3 point = at(p);
    std::vector<char> visible(faces.size(), 0);
    bool any = false;
    for (size_t f = 0; f < faces.size(); ++f) {
      visible[f] = glm::dot(faces[f].normal, point) - faces[f].offset > eps;
      any |= visible[f] != 0;
    }
    if (!any) continue;
    // The horizon: edges of seen faces whose other side is not seen (its reverse is in no seen face).
    std::unordered_set<uint64_t> seen_edges;
    for (size_t f = 0; f < faces.size(); ++f)
      if (visible[f])
        for (int k = 0; k < 3; ++k) seen_edges.insert(edge(faces[f].v[k], faces[f].v[(k + 1) % 3]));
    std::vector<Face> kept;
    std::vector<std::pair<uint32_t, uint32_t>> horizon;
    for (size_t f = 0; f < faces.size(); ++f) {
      if (!visible[f]) {
        kept.push_back(faces[f]);
        continue;
      }
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = faces[f].v[k], b = faces[f].v[(k + 1) % 3];
        if (!seen_edges.count(edge(b, a))) horizon.push_back({a, b});
      }
    }
    faces.swap(kept);
    for (const auto& [a, b] : horizon) {
      Face f{{a, b, uint32_t(p)}, glm::cross(at(b) - at(a), point - at(a)), 0};
      const double length = glm::length(f.normal);
      f.normal = length > 0 ? f.normal / length : glm::dvec3(0);
      f.offset = glm::dot(f.normal, at(a));
      faces.push_back(f);
    }
  }
  std::vector<uint32_t> out;
  out.reserve(3 * faces.size());
  for (const Face& f : faces) out.insert(out.end(), {f.v[0], f.v[1], f.v[2]});
  return out;
}

}  // namespace rp
