# The benchmark links the installed-style shared library and uses only raypick.h; the naive
# baseline builds its own Embree scene.
# OpenSceneGraph's picking against raypick's adapter, when OSG's package is found.
bench_osg_dep = dependency('openscenegraph-osgUtil', required: false)
bench_osg_sources = bench_osg_dep.found() ? files('osg.cpp') : []
bench_osg_deps = bench_osg_dep.found() ? [bench_osg_dep, dependency('openscenegraph-osg')] : []
# And Irrlicht's collision manager against its adapter.
bench_irrlicht_dep = cpp.find_library('Irrlicht', required: false)
bench_irrlicht = bench_irrlicht_dep.found() and cpp.has_header('irrlicht/irrlicht.h')
if bench_irrlicht
  bench_osg_sources += files('irrlicht.cpp')
  bench_osg_deps += bench_irrlicht_dep
endif
# And Bullet's rayTest, when its package is found.
bench_bullet_dep = dependency('bullet', required: false)
if bench_bullet_dep.found()
  bench_osg_sources += files('bullet.cpp')
  bench_osg_deps += bench_bullet_dep
endif

raypick_bench = executable('raypick_bench',
  bench_osg_sources,
  'main.cpp',
  'alloc_counter.cpp',
  'commits.cpp',
  'engine.cpp',
  'naive.cpp',
  'picking.cpp',
  'queries.cpp',
  'report.cpp',
  'scenes.cpp',
  'shapes.cpp',
  'wires.cpp',
  'world_rays.cpp',
  'frames.cpp',
  'threejs.cpp',
  dependencies: [raypick_dep, embree_dep, glm_dep] + bench_osg_deps,
  include_directories: src_inc,
  # The compressors of the compressed-glTF load rows (bench/run installs both).
  cpp_args: ['-DRAYPICK_GLTFPACK="' + gltfpack_path + '"', '-DRAYPICK_GLTF_TRANSFORM="' + gltf_transform_path + '"',
             '-DRAYPICK_BENCH_DIR="' + meson.current_source_dir() + '"'] +
    (bench_osg_dep.found() ? ['-DRAYPICK_BENCH_OSG'] : []) + (bench_irrlicht ? ['-DRAYPICK_BENCH_IRRLICHT'] : []) +
    (bench_bullet_dep.found() ? ['-DRAYPICK_BENCH_BULLET'] : []))

test('bench-smoke', raypick_bench, args: ['--quick', '--out', meson.current_build_dir() / 'bench-quick'],
  suite: 'bench-smoke', timeout: 900, is_parallel: false)
