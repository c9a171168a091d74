// The Embree device and the worker threads that batches and commits run on.
#pragma once

#include "handover.hpp"
#include "counting_sort.hpp"
#include "memory_budget.hpp"
#include "stats.hpp"

#include <raypick/raypick.h>

#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace rp {

// Memory a batch needs beyond its inputs and outputs, kept between batches so that a warm
// context allocates nothing per batch.
struct Scratch {
  CountingSortBuffers sort;             // keys and ranks: a click's tile, a world ray's cell
  std::vector<float> sorted_xy;         // clicks in tile order
  std::vector<rp_ray> sorted_rays;      // world rays in key order
  std::vector<rp_hit> sorted_hits;      // hits in sorted order, before they go back to input order
  std::vector<rp_id> sorted_ids;        // the same for rp_pick_ids
  std::vector<uint8_t> sorted_outcome;  // hit, miss or invalid, in sorted order
};

class Context {
 public:
  // config is Embree's device config (see embree_config); memory_limit is in bytes (0: none).
  // Throws rp::Error if Embree refuses the config.
  Context(uint32_t thread_count, const std::string& config, size_t memory_limit);
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  RTCDevice device() const { return device_; }
  unsigned thread_count() const { return thread_count_; }
  // The instruction set Embree traces with: "sse2", "sse4.2", "avx", "avx2" or "avx512".
  const std::string& isa() const { return isa_; }
  // What the context's objects hold, Embree's memory included, against memory_limit.
  const std::shared_ptr<MemoryBudget>& budget() const { return budget_; }
  // What batches and commits on this context did, when the engine asked (rp_context_enable_stats).
  Stats& stats() { return stats_; }

  // Runs f on this context's threads (the calling thread joins them, or hands f to one of them).
  template <class F>
  void run(const F& f) {
    const Handed<F> handed{f};
    hand_over(&handed);
    arena_.execute(handed);
    take_over(&handed);
  }

  // tbb::parallel_for(range, body) on this context's threads, each piece handed over as
  // handover.hpp says.
  template <class Range, class Body>
  void parallel_for(const Range& range, const Body& body) {
    const char token = 0;
    const Piece<Range, Body> piece{&body, &token};
    hand_over(&token);
    run([&] { tbb::parallel_for(range, piece); });
    take_over(&token);
  }

  // tbb::parallel_reduce(range, identity, reduce, join) the same way.
  template <class Range, class Value, class Reduce, class Join>
  Value parallel_reduce(const Range& range, const Value& identity, const Reduce& reduce, const Join& join) {
    const char token = 0;
    const ReducePiece<Range, Value, Reduce> piece{&reduce, &token};
    const JoinPieces<Value, Join> joined{&join, &token};
    Value result = identity;
    hand_over(&token);
    run([&] { result = tbb::parallel_reduce(range, identity, piece, joined); });
    take_over(&token);
    return result;
  }

  // A scratch block for one batch; give it back with release_scratch.
  std::unique_ptr<Scratch> acquire_scratch();
  void release_scratch(std::unique_ptr<Scratch> scratch);

 private:
  // Work as TBB runs it, handed over (handover.hpp). Its own address is the token of a function
  // given to the arena, so that taking it over reads no memory another thread wrote; pieces of a
  // parallel loop are copied by TBB and carry their loop's token.
  template <class F>
  struct Handed {
    const F& f;
    void operator()() const {
      take_over(this);
      f();
      hand_over(this);
    }
  };
  template <class Range, class Body>
  struct Piece {
    const Body* body;
    const char* token;
    void operator()(const Range& range) const {
      take_over(token);
      (*body)(range);
      hand_over(token);
    }
  };
  template <class Range, class Value, class Reduce>
  struct ReducePiece {
    const Reduce* reduce;
    const char* token;
    Value operator()(const Range& range, Value value) const {
      take_over(token);
      Value reduced = (*reduce)(range, std::move(value));
      hand_over(token);
      return reduced;
    }
  };
  template <class Value, class Join>
  struct JoinPieces {
    const Join* join;
    const char* token;
    Value operator()(Value a, const Value& b) const {
      take_over(token);
      Value joined = (*join)(std::move(a), b);
      hand_over(token);
      return joined;
    }
  };

  RTCDevice device_ = nullptr;
  unsigned thread_count_;
  tbb::task_arena arena_;
  std::string isa_;
  std::shared_ptr<MemoryBudget> budget_;
  Stats stats_;
  std::mutex scratch_mutex_;
  std::vector<std::unique_ptr<Scratch>> free_scratch_;
};

// The device config: `given` (may be NULL), then the environment's RAYPICK_EMBREE_CONFIG, so
// that a user can pick Embree's instruction set (isa=avx2) without rebuilding the engine.
std::string embree_config(const char* given);

// Throws rp::Error if an Embree call made on this thread since the last check reported an error.
// `what` says what was being done ("building the scene").
void check_embree(const char* what);

}  // namespace rp
