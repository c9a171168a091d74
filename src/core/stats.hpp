// What a context's batches and commits did, counted only while an engine has asked for it
// (rp_context_enable_stats), so that the hot path pays one relaxed load otherwise.
#pragma once

#include <raypick/raypick.h>

#include <atomic>
#include <chrono>
#include <cstdint>

namespace rp {

class Stats {
 public:
  bool enabled() const { return enabled_.load(std::memory_order_relaxed); }
  // Turns counting on or off; either way the counters start again from zero.
  void enable(bool on);
  rp_stats read() const;

  void count_batch(uint64_t queries) { add(batches_, 1), add(queries_, queries); }
  void count_sorted(uint64_t queries, uint64_t packets, uint64_t chunks) {
    add(sorted_, queries), add(packets_, packets), add(chunks_, chunks);
  }
  void count_commit(bool refitted, bool rebuilt) { add(commits_, 1), add(refits_, refitted), add(rebuilds_, rebuilt); }
  void count_custom_failure() { add(custom_failures_, 1); }
  enum Phase { sort, trace, unsort, kPhases };
  void add_time(Phase phase, std::chrono::steady_clock::duration time) {
    add(phase_ns_[phase], uint64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(time).count()));
  }

 private:
  static void add(std::atomic<uint64_t>& counter, uint64_t value) {
    counter.fetch_add(value, std::memory_order_relaxed);
  }
  std::atomic<bool> enabled_{false};
  std::atomic<uint64_t> batches_{0}, queries_{0}, sorted_{0}, packets_{0}, chunks_{0}, commits_{0}, refits_{0},
      rebuilds_{0}, custom_failures_{0};
  std::atomic<uint64_t> phase_ns_[kPhases] = {};
};

// Times one phase into stats when they are enabled; does nothing otherwise.
class PhaseTimer {
 public:
  PhaseTimer(Stats& stats, Stats::Phase phase) : stats_(stats.enabled() ? &stats : nullptr), phase_(phase) {
    if (stats_) start_ = std::chrono::steady_clock::now();
  }
  ~PhaseTimer() {
    if (stats_) stats_->add_time(phase_, std::chrono::steady_clock::now() - start_);
  }
  PhaseTimer(const PhaseTimer&) = delete;
  PhaseTimer& operator=(const PhaseTimer&) = delete;

 private:
  Stats* stats_;
  Stats::Phase phase_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace rp
