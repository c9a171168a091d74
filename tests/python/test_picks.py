"""Hand-worked picks through the Python package, and a double-precision reference on random scenes."""
import math
import threading

import numpy as np
import pytest

import raypick
from conftest import clicks
from gltf_writer import write_gltf


def one(scene, camera, x=50, y=50, **query):
    return scene.pick(camera, clicks(x, y), **query)[0]


def test_sphere_box_mesh_and_obb_straight_ahead(context, camera):
    # The ray of pixel (50, 50) starts on the near plane at z = -1 and runs down -z.
    scene = context.scene()
    scene.add_spheres(np.array([[0, 0, -10]]), np.array([2.0]), np.array([1]))
    hit = one(scene, camera)
    assert hit["id"] == raypick.INVALID_ID and math.isinf(hit["distance"])  # not committed yet
    scene.commit()
    hit = one(scene, camera)
    assert (hit["id"], hit["distance"]) == (1, 7.0)
    assert hit["position"].tolist() == [0, 0, -8] and hit["normal"].tolist() == [0, 0, 1]

    scene.add_aabbs(np.array([[-1, -1, -6]]), np.array([[1, 1, -4]]), np.array([2]))
    scene.commit()
    assert (one(scene, camera)["id"], one(scene, camera)["distance"]) == (2, 3.0)
    scene.remove(2)
    scene.remove(1)

    vertices = np.array([[-1, -1, -20], [1, -1, -20], [0, 1, -20]], dtype=np.float32)
    scene.add_mesh(vertices, np.array([[0, 1, 2]], dtype=np.uint32), 3)
    scene.commit()
    hit = one(scene, camera)
    assert (hit["id"], hit["primitive"]) == (3, 0) and hit["distance"] == pytest.approx(19.0, rel=1e-6)
    assert hit["uv"].tolist() == pytest.approx([0.25, 0.5], abs=1e-6)

    s = math.sin(math.pi / 8)
    scene.add_obbs(np.array([[0, 0, -15]]), np.array([[1, 1, 1]]), np.array([[0, 0, s, math.cos(math.pi / 8)]]),
                   np.array([4]))
    scene.commit()
    hit = one(scene, camera)
    assert hit["id"] == 4 and hit["distance"] == pytest.approx(13.0, abs=1e-5)


def test_mesh_with_16_bit_triangles_picks_as_with_32_bit(context, camera):
    vertices = np.array([[-1, -1, -20], [1, -1, -20], [0, 1, -20], [0, 0, -30]], dtype=np.float32)
    picks = []
    for dtype in (np.uint32, np.uint16):
        scene = context.scene()
        scene.add_mesh(vertices, np.array([[3, 3, 3], [0, 1, 2]], dtype=dtype), 3)
        scene.commit()
        picks.append(scene.pick(camera, clicks(50, 50, 49, 48, 10, 10)))
    assert picks[0].tobytes() == picks[1].tobytes()
    assert (picks[1][0]["id"], picks[1][0]["primitive"]) == (3, 1)
    with pytest.raises(raypick.InvalidArgumentError, match=r"mesh.indices16\[3\] \(triangle 1\) is 9 but vertex_count is 4"):
        context.scene().add_mesh(vertices, np.array([[0, 1, 2], [9, 1, 2]], dtype=np.uint16), 4)


def test_capsules_and_cylinders(context, camera):
    # Both along y through (0, 0, z), radius 1: hit across the axis at z + 1 (the ray runs down -z).
    scene = context.scene()
    scene.add_capsules(np.array([[0, -1, -10]]), np.array([[0, 1, -10]]), np.array([1.0]), np.array([1]))
    scene.add_cylinders(np.array([[0, -1, -6]]), np.array([[0, 1, -6]]), np.array([1.0]), np.array([2]))
    scene.commit()
    hit = one(scene, camera)
    assert (hit["id"], hit["distance"]) == (2, 4.0) and hit["normal"].tolist() == [0, 0, 1]
    scene.update_cylinders(np.array([[5, -1, -6]]), np.array([[5, 1, -6]]), np.array([1.0]), np.array([2]))
    scene.commit()
    assert (one(scene, camera)["id"], one(scene, camera)["distance"]) == (1, 8.0)
    scene.update_capsules(np.array([[0, 0, -30]]), np.array([[0, 0, -20]]), np.array([0.5]), np.array([1]))
    scene.commit()
    assert one(scene, camera)["distance"] == pytest.approx(18.5, rel=1e-6)  # its round end, along the axis
    with pytest.raises(raypick.Error, match=r"cylinders\[0\]\.a equals \.b") as error:
        scene.add_cylinders(np.zeros((1, 3)), np.zeros((1, 3)), np.array([1.0]), np.array([3]))
    assert error.value.result == 1  # RP_ERROR_INVALID_ARGUMENT
    prototype = context.prototype()
    prototype.add_capsules(np.array([[0, -1, 0]]), np.array([[0, 1, 0]]), np.array([1.0]), np.array([0]))
    prototype.add_cylinders(np.array([[3, -1, 0]]), np.array([[3, 1, 0]]), np.array([1.0]), np.array([0]))
    prototype.commit()
    # Tapered: a cone frustum of radii 1 and 0.5 along y; its side at y = 0 is at radius 0.75.
    scene.add_tapered_cylinders(np.array([[0, -1, -4]]), np.array([[0, 1, -4]]), np.array([1.0]), np.array([0.5]),
                                np.array([5]))
    scene.add_tapered_capsules(np.array([[3, 0, -4]]), np.array([[3, 1, -4]]), np.array([1.0]), np.array([0.5]),
                               np.array([6]))
    scene.commit()
    hit = one(scene, camera)
    assert hit["id"] == 5 and hit["distance"] == pytest.approx(2.25, rel=1e-6)


def test_custom_shapes(context, camera):
    # Two unit spheres answered in Python, at z = -5 and z = -20; the ray of pixel (50, 50) runs
    # down -z from z = -1.
    centres = [(0.0, 0.0, -5.0), (0.0, 0.0, -20.0)]

    def bounds(i):
        c = centres[i]
        return [v - 1 for v in c], [v + 1 for v in c]

    def intersect(i, origin, direction, tmin, tmax):
        f = np.subtract(origin, centres[i])
        d = np.array(direction)
        a, b, c = d @ d, f @ d, f @ f - 1
        disc = b * b - a * c
        if disc < 0:
            return None
        t = (-b - math.sqrt(disc)) / a
        return (t, f + t * d) if tmin <= t <= tmax else None

    scene = context.scene()
    scene.add_custom(np.array([7, 8]), bounds, intersect)
    scene.commit()
    hit = one(scene, camera)
    assert hit["id"] == 7 and hit["distance"] == pytest.approx(3.0, rel=1e-6)
    assert hit["normal"].tolist() == pytest.approx([0, 0, 1], abs=1e-6)
    centres[0] = (10.0, 0.0, -5.0)  # moved away
    scene.update_custom(np.array([7]))
    scene.commit()
    assert one(scene, camera)["id"] == 8

    def broken(i, origin, direction, tmin, tmax):
        raise RuntimeError("engine bug")

    failing = context.scene()
    failing.add_custom(np.array([9]), bounds, broken)
    failing.commit()
    assert one(failing, camera)["id"] == raypick.INVALID_ID


def test_gltf_colliders(context, camera, tmp_path):
    # A node with a KHR sphere collider of radius 2 at z = -10 and no render mesh.
    path = tmp_path / "collider.gltf"
    path.write_text(
        '{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],'
        ' "extensionsUsed": ["KHR_implicit_shapes", "KHR_physics_rigid_bodies"],'
        ' "extensions": {"KHR_implicit_shapes": {"shapes": [{"type": "sphere", "sphere": {"radius": 2}}]}},'
        ' "nodes": [{"translation": [0, 0, -10],'
        ' "extensions": {"KHR_physics_rigid_bodies": {"collider": {"geometry": {"shape": 0}}}}}]}'
    )
    scene = context.scene()
    scene.add_gltf(str(path), base_id=40, colliders=True)
    scene.commit()
    hit = one(scene, camera)
    assert (hit["id"], hit["distance"]) == (40, 7.0)
    plain = context.scene()
    plain.add_gltf(str(path), base_id=40)
    plain.commit()
    assert one(plain, camera)["id"] == raypick.INVALID_ID


def test_intersect_world_rays_and_their_limits(context):
    scene = context.scene()
    scene.add_spheres(np.array([[0, 0, 0]]), np.array([1.0]), np.array([5]))
    scene.commit()
    origins = np.array([[-5, 0, 0], [-5, 0, 0], [-5, 3, 0]], dtype=np.float32)
    directions = np.array([[2, 0, 0], [1, 0, 0], [1, 0, 0]], dtype=np.float32)
    hits = scene.intersect(origins, directions)
    assert hits["id"].tolist() == [5, 5, raypick.INVALID_ID]
    assert hits["distance"][:2].tolist() == [4.0, 4.0]  # along the normalised direction
    assert scene.intersect(origins, directions, tmax=3.5)["id"].tolist() == [raypick.INVALID_ID] * 3
    assert scene.intersect(origins, directions, tmax=np.array([5, 3, 5]))["id"].tolist() == [
        5, raypick.INVALID_ID, raypick.INVALID_ID]
    assert scene.intersect(origins, directions, max_distance=3.9)["id"][0] == raypick.INVALID_ID
    hits = scene.intersect(np.array([[0, 0, 0]]), np.array([[0, 0, 1]]))  # from inside: where it leaves
    assert (hits["id"][0], hits["distance"][0]) == (5, 1.0)
    nan = scene.intersect(np.array([[math.nan, 0, 0]]), np.array([[1, 0, 0]]))
    assert nan["flags"][0] == raypick.HIT_INVALID_INPUT


def test_intersect_takes_rp_ray_records_in_place(context):
    scene = context.scene()
    scene.add_spheres(np.array([[0, 0, 0]]), np.array([1.0]), np.array([5]))
    scene.commit()
    origins = np.array([[-5, 0, 0], [-5, 0, 0], [-5, 3, 0], [-5, 0, 0]], dtype=np.float32)
    directions = np.array([[2, 0, 0], [1, 0, 0], [1, 0, 0], [1, 0, 0]], dtype=np.float32)
    tmax = np.array([np.inf, np.inf, np.inf, 3.5], dtype=np.float32)
    rays = np.zeros(4, dtype=raypick.RAY_DTYPE)
    rays["origin"], rays["direction"], rays["tmax"] = origins, directions, tmax
    packed = scene.intersect(rays)
    assert packed["id"].tolist() == [5, 5, raypick.INVALID_ID, raypick.INVALID_ID]
    assert packed.tobytes() == scene.intersect(origins, directions, tmax=tmax).tobytes()
    everything = scene.intersect_all(rays, None, 2)
    assert everything.tobytes() == scene.intersect_all(origins, directions, 2, tmax=tmax).tobytes()
    with pytest.raises(ValueError, match="tmin and tmax are the rays' own"):
        scene.intersect(rays, tmax=2.0)
    with pytest.raises(TypeError, match="RAY_DTYPE"):
        scene.intersect(origins)
    with pytest.raises(ValueError, match="C-contiguous"):
        scene.intersect(rays[::2])


def test_masks_ignore_lists_culling_and_pick_radius(context, camera):
    scene = context.scene()
    scene.add_spheres(np.array([[0, 0, -5], [0, 0, -10]]), np.array([1.0, 1.0]), np.array([1, 2]))
    scene.set_mask(1, 0b01)
    scene.set_mask(2, 0b10)
    scene.commit()
    assert one(scene, camera)["id"] == 1
    assert one(scene, camera, mask=0b10)["id"] == 2
    assert one(scene, camera, ignore=[1])["id"] == 2
    assert one(scene, camera, ignore=np.array([1, 2]))["id"] == raypick.INVALID_ID
    # Culled, the near sphere is still hit from outside.
    assert one(scene, camera, cull_back_faces=True)["id"] == 1
    # 10 px right of the near sphere's edge: missed by the ray, found within a 12 px radius.
    x = 50 + 50 * math.tan(math.asin(1 / 5)) + 10
    assert one(scene, camera, x=x)["id"] == raypick.INVALID_ID
    near = one(scene, camera, x=x, pick_radius=12)
    assert near["id"] == 1 and near["flags"] == raypick.HIT_NEAR
    ids = scene.pick_ids(camera, clicks(50, 50, x, 50, 0, 0))
    assert ids.dtype == np.uint64 and ids.tolist() == [1, raypick.INVALID_ID, raypick.INVALID_ID]


def test_pick_all_select_rect_and_pick_plane(context, camera):
    scene = context.scene()
    scene.add_spheres(np.array([[0, 0, -5], [0, 0, -10], [30, 0, -10]]), np.array([1.0, 1.0, 1.0]),
                      np.array([1, 2, 3]))
    scene.commit()
    all_hits = scene.pick_all(camera, clicks(50, 50), 3)
    assert all_hits.shape == (1, 3)
    assert all_hits["id"][0].tolist() == [1, 2, raypick.INVALID_ID]
    assert all_hits["distance"][0][:2].tolist() == [3.0, 8.0]
    rays = scene.intersect_all(np.array([[0, 0, 0]]), np.array([[0, 0, -1]]), 2)
    assert rays["id"][0].tolist() == [1, 2] and rays["distance"][0].tolist() == [4.0, 9.0]
    assert scene.select_rect(camera, (0, 0, 100, 100)).tolist() == [1, 2]  # 3 lies outside the 90-degree view
    assert scene.select_rect(camera, (40, 40, 60, 60), "enclosed").tolist() == [2]  # 1 fills more than 20 px
    assert scene.select_rect(camera, (0, 0, 100, 100), raypick.SELECT_VISIBLE).tolist() == [1]
    assert scene.select_rect(camera, (0, 0, 100, 0)).size == 0
    # The ground y = -1 under pixel (50, 75): the eye ray (0, -0.5, -1) meets it at (0, -1, -2).
    points, flags = raypick.pick_plane(camera, (0, 1, 0, 1), clicks(50, 75, 50, 25))
    assert points[0].tolist() == pytest.approx([0, -1, -2], abs=1e-6) and flags[0] == 0
    assert np.isnan(points[1]).all() and flags[1] == raypick.PLANE_MISS


def test_instances_moves_updates_and_enable(context, camera):
    prototype = context.prototype()
    prototype.add_spheres(np.array([[0, 0, 0]]), np.array([0.5]), np.array([0]))
    prototype.add_aabbs(np.array([[-1, -1, -1]]), np.array([[1, 1, 1]]), np.array([1]))
    prototype.commit()
    scene = context.scene()
    placement = np.identity(4)
    placement[:3, 3] = (0, 0, -10)  # numpy convention: the translation is the last column
    scene.add_instance(prototype, placement, 9)
    scene.commit()
    hit = one(scene, camera)
    assert (hit["id"], hit["part"], hit["distance"]) == (9, 1, 8.0)  # the box (part 1) is met first
    placement[:3, 3] = (0, 0, -20)
    scene.set_transform(9, placement)
    scene.commit()
    assert one(scene, camera)["distance"] == 18.0
    scene.set_enabled(9, False)
    scene.add_spheres(np.array([[0, 0, -5]]), np.array([1.0]), np.array([4]))
    scene.commit()
    assert one(scene, camera)["id"] == 4
    scene.update_spheres(np.array([[0, 0, -7]]), np.array([1.0]), np.array([4]))
    scene.commit()
    assert one(scene, camera)["distance"] == 5.0
    scene.set_enabled(9, True)
    scene.remove(4)
    scene.commit()
    assert one(scene, camera)["id"] == 9


def test_gltf_nodes_are_picked_by_node_id(context, camera, tmp_path):
    quad = [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]
    path = write_gltf(tmp_path / "quads.gltf", quad, [[0, 1, 2], [0, 2, 3]], [(0, 0, -10), (0, 0, -4), (50, 0, -4)])
    scene = context.scene()
    info = scene.add_gltf(path, base_id=100)
    assert info == raypick.GltfInfo(
        instance_count=3, mesh_count=1, triangle_count=2, skipped_primitives=0, node_count=3, shared_mesh_count=0,
        point_count=0, segment_count=0,
    )
    assert info.triangle_count == 2
    scene.commit()
    hit = one(scene, camera)
    assert hit["id"] == 101 and hit["distance"] == pytest.approx(3.0, rel=1e-6)
    # The same file again, as a prefab 20 further down -z: its mesh is shared.
    root = np.eye(4)
    root[2, 3] = -20
    again = scene.add_gltf(path, base_id=200, root_transform=root)
    assert (again.node_count, again.shared_mesh_count) == (3, 1)
    assert scene.contains(201) and not scene.contains(203)
    low, high = scene.bounds(201)
    assert low.tolist() == [-1, -1, -24] and high.tolist() == [1, 1, -24]


def test_mesh_vertices_update_in_place(context, camera):
    quad = np.array([[-1, -1, -5], [1, -1, -5], [1, 1, -5], [-1, 1, -5]], np.float32)
    triangles = np.array([[0, 1, 2], [0, 2, 3]], np.uint32)
    scene = context.scene()
    scene.add_mesh(quad, triangles, 7)
    scene.commit()
    assert one(scene, camera)["distance"] == pytest.approx(4.0, rel=1e-6)
    for depth in (-8, -6):
        quad[:, 2] = depth
        scene.update_mesh_vertices(7, quad)
        scene.commit()
        assert one(scene, camera)["distance"] == pytest.approx(-depth - 1, rel=1e-6)
    with pytest.raises(raypick.InvalidArgumentError, match="vertex_count is 3 but mesh id 7"):
        scene.update_mesh_vertices(7, quad[:3])


def test_camera_conventions(context):
    # A y-up viewport flips which half of the screen a click is in; a zero-to-one projection must say so.
    scene = context.scene()
    scene.add_spheres(np.array([[0, 2, -10]]), np.array([1.0]), np.array([1]))
    scene.commit()
    down = raypick.Camera.look_at((0, 0, 0), (0, 0, -1), (0, 1, 0), 90, 100, 100, 1.0, 100.0)
    y = 50 - 50 * 0.2  # 2/10 of the half height above the centre
    assert scene.pick(down, clicks(50, y))["id"][0] == 1
    up = raypick.Camera(down.view, down.projection, down.viewport, raypick.Y_UP)
    assert scene.pick(up, clicks(50, y))["id"][0] == raypick.INVALID_ID
    assert scene.pick(up, clicks(50, 100 - y))["id"][0] == 1
    near, far = 1.0, 100.0
    zo = down.projection.astype(np.float64)
    zo[2, 2], zo[2, 3] = -far / (far - near), -far * near / (far - near)
    ray = raypick.Camera(down.view, zo, down.viewport, raypick.DEPTH_ZERO_TO_ONE).ray(50, 50)
    assert ray.origin.tolist() == pytest.approx([0, 0, -1], abs=1e-6)
    assert ray.tmax == pytest.approx(99, rel=1e-5)
    infinite = raypick.Camera.look_at((0, 0, 0), (0, 0, -1), (0, 1, 0), 90, 100, 100, 1.0, math.inf)
    assert math.isinf(infinite.ray(50, 50).tmax)


def reference_hits(centers, radii, mins, maxs, origins, directions):
    """Nearest sphere or box per ray in double: (index into spheres then boxes or -1, distance)."""
    d = directions / np.linalg.norm(directions, axis=1, keepdims=True)
    oc = origins[:, None, :] - centers[None, :, :]
    b = np.einsum("rk,rsk->rs", d, oc)
    c = np.einsum("rsk,rsk->rs", oc, oc) - radii[None, :] ** 2
    disc = b * b - c
    root = np.sqrt(np.where(disc >= 0, disc, np.nan))
    t_sphere = np.where(-b - root >= 0, -b - root, -b + root)
    t_sphere = np.where(np.isnan(t_sphere) | (t_sphere < 0), np.inf, t_sphere)
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (mins[None, :, :] - origins[:, None, :]) / d[:, None, :]
        t2 = (maxs[None, :, :] - origins[:, None, :]) / d[:, None, :]
    near = np.nanmax(np.minimum(t1, t2), axis=2)
    far = np.nanmin(np.maximum(t1, t2), axis=2)
    # From inside a box, the hit is where the ray leaves it (as for spheres).
    t_box = np.where(far >= np.maximum(near, 0), np.where(near >= 0, near, far), np.inf)
    t = np.concatenate([t_sphere, t_box], axis=1)
    order = np.argsort(t, axis=1)
    best = order[:, 0]
    first = t[np.arange(len(t)), best]
    second = t[np.arange(len(t)), order[:, 1]]
    return np.where(np.isinf(first), -1, best), first, second


def test_random_scenes_agree_with_a_double_precision_reference(context):
    rng = np.random.default_rng(14)
    checked = agreed = 0
    for _ in range(3):
        centers = rng.uniform(-20, 20, (150, 3))
        radii = rng.uniform(0.2, 2.0, 150)
        mins = rng.uniform(-20, 20, (150, 3))
        maxs = mins + rng.uniform(0.1, 3.0, (150, 3))
        scene = context.scene()
        scene.add_spheres(centers, radii, np.arange(150))
        scene.add_aabbs(mins, maxs, np.arange(150, 300))
        scene.commit()
        origins = rng.uniform(-30, 30, (4000, 3)).astype(np.float32)
        targets = rng.uniform(-15, 15, (4000, 3)).astype(np.float32)
        directions = targets - origins
        hits = scene.intersect(origins, directions)
        index, first, second = reference_hits(centers.astype(np.float32).astype(np.float64),
                                              radii.astype(np.float32).astype(np.float64),
                                              mins.astype(np.float32).astype(np.float64),
                                              maxs.astype(np.float32).astype(np.float64),
                                              origins.astype(np.float64), directions.astype(np.float64))
        expected = np.where(index < 0, raypick.INVALID_ID, index).astype(np.uint64)
        # A near-tie (two objects within 1e-4) may go either way in float; everything else must agree.
        with np.errstate(invalid="ignore"):
            decided = ~(np.isfinite(first) & (second - first < 1e-4 * np.maximum(1, first)))
        checked += int(decided.sum())
        agreed += int((hits["id"][decided] == expected[decided]).sum())
        hit = decided & (index >= 0)
        assert np.allclose(hits["distance"][hit], first[hit], rtol=1e-4, atol=1e-4)
        scene.close()
    assert checked > 11000
    assert agreed == checked


def test_python_threads_pick_at_once_with_the_serial_answers(context, camera):
    rng = np.random.default_rng(3)
    scene = context.scene()
    scene.add_spheres(rng.uniform(-10, 10, (500, 3)) + [0, 0, -30], rng.uniform(0.5, 2, 500), np.arange(500))
    scene.commit()
    xy = rng.uniform(0, 100, (20000, 2)).astype(np.float32)
    serial = scene.pick(camera, xy)
    results = [None] * 4

    def work(slot):
        results[slot] = scene.pick(camera, xy)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for result in results:
        assert result.tobytes() == serial.tobytes()  # bit-identical
    assert (serial["id"] != raypick.INVALID_ID).sum() > 1000


def test_large_worlds_double_placements_under_an_origin(context, camera):
    # Two 30 cm boxes side by side 1e7 m out: float32 cannot tell them apart there, double can.
    prototype = context.prototype()
    prototype.add_aabbs(np.array([[-0.15, -0.15, -0.15]]), np.array([[0.15, 0.15, 0.15]]), np.array([0]))
    prototype.commit()
    scene = context.scene()
    far = 1.0e7
    for id, x in ((1, far - 0.15), (2, far + 0.15)):
        placement = np.identity(4)  # float64: the double path
        placement[:3, 3] = (x, 0.0, -10.0)
        scene.add_instance(prototype, placement, id)
    scene.set_origin((far + 0.1, 0.0, 0.0))  # the camera is at the origin, 0.1 m right of the seam
    scene.commit()
    assert one(scene, camera)["id"] == 2
    low, high = scene.bounds(2)
    assert np.allclose(low, (-0.1, -0.15, -10.15), atol=1e-6) and np.allclose(high, (0.2, 0.15, -9.85), atol=1e-6)
    low_d, high_d = scene.bounds_d(2)
    assert low_d.dtype == np.float64 and abs(low_d[0] - far) < 1e-6 and abs(high_d[0] - (far + 0.3)) < 1e-6
    scene.set_origin((far - 0.1, 0.0, 0.0))
    scene.commit()
    assert one(scene, camera)["id"] == 1
    # A float32 matrix takes the float path: 1e7 + 0.15 rounds to 1e7, and the seam is lost.
    placement = np.identity(4, dtype=np.float32)
    placement[:3, 3] = (far + 0.15, 0.0, -10.0)
    scene.set_transform(2, placement)
    assert abs(scene.bounds_d(2)[0][0] - (far - 0.15)) < 1e-6  # centred on 1e7, not 1e7 + 0.15
    with pytest.raises(ValueError):
        scene.set_origin((0.0, math.nan, 0.0))
    with pytest.raises(ValueError):
        scene.set_origin((1.0, 2.0))


def test_pick_grid_is_pick_at_every_pixel_centre(context, camera):
    scene = context.scene()
    rng = np.random.default_rng(3)
    centers = rng.uniform((-8, -8, -30), (8, 8, -10), (400, 3)).astype(np.float32)
    scene.add_spheres(centers, rng.uniform(0.2, 1.0, 400).astype(np.float32), np.arange(1, 401, dtype=np.uint64))
    scene.commit()
    x, y, columns, rows = -3, 10, 90, 70  # past the viewport's left edge, not a multiple of 4
    cols, rws = np.meshgrid(np.arange(columns), np.arange(rows))
    xy = np.stack([x + cols.ravel() + 0.5, y + rws.ravel() + 0.5], axis=1).astype(np.float32)
    expected = scene.pick(camera, xy)
    grid = scene.pick_grid(camera, x, y, columns, rows)
    assert grid.shape == (rows, columns)
    assert grid.tobytes() == expected.tobytes()
    ids = scene.pick_grid(camera, x, y, columns, rows, ids_only=True)
    assert ids.dtype == np.uint64 and (ids.ravel() == expected["id"]).all()
    assert 0 < (ids != raypick.INVALID_ID).sum() < ids.size
    assert scene.pick_grid(camera, 0, 0, 0, 5).shape == (5, 0)
    with pytest.raises(ValueError):
        scene.pick_grid(camera, 0, 0, -1, 5)
    with pytest.raises(ValueError, match="more than 2\\^32 pixels"):
        scene.pick_grid(camera, 0, 0, 65536, 65537, ids_only=True)
