"""raypick.Context, Scene and Prototype: handles over libraypick's, closed explicitly or by `with`."""
import collections
import ctypes
import math
import os

import numpy as np

from . import _native, arrays
from .camera import Camera, _check_camera
from .errors import check

CULL_BACK_FACES = 1
HIT_INVALID_INPUT = 1
HIT_NEAR = 2
PLANE_MISS = 4
HIT_INSIDE = 8
GLTF_SKIP_POINTS_LINES = 4
SELECT_TOUCHING, SELECT_ENCLOSED, SELECT_VISIBLE = 0, 1, 2
MAX_THREAD_COUNT = 1024  # RP_MAX_THREAD_COUNT
_select_modes = {"touching": SELECT_TOUCHING, "enclosed": SELECT_ENCLOSED, "visible": SELECT_VISIBLE}

GltfInfo = collections.namedtuple(
    "GltfInfo",
    "instance_count mesh_count triangle_count skipped_primitives node_count shared_mesh_count point_count segment_count",
)


class _Handle:
    """A libraypick handle destroyed once, by close(), `with` or garbage collection."""

    _destroy = None

    def __init__(self, handle):
        self._handle = handle

    @property
    def handle(self):
        if not self._handle:
            raise ValueError(f"this raypick.{type(self).__name__} is closed")
        return self._handle

    def close(self):
        handle, self._handle = self._handle, None
        if handle:
            type(self)._destroy(handle)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        if getattr(self, "_handle", None):
            self.close()


class Context(_Handle):
    """The Embree device and worker threads (threads=0: every hardware thread). embree_config is
    appended to Embree's device config, e.g. "isa=avx2"."""

    _destroy = staticmethod(_native.lib.rp_context_destroy)

    def __init__(self, threads=0, embree_config=None, memory_limit=0):
        threads = _integer("threads", threads, 0, MAX_THREAD_COUNT, f"be in 0..{MAX_THREAD_COUNT} (0: all threads)")
        config = embree_config.encode() if embree_config else None
        desc = _native.ContextDesc(threads, config, _size("memory_limit", memory_limit))
        handle = ctypes.c_void_p()
        check(_native.lib.rp_context_create(ctypes.byref(desc), ctypes.byref(handle)))
        super().__init__(handle.value)

    def scene(self):
        return Scene(self)

    def prototype(self):
        return Prototype(self)

    @property
    def info(self):
        """(thread_count, isa, memory_limit) the context runs with."""
        out = _native.ContextInfo()
        check(_native.lib.rp_context_get_info(self.handle, ctypes.byref(out)))
        return {"thread_count": out.thread_count, "isa": out.isa.decode(), "memory_limit": out.memory_limit}

    @property
    def memory_usage(self):
        out = ctypes.c_size_t()
        check(_native.lib.rp_context_memory_usage(self.handle, ctypes.byref(out)))
        return out.value


def _spheres(centers, radii, ids):
    centers = arrays.values("centers", centers, np.float32, (3,))
    packed = np.empty(centers.shape[0], dtype=_native.SPHERE_DTYPE)
    packed["center"] = centers
    packed["radius"] = arrays.values("radii", radii, np.float32, (), len(packed))
    packed["id"] = arrays.ids("ids", ids, len(packed))
    return packed


def _aabbs(mins, maxs, ids):
    mins = arrays.values("mins", mins, np.float32, (3,))
    packed = np.empty(mins.shape[0], dtype=_native.AABB_DTYPE)
    packed["min"] = mins
    packed["max"] = arrays.values("maxs", maxs, np.float32, (3,), len(packed))
    packed["id"] = arrays.ids("ids", ids, len(packed))
    return packed


def _obbs(centers, half_extents, rotations, ids):
    centers = arrays.values("centers", centers, np.float32, (3,))
    packed = np.empty(centers.shape[0], dtype=_native.OBB_DTYPE)
    packed["center"] = centers
    packed["half_extents"] = arrays.values("half_extents", half_extents, np.float32, (3,), len(packed))
    packed["rotation"] = arrays.values("rotations", rotations, np.float32, (4,), len(packed))
    packed["id"] = arrays.ids("ids", ids, len(packed))
    return packed


def _swept(a, b, radii, ids):
    a = arrays.values("a", a, np.float32, (3,))
    packed = np.empty(a.shape[0], dtype=_native.SWEPT_DTYPE)
    packed["a"] = a
    packed["b"] = arrays.values("b", b, np.float32, (3,), len(packed))
    packed["radius"] = arrays.values("radii", radii, np.float32, (), len(packed))
    packed["id"] = arrays.ids("ids", ids, len(packed))
    return packed


def _tapered(a, b, radii_a, radii_b, ids):
    a = arrays.values("a", a, np.float32, (3,))
    packed = np.empty(a.shape[0], dtype=_native.TAPERED_DTYPE)
    packed["a"] = a
    packed["b"] = arrays.values("b", b, np.float32, (3,), len(packed))
    packed["radius_a"] = arrays.values("radii_a", radii_a, np.float32, (), len(packed))
    packed["radius_b"] = arrays.values("radii_b", radii_b, np.float32, (), len(packed))
    packed["id"] = arrays.ids("ids", ids, len(packed))
    return packed


class _Geometry(_Handle):
    """Adds shared by scenes and prototypes; each add is atomic, as in C. Shapes are packed into
    the C structs (one copy); mesh arrays are read in place."""

    _create = _add_spheres = _add_aabbs = _add_obbs = _add_capsules = _add_cylinders = _add_mesh = None
    _add_tapered_capsules = _add_tapered_cylinders = _add_points = _add_lines = None

    def __init__(self, context):
        handle = ctypes.c_void_p()
        check(type(self)._create(context.handle, ctypes.byref(handle)))
        super().__init__(handle.value)
        self.context = context  # kept alive while this is

    def add_spheres(self, centers, radii, ids):
        packed = _spheres(centers, radii, ids)
        check(type(self)._add_spheres(self.handle, packed.ctypes.data, len(packed)))

    def add_aabbs(self, mins, maxs, ids):
        packed = _aabbs(mins, maxs, ids)
        check(type(self)._add_aabbs(self.handle, packed.ctypes.data, len(packed)))

    def add_obbs(self, centers, half_extents, rotations, ids):
        """rotations are quaternions (x, y, z, w), world from box."""
        packed = _obbs(centers, half_extents, rotations, ids)
        check(type(self)._add_obbs(self.handle, packed.ctypes.data, len(packed)))

    def add_capsules(self, a, b, radii, ids):
        """Segments a-b (N, 3) swept by spheres of radii (N,); a = b is a sphere."""
        packed = _swept(a, b, radii, ids)
        check(type(self)._add_capsules(self.handle, packed.ctypes.data, len(packed)))

    def add_cylinders(self, a, b, radii, ids):
        """Capped cylinders with axes a-b (N, 3), a != b, of radii (N,)."""
        packed = _swept(a, b, radii, ids)
        check(type(self)._add_cylinders(self.handle, packed.ctypes.data, len(packed)))

    def add_tapered_capsules(self, a, b, radii_a, radii_b, ids):
        """The hulls of the spheres (a, radii_a) and (b, radii_b)."""
        packed = _tapered(a, b, radii_a, radii_b, ids)
        check(type(self)._add_tapered_capsules(self.handle, packed.ctypes.data, len(packed)))

    def add_tapered_cylinders(self, a, b, radii_a, radii_b, ids):
        """Capped cone frustums: a disc of radii_a at a, one of radii_b at b (a != b)."""
        packed = _tapered(a, b, radii_a, radii_b, ids)
        check(type(self)._add_tapered_cylinders(self.handle, packed.ctypes.data, len(packed)))

    def add_mesh(self, vertices, triangles, id):
        """vertices (V, 3) float32 and triangles (T, 3) uint32 or uint16, both C-contiguous; copied."""
        vertices = arrays.exact("vertices", vertices, np.float32, (3,))
        narrow = isinstance(triangles, np.ndarray) and triangles.dtype == np.uint16
        triangles = arrays.exact("triangles", triangles, np.uint16 if narrow else np.uint32, (3,))
        wide, short = (None, triangles.ctypes.data) if narrow else (triangles.ctypes.data, None)
        mesh = _native.Mesh(vertices.ctypes.data, vertices.shape[0], 12, wide, triangles.shape[0], _id("id", id),
                            short, 0)
        check(type(self)._add_mesh(self.handle, ctypes.byref(mesh)))

    def add_points(self, positions, id, pixel_radius=0.0, world_radius=0.0):
        """A point cloud as one object: positions (N, 3) float32, C-contiguous, read in place; hit
        within world_radius + pixel_radius pixels (rp_points). part and primitive: the point's index."""
        check(type(self)._add_points(self.handle, ctypes.byref(_points(positions, id, pixel_radius, world_radius))))

    def add_lines(self, positions, id, pixel_radius=0.0, world_radius=0.0, indices=None, strip=False):
        """Polylines as one object: positions (V, 3) float32; indices (uint32, flat) or None for the
        vertices in order; strip: each entry joins the next, else they pair up (rp_lines)."""
        lines, _keep = _lines(positions, id, pixel_radius, world_radius, indices, strip)
        check(type(self)._add_lines(self.handle, ctypes.byref(lines)))


def _points(positions, id, pixel_radius, world_radius):
    positions = arrays.exact("positions", positions, np.float32, (3,))
    return _native.Points(positions.ctypes.data, positions.shape[0], 12, float(pixel_radius), float(world_radius),
                          _id("id", id))


def _lines(positions, id, pixel_radius, world_radius, indices, strip):
    positions = arrays.exact("positions", positions, np.float32, (3,))
    keep = None
    if indices is not None:
        keep = np.ascontiguousarray(np.asarray(indices).reshape(-1))
        if keep.dtype != np.uint32:
            raise TypeError(f"indices must be uint32, got {keep.dtype}")
    lines = _native.Lines(positions.ctypes.data, positions.shape[0], 12, None if keep is None else keep.ctypes.data,
                          0 if keep is None else keep.shape[0], 1 if strip else 0, float(pixel_radius),
                          float(world_radius), _id("id", id))
    return lines, keep


class Prototype(_Geometry):
    """Geometry defined once and placed many times with Scene.add_instance."""

    _create = staticmethod(_native.lib.rp_prototype_create)
    _destroy = staticmethod(_native.lib.rp_prototype_destroy)
    _add_spheres = staticmethod(_native.lib.rp_prototype_add_spheres)
    _add_aabbs = staticmethod(_native.lib.rp_prototype_add_aabbs)
    _add_obbs = staticmethod(_native.lib.rp_prototype_add_obbs)
    _add_capsules = staticmethod(_native.lib.rp_prototype_add_capsules)
    _add_cylinders = staticmethod(_native.lib.rp_prototype_add_cylinders)
    _add_tapered_capsules = staticmethod(_native.lib.rp_prototype_add_tapered_capsules)
    _add_tapered_cylinders = staticmethod(_native.lib.rp_prototype_add_tapered_cylinders)
    _add_mesh = staticmethod(_native.lib.rp_prototype_add_mesh)
    _add_points = staticmethod(_native.lib.rp_prototype_add_points)
    _add_lines = staticmethod(_native.lib.rp_prototype_add_lines)

    def commit(self):
        check(_native.lib.rp_prototype_commit(self.handle))


class Scene(_Geometry):
    """What is picked. Adds, moves and removals take effect at commit(); queries may run from
    several Python threads at once (ctypes releases the GIL during each call)."""

    _create = staticmethod(_native.lib.rp_scene_create)
    _destroy = staticmethod(_native.lib.rp_scene_destroy)
    _add_spheres = staticmethod(_native.lib.rp_scene_add_spheres)
    _add_aabbs = staticmethod(_native.lib.rp_scene_add_aabbs)
    _add_obbs = staticmethod(_native.lib.rp_scene_add_obbs)
    _add_capsules = staticmethod(_native.lib.rp_scene_add_capsules)
    _add_cylinders = staticmethod(_native.lib.rp_scene_add_cylinders)
    _add_tapered_capsules = staticmethod(_native.lib.rp_scene_add_tapered_capsules)
    _add_tapered_cylinders = staticmethod(_native.lib.rp_scene_add_tapered_cylinders)
    _add_mesh = staticmethod(_native.lib.rp_scene_add_mesh)
    _add_points = staticmethod(_native.lib.rp_scene_add_points)
    _add_lines = staticmethod(_native.lib.rp_scene_add_lines)

    def add_gltf(self, path, base_id=0, root_transform=None, children_follow=False, colliders=False,
                 points_and_lines=True, pixel_radius=0.0, world_radius=0.0):
        """Adds a .gltf or .glb file's default scene; node i gets id base_id + i, placed by
        root_transform (4x4, world from the file) when given: in double when it is a float64 numpy
        array (large worlds). Another load of the same file on this context shares its meshes (a
        prefab). children_follow: set_transform on a node moves its descendants. colliders: each
        node is hit as its physics collider (KHR_physics_rigid_bodies, OMI_physics_body) instead of
        its render mesh (RP_GLTF_COLLIDERS). Points and lines load with pixel_radius and world_radius
        (both 0: 3 pixels) unless points_and_lines is False (RP_GLTF_SKIP_POINTS_LINES)."""
        root = root_d = None
        if root_transform is not None:
            matrix, in_double = _placement(root_transform, "root_transform")
            root_d, root = (matrix, None) if in_double else (None, matrix)
        flags = (1 if children_follow else 0) | (2 if colliders else 0) | (0 if points_and_lines else 4)
        desc = _native.GltfDesc(
            _id("base_id", base_id),
            flags,
            None if root is None else root.ctypes.data,
            None,
            None,
            None if root_d is None else root_d.ctypes.data,
            float(pixel_radius),
            float(world_radius),
        )
        info = _native.GltfInfoStruct()
        check(_native.lib.rp_scene_add_gltf(self.handle, os.fsencode(path), ctypes.byref(desc), ctypes.byref(info)))
        return GltfInfo(
            info.instance_count,
            info.mesh_count,
            info.triangle_count,
            info.skipped_primitives,
            info.node_count,
            info.shared_mesh_count,
            info.point_count,
            info.segment_count,
        )

    def add_custom(self, ids, bounds, intersect, select=None):
        """Primitives of the caller's own kind, one per id, answered by Python callables:
        bounds(i) -> (lo, hi), three numbers each; intersect(i, origin, direction, tmin, tmax) ->
        None for a miss, or (t, outward_normal); select(i, planes, enclosed) -> bool, planes a
        (6, 4) array (a point p is inside where planes @ [p, 1] >= 0), or None to leave them out of
        marquees. They run on raypick's threads while a query runs, each holding the GIL (so they
        trace one at a time), and must not call raypick. An intersect that raises is a miss, counted
        in the context's stats as a custom failure; a bounds that raises fails the add, the error
        chained to it. The callables stay alive as long as the scene."""
        ids = arrays.ids("ids", ids)
        raised = []  # what a bounds callable raised, to raise again from the failed add

        def c_bounds(_user, index, lo, hi):
            try:
                low, high = bounds(index)
                for k in range(3):
                    lo[k], hi[k] = float(low[k]), float(high[k])
                return 1
            except Exception as error:  # noqa: BLE001 - nothing may unwind through the C frames
                raised.append(error)
                return 0

        def c_intersect(_user, index, origin, direction, tmin, tmax, t, normal):
            try:
                found = intersect(index, (origin[0], origin[1], origin[2]),
                                  (direction[0], direction[1], direction[2]), tmin, tmax)
                if found is None:
                    return 0
                t[0] = float(found[0])
                for k in range(3):
                    normal[k] = float(found[1][k])
            except Exception:  # noqa: BLE001 - a NaN answer: a miss that raypick counts as a failure
                t[0] = math.nan
            return 1

        def c_select(_user, index, planes, enclosed):
            try:
                return 1 if select(index, np.array([list(planes[f]) for f in range(6)]), bool(enclosed)) else 0
            except Exception:  # noqa: BLE001 - not selected
                return 0

        callbacks = (_native.CUSTOM_BOUNDS(c_bounds), _native.CUSTOM_INTERSECT(c_intersect),
                     _native.CUSTOM_SELECT(c_select) if select else _native.CUSTOM_SELECT(), ids)
        desc = _native.CustomDesc(len(ids), ids.ctypes.data, None, *callbacks[:3])
        try:
            check(_native.lib.rp_scene_add_custom(self.handle, ctypes.byref(desc)))
        except Exception as error:
            if raised:
                raise error from raised[0]
            raise
        self.__dict__.setdefault("_custom", []).append(callbacks)

    def update_custom(self, ids):
        """Asks these custom primitives' bounds callables again (their data moved)."""
        ids = arrays.ids("ids", ids)
        check(_native.lib.rp_scene_update_custom(self.handle, ids.ctypes.data, len(ids)))

    def update_mesh_vertices(self, id, vertices):
        """New (V, 3) float32 C-contiguous vertices for a mesh, its triangles kept; read in place."""
        vertices = arrays.exact("vertices", vertices, np.float32, (3,))
        check(
            _native.lib.rp_scene_update_mesh_vertices(
                self.handle, _id("id", id), vertices.ctypes.data, vertices.shape[0], 12
            )
        )

    def contains(self, id):
        """Whether an object has this id now, committed or not."""
        return bool(_native.lib.rp_scene_contains(self.handle, _id("id", id)))

    def bounds(self, id):
        """The object's world box as (min, max), two float32 arrays of 3 (+inf, -inf when empty)."""
        low = np.empty(3, np.float32)
        high = np.empty(3, np.float32)
        check(_native.lib.rp_scene_bounds(self.handle, _id("id", id), low.ctypes.data, high.ctypes.data))
        return low, high

    def bounds_d(self, id):
        """The object's box in world coordinates, whatever the origin, as two float64 arrays."""
        low = np.empty(3, np.float64)
        high = np.empty(3, np.float64)
        check(_native.lib.rp_scene_bounds_d(self.handle, _id("id", id), low.ctypes.data, high.ctypes.data))
        return low, high

    def set_origin(self, xyz):
        """From the next commit, cameras, rays and returned positions are relative to this world
        point (3 numbers, kept in double): the engine's camera-relative frame."""
        origin = np.ascontiguousarray(arrays.vector("origin", xyz, 3), dtype=np.float64)
        check(_native.lib.rp_scene_set_origin(self.handle, origin.ctypes.data))

    def add_instance(self, prototype, transform, id):
        """Places the prototype by transform (4x4, world from local); a float64 numpy array is kept
        in double (large worlds), anything else is taken as float32."""
        if not isinstance(prototype, Prototype):
            raise TypeError(f"prototype must be a raypick.Prototype, got {type(prototype).__name__}")
        matrix, in_double = _placement(transform)
        call = _native.lib.rp_scene_add_instance_d if in_double else _native.lib.rp_scene_add_instance
        check(call(self.handle, prototype.handle, matrix.ctypes.data, _id("id", id)))

    def commit(self):
        check(_native.lib.rp_scene_commit(self.handle))

    def set_transform(self, id, transform):
        """A new world-from-local transform; float64 numpy arrays take the double path."""
        matrix, in_double = _placement(transform)
        call = _native.lib.rp_scene_set_transform_d if in_double else _native.lib.rp_scene_set_transform
        check(call(self.handle, _id("id", id), matrix.ctypes.data))

    def update_spheres(self, centers, radii, ids):
        packed = _spheres(centers, radii, ids)
        check(_native.lib.rp_scene_update_spheres(self.handle, packed.ctypes.data, len(packed)))

    def update_aabbs(self, mins, maxs, ids):
        packed = _aabbs(mins, maxs, ids)
        check(_native.lib.rp_scene_update_aabbs(self.handle, packed.ctypes.data, len(packed)))

    def update_obbs(self, centers, half_extents, rotations, ids):
        packed = _obbs(centers, half_extents, rotations, ids)
        check(_native.lib.rp_scene_update_obbs(self.handle, packed.ctypes.data, len(packed)))

    def update_capsules(self, a, b, radii, ids):
        packed = _swept(a, b, radii, ids)
        check(_native.lib.rp_scene_update_capsules(self.handle, packed.ctypes.data, len(packed)))

    def update_cylinders(self, a, b, radii, ids):
        packed = _swept(a, b, radii, ids)
        check(_native.lib.rp_scene_update_cylinders(self.handle, packed.ctypes.data, len(packed)))

    def update_tapered_capsules(self, a, b, radii_a, radii_b, ids):
        packed = _tapered(a, b, radii_a, radii_b, ids)
        check(_native.lib.rp_scene_update_tapered_capsules(self.handle, packed.ctypes.data, len(packed)))

    def update_tapered_cylinders(self, a, b, radii_a, radii_b, ids):
        packed = _tapered(a, b, radii_a, radii_b, ids)
        check(_native.lib.rp_scene_update_tapered_cylinders(self.handle, packed.ctypes.data, len(packed)))

    def update_points(self, positions, id, pixel_radius=0.0, world_radius=0.0):
        """New points (count and radii included) for the points object id."""
        check(_native.lib.rp_scene_update_points(self.handle,
                                                 ctypes.byref(_points(positions, id, pixel_radius, world_radius))))

    def update_lines(self, positions, id, pixel_radius=0.0, world_radius=0.0, indices=None, strip=False):
        lines, _keep = _lines(positions, id, pixel_radius, world_radius, indices, strip)
        check(_native.lib.rp_scene_update_lines(self.handle, ctypes.byref(lines)))

    def set_enabled(self, id, enabled):
        check(_native.lib.rp_scene_set_enabled(self.handle, _id("id", id), 1 if enabled else 0))

    def set_mask(self, id, mask):
        check(_native.lib.rp_scene_set_mask(self.handle, _id("id", id), _uint32("mask", mask)))

    def remove(self, id):
        check(_native.lib.rp_scene_remove(self.handle, _id("id", id)))

    # ---- queries: each takes the rp_query fields as keywords ----

    def pick(self, camera, xy, max_distance=0.0, **query):
        """Nearest hit per click: xy (N, 2) float32 pixels; returns (N,) HIT_DTYPE."""
        _check_camera(camera)
        xy = arrays.exact("xy", xy, np.float32, (2,))
        hits = np.empty(xy.shape[0], dtype=_native.HIT_DTYPE)
        q, _ignore = _query(max_distance, **query)
        check(_native.lib.rp_pick(self.handle, ctypes.byref(camera._struct), xy.ctypes.data, xy.shape[0],
                                  hits.ctypes.data, ctypes.byref(q)))
        return hits

    def pick_ids(self, camera, xy, max_distance=0.0, **query):
        """rp_pick's ids only: (N,) uint64, INVALID_ID on a miss."""
        _check_camera(camera)
        xy = arrays.exact("xy", xy, np.float32, (2,))
        ids = np.empty(xy.shape[0], dtype=np.uint64)
        q, _ignore = _query(max_distance, **query)
        check(_native.lib.rp_pick_ids(self.handle, ctypes.byref(camera._struct), xy.ctypes.data, xy.shape[0],
                                      ids.ctypes.data, ctypes.byref(q)))
        return ids

    def pick_grid(self, camera, x, y, columns, rows, ids_only=False, max_distance=0.0, **query):
        """Every pixel centre (x + c + 0.5, y + r + 0.5) of columns x rows pixels, as pick answers
        them: (rows, columns) HIT_DTYPE, or uint64 ids with ids_only (rp_pick_grid, rp_pick_grid_ids)."""
        _check_camera(camera)
        x, y = (_integer(name, v, -(2**31), 2**31 - 1, "fit in int32") for name, v in (("x", x), ("y", y)))
        columns, rows = (_uint32(name, v) for name, v in (("columns", columns), ("rows", rows)))
        if columns * rows > 2**32:  # refused before the output is allocated
            raise ValueError(f"columns {columns} x rows {rows} is more than 2^32 pixels")
        out = np.empty((rows, columns), dtype=np.uint64 if ids_only else _native.HIT_DTYPE)
        q, _ignore = _query(max_distance, **query)
        call = _native.lib.rp_pick_grid_ids if ids_only else _native.lib.rp_pick_grid
        check(call(self.handle, ctypes.byref(camera._struct), x, y, columns, rows, out.ctypes.data if out.size else None,
                   ctypes.byref(q)))
        return out

    def pick_all(self, camera, xy, max_hits, max_distance=0.0, **query):
        """The max_hits nearest distinct objects per click: (N, max_hits) HIT_DTYPE, misses last."""
        _check_camera(camera)
        xy = arrays.exact("xy", xy, np.float32, (2,))
        max_hits = _count("max_hits", max_hits)
        hits = np.empty((xy.shape[0], max_hits), dtype=_native.HIT_DTYPE)
        q, _ignore = _query(max_distance, **query)
        check(_native.lib.rp_pick_all(self.handle, ctypes.byref(camera._struct), xy.ctypes.data, xy.shape[0],
                                      max_hits, hits.ctypes.data, ctypes.byref(q)))
        return hits

    def intersect(self, origins, directions=None, tmin=None, tmax=None, max_distance=0.0, **query):
        """Nearest hit per world ray: origins and directions (N, 3); tmin, tmax scalars or (N,)
        (0 and infinity by default). Or the rays alone as an (N,) RAY_DTYPE array (rp_ray), which C
        reads in place, without the copy that interleaves origins and directions."""
        rays = _rays(origins, directions, tmin, tmax)
        hits = np.empty(rays.shape[0], dtype=_native.HIT_DTYPE)
        q, _ignore = _query(max_distance, **query)
        check(_native.lib.rp_intersect(self.handle, rays.ctypes.data, rays.shape[0], hits.ctypes.data, ctypes.byref(q)))
        return hits

    def intersect_all(self, origins, directions, max_hits, tmin=None, tmax=None, max_distance=0.0, **query):
        """The max_hits nearest distinct objects per world ray, nearest first: (N, max_hits); the rays
        as intersect takes them (directions None for an (N,) RAY_DTYPE array)."""
        rays = _rays(origins, directions, tmin, tmax)
        max_hits = _count("max_hits", max_hits)
        hits = np.empty((rays.shape[0], max_hits), dtype=_native.HIT_DTYPE)
        q, _ignore = _query(max_distance, **query)
        check(_native.lib.rp_intersect_all(self.handle, rays.ctypes.data, rays.shape[0], max_hits, hits.ctypes.data,
                                           ctypes.byref(q)))
        return hits

    def closest_points(self, points, max_distance=math.inf, **query):
        """The nearest point of any object to each of points (N, 3) float32, within max_distance:
        (N,) HIT_DTYPE (rp_closest_points); HIT_INSIDE in flags for a point inside a solid."""
        points = arrays.exact("points", points, np.float32, (3,))
        hits = np.empty(points.shape[0], dtype=_native.HIT_DTYPE)
        q, _ignore = _query(0.0, **query)
        check(_native.lib.rp_closest_points(self.handle, points.ctypes.data, points.shape[0], float(max_distance),
                                            hits.ctypes.data, ctypes.byref(q)))
        return hits

    def select_rect(self, camera, rect, mode="touching", **query):
        """Ids (ascending, uint64) of the objects in the rectangle's frustum: rect (x0, y0, x1, y1);
        mode "touching", "enclosed" or "visible" (or SELECT_*)."""
        _check_camera(camera)
        rect = arrays.vector("rect", rect, 4).astype(np.float32)
        if isinstance(mode, str):
            if mode not in _select_modes:
                raise ValueError(f"mode must be one of {sorted(_select_modes)}, got {mode!r}")
            mode = _select_modes[mode]
        modes = "be SELECT_TOUCHING, SELECT_ENCLOSED or SELECT_VISIBLE"
        mode = _integer("mode", mode, SELECT_TOUCHING, SELECT_VISIBLE, modes)
        q, _ignore = _query(0.0, **query)
        count = ctypes.c_size_t()
        args = (self.handle, ctypes.byref(camera._struct), rect.ctypes.data, mode, ctypes.byref(q))
        check(_native.lib.rp_select_rect(*args, None, 0, ctypes.byref(count)))
        while True:
            ids = np.empty(count.value, dtype=np.uint64)
            capacity = count.value
            check(_native.lib.rp_select_rect(*args, ids.ctypes.data if capacity else None, capacity,
                                             ctypes.byref(count)))
            if count.value <= capacity:
                return ids[: count.value]


def _rays(origins, directions, tmin, tmax):
    if directions is None:
        if tmin is not None or tmax is not None:
            raise ValueError("tmin and tmax are the rays' own when the rays come as one RAY_DTYPE array")
        if not isinstance(origins, np.ndarray) or origins.dtype != _native.RAY_DTYPE:
            got = f"dtype {origins.dtype}" if isinstance(origins, np.ndarray) else type(origins).__name__
            raise TypeError(f"without directions, the rays must be an (N,) raypick.RAY_DTYPE array, got {got}")
        return arrays.exact("rays", origins, _native.RAY_DTYPE, ())
    tmin = 0.0 if tmin is None else tmin
    tmax = math.inf if tmax is None else tmax
    origins = arrays.values("origins", origins, np.float32, (3,))
    n = origins.shape[0]
    rays = np.empty(n, dtype=_native.RAY_DTYPE)
    rays["origin"] = origins
    rays["direction"] = arrays.values("directions", directions, np.float32, (3,), n)
    for name, value in (("tmin", tmin), ("tmax", tmax)):
        value = np.asarray(value)
        rays[name] = value if value.ndim == 0 else arrays.values(name, value, np.float32, (), n)
    return rays


def _placement(transform, name="transform"):
    """The C ABI's 16 column-major values of a 4x4 placement, and whether they are doubles: a float64
    numpy array takes the double path (large worlds), anything else float32."""
    if arrays.is_double(transform):
        return arrays.matrix4(name, transform, np.float64), True
    return arrays.matrix4(name, transform), False


def _query(max_distance, flags=0, mask=0, pick_radius=0.0, ignore=None, cull_back_faces=False, pixel_width=0.0,
           pixel_spread=0.0):
    """An rp_query and the ignore array it points into (kept alive by the caller)."""
    flags = _uint32("flags", flags) | (CULL_BACK_FACES if cull_back_faces else 0)
    keep = None
    q = _native.Query(float(max_distance), flags, _uint32("mask", mask), float(pick_radius), None, 0, None,
                      float(pixel_width), float(pixel_spread))
    if ignore is not None:
        keep = np.ascontiguousarray(arrays.ids("ignore", np.atleast_1d(np.asarray(ignore))))
        q.ignore, q.ignore_count = keep.ctypes.data, keep.shape[0]
    return q, keep


def _integer(name, value, low, high, what):
    """value as a Python int, checked before it crosses the C ABI, where ctypes would silently
    truncate it (2**32 + 1 threads would run one)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an int, got {type(value).__name__}")
    if not low <= int(value) <= high:
        raise ValueError(f"{name} must {what}, got {value}")
    return int(value)


def _id(name, value):
    return _integer(name, value, 0, _native.INVALID_ID, "be in 0..2**64-1")


def _uint32(name, value):
    return _integer(name, value, 0, 0xFFFFFFFF, "fit in 32 bits")


def _size(name, value):
    return _integer(name, value, 0, 2**64 - 1, "be in 0..2**64-1")


def _count(name, value):
    return _integer(name, value, 1, 2**64 - 1, "be at least 1 (and below 2**64)")


__all__ = ["Camera", "Context", "Scene", "Prototype", "GltfInfo"]
