// Reading a glTF file: its bytes (from disk or memory), the schema and extension checks, and
// tinygltf's parse into a Model, with every failure named after the file.
#pragma once

#include "core/error.hpp"
#include "core/memory_budget.hpp"
#include "gltf/loader.hpp"

#include "gltf/tinygltf_config.hpp"

#include <tiny_gltf.h>

#include <memory>
#include <string>

namespace rp {

// The file being loaded, for messages and memory: every failure is an rp::Error with the file's
// name in front, and what the load holds is charged to the context's budget.
class GltfFile {
 public:
  GltfFile(std::string name, std::shared_ptr<MemoryBudget> budget)
      : name_(std::move(name)), budget_(std::move(budget)) {}
  [[noreturn]] void fail(rp_result code, const std::string& what) const { rp::fail(code, name_ + ": " + what); }
  // Sets charge to bytes; out of memory names the file.
  void charge(MemoryCharge& charge, size_t bytes, const char* what) const;
  // Runs f, putting the file's name in front of any rp::Error it throws.
  template <class F>
  auto named(const F& f) const -> decltype(f()) {
    try {
      return f();
    } catch (const Error& error) {
      fail(error.code, error.message);
    }
  }

 private:
  std::string name_;
  std::shared_ptr<MemoryBudget> budget_;
};

// Reads and parses the source: I/O failures are RP_ERROR_IO, malformed files RP_ERROR_PARSE,
// required extensions raypick lacks RP_ERROR_UNSUPPORTED (before anything else). held is charged
// for what the model keeps (its buffers, and the file's bytes when read here, in bytes_read).
void load_model(const GltfSource& source, const GltfFile& file, tinygltf::Model& model,
                std::vector<unsigned char>& bytes_read, MemoryCharge& held);

}  // namespace rp
