#include "error.hpp"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <mutex>

namespace rp {

namespace {

thread_local std::string last_error_message;

// The callback and its user pointer change together, so a mutex rather than two atomics.
std::mutex callback_mutex;
rp_error_callback error_callback = nullptr;
void* error_callback_user = nullptr;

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

void report_error(rp_result code, const std::string& message) {
  last_error_message = message;
  rp_error_callback callback;
  void* user;
  {
    std::lock_guard<std::mutex> lock(callback_mutex);
    callback = error_callback;
    user = error_callback_user;
  }
  if (callback) callback(user, code, last_error_message.c_str());
}

const char* last_error() { return last_error_message.c_str(); }

void set_error_callback(rp_error_callback callback, void* user) {
  std::lock_guard<std::mutex> lock(callback_mutex);
  error_callback = callback;
  error_callback_user = user;
}

}  // namespace rp
