// What a shape's intersect callback sees of the traversal Embree is running: the Embree context,
// and whether the query checks each hit a shape finds. The query part makes a Traversal the first
// member of its own context and fills it in; the shapes know nothing else of a query.
#pragma once

#include <embree3/rtcore.h>

namespace rp {

struct Traversal {
  RTCIntersectContext embree;  // first: Embree hands &embree back to the callbacks
  // Null when Embree stores every hit a shape finds; else asked first, for the hit on (instance,
  // geometry, primitive) at t with the unit normal in the shape's space: whether Embree stores it.
  // It may also take the hit for itself (rp_pick_all) and refuse it, so that traversal goes on.
  bool (*keep_shape_hit)(const Traversal& traversal, unsigned instance, unsigned geometry, unsigned primitive,
                         bool from_inside, float t, const float normal[3]);
};

inline const Traversal& traversal_of(const RTCIntersectContext* context) {
  return *reinterpret_cast<const Traversal*>(context);
}

}  // namespace rp
