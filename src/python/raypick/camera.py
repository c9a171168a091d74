"""raypick.Camera: the engine's view and projection matrices and viewport, as rp_camera."""
import collections
import ctypes
import math

import numpy as np

from . import _native, arrays
from .errors import check

DEPTH_ZERO_TO_ONE = 1
Y_UP = 2

Ray = collections.namedtuple("Ray", "origin direction tmin tmax")


class Camera:
    """view and projection are 4x4 arrays indexed [row, column], so that view @ [x, y, z, 1] is the
    eye-space point (numpy's convention; a GLM matrix's memory is the transpose of this). viewport
    is (x, y, width, height) in pixels; flags are DEPTH_ZERO_TO_ONE and Y_UP as in raypick.h."""

    def __init__(self, view, projection, viewport, flags=0):
        self._struct = _native.CameraStruct()
        self._struct.view[:] = arrays.matrix4("view", view).tolist()
        self._struct.projection[:] = arrays.matrix4("projection", projection).tolist()
        self._struct.viewport[:] = arrays.vector("viewport", viewport, 4).astype(np.float32).tolist()
        if not isinstance(flags, (int, np.integer)) or isinstance(flags, bool):
            raise TypeError(f"flags must be an int, got {type(flags).__name__}")
        if not 0 <= int(flags) <= 0xFFFFFFFF:
            raise ValueError(f"flags must fit in 32 bits, got {flags}")
        self._struct.flags = int(flags)

    @classmethod
    def look_at(cls, eye, target, up, fov_y, width, height, near, far):
        """OpenGL conventions, as gluLookAt and gluPerspective (GLM's lookAt and perspective):
        fov_y in degrees, clip depth -1..1, pixel y downward from the top; far may be math.inf."""
        eye = arrays.vector("eye", eye, 3)
        target = arrays.vector("target", target, 3)
        up = arrays.vector("up", up, 3)
        forward = target - eye
        side = np.cross(forward, up)
        if not (np.linalg.norm(forward) > 0 and np.linalg.norm(side) > 0):
            raise ValueError("look_at needs eye != target and up not parallel to the view direction")
        forward /= np.linalg.norm(forward)
        side /= np.linalg.norm(side)
        true_up = np.cross(side, forward)
        view = np.identity(4)
        view[0, :3], view[1, :3], view[2, :3] = side, true_up, -forward
        view[:3, 3] = -view[:3, :3] @ eye
        if not (0 < fov_y < 180 and width > 0 and height > 0 and 0 < near < far):
            raise ValueError(
                f"look_at needs 0 < fov_y < 180, width and height > 0 and 0 < near < far; got fov_y={fov_y}, "
                f"{width}x{height}, near={near}, far={far}"
            )
        f = 1.0 / math.tan(math.radians(fov_y) / 2)
        projection = np.zeros((4, 4))
        projection[0, 0] = f / (width / height)
        projection[1, 1] = f
        projection[3, 2] = -1.0
        if math.isinf(far):
            projection[2, 2], projection[2, 3] = -1.0, -2.0 * near
        else:
            projection[2, 2] = -(far + near) / (far - near)
            projection[2, 3] = -2.0 * far * near / (far - near)
        return cls(view, projection, (0, 0, width, height))

    @property
    def view(self):
        return np.array(self._struct.view, dtype=np.float32).reshape(4, 4).T

    @property
    def projection(self):
        return np.array(self._struct.projection, dtype=np.float32).reshape(4, 4).T

    @property
    def viewport(self):
        return np.array(self._struct.viewport, dtype=np.float32)

    @property
    def flags(self):
        return self._struct.flags

    def ray(self, x, y):
        """The ray rp_pick traces for pixel (x, y): Ray(origin, direction, tmin, tmax)."""
        out = _native.RayStruct()
        check(_native.lib.rp_camera_ray(ctypes.byref(self._struct), float(x), float(y), ctypes.byref(out)))
        return Ray(np.array(out.origin, dtype=np.float32), np.array(out.direction, dtype=np.float32), out.tmin, out.tmax)

    def __repr__(self):
        return f"raypick.Camera(viewport={tuple(self._struct.viewport)}, flags={self._struct.flags})"


def pick_plane(camera, plane, xy):
    """Where each click's ray meets the plane a*x + b*y + c*z + d = 0: (points (N, 3), flags (N,)),
    NaN points for misses (flags PLANE_MISS or HIT_INVALID_INPUT)."""
    _check_camera(camera)
    plane = arrays.vector("plane", plane, 4).astype(np.float32)
    xy = arrays.exact("xy", xy, np.float32, (2,))
    points = np.empty((xy.shape[0], 3), dtype=np.float32)
    flags = np.empty(xy.shape[0], dtype=np.uint32)
    check(
        _native.lib.rp_pick_plane(
            ctypes.byref(camera._struct), plane.ctypes.data, xy.ctypes.data, xy.shape[0], points.ctypes.data, flags.ctypes.data
        )
    )
    return points, flags


def _check_camera(camera):
    if not isinstance(camera, Camera):
        raise TypeError(f"camera must be a raypick.Camera, got {type(camera).__name__}")
