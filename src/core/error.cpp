#include "core/error.hpp"

#include <condition_variable>
#include <cmath>
#include <cstdio>
#include <mutex>

namespace rp {

namespace {

thread_local std::string last_error_message;

// Callbacks in flight on this thread's stack, in any slot: set() called from inside one must not
// wait, or it could deadlock with another thread's callback doing the same.
thread_local size_t running_here = 0;

ErrorCallbackSlot process_slot;

}  // namespace

void fail(rp_result code, std::string message) { throw Error{code, std::move(message)}; }

std::string show(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", value);
  return text;
}

std::string show(unsigned long long value) { return std::to_string(value); }

std::string show_id(unsigned long long id) {
  char hex[24];
  std::snprintf(hex, sizeof hex, "%llx", id);
  return std::to_string(id) + " (0x" + hex + ")";
}

void ErrorCallbackSlot::call(rp_result code, const std::string& message) {
  rp_error_callback callback;
  void* user;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    callback = callback_;
    user = user_;
    if (!callback) return;
    ++running_;
  }
  // The callback's own copy: a failing raypick call inside it replaces the last error.
  const std::string own = message;
  ++running_here;
  callback(user, code, own.c_str());
  --running_here;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    --running_;
  }
  idle_.notify_all();
}

void ErrorCallbackSlot::set(rp_error_callback callback, void* user) {
  std::unique_lock<std::mutex> lock(mutex_);
  callback_ = callback;
  user_ = user;
  if (running_here == 0) idle_.wait(lock, [this] { return running_ == 0; });
}

void report_error(rp_result code, const std::string& message, ErrorCallbackSlot* context_slot) {
  last_error_message = message;
  if (context_slot) context_slot->call(code, message);
  process_slot.call(code, message);
}

const char* last_error() { return last_error_message.c_str(); }

void set_error_callback(rp_error_callback callback, void* user) { process_slot.set(callback, user); }

}  // namespace rp
