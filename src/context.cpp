#include "context.hpp"

#include "error.hpp"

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

unsigned resolve_thread_count(uint32_t requested) {
  if (requested) return requested;
  unsigned hardware = std::thread::hardware_concurrency();
  return hardware ? hardware : 1;
}

}  // namespace

void check_embree(const char* what) {
  if (embree_failure.code == RTC_ERROR_NONE) return;
  EmbreeFailure failure = std::move(embree_failure);
  embree_failure = EmbreeFailure{};
  std::string message = std::string("Embree failed while ") + what + ": " + failure.message;
  fail(failure.code == RTC_ERROR_OUT_OF_MEMORY ? RP_ERROR_OUT_OF_MEMORY : RP_ERROR_INTERNAL,
       std::move(message));
}

// Embree's own "threads=N" would set a process-wide TBB limit; instead every Embree build and
// every batch runs inside this context's arena, which caps it at thread_count threads.
Context::Context(uint32_t thread_count)
    : thread_count_(resolve_thread_count(thread_count)), arena_(static_cast<int>(thread_count_)) {
  embree_failure = EmbreeFailure{};
  device_ = rtcNewDevice("");
  if (!device_) {
    RTCError code = rtcGetDeviceError(nullptr);
    fail(code == RTC_ERROR_OUT_OF_MEMORY ? RP_ERROR_OUT_OF_MEMORY : RP_ERROR_INTERNAL,
         "Embree could not create a device (error " + std::to_string(static_cast<int>(code)) + ")");
  }
  rtcSetDeviceErrorFunction(device_, on_embree_error, nullptr);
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
