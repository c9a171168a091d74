// Errors inside raypick: C++ code throws rp::Error; only the C boundary (src/api/) catches it,
// and turns it into an rp_result plus the thread-local message.
#pragma once

#include <raypick/raypick.h>

#include <condition_variable>
#include <mutex>
#include <string>

namespace rp {

struct Error {
  rp_result code;
  std::string message;
};

[[noreturn]] void fail(rp_result code, std::string message);

// "17", "-1", "0.5", "nan", "inf": numbers as a user wrote them, for messages.
std::string show(double value);
std::string show(unsigned long long value);
// An id in decimal and hex, "4096 (0x1000)", so that ids with tag bits can be read.
std::string show_id(unsigned long long id);

// An error callback and its user pointer, changed together; set() returns once no other thread
// runs the previous callback (unless called from inside a callback).
class ErrorCallbackSlot {
 public:
  void set(rp_error_callback callback, void* user);
  void call(rp_result code, const std::string& message);  // nothing without a callback

 private:
  std::mutex mutex_;
  std::condition_variable idle_;
  rp_error_callback callback_ = nullptr;
  void* user_ = nullptr;
  size_t running_ = 0;  // callbacks in flight on every thread
};

// Records a failure for rp_last_error() and calls the error callbacks: the context's (when the
// failing call was on a context's object), then the process-wide one.
void report_error(rp_result code, const std::string& message, ErrorCallbackSlot* context_slot = nullptr);
const char* last_error();
void set_error_callback(rp_error_callback callback, void* user);

}  // namespace rp
