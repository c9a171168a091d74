# libFuzzer targets (meson -Dfuzz=true, with clang and -fsanitize=fuzzer-no-link in cpp_args, as
# tests/fuzz/run configures them). They link the library's static core directly.
fuzz_link = ['-fsanitize=fuzzer']
foreach target : ['gltf', 'api']
  executable(target + '_fuzzer', target + '_fuzzer.cpp',
    link_with: raypick_core,
    include_directories: inc,
    dependencies: raypick_deps,
    link_args: fuzz_link)
endforeach

# Writes the glTF fuzzer's seed files.
executable('gltf_seeds', 'seeds.cpp', '../compressed_gltf.cpp', '../test_files.cpp', '../../src/gltf/tinygltf.cpp',
  include_directories: [src_inc, inc],
  dependencies: [json_dep, glm_dep, meshopt_dep, draco_dep],
  cpp_args: ['-fno-sanitize=all'],
  override_options: ['warning_level=0'])
