# A parent project that takes raypick as a Meson subproject, as an engine does: tests/run
# configures it and checks that it gets the library alone, and everything when it asks.
project('raypick-parent', 'c', meson_version: '>=1.0', default_options: ['c_std=c99'])
raypick_dep = dependency('raypick', fallback: ['raypick', 'raypick_dep'])
executable('parent', 'parent.c', dependencies: raypick_dep)
