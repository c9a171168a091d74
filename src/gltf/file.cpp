#include "gltf/file.hpp"

#include "gltf/compression.hpp"
#include "gltf/schema.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <limits>

#include <sys/stat.h>

namespace rp {

void GltfFile::charge(MemoryCharge& charge, size_t bytes, const char* what) const {
  named([&] {
    if (charge.active())
      charge.set(bytes, what);
    else
      charge = MemoryCharge(budget_, bytes, what);
  });
}

namespace {

// What the file system callbacks saw: when a load fails after a file was missing or unreadable,
// that is an I/O error, not a parse error, whatever tinygltf makes of it.
struct FileLog {
  std::string unreadable;
};

bool regular_file(const std::string& path) {
  struct stat info;
  return ::stat(path.c_str(), &info) == 0 && S_ISREG(info.st_mode);
}

bool file_exists(const std::string& path, void* user) {
  if (regular_file(path) && std::ifstream(path, std::ios::binary).good()) return true;
  auto* log = static_cast<FileLog*>(user);
  if (log->unreadable.empty()) log->unreadable = path;
  return false;
}
std::string expand_path(const std::string& path, void*) { return path; }
bool read_whole_file(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  std::ifstream in;
  if (regular_file(path)) in.open(path, std::ios::binary);  // a directory opens, then "reads" 2^63 bytes
  if (in) {
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    in.seekg(0, std::ios::beg);
    if (size >= 0) {
      out->resize(static_cast<size_t>(size));
      if (size == 0 || in.read(reinterpret_cast<char*>(out->data()), size)) return true;
    }
  }
  auto* log = static_cast<FileLog*>(user);
  if (log->unreadable.empty()) log->unreadable = path;
  if (err) *err += "cannot read " + path + "\n";
  return false;
}
bool write_whole_file(std::string*, const std::string&, const std::vector<unsigned char>&, void*) { return false; }
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

std::string directory_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

// Extensions that change nothing a pick can see, and the geometry extensions handled here.
bool extension_supported(const std::string& name) {
  if (name == "KHR_mesh_quantization" || name == "EXT_meshopt_compression" || name == "KHR_draco_mesh_compression" ||
      name == "KHR_lights_punctual" || name == "KHR_materials_variants" || name == "KHR_implicit_shapes" ||
      name == "KHR_physics_rigid_bodies" || name == "OMI_physics_shape" || name == "OMI_physics_body")
    return true;
  return name.rfind("KHR_materials_", 0) == 0 || name.rfind("KHR_texture_", 0) == 0;
}

// tinygltf 2.7 lets a .glb's BIN chunk claim up to 8 bytes more than the file holds (it forgets
// the chunk's own header) and then copies them; refuse that before it reads.
void check_bin_chunk(const unsigned char* bytes, size_t size, const GltfFile& file) {
  if (size < 20) return;  // tinygltf refuses it
  uint32_t declared_length, json_length, bin_length;
  std::memcpy(&declared_length, bytes + 8, 4);
  std::memcpy(&json_length, bytes + 12, 4);
  const uint64_t end = std::min<uint64_t>(declared_length, size);
  const uint64_t bin_header = 20ull + json_length;
  if (bin_header + 8 > end) return;  // no BIN chunk, or tinygltf refuses its header
  std::memcpy(&bin_length, bytes + bin_header, 4);
  if (bin_header + 8 + bin_length > end)
    file.fail(RP_ERROR_PARSE, "the .glb's BIN chunk claims " + std::to_string(bin_length) + " bytes, but only " +
                                  std::to_string(end - bin_header - 8) + " follow its header");
}

}  // namespace

void load_model(const GltfSource& source, const GltfFile& file, tinygltf::Model& model,
                std::vector<unsigned char>& bytes_read, MemoryCharge& held) {
  const unsigned char* bytes = static_cast<const unsigned char*>(source.data);
  size_t size = source.size;
  if (!bytes) {
    FileLog ignored;
    if (!read_whole_file(&bytes_read, nullptr, source.path, &ignored))
      file.fail(RP_ERROR_IO, "cannot open or read the file");
    bytes = bytes_read.data();
    size = bytes_read.size();
  }
  if (size > std::numeric_limits<unsigned int>::max())
    file.fail(RP_ERROR_PARSE, "the file is larger than tinygltf can read (4 GiB)");
  const bool binary = size >= 4 && std::memcmp(bytes, "glTF", 4) == 0;
  nlohmann::json root = file.named([&] { return check_gltf_json(bytes, size, binary, extension_supported); });
  std::vector<unsigned char> rewritten;
  // The document moves in and is freed there, before tinygltf parses the file again.
  if (file.named([&] { return prepared_for_tinygltf(std::move(root), bytes, size, binary, rewritten); })) {
    bytes = rewritten.data();
    size = rewritten.size();
  }

  if (binary) check_bin_chunk(bytes, size, file);

  FileLog log;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(skip_image, nullptr);
  // The compression extensions are read from their JSON text: tinygltf's values hold 32-bit ints.
  loader.SetStoreOriginalJSONForExtrasAndExtensions(true);
  loader.SetFsCallbacks(tinygltf::FsCallbacks{file_exists, expand_path, read_whole_file, write_whole_file, &log});
  std::string err, warn;
  const std::string base_dir =
      source.base_dir.empty() ? (source.path.empty() ? "." : directory_of(source.path)) : source.base_dir;
  bool loaded = false;
  try {
    loaded = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, bytes, static_cast<unsigned int>(size), base_dir)
                    : loader.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(bytes),
                                                 static_cast<unsigned int>(size), base_dir);
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& error) {  // tinygltf's own conversions (std::out_of_range...)
    file.fail(RP_ERROR_PARSE, std::string("tinygltf could not read it: ") + error.what());
  }
  if (!loaded && !log.unreadable.empty()) file.fail(RP_ERROR_IO, "cannot read " + log.unreadable);
  if (!loaded) {
    while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
    file.fail(RP_ERROR_PARSE, err.empty() ? std::string("tinygltf could not parse it") : err);
  }
  size_t bytes_held = bytes_read.size();
  for (const tinygltf::Buffer& buffer : model.buffers) bytes_held += buffer.data.size();
  file.charge(held, bytes_held, "the glTF file's buffers");
}

}  // namespace rp
