py.install_sources(
  '__init__.py',
  '_native.py',
  'errors.py',
  'arrays.py',
  'camera.py',
  'scene.py',
  subdir: 'raypick')
