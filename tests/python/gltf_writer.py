"""Small glTF files written by the tests: one mesh of float positions and uint32 indices."""
import base64
import json

import numpy as np


def write_gltf(path, vertices, triangles, translations, mode=4):
    """A .gltf whose buffer is a data URI: one mesh (of primitive mode `mode`, 4 = triangles), one
    node per translation placing it."""
    vertices = np.asarray(vertices, dtype=np.float32)
    indices = np.asarray(triangles, dtype=np.uint32).ravel()
    blob = vertices.tobytes() + indices.tobytes()
    document = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": list(range(len(translations)))}],
        "nodes": [{"mesh": 0, "translation": [float(c) for c in t]} for t in translations],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "mode": mode}]}],
        "buffers": [
            {"byteLength": len(blob), "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": vertices.nbytes},
            {"buffer": 0, "byteOffset": vertices.nbytes, "byteLength": indices.nbytes},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": len(vertices), "type": "VEC3",
             "min": vertices.min(axis=0).tolist(), "max": vertices.max(axis=0).tolist()},
            {"bufferView": 1, "componentType": 5125, "count": len(indices), "type": "SCALAR"},
        ],
    }
    path.write_text(json.dumps(document))
    return path
