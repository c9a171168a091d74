// Work handed to TBB's or Embree's threads, as ThreadSanitizer must be told of it: their own
// synchronisation is in libraries that are not instrumented, so it cannot see that a task runs
// after the code that handed it over, and before the code that goes on once it is done. Code
// that hands work over calls hand_over(token) before and take_over(token) after; the work calls
// take_over(token) first and hand_over(token) last. No-ops in other builds.
#pragma once

#if defined(__SANITIZE_THREAD__)
#define RAYPICK_THREAD_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define RAYPICK_THREAD_SANITIZER 1
#endif
#endif

#ifdef RAYPICK_THREAD_SANITIZER
extern "C" void __tsan_acquire(void* address);
extern "C" void __tsan_release(void* address);
#endif

namespace rp {

inline void hand_over([[maybe_unused]] const void* token) {
#ifdef RAYPICK_THREAD_SANITIZER
  __tsan_release(const_cast<void*>(token));
#endif
}

inline void take_over([[maybe_unused]] const void* token) {
#ifdef RAYPICK_THREAD_SANITIZER
  __tsan_acquire(const_cast<void*>(token));
#endif
}

// The token of Embree's builds: commit_scene hands it over, and the bounds callbacks that Embree's
// build threads call take it over.
inline const void* build_token() {
  static const char token = 0;
  return &token;
}

}  // namespace rp
