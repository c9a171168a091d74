// What Embree carries through a traversal for raypick: the query's options, applied to every
// candidate hit (triangles through the context filter, shapes in their own intersect callback),
// and, for rp_pick_all, the collector that gathers every object a ray meets.
#pragma once

#include "query/options.hpp"
#include "scene/scene.hpp"
#include "shapes/traversal.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace rp {

// One candidate hit as Embree reports it (normal in the hit object's space), kept to be written
// as an rp_hit once the ray is done.
struct RawHit {
  float t, ng[3], u, v;
  unsigned instance, geometry, primitive;
  rp_id id;
};

// The nearest `capacity` distinct objects along one ray, each at its nearest hit, nearest first;
// ties go to the smaller id, and within one object to the smaller geometry and primitive, so the
// result does not depend on the order Embree finds hits in.
class HitCollector {
 public:
  explicit HitCollector(size_t capacity) : capacity_(capacity) {}
  void clear() { hits_.clear(); }
  const std::vector<RawHit>& hits() const { return hits_; }
  void offer(const RawHit& hit);

 private:
  size_t capacity_;
  std::vector<RawHit> hits_;  // sorted, at most capacity_
};

struct QueryContext {
  Traversal traversal;  // first: Embree hands &traversal.embree back to the callbacks
  const Snapshot* snapshot;
  const QueryOptions* filter;  // null when the query filters nothing
  HitCollector* collector;     // null: the nearest hit only; else every hit is collected (single rays only)
};

// A context for tracing `snapshot` with `options`; collector may be null.
void init_query_context(QueryContext& context, const Snapshot& snapshot, const QueryOptions& options,
                        HitCollector* collector, bool coherent);

inline const QueryContext& query_context(const RTCIntersectContext* context) {
  return *reinterpret_cast<const QueryContext*>(context);
}

// Whether a candidate hit on the object at (instance, geometry, primitive) passes the mask and
// the ignore list.
inline bool passes_filter(const QueryContext& q, unsigned instance, unsigned geometry, unsigned primitive) {
  const QueryOptions& o = *q.filter;
  if (o.mask != 0 && (q.snapshot->object_mask(instance, geometry, primitive) & o.mask) == 0) return false;
  return o.ignore.empty() || !o.ignore.contains(q.snapshot->object_id(instance, geometry, primitive));
}


}  // namespace rp
