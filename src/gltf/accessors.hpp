// Reading glTF accessors, bounds-checked before anything is allocated: positions as doubles
// (normalised integers of KHR_mesh_quantization mapped as glTF says), indices as integers.
// Sparse accessors and byteStride are honoured.
#pragma once

#include "gltf/file.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace rp {

// Every element of VEC3 accessor `index`, xyz interleaved. role names it in messages
// ("mesh 0 primitive 1 POSITION"); charge is set to what the values hold.
std::vector<double> read_positions(const tinygltf::Model& model, const GltfFile& file, int index,
                                   const std::string& role, MemoryCharge& charge);

// Every element of SCALAR accessor `index`, which must have an unsigned integer componentType.
std::vector<uint32_t> read_indices(const tinygltf::Model& model, const GltfFile& file, int index,
                                   const std::string& role, MemoryCharge& charge);

}  // namespace rp
