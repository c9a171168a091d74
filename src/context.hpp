// The Embree device and the worker threads that batches and commits run on.
#pragma once

#include <raypick/raypick.h>

#include <embree3/rtcore.h>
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
  std::vector<uint32_t> key;            // each query's sort key: a click's tile, a world ray's cell
  std::vector<uint32_t> rank;           // each query's position in sorted order
  std::vector<uint32_t> bucket_start;   // counting-sort offsets, one per key and input block
  std::vector<float> sorted_xy;         // clicks in tile order
  std::vector<rp_ray> sorted_rays;      // world rays in key order
  std::vector<rp_hit> sorted_hits;      // hits in sorted order, before they go back to input order
  std::vector<uint8_t> sorted_outcome;  // hit, miss or invalid, in sorted order
};

class Context {
 public:
  // config is Embree's device config (see embree_config); throws rp::Error if Embree refuses it.
  Context(uint32_t thread_count, const std::string& config);
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  RTCDevice device() const { return device_; }
  unsigned thread_count() const { return thread_count_; }
  // The instruction set Embree traces with: "sse2", "sse4.2", "avx", "avx2" or "avx512".
  const std::string& isa() const { return isa_; }

  // Runs f on this context's threads (the calling thread joins them).
  template <class F>
  void run(F&& f) {
    arena_.execute(std::forward<F>(f));
  }

  // A scratch block for one batch; give it back with release_scratch.
  std::unique_ptr<Scratch> acquire_scratch();
  void release_scratch(std::unique_ptr<Scratch> scratch);

 private:
  RTCDevice device_ = nullptr;
  unsigned thread_count_;
  tbb::task_arena arena_;
  std::string isa_;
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
