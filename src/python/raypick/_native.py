"""libraypick through ctypes: the library inside this package, its structs and signatures.

Every struct mirrors include/raypick/raypick.h field by field; tests/python checks the layouts
against the header compiled by a C compiler.
"""
import ctypes
import os

import numpy as np

_here = os.path.dirname(os.path.abspath(__file__))
lib = ctypes.CDLL(os.path.join(_here, "libraypick.so"))

rp_id = ctypes.c_uint64
INVALID_ID = 0xFFFFFFFFFFFFFFFF

# rp_hit, 56 bytes; numpy views the buffer rp_pick writes, so no field is copied.
HIT_DTYPE = np.dtype(
    [
        ("id", "<u8"),
        ("primitive", "<u4"),
        ("flags", "<u4"),
        ("distance", "<f4"),
        ("position", "<f4", (3,)),
        ("normal", "<f4", (3,)),
        ("uv", "<f4", (2,)),
        ("part", "<u4"),
    ]
)
RAY_DTYPE = np.dtype([("origin", "<f4", (3,)), ("direction", "<f4", (3,)), ("tmin", "<f4"), ("tmax", "<f4")])
SPHERE_DTYPE = np.dtype([("center", "<f4", (3,)), ("radius", "<f4"), ("id", "<u8")])
AABB_DTYPE = np.dtype([("min", "<f4", (3,)), ("max", "<f4", (3,)), ("id", "<u8")])
OBB_DTYPE = np.dtype(
    [("center", "<f4", (3,)), ("half_extents", "<f4", (3,)), ("rotation", "<f4", (4,)), ("id", "<u8")],
    align=True,
)
# rp_capsule and rp_cylinder share one layout.
SWEPT_DTYPE = np.dtype([("a", "<f4", (3,)), ("b", "<f4", (3,)), ("radius", "<f4"), ("id", "<u8")], align=True)
# rp_tapered_capsule and rp_tapered_cylinder share one layout.
TAPERED_DTYPE = np.dtype(
    [("a", "<f4", (3,)), ("b", "<f4", (3,)), ("radius_a", "<f4"), ("radius_b", "<f4"), ("id", "<u8")], align=True
)


class ContextDesc(ctypes.Structure):
    _fields_ = [
        ("thread_count", ctypes.c_uint32),
        ("embree_config", ctypes.c_char_p),
        ("memory_limit", ctypes.c_size_t),
        ("threading", ctypes.c_int),
        ("run_tasks", ctypes.c_void_p),
        ("run_tasks_user_data", ctypes.c_void_p),
    ]


class ContextInfo(ctypes.Structure):
    _fields_ = [("thread_count", ctypes.c_uint32), ("isa", ctypes.c_char_p), ("memory_limit", ctypes.c_size_t)]


class Mesh(ctypes.Structure):
    _fields_ = [
        ("vertices", ctypes.c_void_p),
        ("vertex_count", ctypes.c_size_t),
        ("vertex_stride", ctypes.c_size_t),
        ("indices", ctypes.c_void_p),
        ("triangle_count", ctypes.c_size_t),
        ("id", rp_id),
        ("indices16", ctypes.c_void_p),
        ("flags", ctypes.c_uint32),
    ]


class CameraStruct(ctypes.Structure):
    _fields_ = [
        ("view", ctypes.c_float * 16),
        ("projection", ctypes.c_float * 16),
        ("viewport", ctypes.c_float * 4),
        ("flags", ctypes.c_uint32),
    ]


class RayStruct(ctypes.Structure):
    _fields_ = [
        ("origin", ctypes.c_float * 3),
        ("direction", ctypes.c_float * 3),
        ("tmin", ctypes.c_float),
        ("tmax", ctypes.c_float),
    ]


class Query(ctypes.Structure):
    _fields_ = [
        ("max_distance", ctypes.c_float),
        ("flags", ctypes.c_uint32),
        ("mask", ctypes.c_uint32),
        ("pick_radius", ctypes.c_float),
        ("ignore", ctypes.c_void_p),
        ("ignore_count", ctypes.c_size_t),
        ("traced_origin", ctypes.c_void_p),
        ("pixel_width", ctypes.c_float),
        ("pixel_spread", ctypes.c_float),
    ]


class GltfDesc(ctypes.Structure):
    _fields_ = [
        ("base_id", rp_id),
        ("flags", ctypes.c_uint32),
        ("root_transform", ctypes.c_void_p),
        ("on_node", ctypes.c_void_p),
        ("user_data", ctypes.c_void_p),
        ("root_transform_d", ctypes.c_void_p),
        ("pixel_radius", ctypes.c_float),
        ("world_radius", ctypes.c_float),
    ]


class GltfInfoStruct(ctypes.Structure):
    _fields_ = [
        ("instance_count", ctypes.c_size_t),
        ("mesh_count", ctypes.c_size_t),
        ("triangle_count", ctypes.c_size_t),
        ("skipped_primitives", ctypes.c_size_t),
        ("node_count", ctypes.c_size_t),
        ("shared_mesh_count", ctypes.c_size_t),
        ("point_count", ctypes.c_size_t),
        ("segment_count", ctypes.c_size_t),
    ]


class Points(ctypes.Structure):
    _fields_ = [
        ("positions", ctypes.c_void_p),
        ("count", ctypes.c_size_t),
        ("stride", ctypes.c_size_t),
        ("pixel_radius", ctypes.c_float),
        ("world_radius", ctypes.c_float),
        ("id", rp_id),
    ]


class Lines(ctypes.Structure):
    _fields_ = [
        ("positions", ctypes.c_void_p),
        ("vertex_count", ctypes.c_size_t),
        ("stride", ctypes.c_size_t),
        ("indices", ctypes.c_void_p),
        ("index_count", ctypes.c_size_t),
        ("strip", ctypes.c_uint32),
        ("pixel_radius", ctypes.c_float),
        ("world_radius", ctypes.c_float),
        ("id", rp_id),
    ]


_p = ctypes.c_void_p
_size = ctypes.c_size_t
_res = ctypes.c_int

# rp_custom_desc and its callbacks.
_floats = ctypes.POINTER(ctypes.c_float)
CUSTOM_BOUNDS = ctypes.CFUNCTYPE(ctypes.c_int, _p, _size, _floats, _floats)
CUSTOM_INTERSECT = ctypes.CFUNCTYPE(
    ctypes.c_int, _p, _size, _floats, _floats, ctypes.c_float, ctypes.c_float, _floats, _floats
)
CUSTOM_SELECT = ctypes.CFUNCTYPE(ctypes.c_int, _p, _size, ctypes.POINTER(ctypes.c_double * 4), ctypes.c_int)


class CustomDesc(ctypes.Structure):
    _fields_ = [
        ("count", _size),
        ("ids", _p),
        ("user", _p),
        ("bounds", CUSTOM_BOUNDS),
        ("intersect", CUSTOM_INTERSECT),
        ("select", CUSTOM_SELECT),
    ]
_signatures = {
    "rp_version": (ctypes.c_uint32, []),
    "rp_result_string": (ctypes.c_char_p, [ctypes.c_int]),
    "rp_last_error": (ctypes.c_char_p, []),
    "rp_context_create": (_res, [ctypes.POINTER(ContextDesc), ctypes.POINTER(_p)]),
    "rp_context_get_info": (_res, [_p, ctypes.POINTER(ContextInfo)]),
    "rp_context_memory_usage": (_res, [_p, ctypes.POINTER(_size)]),
    "rp_context_destroy": (None, [_p]),
    "rp_scene_create": (_res, [_p, ctypes.POINTER(_p)]),
    "rp_scene_destroy": (None, [_p]),
    "rp_scene_add_spheres": (_res, [_p, _p, _size]),
    "rp_scene_add_aabbs": (_res, [_p, _p, _size]),
    "rp_scene_add_obbs": (_res, [_p, _p, _size]),
    "rp_scene_add_capsules": (_res, [_p, _p, _size]),
    "rp_scene_add_cylinders": (_res, [_p, _p, _size]),
    "rp_scene_add_tapered_capsules": (_res, [_p, _p, _size]),
    "rp_scene_add_tapered_cylinders": (_res, [_p, _p, _size]),
    "rp_scene_add_mesh": (_res, [_p, ctypes.POINTER(Mesh)]),
    "rp_scene_add_points": (_res, [_p, ctypes.POINTER(Points)]),
    "rp_scene_add_lines": (_res, [_p, ctypes.POINTER(Lines)]),
    "rp_scene_update_points": (_res, [_p, ctypes.POINTER(Points)]),
    "rp_scene_update_lines": (_res, [_p, ctypes.POINTER(Lines)]),
    "rp_scene_add_custom": (_res, [_p, ctypes.POINTER(CustomDesc)]),
    "rp_scene_update_custom": (_res, [_p, _p, _size]),
    "rp_scene_commit": (_res, [_p]),
    "rp_scene_add_instance": (_res, [_p, _p, _p, rp_id]),
    "rp_scene_set_transform": (_res, [_p, rp_id, _p]),
    "rp_scene_add_instance_d": (_res, [_p, _p, _p, rp_id]),
    "rp_scene_set_transform_d": (_res, [_p, rp_id, _p]),
    "rp_scene_set_origin": (_res, [_p, _p]),
    "rp_scene_bounds_d": (_res, [_p, rp_id, _p, _p]),
    "rp_scene_update_spheres": (_res, [_p, _p, _size]),
    "rp_scene_update_aabbs": (_res, [_p, _p, _size]),
    "rp_scene_update_obbs": (_res, [_p, _p, _size]),
    "rp_scene_update_capsules": (_res, [_p, _p, _size]),
    "rp_scene_update_cylinders": (_res, [_p, _p, _size]),
    "rp_scene_update_tapered_capsules": (_res, [_p, _p, _size]),
    "rp_scene_update_tapered_cylinders": (_res, [_p, _p, _size]),
    "rp_scene_set_enabled": (_res, [_p, rp_id, ctypes.c_int]),
    "rp_scene_set_mask": (_res, [_p, rp_id, ctypes.c_uint32]),
    "rp_scene_remove": (_res, [_p, rp_id]),
    "rp_scene_update_mesh_vertices": (_res, [_p, rp_id, _p, _size, _size]),
    "rp_scene_contains": (ctypes.c_int, [_p, rp_id]),
    "rp_scene_bounds": (_res, [_p, rp_id, _p, _p]),
    "rp_scene_add_gltf": (_res, [_p, ctypes.c_char_p, ctypes.POINTER(GltfDesc), ctypes.POINTER(GltfInfoStruct)]),
    "rp_scene_add_gltf_memory": (
        _res,
        [_p, _p, _size, ctypes.c_char_p, ctypes.POINTER(GltfDesc), ctypes.POINTER(GltfInfoStruct)],
    ),
    "rp_prototype_create": (_res, [_p, ctypes.POINTER(_p)]),
    "rp_prototype_add_spheres": (_res, [_p, _p, _size]),
    "rp_prototype_add_aabbs": (_res, [_p, _p, _size]),
    "rp_prototype_add_obbs": (_res, [_p, _p, _size]),
    "rp_prototype_add_capsules": (_res, [_p, _p, _size]),
    "rp_prototype_add_cylinders": (_res, [_p, _p, _size]),
    "rp_prototype_add_tapered_capsules": (_res, [_p, _p, _size]),
    "rp_prototype_add_tapered_cylinders": (_res, [_p, _p, _size]),
    "rp_prototype_add_mesh": (_res, [_p, ctypes.POINTER(Mesh)]),
    "rp_prototype_add_points": (_res, [_p, ctypes.POINTER(Points)]),
    "rp_prototype_add_lines": (_res, [_p, ctypes.POINTER(Lines)]),
    "rp_prototype_commit": (_res, [_p]),
    "rp_prototype_destroy": (None, [_p]),
    "rp_camera_ray": (_res, [ctypes.POINTER(CameraStruct), ctypes.c_float, ctypes.c_float, ctypes.POINTER(RayStruct)]),
    "rp_pick": (_res, [_p, ctypes.POINTER(CameraStruct), _p, _size, _p, ctypes.POINTER(Query)]),
    "rp_intersect": (_res, [_p, _p, _size, _p, ctypes.POINTER(Query)]),
    "rp_closest_points": (_res, [_p, _p, _size, ctypes.c_float, _p, ctypes.POINTER(Query)]),
    "rp_pick_ids": (_res, [_p, ctypes.POINTER(CameraStruct), _p, _size, _p, ctypes.POINTER(Query)]),
    "rp_pick_all": (_res, [_p, ctypes.POINTER(CameraStruct), _p, _size, _size, _p, ctypes.POINTER(Query)]),
    "rp_pick_grid": (_res, [_p, ctypes.POINTER(CameraStruct), ctypes.c_int32, ctypes.c_int32, ctypes.c_uint32,
                            ctypes.c_uint32, _p, ctypes.POINTER(Query)]),
    "rp_pick_grid_ids": (_res, [_p, ctypes.POINTER(CameraStruct), ctypes.c_int32, ctypes.c_int32, ctypes.c_uint32,
                                ctypes.c_uint32, _p, ctypes.POINTER(Query)]),
    "rp_intersect_all": (_res, [_p, _p, _size, _size, _p, ctypes.POINTER(Query)]),
    "rp_select_rect": (
        _res,
        [_p, ctypes.POINTER(CameraStruct), _p, ctypes.c_int, ctypes.POINTER(Query), _p, _size, ctypes.POINTER(_size)],
    ),
    "rp_pick_plane": (_res, [ctypes.POINTER(CameraStruct), _p, _p, _size, _p, _p]),
}
for _name, (_restype, _argtypes) in _signatures.items():
    _function = getattr(lib, _name)
    _function.restype = _restype
    _function.argtypes = _argtypes
