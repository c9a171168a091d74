// What a context's objects hold in memory, against the engine's limit (rp_context_desc's
// memory_limit): Embree's allocations, through its memory monitor, and raypick's own large ones
// (shape, mesh and BLAS data, glTF buffers and accessors), as charges that are given back when
// what they pay for is freed.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>

namespace rp {

class MemoryBudget {
 public:
  explicit MemoryBudget(size_t limit) : limit_(limit) {}
  // Takes bytes, or throws rp::Error (RP_ERROR_OUT_OF_MEMORY) naming `what`, taking nothing,
  // when they would go over the limit.
  void take(size_t bytes, const char* what);
  // For Embree's monitor: takes bytes unless they would go over the limit; false then.
  bool try_take(size_t bytes);
  // Never below zero: Embree may free memory it took before the monitor was set.
  void give_back(size_t bytes);
  // Bytes already allocated, over the limit or not (Embree's monitor after the fact).
  void take_anyway(size_t bytes) { used_.fetch_add(bytes, std::memory_order_relaxed); }
  size_t used() const { return used_.load(std::memory_order_relaxed); }
  size_t limit() const { return limit_; }

  // While one lives, Embree's allocations (try_take_embree) are counted but never refused: for the
  // steps of a commit that change the published state in place, which must not stop half-way.
  class Unrefusable {
   public:
    explicit Unrefusable(MemoryBudget& budget) : budget_(budget) { budget_.unrefusable_.fetch_add(1); }
    ~Unrefusable() { budget_.unrefusable_.fetch_sub(1); }
    Unrefusable(const Unrefusable&) = delete;
    Unrefusable& operator=(const Unrefusable&) = delete;

   private:
    MemoryBudget& budget_;
  };
  // For Embree's monitor: try_take, or take_anyway while an Unrefusable lives.
  bool try_take_embree(size_t bytes);

 private:
  const size_t limit_;  // 0: none
  std::atomic<size_t> used_{0};
  std::atomic<int> unrefusable_{0};
};

// Bytes taken from a budget until this is destroyed or set to another amount; keeps the budget
// alive. Moves, does not copy.
class MemoryCharge {
 public:
  MemoryCharge() = default;
  MemoryCharge(std::shared_ptr<MemoryBudget> budget, size_t bytes, const char* what);
  MemoryCharge(MemoryCharge&& other) noexcept;
  MemoryCharge& operator=(MemoryCharge&& other) noexcept;
  ~MemoryCharge();
  // Charges `bytes` instead (taking more, or giving some back); throws as MemoryBudget::take.
  void set(size_t bytes, const char* what);
  bool active() const { return budget_ != nullptr; }

 private:
  std::shared_ptr<MemoryBudget> budget_;
  size_t bytes_ = 0;
};

}  // namespace rp
