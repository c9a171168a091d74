// Files and programs the tests write and run: data URIs, a temporary directory, whole files read
// and written, and a command's exit status and output. No GoogleTest here: the fuzzer's seed
// writer uses it too.
#pragma once

#include <filesystem>
#include <string>

namespace rptest {

// "data:application/octet-stream;base64,...", as a glTF buffer's uri.
std::string data_uri(const void* bytes, size_t size);
inline std::string data_uri(const std::string& bytes) { return data_uri(bytes.data(), bytes.size()); }

std::string read_file(const std::filesystem::path& path);
void write_file(const std::filesystem::path& path, const std::string& bytes);

// A fresh directory under the system's temporary one, removed on destruction.
class TempDir {
 public:
  explicit TempDir(const std::string& name);
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// Runs a command line, stderr with stdout; the exit status (-1 when it did not exit), with its
// output in `output`.
int run_command(const std::string& command, std::string& output);

}  // namespace rptest
