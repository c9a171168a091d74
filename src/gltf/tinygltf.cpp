// tinygltf's implementation, compiled once into raypick, without any image code: images cannot
// change a pick, and not decoding them saves time and attack surface. A translation unit of its
// own so that sanitizer builds can leave this third-party code uninstrumented (instrumenting it
// takes minutes to compile); raypick's own checks of what it reads are instrumented in the rest of src/gltf/.
#include "gltf/tinygltf_config.hpp"

#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>
