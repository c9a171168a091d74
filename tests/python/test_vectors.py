"""The published test vectors (tests/vectors, format in its README.md) through the Python package."""
import json
import math
import pathlib

import numpy as np
import pytest

import raypick

VECTORS = pathlib.Path(__file__).resolve().parents[1] / "vectors"
FILES = sorted(VECTORS.glob("*.json"))


def add_shapes(target, section):
    if section["spheres"]:
        target.add_spheres([s["center"] for s in section["spheres"]], [s["radius"] for s in section["spheres"]],
                           [s["id"] for s in section["spheres"]])
    if section["aabbs"]:
        target.add_aabbs([b["min"] for b in section["aabbs"]], [b["max"] for b in section["aabbs"]],
                         [b["id"] for b in section["aabbs"]])
    if section["obbs"]:
        target.add_obbs([b["center"] for b in section["obbs"]], [b["half_extents"] for b in section["obbs"]],
                        [b["rotation"] for b in section["obbs"]], [b["id"] for b in section["obbs"]])
    for m in section["meshes"]:
        target.add_mesh(np.array(m["vertices"], dtype=np.float32).reshape(-1, 3),
                        np.array(m["triangles"], dtype=np.uint32).reshape(-1, 3), m["id"])


def column_major(values):
    """16 column-major floats as a numpy-convention 4x4 matrix."""
    return np.array(values, dtype=np.float32).reshape(4, 4).T


def matches(hit_id, distance, e):
    if e["id"] is None:
        return hit_id == raypick.INVALID_ID
    return hit_id == e["id"] and abs(float(distance) - e["distance"]) <= e["tolerance"]


def agrees(hit_id, distance, e):
    return matches(hit_id, distance, e) or (e["near_tie"] and any(matches(hit_id, distance, a) for a in e["also"]))


def test_there_are_at_least_ten_thousand_cases():
    total = 0
    for path in FILES:
        d = json.loads(path.read_text())
        total += sum(len(d.get(k, [])) for k in ("camera_rays", "clicks", "rays", "plane_clicks"))
    assert len(FILES) >= 5 and total >= 10000


@pytest.mark.parametrize("path", FILES, ids=[p.name for p in FILES])
def test_the_package_agrees_with_every_vector(context, path):
    d = json.loads(path.read_text())
    assert d["format"] == "raypick test vectors 1"
    scene = context.scene()
    add_shapes(scene, d["scene"])
    prototypes = []
    for section in d["scene"]["prototypes"]:
        prototype = context.prototype()
        add_shapes(prototype, section)
        prototype.commit()
        prototypes.append(prototype)
    for instance in d["scene"]["instances"]:
        scene.add_instance(prototypes[instance["prototype"]], column_major(instance["transform"]), instance["id"])
    scene.commit()
    cameras = [raypick.Camera(column_major(c["view"]), column_major(c["projection"]), c["viewport"], c["flags"])
               for c in d["cameras"]]

    for case in d["camera_rays"]:
        ray = cameras[case["camera"]].ray(case["x"], case["y"])
        e = case["expect"]
        assert ray.origin.tolist() == pytest.approx(e["origin"], abs=e["tolerance"]), case
        assert ray.direction.tolist() == pytest.approx(e["direction"], abs=1e-6), case
        assert math.isinf(ray.tmax) if e["tmax"] is None else ray.tmax == pytest.approx(e["tmax"], rel=1e-6), case

    failures = []
    for k, camera in enumerate(cameras):
        cases = [c for c in d["clicks"] if c["camera"] == k]
        xy = np.array([[c["x"], c["y"]] for c in cases], dtype=np.float32).reshape(-1, 2)
        hits = scene.pick(camera, xy)
        failures += [(c, h["id"], h["distance"]) for c, h in zip(cases, hits)
                     if not agrees(h["id"], h["distance"], c["expect"])]
    rays = d["rays"]
    if rays:
        hits = scene.intersect(np.array([r["origin"] for r in rays]), np.array([r["direction"] for r in rays]),
                               tmin=np.array([r["tmin"] for r in rays]),
                               tmax=np.array([math.inf if r["tmax"] is None else r["tmax"] for r in rays]))
        failures += [(r, h["id"], h["distance"]) for r, h in zip(rays, hits)
                     if not agrees(h["id"], h["distance"], r["expect"])]
    assert not failures, failures[:5]

    for case in d.get("plane_clicks", []):
        points, flags = raypick.pick_plane(cameras[case["camera"]], case["plane"],
                                           np.array([[case["x"], case["y"]]], dtype=np.float32))
        e = case["expect"]
        if e["point"] is None:
            assert flags[0] == raypick.PLANE_MISS, case
        else:
            assert flags[0] == 0 and points[0].tolist() == pytest.approx(e["point"], abs=e["tolerance"]), case
