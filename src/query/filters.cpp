#include "query/filters.hpp"

namespace rp {

namespace {

bool before(const RawHit& a, const RawHit& b) {
  if (a.t != b.t) return a.t < b.t;
  if (a.id != b.id) return a.id < b.id;
  if (a.geometry != b.geometry) return a.geometry < b.geometry;
  return a.primitive < b.primitive;
}

// Of two triangle hits at exactly the same distance, whether the candidate (instance, geometry,
// primitive) wins over the hit kept so far, in the collector's order: Embree keeps whichever it
// meets last, which depends on the traversal. The ray's time, unused (nothing moves in time),
// holds the distance of the last triangle hit kept; args->ray is a ray and hit (RTCRayHitN).
bool wins_tie(const QueryContext& q, const RTCFilterFunctionNArguments* args, unsigned i, unsigned instance,
              unsigned geometry, unsigned primitive) {
  const unsigned n = args->N;
  RTCRayN* ray = args->ray;
  const float t = RTCRayN_tfar(ray, n, i);
  RTCHitN* kept = RTCRayHitN_HitN(reinterpret_cast<RTCRayHitN*>(ray), n);
  const unsigned kept_geometry = RTCHitN_geomID(kept, n, i);
  if (kept_geometry != RTC_INVALID_GEOMETRY_ID && t == RTCRayN_time(ray, n, i)) {
    const unsigned kept_instance = RTCHitN_instID(kept, n, i, 0), kept_primitive = RTCHitN_primID(kept, n, i);
    const rp_id id = q.snapshot->object_id(instance, geometry, primitive),
                kept_id = q.snapshot->object_id(kept_instance, kept_geometry, kept_primitive);
    if (id != kept_id) return id < kept_id;
    if (geometry != kept_geometry) return geometry < kept_geometry;
    if (primitive != kept_primitive) return primitive < kept_primitive;
  }
  RTCRayN_time(ray, n, i) = t;
  return true;
}

// Embree's context filter, run for every candidate triangle hit. The ray and the normal are in
// the hit object's space, where the winding is the mesh's own: so a mirrored instance's front
// faces stay the ones its transform shows.
void triangle_filter(const RTCFilterFunctionNArguments* args) {
  const QueryContext& q = query_context(args->context);
  const unsigned n = args->N;
  for (unsigned i = 0; i < n; ++i) {
    if (args->valid[i] != -1) continue;
    const float ng[3] = {RTCHitN_Ng_x(args->hit, n, i), RTCHitN_Ng_y(args->hit, n, i), RTCHitN_Ng_z(args->hit, n, i)};
    const unsigned instance = RTCHitN_instID(args->hit, n, i, 0), geometry = RTCHitN_geomID(args->hit, n, i),
                   primitive = RTCHitN_primID(args->hit, n, i);
    if (q.filter) {
      // Embree's normal points out of the counter-clockwise (front) side.
      const float facing = RTCRayN_dir_x(args->ray, n, i) * ng[0] + RTCRayN_dir_y(args->ray, n, i) * ng[1] +
                           RTCRayN_dir_z(args->ray, n, i) * ng[2];
      if ((q.filter->cull_back_faces && facing > 0.0f) || !passes_filter(q, instance, geometry, primitive)) {
        args->valid[i] = 0;
        continue;
      }
    }
    if (q.collector) {
      q.collector->offer(RawHit{RTCRayN_tfar(args->ray, n, i),
                                {ng[0], ng[1], ng[2]},
                                RTCHitN_u(args->hit, n, i),
                                RTCHitN_v(args->hit, n, i),
                                instance,
                                geometry,
                                primitive,
                                q.snapshot->object_id(instance, geometry, primitive)});
      args->valid[i] = 0;
      continue;
    }
    if (!wins_tie(q, args, i, instance, geometry, primitive)) args->valid[i] = 0;
  }
}

// The traversal's keep_shape_hit: a hit the query filters out is dropped; with a collector, it is
// collected and dropped, so that traversal goes on. Called only for a query that filters or
// collects, so that the shapes' lane loops stay as lean as without a filter.
bool keep_shape_hit(const Traversal& traversal, unsigned instance, unsigned geometry, unsigned primitive,
                    bool from_inside, float t, const float normal[3]) {
  const QueryContext& q = *reinterpret_cast<const QueryContext*>(&traversal);
  if (q.filter) {
    if (from_inside && q.filter->cull_back_faces) return false;
    if (!passes_filter(q, instance, geometry, primitive)) return false;
  }
  if (!q.collector) return true;
  q.collector->offer(RawHit{t,
                            {normal[0], normal[1], normal[2]},
                            0.0f,
                            0.0f,
                            instance,
                            geometry,
                            primitive,
                            q.snapshot->object_id(instance, geometry, primitive)});
  return false;
}

}  // namespace

void HitCollector::offer(const RawHit& hit) {
  for (size_t j = 0; j < hits_.size(); ++j) {
    if (hits_[j].id != hit.id) continue;
    if (!before(hit, hits_[j])) return;  // the object is already in at a nearer hit
    hits_.erase(hits_.begin() + static_cast<std::ptrdiff_t>(j));
    break;
  }
  if (hits_.size() == capacity_) {
    if (!before(hit, hits_.back())) return;
    hits_.pop_back();
  }
  hits_.insert(std::upper_bound(hits_.begin(), hits_.end(), hit, before), hit);
}

void init_query_context(QueryContext& context, const Snapshot& snapshot, const QueryOptions& options,
                        HitCollector* collector, bool coherent) {
  rtcInitIntersectContext(&context.traversal.embree);
  if (coherent) context.traversal.embree.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  context.traversal.embree.filter = triangle_filter;
  context.snapshot = &snapshot;
  context.filter = options.filters() ? &options : nullptr;
  context.collector = collector;
  context.traversal.keep_shape_hit = context.filter || collector ? keep_shape_hit : nullptr;
}

}  // namespace rp
