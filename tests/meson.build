gtest_dep = dependency('gtest', main: true)
gmock_dep = dependency('gmock')

# The tests write glTF files with their own tinygltf (the library's is hidden inside it),
# uninstrumented like the library's.
tests_tinygltf = static_library('tests_tinygltf', '../src/tinygltf.cpp',
  dependencies: json_dep,
  cpp_args: ['-fno-sanitize=all'],
  override_options: ['warning_level=0'])

unit_tests = executable('raypick_tests',
  'hand_worked_test.cpp',
  'bad_input_test.cpp',
  'differential_test.cpp',
  'batch_test.cpp',
  'instances_test.cpp',
  'gltf_test.cpp',
  'isa_test.cpp',
  'stress_test.cpp',
  'memory_test.cpp',
  dependencies: [raypick_dep, gtest_dep, gmock_dep, glm_dep, json_dep, thread_dep],
  link_with: tests_tinygltf,
  include_directories: include_directories('../src'),
  # The real glTF files written by others stay in ../shared beside the project.
  cpp_args: ['-DRAYPICK_SHARED_DATA="' + (meson.project_source_root() / '..' / 'shared' / 'data') + '"'],
  override_options: ['warning_level=1'])
test('unit', unit_tests, timeout: 600)

test('symbols', find_program('check_symbols.sh'),
  args: [raypick_lib.full_path(), meson.project_source_root() / 'include' / 'raypick' / 'raypick.h'],
  depends: raypick_lib)
