#include "core/memory_budget.hpp"

#include "core/error.hpp"

#include <string>
#include <utility>

namespace rp {

bool MemoryBudget::try_take(size_t bytes) {
  size_t used = used_.load(std::memory_order_relaxed);
  do {
    if (limit_ && (bytes > limit_ || used > limit_ - bytes)) return false;
  } while (!used_.compare_exchange_weak(used, used + bytes, std::memory_order_relaxed));
  return true;
}

bool MemoryBudget::try_take_embree(size_t bytes) {
  if (unrefusable_.load() == 0) return try_take(bytes);
  take_anyway(bytes);
  return true;
}

void MemoryBudget::give_back(size_t bytes) {
  size_t used = used_.load(std::memory_order_relaxed);
  while (!used_.compare_exchange_weak(used, used > bytes ? used - bytes : 0, std::memory_order_relaxed)) {
  }
}

void MemoryBudget::take(size_t bytes, const char* what) {
  if (try_take(bytes)) return;
  fail(RP_ERROR_OUT_OF_MEMORY, std::string("out of memory: ") + what + " needs " + std::to_string(bytes) +
                                   " bytes, and the context holds " + std::to_string(used()) + " of its limit of " +
                                   std::to_string(limit_) + " (rp_context_desc.memory_limit)");
}

MemoryCharge::MemoryCharge(std::shared_ptr<MemoryBudget> budget, size_t bytes, const char* what)
    : budget_(std::move(budget)) {
  if (budget_) budget_->take(bytes, what);
  bytes_ = budget_ ? bytes : 0;
}

MemoryCharge::MemoryCharge(MemoryCharge&& other) noexcept
    : budget_(std::move(other.budget_)), bytes_(std::exchange(other.bytes_, 0)) {}

MemoryCharge& MemoryCharge::operator=(MemoryCharge&& other) noexcept {
  if (this != &other) {
    if (budget_) budget_->give_back(bytes_);
    budget_ = std::move(other.budget_);
    bytes_ = std::exchange(other.bytes_, 0);
  }
  return *this;
}

MemoryCharge::~MemoryCharge() {
  if (budget_) budget_->give_back(bytes_);
}

void MemoryCharge::set(size_t bytes, const char* what) {
  if (!budget_) return;
  if (bytes > bytes_) {
    budget_->take(bytes - bytes_, what);
  } else {
    budget_->give_back(bytes_ - bytes);
  }
  bytes_ = bytes;
}

}  // namespace rp
