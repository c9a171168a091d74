#include "error.hpp"

#include <condition_variable>
#include <cmath>
#include <cstdio>
#include <mutex>

namespace rp {

namespace {

thread_local std::string last_error_message;

// The callback and its user pointer change together, under one mutex. `running` counts the
// callbacks in flight on every thread, running_here those on this thread's stack, so that
// set_error_callback can wait for the others to finish.
std::mutex callback_mutex;
std::condition_variable callback_idle;
rp_error_callback error_callback = nullptr;
void* error_callback_user = nullptr;
size_t running = 0;
thread_local size_t running_here = 0;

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

void report_error(rp_result code, const std::string& message) {
  last_error_message = message;
  rp_error_callback callback;
  void* user;
  {
    std::lock_guard<std::mutex> lock(callback_mutex);
    callback = error_callback;
    user = error_callback_user;
    if (!callback) return;
    ++running;
  }
  // The callback's own copy: a failing raypick call inside it replaces last_error_message.
  const std::string own = message;
  ++running_here;
  callback(user, code, own.c_str());
  --running_here;
  {
    std::lock_guard<std::mutex> lock(callback_mutex);
    --running;
  }
  callback_idle.notify_all();
}

const char* last_error() { return last_error_message.c_str(); }

void set_error_callback(rp_error_callback callback, void* user) {
  std::unique_lock<std::mutex> lock(callback_mutex);
  error_callback = callback;
  error_callback_user = user;
  // Called from inside a callback, waiting could deadlock with another thread's callback doing
  // the same; only callbacks up this thread's own stack are left running then.
  if (running_here == 0) callback_idle.wait(lock, [] { return running == 0; });
}

}  // namespace rp
