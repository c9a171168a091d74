"""Points and lines with a radius in pixels, glTF lines, and closest points, through the package."""
import math

import numpy as np
import pytest

import raypick
from conftest import clicks
from gltf_writer import write_gltf


def test_points_within_pixels_and_the_world_rays_cone(context, camera):
    scene = context.scene()
    # At depth 10 a pixel of the 100 px, 90 degree camera is 0.2 wide: 4 px reach 0.8.
    scene.add_points(np.array([[0, 0, -10], [3, 0, -10]], dtype=np.float32), 7, pixel_radius=4)
    scene.commit()
    hits = scene.pick(camera, clicks(50, 50, 50 + 3.9, 50, 50 + 4.2, 50, 65, 50))
    assert hits["id"].tolist() == [7, 7, raypick.INVALID_ID, 7]
    assert hits["primitive"].tolist()[3] == 1 and hits["part"].tolist()[3] == 1
    assert hits["distance"][0] == pytest.approx(9.0, rel=1e-6)  # from the near plane at 1
    # World rays: no cone, no pixel radius; with one, 4 px of 0.1 + 0.01 t.
    ray = dict(origins=np.array([[0.5, 0, 0]], dtype=np.float32), directions=np.array([[0, 0, -1]], dtype=np.float32))
    assert scene.intersect(**ray)["id"][0] == raypick.INVALID_ID
    assert scene.intersect(**ray, pixel_width=0.1, pixel_spread=0.01)["id"][0] == 7
    scene.update_points(np.array([[0, 0, -10]], dtype=np.float32), 7, world_radius=0.6)
    scene.commit()
    assert scene.intersect(**ray)["id"][0] == 7


def test_lines_and_the_edge_on_a_face(context, camera):
    scene = context.scene()
    scene.add_aabbs(np.array([[-1, -1, -11]]), np.array([[1, 1, -9]]), np.array([1]))
    edge = np.array([[-1, 1, -9], [1, 1, -9]], dtype=np.float32)
    scene.add_lines(edge, 2, pixel_radius=3, strip=True)
    scene.commit()
    edge_y = 50 - 1 / 0.18  # a pixel is 0.18 wide at depth 9
    hits = scene.pick(camera, clicks(50, edge_y + 1, 50, edge_y + 4))
    assert hits["id"].tolist() == [2, 1]
    all_hits = scene.pick_all(camera, clicks(50, edge_y + 1), 3)
    assert all_hits["id"][0].tolist() == [2, 1, raypick.INVALID_ID]
    assert scene.select_rect(camera, (45, edge_y - 1, 55, edge_y + 1), mode="touching").tolist() == [1, 2]


def test_gltf_lines_load_with_the_radius_given(context, camera, tmp_path):
    strip = [[-2, 0, 0], [0, 0, 0], [2, 0, 0]]
    path = write_gltf(tmp_path / "strip.gltf", strip, [[0, 1, 2]], [(0, 0, -10)], mode=3)
    scene = context.scene()
    info = scene.add_gltf(path, base_id=10, pixel_radius=2)
    assert (info.segment_count, info.skipped_primitives, info.triangle_count) == (2, 0, 0)
    skipped = context.scene()
    assert skipped.add_gltf(path, points_and_lines=False).skipped_primitives == 1
    scene.commit()
    hits = scene.pick(camera, clicks(55, 51.5, 55, 52.5))
    assert hits["id"].tolist() == [10, raypick.INVALID_ID]
    assert hits["primitive"][0] == 1


def test_closest_points(context):
    scene = context.scene()
    scene.add_spheres(np.array([[0, 0, 0]]), np.array([2.0]), np.array([1]))
    scene.add_lines(np.array([[10, 0, 0], [10, 4, 0]], dtype=np.float32), 2, pixel_radius=1, strip=True)
    scene.commit()
    points = np.array([[0, 0, 5], [0, 0, 0.5], [12, 1, 0], [50, 50, 50]], dtype=np.float32)
    hits = scene.closest_points(points, max_distance=10)
    assert hits["id"].tolist() == [1, 1, 2, raypick.INVALID_ID]
    assert hits["distance"][:3] == pytest.approx([3, 1.5, 2])
    assert hits["flags"][1] & raypick.HIT_INSIDE and not hits["flags"][0] & raypick.HIT_INSIDE
    assert hits["position"][2].tolist() == [10, 1, 0]
    assert scene.closest_points(points[:1], ignore=[1])["id"][0] == 2
    with pytest.raises(raypick.InvalidArgumentError, match="max_distance is 0"):
        scene.closest_points(points, max_distance=0)
