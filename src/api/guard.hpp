// What every C entry point shares: running its body with every exception turned into an
// rp_result and a message, and the checks of handles and arrays.
#pragma once

#include <raypick/raypick.h>

#include "core/error.hpp"

#include <cstdint>
#include <cstring>
#include <exception>
#include <new>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

namespace rp::api {

// Runs body; on any exception, reports it prefixed with the function's name, to the context's
// error callback too when slot is not null.
template <class Body>
inline rp_result guarded(const char* function, ErrorCallbackSlot* slot, Body&& body) noexcept {
  try {
    body();
    return RP_OK;
  } catch (const rp::Error& error) {
    try {
      rp::report_error(error.code, std::string(function) + ": " + error.message, slot);
    } catch (...) {
    }
    return error.code;
  } catch (const std::bad_alloc&) {
    try {
      rp::report_error(RP_ERROR_OUT_OF_MEMORY, std::string(function) + ": out of memory", slot);
    } catch (...) {
    }
    return RP_ERROR_OUT_OF_MEMORY;
  } catch (const std::length_error&) {  // a container asked for more than it can address
    try {
      rp::report_error(RP_ERROR_OUT_OF_MEMORY, std::string(function) + ": out of memory (more than can be addressed)",
                       slot);
    } catch (...) {
    }
    return RP_ERROR_OUT_OF_MEMORY;
  } catch (const std::exception& error) {
    try {
      rp::report_error(RP_ERROR_INTERNAL, std::string(function) + ": internal error: " + error.what(), slot);
    } catch (...) {
    }
    return RP_ERROR_INTERNAL;
  } catch (...) {
    try {
      rp::report_error(RP_ERROR_INTERNAL, std::string(function) + ": internal error", slot);
    } catch (...) {
    }
    return RP_ERROR_INTERNAL;
  }
}

template <class Body>
inline rp_result guarded(const char* function, Body&& body) noexcept {
  return guarded(function, nullptr, std::forward<Body>(body));
}

inline void require(const void* pointer, const char* name) {
  if (!pointer) rp::fail(RP_ERROR_INVALID_ARGUMENT, std::string(name) + " is NULL");
}

// An array may be NULL only when it is empty, and its size in bytes must fit a size_t.
inline void require_array(const void* pointer, size_t count, size_t element_size, const char* name) {
  if (!pointer && count > 0)
    rp::fail(RP_ERROR_INVALID_ARGUMENT, std::string(name) + " is NULL but count is " + std::to_string(count));
  if (count > SIZE_MAX / element_size)
    rp::fail(RP_ERROR_INVALID_ARGUMENT, std::string(name) + ": count " + std::to_string(count) + " of " +
                                            std::to_string(element_size) +
                                            "-byte elements overflows the address space");
}

// An enum argument or field as the integer a C caller stored: C may hold any int there, which C++
// must not load as the enum.
template <class Enum>
long long c_enum_value(const Enum& value) {
  std::underlying_type_t<Enum> raw;
  std::memcpy(&raw, &value, sizeof raw);
  return static_cast<long long>(raw);
}

}  // namespace rp::api
