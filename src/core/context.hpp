// The Embree device and the worker threads that batches and commits run on.
#pragma once

#include "core/counting_sort.hpp"
#include "core/error.hpp"
#include "core/handover.hpp"
#include "core/memory_budget.hpp"
#include "core/stats.hpp"

#include <raypick/raypick.h>

#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <type_traits>
#include <typeindex>
#include <typeinfo>
#include <unordered_map>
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

// Where a context's batches and commits run (rp_context_desc.threading).
struct Threading {
  rp_threading mode = RP_THREADS_POOL;
  rp_run_tasks run_tasks = nullptr;  // RP_THREADS_TASKS: the engine's scheduler
  void* run_tasks_user_data = nullptr;
};

// A one-thread TBB arena of the calling thread's own: Embree's builds run on TBB, and inside it
// they run on this thread alone.
tbb::task_arena& calling_thread_arena();

class Context {
 public:
  // config is Embree's device config (see embree_config); memory_limit is in bytes (0: none).
  // Throws rp::Error if Embree refuses the config.
  Context(uint32_t thread_count, const std::string& config, size_t memory_limit, const Threading& threading = {});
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

  rp_threading threading() const { return threading_.mode; }

  // Runs f on this context's threads (the calling thread joins them, or hands f to one of them);
  // on the calling thread alone unless the context has a pool.
  template <class F>
  void run(const F& f) {
    const Handed<F> handed{f};
    hand_over(&handed);
    if (threading_.mode == RP_THREADS_POOL)
      arena_.execute(handed);
    else
      calling_thread_arena().execute(handed);
    take_over(&handed);
  }

  // tbb::parallel_for(range, body) on this context's threads, each piece handed over as
  // handover.hpp says; on the calling thread, or as the engine's tasks, in the other modes.
  template <class Body>
  void parallel_for(const tbb::blocked_range<size_t>& range, const Body& body) {
    if (threading_.mode == RP_THREADS_CALLER) {
      if (!range.empty()) body(range);
      return;
    }
    const char token = 0;
    const Piece<tbb::blocked_range<size_t>, Body> piece{&body, &token};
    hand_over(&token);
    if (threading_.mode == RP_THREADS_TASKS)
      run_as_tasks(range, piece);
    else
      run([&] { tbb::parallel_for(range, piece); });
    take_over(&token);
  }

  // tbb::parallel_reduce(range, identity, reduce, join) the same way. As engine tasks, the pieces'
  // values are joined in order on the calling thread.
  template <class Value, class Reduce, class Join>
  Value parallel_reduce(const tbb::blocked_range<size_t>& range, const Value& identity, const Reduce& reduce,
                        const Join& join) {
    if (threading_.mode == RP_THREADS_CALLER) return range.empty() ? identity : reduce(range, identity);
    const char token = 0;
    const ReducePiece<tbb::blocked_range<size_t>, Value, Reduce> piece{&reduce, &token};
    const JoinPieces<Value, Join> joined{&join, &token};
    Value result = identity;
    hand_over(&token);
    if (threading_.mode == RP_THREADS_TASKS) {
      std::vector<Value> values(task_count(range), identity);
      run_as_tasks(range, [&](const tbb::blocked_range<size_t>& r, size_t task) { values[task] = piece(r, identity); });
      for (const Value& value : values) result = join(std::move(result), value);
    } else {
      run([&] { result = tbb::parallel_reduce(range, identity, piece, joined); });
    }
    take_over(&token);
    return result;
  }

  // rp_context_set_error_callback's: failures of calls on this context's objects.
  ErrorCallbackSlot& error_callbacks() { return error_callbacks_; }

  // The one T this context keeps for a part above it (the glTF part's mesh cache), made on first
  // use and freed with the context: so the context holds it without knowing it.
  template <class T>
  T& attachment() {
    std::lock_guard<std::mutex> lock(attachments_mutex_);
    std::shared_ptr<void>& slot = attachments_[std::type_index(typeid(T))];
    if (!slot) slot = std::make_shared<T>();
    return *static_cast<T*>(slot.get());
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

  // How many engine tasks a range is cut into: enough for every thread to take several.
  size_t task_count(const tbb::blocked_range<size_t>& range) const;
  // The range's pieces as engine tasks, through rp_context_desc.run_tasks; each task calls
  // piece(subrange) or piece(subrange, task index). An exception thrown by a piece is rethrown
  // here once every task has returned.
  template <class PieceFunction>
  void run_as_tasks(const tbb::blocked_range<size_t>& range, const PieceFunction& piece);

  RTCDevice device_ = nullptr;
  Threading threading_;
  unsigned thread_count_;
  tbb::task_arena arena_;
  std::string isa_;
  std::shared_ptr<MemoryBudget> budget_;
  Stats stats_;
  std::mutex scratch_mutex_;
  std::vector<std::unique_ptr<Scratch>> free_scratch_;
  std::mutex attachments_mutex_;
  std::unordered_map<std::type_index, std::shared_ptr<void>> attachments_;
  ErrorCallbackSlot error_callbacks_;
};

namespace detail {
// One run_tasks call: what each task reads, and what the tasks report back.
struct TaskBatch {
  size_t begin, size, tasks;
  const void* piece;
  void (*run_piece)(const void* piece, const tbb::blocked_range<size_t>& range, size_t task);
  std::unique_ptr<std::atomic<uint8_t>[]> ran;  // per task: called once already
  std::atomic<size_t> done{0}, misused{0};      // tasks run; calls with a bad or repeated index
  std::mutex failure_mutex;
  std::exception_ptr failure;  // the first exception a piece threw
};
void run_task(void* batch, uint32_t index);
// Calls the engine's run_tasks and checks that it ran every task; rethrows a piece's exception.
void run_engine_tasks(const Threading& threading, TaskBatch& batch);
}  // namespace detail

template <class PieceFunction>
void Context::run_as_tasks(const tbb::blocked_range<size_t>& range, const PieceFunction& piece) {
  if (range.empty()) return;
  detail::TaskBatch batch;
  batch.begin = range.begin();
  batch.size = range.size();
  batch.tasks = task_count(range);
  batch.piece = &piece;
  batch.ran.reset(new std::atomic<uint8_t>[batch.tasks]());
  batch.run_piece = [](const void* p, const tbb::blocked_range<size_t>& r, size_t task) {
    const PieceFunction& f = *static_cast<const PieceFunction*>(p);
    if constexpr (std::is_invocable_v<const PieceFunction&, const tbb::blocked_range<size_t>&, size_t>)
      f(r, task);
    else
      f(r);
  };
  detail::run_engine_tasks(threading_, batch);
}

// The device config: `given` (may be NULL), then the environment's RAYPICK_EMBREE_CONFIG, so
// that a user can pick Embree's instruction set (isa=avx2) without rebuilding the engine.
std::string embree_config(const char* given);

// Throws rp::Error if an Embree call made on this thread since the last check reported an error.
// `what` says what was being done ("building the scene").
void check_embree(const char* what);

}  // namespace rp
