#include "query/closest_points.hpp"

#include "core/ray.hpp"
#include "query/batch.hpp"
#include "query/embree_rays.hpp"
#include "query/wire_pick.hpp"
#include "shapes/closest.hpp"

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <tbb/blocked_range.h>

#include <algorithm>
#include <cmath>

namespace rp {

namespace {

// What one point's search has found so far; Embree's callback reads and shrinks it.
struct Search {
  const Snapshot* snapshot;
  const QueryOptions* options;
  glm::dvec3 q;
  double best;  // the farthest a better candidate may be
  bool found = false;
  rp_id id = RP_INVALID_ID;
  unsigned geometry = 0, primitive = 0;
  rp_hit hit{};
  // The inverse of the last placement asked for, kept: leaves of one instance come together.
  unsigned inverse_of = RTC_INVALID_GEOMETRY_ID;
  glm::dmat4 inverse{1.0};
};

glm::dvec3 transformed(const glm::dmat4& m, const glm::dvec3& p) { return glm::dvec3(m * glm::dvec4(p, 1.0)); }

// The nearest point of one shape, found in its own space and carried into the world.
template <class Prim>
Nearest3 shape_nearest(const ShapeSet<Prim>& set, unsigned primitive, const glm::dmat4* to_world,
                       const glm::dmat4& to_local, const glm::dvec3& q) {
  if (!to_world) return nearest_on(set.prims[primitive], q);
  Nearest3 n = nearest_on(set.prims[primitive], transformed(to_local, q));
  n.point = transformed(*to_world, n.point);
  n.normal = glm::normalize(glm::transpose(glm::dmat3(to_local)) * n.normal);  // normals take the inverse transpose
  return n;
}

bool offer_primitive(RTCPointQueryFunctionArguments* args) {
  Search& s = *static_cast<Search*>(args->userPtr);
  const Snapshot& snapshot = *s.snapshot;
  const unsigned instance = args->context->instStackSize > 0 ? args->context->instID[0] : RTC_INVALID_GEOMETRY_ID;
  const unsigned geometry = args->geomID, primitive = args->primID;
  const Placement* placement = instance == RTC_INVALID_GEOMETRY_ID ? nullptr : &snapshot.placements[instance];
  const Blas& blas = placement ? *placement->blas : *snapshot.world;
  if (geometry == kCustomGeometry) return false;  // the engine's shapes have no nearest-point callback
  const rp_id id = snapshot.object_id(instance, geometry, primitive);
  const QueryOptions& o = *s.options;
  if (o.mask != 0 && (snapshot.object_mask(instance, geometry, primitive) & o.mask) == 0) return false;
  if (!o.ignore.empty() && o.ignore.contains(id)) return false;
  const glm::dmat4* to_world = placement ? &placement->traced : nullptr;
  if (placement && s.inverse_of != instance) {
    s.inverse = glm::inverse(placement->traced);
    s.inverse_of = instance;
  }
  Nearest3 n;
  double u = 0.0, v = 0.0;
  const BlasContents& c = blas.contents;
  switch (geometry) {
    case kSphereGeometry: n = shape_nearest(c.spheres, primitive, to_world, s.inverse, s.q); break;
    case kAabbGeometry: n = shape_nearest(c.aabbs, primitive, to_world, s.inverse, s.q); break;
    case kObbGeometry: n = shape_nearest(c.obbs, primitive, to_world, s.inverse, s.q); break;
    case kCapsuleGeometry: n = shape_nearest(c.capsules, primitive, to_world, s.inverse, s.q); break;
    case kCylinderGeometry: n = shape_nearest(c.cylinders, primitive, to_world, s.inverse, s.q); break;
    case kTaperedCapsuleGeometry: n = shape_nearest(c.tapered_capsules, primitive, to_world, s.inverse, s.q); break;
    case kTaperedCylinderGeometry: n = shape_nearest(c.tapered_cylinders, primitive, to_world, s.inverse, s.q); break;
    default: {
      // A triangle, exactly in world space whatever the placement.
      const MeshData& m = *c.meshes[geometry - kFirstMeshGeometry].data;
      glm::dvec3 corner[3];
      for (int k = 0; k < 3; ++k) {
        const float* p = m.vertex(m.triangle(primitive)[k]);
        corner[k] = glm::dvec3(p[0], p[1], p[2]);
        if (to_world) corner[k] = transformed(*to_world, corner[k]);
      }
      n.point = nearest_on_triangle(s.q, corner[0], corner[1], corner[2], u, v);
      n.normal = glm::cross(corner[1] - corner[0], corner[2] - corner[0]);
      const double length = glm::length(n.normal);
      n.normal = length > 0.0 ? n.normal / length : glm::dvec3(0, 0, 1);
      if (glm::dot(n.normal, s.q - n.point) < 0.0) n.normal = -n.normal;  // facing the point, as picks face the ray
      n.inside = false;
      break;
    }
  }
  const double distance = glm::length(n.point - s.q);
  if (!(distance <= s.best)) return false;  // a NaN distance is never the nearest
  if (s.found && distance == s.best &&
      (id > s.id || (id == s.id && (geometry > s.geometry || (geometry == s.geometry && primitive >= s.primitive)))))
    return false;
  ResolvedHit resolved;
  float unused[3] = {0, 0, 0};
  snapshot.resolve(instance, geometry, primitive, unused, resolved);
  rp_hit& hit = s.hit;
  hit = rp_hit{};
  hit.id = resolved.id;
  hit.part = resolved.part;
  hit.primitive = resolved.primitive;
  hit.flags = n.inside ? RP_HIT_INSIDE : 0u;
  hit.distance = static_cast<float>(distance);
  for (int k = 0; k < 3; ++k) {
    hit.position[k] = static_cast<float>(n.point[k]);
    hit.normal[k] = static_cast<float>(n.normal[k]);
  }
  hit.uv[0] = static_cast<float>(u);
  hit.uv[1] = static_cast<float>(v);
  s.found = true;
  s.best = distance;
  s.id = id;
  s.geometry = geometry;
  s.primitive = primitive;
  // Embree culls with the radius in float: the next float up keeps ties in.
  const float radius = std::nextafter(static_cast<float>(distance), INFINITY);
  if (radius < args->query->radius) {
    args->query->radius = radius;
    return true;
  }
  return false;
}

void closest_one(const Snapshot& snapshot, const float* point, float max_distance, float first_radius,
                 const QueryOptions& options, rp_hit& out) {
  const float p[3] = {point[0], point[1], point[2]};
  if (!traceable_origin(p, snapshot.origin_limit)) {
    write_miss(out, RP_HIT_INVALID_INPUT);
    return;
  }
  Search s;
  s.snapshot = &snapshot;
  s.options = &options;
  s.q = glm::dvec3(p[0], p[1], p[2]);
  if (snapshot.top) {
    // Embree does not visit nearer nodes first: a small sphere grown until it finds something
    // visits far fewer than one as wide as max_distance.
    float radius = std::min(max_distance, first_radius);
    for (;;) {
      s.best = radius;
      RTCPointQueryContext context;
      rtcInitPointQueryContext(&context);
      RTCPointQuery query;
      query.x = p[0];
      query.y = p[1];
      query.z = p[2];
      query.radius = radius;
      query.time = 0.0f;
      rtcPointQuery(snapshot.top, &query, &context, offer_primitive, &s);
      if (s.found || radius >= max_distance) break;
      radius = std::min(max_distance, radius * 16.0f);
    }
  }
  if (!s.found) s.best = max_distance;
  WireHit wire;
  const double q[3] = {s.q.x, s.q.y, s.q.z};
  if (nearest_wire_point(snapshot, q, options, s.best, wire) && (!s.found || wire.t < s.best || wire.id < s.id)) {
    rp_hit& hit = s.hit;
    hit = rp_hit{};
    hit.id = wire.id;
    hit.part = wire.part;
    hit.primitive = wire.primitive;
    hit.distance = static_cast<float>(wire.t);
    double length = 0.0;
    for (int k = 0; k < 3; ++k) {
      hit.position[k] = static_cast<float>(wire.position[k]);
      length += (q[k] - wire.position[k]) * (q[k] - wire.position[k]);
    }
    length = std::sqrt(length);
    for (int k = 0; k < 3; ++k)  // toward the point, as a pick's faces the ray origin
      hit.normal[k] = length > 0.0 ? static_cast<float>((q[k] - wire.position[k]) / length) : (k == 2 ? 1.0f : 0.0f);
    s.found = true;
  }
  if (s.found)
    out = s.hit;
  else
    write_miss(out, 0);
}

}  // namespace

void closest_points(const Scene& scene, const float* points, size_t count, float max_distance, rp_hit* hits,
                    const QueryOptions& options) {
  Context& context = scene.context();
  if (context.stats().enabled()) context.stats().count_batch(count);
  const QueryState state = scene.begin_query();
  const Snapshot* snapshot = state.snapshot.get();
  report_origin(options, snapshot);
  // The first sphere each search tries: a thousandth of the scene's extent.
  float first_radius = max_distance;
  if (snapshot) {
    double lo[3], hi[3];
    snapshot->bounds(lo, hi);
    double extent = 0.0;
    for (int k = 0; k < 3; ++k) extent = std::max(extent, hi[k] - lo[k]);
    if (extent > 0.0 && std::isfinite(extent)) first_radius = std::max(float(extent * 1e-3), 1e-30f);
  }
  auto run = [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      if (!snapshot)
        write_miss(hits[i], traceable_origin(&points[3 * i]) ? 0u : RP_HIT_INVALID_INPUT);
      else
        closest_one(*snapshot, &points[3 * i], max_distance, first_radius, options, hits[i]);
    }
  };
  if (count <= 64) {
    run(0, count);
    return;
  }
  context.parallel_for(tbb::blocked_range<size_t>(0, count, 64),
                       [&](const tbb::blocked_range<size_t>& r) { run(r.begin(), r.end()); });
}

}  // namespace rp
