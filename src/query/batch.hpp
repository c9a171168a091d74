// The batch engine: clicks or world rays -> Embree -> one answer per query, in input order.
#pragma once

#include "query/camera.hpp"
#include "query/options.hpp"
#include "scene/scene.hpp"

#include <raypick/raypick.h>

namespace rp {

// Writes the origin the query traces in (its snapshot's; 0 before the first commit) where the
// query asked for it (rp_query.traced_origin).
inline void report_origin(const QueryOptions& options, const Snapshot* snapshot) {
  if (!options.traced_origin) return;
  for (int k = 0; k < 3; ++k) options.traced_origin[k] = snapshot ? snapshot->origin[k] : 0.0;
}

// The nearest hit of each click (Out = rp_hit), or its id alone (Out = rp_id). Inputs are
// already validated by the caller.
template <class Out>
void pick(const Scene& scene, const Camera& camera, const float* xy, size_t count, Out* out,
          const QueryOptions& options);
// Large batches of coherent world rays (from one eye, or nearly parallel) are sorted and traced in
// packets like clicks; others one by one.
void intersect(const Scene& scene, const rp_ray* rays, size_t count, rp_hit* hits, const QueryOptions& options);

// The max_hits nearest distinct objects along each click's or ray's ray, at hits[i * max_hits + j].
void pick_all(const Scene& scene, const Camera& camera, const float* xy, size_t count, size_t max_hits, rp_hit* hits,
              const QueryOptions& options);
void intersect_all(const Scene& scene, const rp_ray* rays, size_t count, size_t max_hits, rp_hit* hits,
                   const QueryOptions& options);

}  // namespace rp
