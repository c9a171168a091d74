#include "core/stats.hpp"

#include <initializer_list>

namespace rp {

void Stats::enable(bool on) {
  enabled_.store(false, std::memory_order_relaxed);
  for (std::atomic<uint64_t>* counter :
       {&batches_, &queries_, &sorted_, &packets_, &chunks_, &commits_, &refits_, &rebuilds_, &custom_failures_})
    counter->store(0, std::memory_order_relaxed);
  for (std::atomic<uint64_t>& ns : phase_ns_) ns.store(0, std::memory_order_relaxed);
  enabled_.store(on, std::memory_order_relaxed);
}

rp_stats Stats::read() const {
  rp_stats out = {};
  out.enabled = enabled() ? 1 : 0;
  out.batches = batches_.load(std::memory_order_relaxed);
  out.queries = queries_.load(std::memory_order_relaxed);
  out.sorted_queries = sorted_.load(std::memory_order_relaxed);
  out.packets = packets_.load(std::memory_order_relaxed);
  out.chunks = chunks_.load(std::memory_order_relaxed);
  out.commits = commits_.load(std::memory_order_relaxed);
  out.refits = refits_.load(std::memory_order_relaxed);
  out.rebuilds = rebuilds_.load(std::memory_order_relaxed);
  out.sort_seconds = 1e-9 * double(phase_ns_[sort].load(std::memory_order_relaxed));
  out.trace_seconds = 1e-9 * double(phase_ns_[trace].load(std::memory_order_relaxed));
  out.unsort_seconds = 1e-9 * double(phase_ns_[unsort].load(std::memory_order_relaxed));
  out.custom_failures = custom_failures_.load(std::memory_order_relaxed);
  return out;
}

}  // namespace rp
