// Errors inside raypick: C++ code throws rp::Error; only api.cpp catches and turns it into an
// rp_result plus the thread-local message.
#pragma once

#include <raypick/raypick.h>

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

// Records a failure for rp_last_error() and calls the user's error callback.
void report_error(rp_result code, const std::string& message);
const char* last_error();
void set_error_callback(rp_error_callback callback, void* user);

}  // namespace rp
