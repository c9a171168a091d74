"""raypick: batches of mouse picks answered with Intel Embree, through libraypick's C ABI.

    import numpy as np, raypick
    with raypick.Context() as ctx, ctx.scene() as scene:
        scene.add_spheres(np.array([[0, 0, -5]]), np.array([1.0]), np.array([7]))
        scene.commit()
        camera = raypick.Camera.look_at((0, 0, 0), (0, 0, -1), (0, 1, 0), 60, 640, 480, 0.1, 100)
        hits = scene.pick(camera, np.array([[320, 240]], dtype=np.float32))
        hits["id"], hits["distance"]   # 7, 3.9 (measured from the near plane, as in C)

Arrays that C reads in place (clicks, mesh vertices and triangles) must have the exact dtype and
be C-contiguous; results are numpy arrays over the buffers C wrote (HIT_DTYPE is rp_hit).
"""
from ._native import HIT_DTYPE, INVALID_ID, RAY_DTYPE, lib as _lib
from .camera import DEPTH_ZERO_TO_ONE, Y_UP, Camera, Ray, pick_plane
from .errors import (
    Error,
    InternalError,
    InvalidArgumentError,
    InvalidOperationError,
    IoError,
    OutOfMemoryError,
    ParseError,
    UnsupportedError,
)
from .scene import (
    CULL_BACK_FACES,
    HIT_INVALID_INPUT,
    HIT_INSIDE,
    HIT_NEAR,
    PLANE_MISS,
    SELECT_ENCLOSED,
    SELECT_TOUCHING,
    SELECT_VISIBLE,
    Context,
    GltfInfo,
    Prototype,
    Scene,
)

__version__ = "0.8.0"

_linked = _lib.rp_version()
if _linked // 100 != 8:  # 0.8.x: the structs above are 0.8's (0.7's)
    raise ImportError(f"raypick {__version__} found libraypick {_linked // 10000}.{_linked // 100 % 100}.{_linked % 100}")
