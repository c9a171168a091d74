executable('raypick_bench',
  'main.cpp',
  'alloc_counter.cpp',
  'baselines.cpp',
  'report.cpp',
  'scenes.cpp',
  dependencies: [raypick_core_dep])
