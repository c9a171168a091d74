// Tracing one query or one packet of up to 16 through Embree, for the batch engine (batch.cpp).
// Out is what a query writes: rp_hit in full, or rp_id alone (rp_pick_ids).
#pragma once

#include "query/camera.hpp"
#include "query/embree_rays.hpp"
#include "query/options.hpp"
#include "query/rays.hpp"
#include "scene/scene.hpp"

#include <raypick/raypick.h>

#include <cstddef>
#include <cstdint>

namespace rp {

constexpr size_t kPacket = RayPacket::kLanes;

// What became of a sorted query: only hits are written in full before going back to input order.
enum Outcome : uint8_t { kHit, kMiss, kInvalid };

// A query's answer from its outcome: the hit traced for it, or a miss (flagged for a bad input).
template <class Out>
void write_outcome(Out& out, uint8_t outcome, const Out& hit) {
  if (outcome == kHit)
    out = hit;
  else
    write_miss(out, outcome == kInvalid ? RP_HIT_INVALID_INPUT : 0);
}

// Queries [begin, end) one at a time with rtcIntersect1, out[j] for query j. snapshot may be
// null or empty: every query is then a miss.
template <class Out>
void trace_one_by_one(const Snapshot* snapshot, const ClickRays& clicks, const QueryOptions& options, size_t begin,
                      size_t end, Out* out);
void trace_one_by_one(const Snapshot* snapshot, const WorldRays& rays, const QueryOptions& options, size_t begin,
                      size_t end, rp_hit* hits);

// n <= 16 sorted clicks (xy interleaved) as one coherent packet; their outcomes go to
// outcome[0, n) and the hits among them to out[0, n).
template <class Out>
void trace_click_packet(const Snapshot& snapshot, const Camera& camera, const float* xy, size_t n,
                        const QueryOptions& options, Out* out, uint8_t* outcome);

// n <= 16 sorted world rays: as one packet where they are coherent (packet_coherent with
// `spread`), one by one where they are not; outcomes and hits as trace_click_packet.
void trace_ray_packet(const Snapshot& snapshot, const rp_ray* rays, size_t n, const QueryOptions& options, float spread,
                      rp_hit* hits, uint8_t* outcome);

// Queries [begin, end) one at a time, each writing the max_hits nearest distinct objects along
// its ray to hits[j * max_hits, (j + 1) * max_hits), unused slots as misses.
template <class Rays>
void trace_all_hits(const Snapshot* snapshot, const Rays& rays, const QueryOptions& options, size_t max_hits,
                    size_t begin, size_t end, rp_hit* hits);

}  // namespace rp
