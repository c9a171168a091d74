gtest_dep = dependency('gtest', main: true)
gmock_dep = dependency('gmock')

# The tests write glTF files with their own tinygltf (the library's is hidden inside it),
# uninstrumented like the library's.
tests_tinygltf = static_library('tests_tinygltf', '../src/gltf/tinygltf.cpp',
  include_directories: src_inc,
  dependencies: json_dep,
  cpp_args: ['-fno-sanitize=all'],
  override_options: ['warning_level=0'])

# Writes tests/vectors/*.json from the double-precision reference (tests/vectors/README.md).
make_vectors = executable('make_vectors', 'vectors/make_vectors.cpp',
  dependencies: [raypick_dep, dependency('gtest', main: false), glm_dep, json_dep])

# Without meshoptimizer or Draco in the library, its refusals are tested instead of its decoding;
# the tests write their compressed files with both encoders either way.
tests_meshopt_dep = with_meshopt ? meshopt_dep : dependency('meshoptimizer', method: 'cmake',
  modules: ['meshoptimizer::meshoptimizer'])
tests_draco_dep = with_draco ? draco_dep : dependency('draco')
compressed_tests = files('compression_unavailable_test.cpp')
if with_meshopt and with_draco
  compressed_tests += files('compressed_gltf_test.cpp', 'compressed_tools_test.cpp')
endif
without_compression_args = (with_meshopt ? [] : ['-DRAYPICK_WITHOUT_MESHOPT']) + (with_draco ? [] : ['-DRAYPICK_WITHOUT_DRACO'])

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
  'counting_sort_test.cpp',
  'plane_pick_test.cpp',
  'queries_test.cpp',
  'select_test.cpp',
  'render_test.cpp',
  'compressed_gltf.cpp',
  'test_files.cpp',
  compressed_tests,
  'vectors_test.cpp',
  'threading_test.cpp',
  'deform_test.cpp',
  'gltf_prefab_test.cpp',
  'camera_info_test.cpp',
  'scene_info_test.cpp',
  'large_world_test.cpp',
  'swept_shapes_test.cpp',
  'gltf_colliders_test.cpp',
  'custom_shapes_test.cpp',
  'wires_test.cpp',
  'closest_points_test.cpp',
  'engine_meshes_test.cpp',
  'pixel_grid_test.cpp',
  'c_callers.c',
  dependencies: [raypick_dep, gtest_dep, gmock_dep, glm_dep, json_dep, thread_dep, tests_meshopt_dep, tests_draco_dep],
  link_with: tests_tinygltf,
  include_directories: src_inc,
  # The real glTF files written by others stay in ../shared beside the project.
  cpp_args: ['-DRAYPICK_SHARED_DATA="' + (meson.project_source_root() / '..' / 'shared' / 'data') + '"',
             '-DRAYPICK_RENDER="' + raypick_render.full_path() + '"',
             # The compressors the compressed-glTF tests run (see the top-level meson.build).
             '-DRAYPICK_GLTFPACK="' + gltfpack_path + '"',
             '-DRAYPICK_GLTF_TRANSFORM="' + gltf_transform_path + '"',
             '-DRAYPICK_VECTORS_DIR="' + (meson.current_source_dir() / 'vectors') + '"',
             '-DRAYPICK_MAKE_VECTORS="' + make_vectors.full_path() + '"'] + portable_args + without_compression_args)

# `meson test` runs the suites tests/run runs: unit (the GoogleTest suite, and the cross-ISA
# comparison, which forces each Embree path itself), c99, symbols and bench-smoke. tests/run adds
# a run of `unit` per ISA, the valgrind setup, and the sanitizer and fuzz builds.
test('unit', unit_tests, args: ['--gtest_filter=-CrossIsa.*'], suite: 'unit', timeout: 3600, is_parallel: false,
  depends: [raypick_render, make_vectors])
test('cross-isa', unit_tests, args: ['--gtest_filter=CrossIsa.*'], suite: 'unit', timeout: 3600,
  is_parallel: false)

# Which threads each threading mode starts: a process of its own (TBB's workers stay once started).
threads_tests = executable('threads_tests', 'threads_started_test.cpp',
  dependencies: [raypick_dep, gtest_dep, glm_dep, thread_dep])
test('threads', threads_tests, suite: 'threads', timeout: 600, is_parallel: false)

# The engine adapters (src/adapters), each built and tested against its engine's own picking when
# the engine's development package is found (tests/run installs them).
osg_dep = dependency('openscenegraph-osgUtil', required: false)
if osg_dep.found()
  osg_adapter_tests = executable('osg_adapter_tests', 'adapters/osg_adapter_test.cpp',
    dependencies: [raypick_dep, gtest_dep, osg_dep, dependency('openscenegraph-osg')],
    include_directories: src_inc)
  test('osg-adapter', osg_adapter_tests, suite: 'adapters', timeout: 1800, is_parallel: false)
endif
irrlicht_dep = cpp.find_library('Irrlicht', required: false)
if irrlicht_dep.found() and cpp.has_header('irrlicht/irrlicht.h')
  irrlicht_adapter_tests = executable('irrlicht_adapter_tests', 'adapters/irrlicht_adapter_test.cpp',
    dependencies: [raypick_dep, gtest_dep, irrlicht_dep],
    include_directories: src_inc)
  test('irrlicht-adapter', irrlicht_adapter_tests, suite: 'adapters', timeout: 1800, is_parallel: false)
endif

# A C99 program using only the header, strictly compiled.
c99_consumer = executable('c99_consumer', 'c99_consumer.c',
  dependencies: raypick_dep,
  c_args: ['-pedantic', '-Werror'],
  override_options: ['c_std=c99'])
test('c99', c99_consumer, suite: 'c99', timeout: 600)

test('symbols', find_program('check_symbols.sh'),
  args: [raypick_lib.full_path(), meson.project_source_root() / 'include' / 'raypick' / 'raypick.h',
         files('exported_symbols.txt')],
  depends: raypick_lib, suite: 'symbols')

# meson test --setup valgrind c99: memcheck, no error and no leak. Embree is held to AVX2, which
# valgrind emulates (it has no AVX-512).
add_test_setup('valgrind',
  exe_wrapper: ['valgrind', '--error-exitcode=1', '--suppressions=' + (meson.current_source_dir() / 'valgrind.supp'),
                '--leak-check=full', '--show-leak-kinds=definite,indirect,possible',
                '--errors-for-leak-kinds=definite,indirect,possible'],
  env: ['RAYPICK_EMBREE_CONFIG=max_isa=avx2'],
  timeout_multiplier: 20)
