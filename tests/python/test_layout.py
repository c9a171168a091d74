"""The numpy dtypes and ctypes structs against include/raypick/raypick.h, compiled by a C compiler."""
import ctypes
import pathlib
import shutil
import subprocess

import numpy as np
import pytest

import raypick
from raypick import _native

HEADER_DIR = pathlib.Path(__file__).resolve().parents[2] / "include"

# struct name -> (field names, the Python layout: a numpy dtype or a ctypes struct)
LAYOUTS = {
    "rp_hit": (raypick.HIT_DTYPE.names, raypick.HIT_DTYPE),
    "rp_ray": (raypick.RAY_DTYPE.names, raypick.RAY_DTYPE),
    "rp_sphere": (_native.SPHERE_DTYPE.names, _native.SPHERE_DTYPE),
    "rp_aabb": (_native.AABB_DTYPE.names, _native.AABB_DTYPE),
    "rp_obb": (_native.OBB_DTYPE.names, _native.OBB_DTYPE),
    "rp_capsule": (_native.SWEPT_DTYPE.names, _native.SWEPT_DTYPE),
    "rp_cylinder": (_native.SWEPT_DTYPE.names, _native.SWEPT_DTYPE),
    "rp_tapered_capsule": (_native.TAPERED_DTYPE.names, _native.TAPERED_DTYPE),
    "rp_tapered_cylinder": (_native.TAPERED_DTYPE.names, _native.TAPERED_DTYPE),
    "rp_camera": None,
    "rp_query": None,
    "rp_mesh": None,
    "rp_context_desc": None,
    "rp_context_info": None,
    "rp_gltf_desc": None,
    "rp_gltf_info": None,
    "rp_points": None,
    "rp_lines": None,
}
STRUCTS = {
    "rp_camera": _native.CameraStruct,
    "rp_query": _native.Query,
    "rp_mesh": _native.Mesh,
    "rp_context_desc": _native.ContextDesc,
    "rp_context_info": _native.ContextInfo,
    "rp_gltf_desc": _native.GltfDesc,
    "rp_gltf_info": _native.GltfInfoStruct,
    "rp_ray": _native.RayStruct,
    "rp_points": _native.Points,
    "rp_lines": _native.Lines,
}


def python_layout(name):
    """{field: (offset, size)} and the struct size, as the package sees them."""
    if LAYOUTS[name] is not None:
        dtype = LAYOUTS[name][1]
        return {f: (dtype.fields[f][1], dtype.fields[f][0].itemsize) for f in dtype.names}, dtype.itemsize
    struct = STRUCTS[name]
    return {f: (getattr(struct, f).offset, getattr(struct, f).size) for f, _ in struct._fields_}, ctypes.sizeof(struct)


@pytest.fixture(scope="module")
def c_layouts(tmp_path_factory):
    compiler = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
    if compiler is None:
        pytest.fail("no C compiler to compile raypick.h with")
    lines = ['#include <stddef.h>', '#include <stdio.h>', '#include "raypick/raypick.h"', "int main(void) {"]
    for name in LAYOUTS:
        fields, _ = python_layout(name)
        lines.append(f'  printf("{name} size %zu\\n", sizeof({name}));')
        for field in fields:
            lines.append(
                f'  printf("{name} {field} %zu %zu\\n", offsetof({name}, {field}), sizeof((({name}*)0)->{field}));'
            )
    lines += ["  return 0;", "}"]
    directory = tmp_path_factory.mktemp("layout")
    source = directory / "layout.c"
    source.write_text("\n".join(lines) + "\n")
    program = directory / "layout"
    subprocess.run([compiler, "-std=c99", "-I", str(HEADER_DIR), str(source), "-o", str(program)], check=True)
    result = {}
    for line in subprocess.run([str(program)], check=True, capture_output=True, text=True).stdout.splitlines():
        words = line.split()
        if words[1] == "size":
            result.setdefault(words[0], [{}, 0])[1] = int(words[2])
        else:
            result.setdefault(words[0], [{}, 0])[0][words[1]] = (int(words[2]), int(words[3]))
    return result


@pytest.mark.parametrize("name", sorted(set(LAYOUTS) | set(STRUCTS)))
def test_layout_matches_the_header(c_layouts, name):
    fields, size = python_layout(name)
    assert (fields, size) == tuple(c_layouts[name])


def test_hit_dtype_is_56_bytes_with_the_header_field_order():
    assert raypick.HIT_DTYPE.itemsize == 56
    assert raypick.HIT_DTYPE.names == ("id", "primitive", "flags", "distance", "position", "normal", "uv", "part")
    assert raypick.INVALID_ID == np.iinfo(np.uint64).max
