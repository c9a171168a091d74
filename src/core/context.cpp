#include "core/context.hpp"

#include "core/compiler.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cstdlib>
#include <string>
#include <thread>

namespace rp {

namespace {

// Embree reports errors through a callback on the thread that made the failing call; keep the
// first one until check_embree() turns it into an exception on that same thread.
struct EmbreeFailure {
  RTCError code = RTC_ERROR_NONE;
  std::string message;
};
thread_local EmbreeFailure embree_failure;

void on_embree_error(void*, RTCError code, const char* message) {
  if (embree_failure.code != RTC_ERROR_NONE) return;
  embree_failure.code = code;
  embree_failure.message = message ? message : "";
}

// Embree's allocations count against the context's budget; one that would go over it is
// refused before it happens (post false), or counted and the operation cancelled (post true).
// Embree's build threads call it, as they call the bounds callbacks (handover.hpp).
bool monitor_embree_memory(void* user, ssize_t bytes, bool post) {
  take_over(build_token());
  MemoryBudget& budget = *static_cast<MemoryBudget*>(user);
  bool granted = true;
  if (bytes <= 0) {
    budget.give_back(size_t(-bytes));
  } else if (!budget.try_take_embree(size_t(bytes))) {
    if (post) budget.take_anyway(size_t(bytes));
    granted = false;
  }
  hand_over(build_token());
  return granted;
}

unsigned resolve_thread_count(uint32_t requested) {
  if (requested) return requested;
  unsigned hardware = std::thread::hardware_concurrency();
  return hardware ? hardware : 1;
}

int isa_rank(const std::string& isa) {
  static const char* const order[] = {"sse2", "sse4.2", "avx", "avx2", "avx512"};
  for (int i = 0; i < 5; ++i)
    if (isa == order[i] || (i == 4 && isa == "avx512skx")) return i;
  return -1;
}

// The value of the last `key=` in a comma-separated Embree config; "" when there is none.
std::string config_value(const std::string& config, const std::string& key) {
  std::string value;
  size_t start = 0;
  while (start <= config.size()) {
    size_t end = config.find(',', start);
    if (end == std::string::npos) end = config.size();
    std::string item = config.substr(start, end - start);
    const size_t first = item.find_first_not_of(" \t"), last = item.find_last_not_of(" \t");
    item = first == std::string::npos ? "" : item.substr(first, last - first + 1);
    if (item.compare(0, key.size() + 1, key + "=") == 0) value = item.substr(key.size() + 1);
    start = end + 1;
  }
  return value;
}

// What Embree runs with under `config`: isa= names it exactly, max_isa= caps the CPU's widest.
std::string selected_isa(const std::string& config) {
  const std::string exact = config_value(config, "isa");
  if (isa_rank(exact) >= 0) return exact == "avx512skx" ? "avx512" : exact;
  const std::string widest = widest_isa_of_this_cpu();
  const std::string cap = config_value(config, "max_isa");
  if (isa_rank(cap) >= 0 && isa_rank(cap) < isa_rank(widest)) return cap == "avx512skx" ? "avx512" : cap;
  return widest;
}

}  // namespace

std::string embree_config(const char* given) {
  std::string config = given ? given : "";
  if (const char* extra = std::getenv("RAYPICK_EMBREE_CONFIG")) {
    if (!config.empty() && *extra) config += ",";
    config += extra;
  }
  return config;
}

void check_embree(const char* what) {
  if (embree_failure.code == RTC_ERROR_NONE) return;
  EmbreeFailure failure = std::move(embree_failure);
  embree_failure = EmbreeFailure{};
  std::string message = std::string("Embree failed while ") + what + ": " + failure.message;
  fail(failure.code == RTC_ERROR_OUT_OF_MEMORY ? RP_ERROR_OUT_OF_MEMORY : RP_ERROR_INTERNAL, std::move(message));
}

tbb::task_arena& calling_thread_arena() {
  thread_local tbb::task_arena arena(1, 1);
  return arena;
}

size_t Context::task_count(const tbb::blocked_range<size_t>& range) const {
  const size_t pieces = (range.size() + range.grainsize() - 1) / range.grainsize();
  return std::max<size_t>(1, std::min<size_t>(pieces, 4 * size_t(thread_count_)));
}

namespace detail {

void run_task(void* opaque, uint32_t index) {
  TaskBatch& batch = *static_cast<TaskBatch*>(opaque);
  if (index >= batch.tasks || batch.ran[index].exchange(1)) {
    batch.misused.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  {
    // Task i takes the i-th of `tasks` near-equal parts, so the parts depend on the count alone.
    const size_t begin = batch.begin + batch.size * index / batch.tasks;
    const size_t end = batch.begin + batch.size * (index + 1) / batch.tasks;
    try {
      if (begin < end) batch.run_piece(batch.piece, tbb::blocked_range<size_t>(begin, end, end - begin), index);
    } catch (...) {
      std::lock_guard<std::mutex> lock(batch.failure_mutex);
      if (!batch.failure) batch.failure = std::current_exception();
    }
  }
  batch.done.fetch_add(1, std::memory_order_acq_rel);
}

void run_engine_tasks(const Threading& threading, TaskBatch& batch) {
  if (batch.tasks == 1)  // nothing to share: no round trip through the engine's queue
    run_task(&batch, 0);
  else
    threading.run_tasks(threading.run_tasks_user_data, run_task, &batch, static_cast<uint32_t>(batch.tasks));
  const size_t done = batch.done.load(std::memory_order_acquire);
  if (batch.failure) std::rethrow_exception(batch.failure);
  if (batch.misused.load() != 0)
    fail(RP_ERROR_INTERNAL, "rp_context_desc.run_tasks called a task with an index out of [0, " +
                                std::to_string(batch.tasks) + ") or twice; it must run every task once");
  if (done != batch.tasks)
    fail(RP_ERROR_INTERNAL, "rp_context_desc.run_tasks returned after " + std::to_string(done) + " of " +
                                std::to_string(batch.tasks) + " tasks had run; it must run every task once");
}

}  // namespace detail

// Embree's own "threads=N" would set a process-wide TBB limit; instead every Embree build and
// every batch runs inside this context's arena, which caps it at thread_count threads (or in the
// calling thread's own one-thread arena when the context has no pool).
Context::Context(uint32_t thread_count, const std::string& config, size_t memory_limit, const Threading& threading)
    : threading_(threading),
      thread_count_(threading.mode == RP_THREADS_CALLER ? 1u : resolve_thread_count(thread_count)),
      arena_(static_cast<int>(thread_count_)),
      isa_(selected_isa(config)),
      budget_(std::make_shared<MemoryBudget>(memory_limit)) {
  embree_failure = EmbreeFailure{};
  device_ = rtcNewDevice(config.c_str());
  if (!device_) {
    const RTCError code = rtcGetDeviceError(nullptr);
    const std::string with = "Embree could not create a device with config \"" + config + "\"";
    if (code == RTC_ERROR_OUT_OF_MEMORY) fail(RP_ERROR_OUT_OF_MEMORY, with + ": out of memory");
    if (code == RTC_ERROR_UNSUPPORTED_CPU)
      fail(RP_ERROR_UNSUPPORTED, with + ": this CPU lacks the instruction set it names (the widest here is " +
                                     widest_isa_of_this_cpu() + ")");
    if (code == RTC_ERROR_INVALID_ARGUMENT) fail(RP_ERROR_INVALID_ARGUMENT, with + ": Embree rejects the config");
    fail(RP_ERROR_INTERNAL, with + " (Embree error " + std::to_string(static_cast<int>(code)) + ")");
  }
  rtcSetDeviceErrorFunction(device_, on_embree_error, nullptr);
  rtcSetDeviceMemoryMonitorFunction(device_, monitor_embree_memory, budget_.get());
}

Context::~Context() { rtcReleaseDevice(device_); }

std::unique_ptr<Scratch> Context::acquire_scratch() {
  {
    std::lock_guard<std::mutex> lock(scratch_mutex_);
    if (!free_scratch_.empty()) {
      std::unique_ptr<Scratch> scratch = std::move(free_scratch_.back());
      free_scratch_.pop_back();
      return scratch;
    }
  }
  return std::make_unique<Scratch>();
}

void Context::release_scratch(std::unique_ptr<Scratch> scratch) {
  std::lock_guard<std::mutex> lock(scratch_mutex_);
  free_scratch_.push_back(std::move(scratch));
}

}  // namespace rp
