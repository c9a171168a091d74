// The batch engine: clicks or rays -> Embree -> one rp_hit per query, in input order.
#pragma once

#include "camera.hpp"
#include "scene.hpp"

#include <raypick/raypick.h>

namespace rp {

// Where one batch's time went, for the benchmark's breakdown: seconds summed over threads (for the
// parallel sort and un-permute passes, their wall time times the thread count).
struct PickStats {
  double setup = 0, sort = 0, trace = 0, write = 0;
};

// Switches for measuring one engine variant against another in the same run (the benchmark's
// --experiment); the defaults are what measured fastest.
struct PickTuning {
  unsigned tile = 6;         // tile size in pixels (measured against 4, 8, 12 and 16)
  unsigned sort_blocks = 0;  // input blocks sorted in parallel; 0 = one per thread
  unsigned chunk = 1u << 19; // clicks sorted and traced together (measured against 128k..1M)
};
PickTuning& pick_tuning();  // process-wide; only the benchmark changes it

// Hits beyond max_distance (0 = no limit) are misses. Inputs are already validated by the caller.
// The benchmark may pass `threads` to run on another context's threads and `stats` to time the
// phases (timing perturbs the batch slightly; the C API passes neither).
void pick(const Scene& scene, const Camera& camera, const float* xy, size_t count, rp_hit* hits,
          float max_distance, Context* threads = nullptr, PickStats* stats = nullptr);
// Large batches of coherent world rays (from one eye, or nearly parallel) are sorted and traced in
// packets like clicks; others one by one.
void intersect(const Scene& scene, const rp_ray* rays, size_t count, rp_hit* hits, float max_distance);

}  // namespace rp
