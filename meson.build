project('raypick', 'cpp', 'c',
  version: '0.8.0',
  license: 'MIT',
  meson_version: '>=1.0',
  default_options: [
    'cpp_std=c++17',
    'c_std=c99',
    'warning_level=3',
    'buildtype=release',
    'b_ndebug=if-release',
  ])

# Bumped as raypick.h's ABI rules say (1: rp_query grew in 0.2; 2: rp_context_desc, rp_gltf_desc and
# rp_gltf_info grew in 0.3; 3: rp_query, rp_gltf_desc and rp_gltf_node grew in 0.4; 4: rp_query and
# rp_scene_info grew in 0.6; 5: rp_mesh grew in 0.7).
soversion = '5'

embree_dep = dependency('embree', version: '>=3.13', method: 'cmake', modules: ['embree'])
tbb_dep = dependency('tbb')
glm_dep = dependency('glm')
cpp = meson.get_compiler('cpp')
thread_dep = dependency('threads')
# tinygltf is compiled into raypick (header-only, without its image code); it reads JSON with
# nlohmann-json. Both come from Debian's packages. -Dgltf=disabled leaves them out, and with them
# the compressed-geometry decoders.
with_gltf = not get_option('gltf').disabled()
json_dep = dependency('nlohmann_json', required: get_option('gltf'))
if with_gltf and not cpp.has_header('tiny_gltf.h', dependencies: json_dep)
  error('tiny_gltf.h not found: install libtinygltf-dev, or configure with -Dgltf=disabled')
endif
# Compressed glTF geometry: EXT_meshopt_compression and KHR_draco_mesh_compression.
with_meshopt = with_gltf and not get_option('meshopt').disabled()
with_draco = with_gltf and not get_option('draco').disabled()
meshopt_dep = with_meshopt ? dependency('meshoptimizer', method: 'cmake', modules: ['meshoptimizer::meshoptimizer']) : []
draco_dep = with_draco ? dependency('draco') : []

inc = include_directories('include')
# The library's own includes name the part first: "core/error.hpp" (src/README.md).
src_inc = include_directories('src')

raypick_sources = files(
  'src/api/objects.cpp',
  'src/api/queries.cpp',
  'src/core/context.cpp',
  'src/core/error.cpp',
  'src/core/memory_budget.cpp',
  'src/core/stats.cpp',
  'src/query/batch.cpp',
  'src/query/camera.cpp',
  'src/query/closest_points.cpp',
  'src/query/filters.cpp',
  'src/query/frustum.cpp',
  'src/query/near_pick.cpp',
  'src/query/options.cpp',
  'src/query/packet_trace.cpp',
  'src/query/pixel_grid.cpp',
  'src/query/plane_pick.cpp',
  'src/query/wire_pick.cpp',
  'src/query/ray_sort.cpp',
  'src/query/select_rect.cpp',
  'src/query/visible_set.cpp',
  'src/scene/blas.cpp',
  'src/scene/commit.cpp',
  'src/scene/info.cpp',
  'src/scene/mesh.cpp',
  'src/scene/wires.cpp',
  'src/scene/nodes.cpp',
  'src/scene/object_bounds.cpp',
  'src/scene/prototype.cpp',
  'src/scene/registry.cpp',
  'src/scene/spatial_order.cpp',
  'src/scene/transform.cpp',
  'src/shapes/box.cpp',
  'src/shapes/capsule.cpp',
  'src/shapes/closest.cpp',
  'src/shapes/custom.cpp',
  'src/shapes/cylinder.cpp',
  'src/shapes/sphere.cpp',
  'src/shapes/tapered.cpp',
  'src/shapes/user_geometry.cpp',
)

gltf_sources = files(
  'src/gltf/accessors.cpp',
  'src/gltf/cache.cpp',
  'src/gltf/colliders.cpp',
  'src/gltf/compression.cpp',
  'src/gltf/file.cpp',
  'src/gltf/hull.cpp',
  'src/gltf/loader.cpp',
  'src/gltf/nodes.cpp',
  'src/gltf/schema.cpp',
)
if with_gltf
  raypick_sources += gltf_sources
  raypick_sources += files(with_meshopt ? 'src/gltf/meshopt.cpp' : 'src/gltf/without_meshopt.cpp')
  raypick_sources += files(with_draco ? 'src/gltf/draco.cpp' : 'src/gltf/without_draco.cpp')
else
  raypick_sources += files('src/gltf/without_gltf.cpp')
endif

# tests, bench and tool ('auto': only when raypick is not someone's subproject). All three read
# glTF files, so a build without glTF has none of them.
wanted = {}
foreach extra : ['tests', 'bench', 'tool']
  asked = get_option(extra) == 'true'
  if asked and not with_gltf
    error('-D' + extra + '=true needs glTF: configure without -Dgltf=disabled, or with -D' + extra + '=false')
  endif
  wanted += {extra: with_gltf and (asked or (get_option(extra) == 'auto' and not meson.is_subproject()))}
endforeach
# The tests run raypick-render, built for them even when it is not installed.
build_tool = wanted['tool'] or wanted['tests']

raypick_deps = [embree_dep, tbb_dep, glm_dep, json_dep, thread_dep, meshopt_dep, draco_dep]

# tinygltf's implementation, uninstrumented even in sanitizer builds (see src/gltf/tinygltf.cpp).
tinygltf_impl = []
if with_gltf
  tinygltf_impl = static_library('raypick_tinygltf', 'src/gltf/tinygltf.cpp',
    include_directories: src_inc,
    dependencies: json_dep,
    cpp_args: ['-fno-sanitize=all'],
    gnu_symbol_visibility: 'hidden',
    override_options: ['warning_level=0'],
    pic: true,
    install: false)
endif

# -Dportable=true: none of src/core/compiler.hpp's compiler-specific code (the tests read it too).
portable_args = get_option('portable') ? ['-DRAYPICK_PORTABLE'] : []

# Everything but the export rules: the shared library links it whole, and the fuzzers link it
# statically to be instrumented with it.
raypick_core = static_library('raypick_core', raypick_sources,
  include_directories: [inc, src_inc],
  dependencies: raypick_deps,
  link_whole: tinygltf_impl,
  # No fused multiply-adds: every code path and every ISA clone rounds alike (bit-identical hits).
  # errno and the floating-point exception flags are never read, so sqrt may vectorise and a
  # conditional conversion may be if-converted (else GCC leaves the camera's lane loop scalar).
  cpp_args: cpp.get_supported_arguments(['-ffp-contract=off', '-fno-math-errno', '-fno-trapping-math']) +
    (get_option('target_clones') ? [] : ['-DRAYPICK_NO_TARGET_CLONES']) +
    portable_args +
    (get_option('static') ? ['-DRAYPICK_STATIC'] : []),
  gnu_symbol_visibility: 'hidden',
  pic: true,
  install: false)

symbol_map = meson.current_source_dir() / 'src' / 'api' / 'raypick.map'
raypick_lib_kwargs = {
  'link_whole': raypick_core,
  'dependencies': raypick_deps,
  'link_args': ['-Wl,--version-script=' + symbol_map],
  'link_depends': symbol_map,
  'install': true,
}
if get_option('python')
  # pip install . (meson-python, pyproject.toml): the library goes inside the Python package,
  # unversioned (a wheel holds no symlinks), where src/python/raypick loads it with ctypes.
  py = import('python').find_installation(pure: false)
  raypick_lib = shared_library('raypick', kwargs: raypick_lib_kwargs, install_dir: py.get_install_dir() / 'raypick')
  subdir('src/python/raypick')
  raypick_dep = declare_dependency(link_with: raypick_lib, include_directories: inc)
elif get_option('static')
  # libraypick.a for engines that link statically: RAYPICK_STATIC keeps its symbols hidden, so that
  # a plugin linking it does not export raypick's functions to the rest of the process.
  raypick_lib = static_library('raypick', objects: raypick_core.extract_all_objects(recursive: true),
    dependencies: raypick_deps, install: true)
  install_headers('include/raypick/raypick.h', subdir: 'raypick')
  pkg = import('pkgconfig')
  pkg.generate(raypick_lib,
    name: 'raypick',
    description: 'Batches of screen-space mouse picks answered with Intel Embree (static library)',
    extra_cflags: ['-DRAYPICK_STATIC'],
    libraries_private: ['-lstdc++', '-lm'],
    subdirs: [])
  raypick_dep = declare_dependency(link_with: raypick_lib, include_directories: inc,
    compile_args: ['-DRAYPICK_STATIC'])
  if build_tool
    raypick_render = executable('raypick-render', 'src/render/raypick_render.cpp',
      dependencies: [raypick_dep, glm_dep, json_dep],
      include_directories: src_inc,
      link_with: tinygltf_impl)
  endif
else
  raypick_lib = shared_library('raypick', kwargs: raypick_lib_kwargs, version: meson.project_version(),
    soversion: soversion)

  install_headers('include/raypick/raypick.h', subdir: 'raypick')

  pkg = import('pkgconfig')
  pkg.generate(raypick_lib,
    name: 'raypick',
    description: 'Batches of screen-space mouse picks answered with Intel Embree',
    subdirs: [])

  # The CMake package (src/cmake): find_package(raypick 0.4 CONFIG) against the installed tree.
  cmake = import('cmake')
  cmake_conf = configuration_data()
  cmake_conf.set('RAYPICK_LIBDIR', get_option('libdir'))
  cmake_conf.set('RAYPICK_INCLUDEDIR', get_option('includedir'))
  cmake_conf.set('RAYPICK_LIBRARY', 'libraypick.so.' + soversion)
  cmake.configure_package_config_file(name: 'raypick',
    input: 'src/cmake/raypickConfig.cmake.in',
    configuration: cmake_conf)
  # raypick.h only ever adds calls (its ABI rules), so any later 0.x serves a program that asked
  # for an earlier one: find_package(raypick 0.2) finds 0.4.
  cmake.write_basic_package_version_file(name: 'raypick',
    version: meson.project_version(),
    compatibility: 'SameMajorVersion')

  raypick_dep = declare_dependency(link_with: raypick_lib, include_directories: inc)

  # An ID image of a glTF scene from rp_pick at every pixel centre (src/render). Installed programs
  # find the library in the prefix they were installed to, wherever that is.
  if build_tool
    raypick_render = executable('raypick-render', 'src/render/raypick_render.cpp',
      dependencies: [raypick_dep, glm_dep, json_dep],
      include_directories: src_inc,
      link_with: tinygltf_impl,
      install_rpath: get_option('prefix') / get_option('libdir'),
      install: wanted['tool'])
  endif
endif
meson.override_dependency('raypick', raypick_dep)

# The compressors that the compressed-glTF tests and benchmark rows run: gltfpack from Debian, and
# glTF-Transform's CLI from npm, which tests/run and bench/run install under build/node.
gltfpack = find_program('gltfpack', required: false)
gltfpack_path = gltfpack.found() ? gltfpack.full_path() : 'gltfpack-not-found'
gltf_transform_path = meson.project_source_root() / 'build' / 'node' / 'node_modules' / '.bin' / 'gltf-transform'

if wanted['tests']
  subdir('tests')
endif
if wanted['bench']
  subdir('bench')
endif
if get_option('fuzz')
  subdir('tests/fuzz')
endif
