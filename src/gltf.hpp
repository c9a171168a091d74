// glTF 2.0 files through tinygltf: every mesh becomes a BLAS (built once), every node that uses
// it an instance of that BLAS placed by the node's world transform.
#pragma once

#include "blas.hpp"
#include "scene.hpp"

#include <raypick/raypick.h>

#include <string>

namespace rp {

struct GltfSource {
  const void* data = nullptr;  // the file's bytes, or nullptr to read `path`
  size_t size = 0;
  std::string path;      // for messages and, when data is nullptr, the file to read
  std::string base_dir;  // where external buffers are looked up
};

// Loads the file's default scene (scene 0 when none is named) and adds one instance per node with
// a mesh, with id base_id + node index. Atomic: on any error (rp::Error naming the file and what
// is wrong) nothing is added.
rp_gltf_info add_gltf(Scene& scene, const GltfSource& source, rp_id base_id);

}  // namespace rp
