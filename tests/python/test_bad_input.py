"""Bad arrays are ValueError or TypeError before C sees them; C's refusals are raypick.Error
subclasses with rp_last_error's text; either way the scene is unchanged."""
import math

import numpy as np
import pytest

import raypick
from conftest import clicks


@pytest.fixture
def scene(context):
    scene = context.scene()
    scene.add_spheres(np.array([[0, 0, -10]]), np.array([1.0]), np.array([1]))
    scene.commit()
    return scene


def ids_seen(scene, camera):
    return scene.pick(camera, clicks(50, 50))["id"].tolist()


@pytest.mark.parametrize(
    "xy, error, words",
    [
        (np.array([[50, 50]], dtype=np.float64), TypeError, "xy must have dtype float32, got float64"),
        ([[50.0, 50.0]], TypeError, "xy must be a numpy array of float32, got list"),
        (np.zeros((2, 3), dtype=np.float32), ValueError, "xy must have shape (N, 2), got shape (2, 3)"),
        (np.zeros(4, dtype=np.float32), ValueError, "xy must have shape (N, 2)"),
        (np.zeros((8, 2), dtype=np.float32)[::2], ValueError, "xy must be C-contiguous"),
        (np.zeros((2, 4), dtype=np.float32)[:, :2], ValueError, "xy must be C-contiguous"),
    ],
)
def test_clicks_of_the_wrong_kind_are_refused_before_any_pick(scene, camera, xy, error, words):
    for call in (scene.pick, scene.pick_ids):
        with pytest.raises(error) as caught:
            call(camera, xy)
        assert words in str(caught.value)
    with pytest.raises(error):
        scene.pick_all(camera, xy, 2)
    with pytest.raises(error):
        raypick.pick_plane(camera, (0, 1, 0, 0), xy)


def test_mesh_arrays_must_be_the_exact_layout(scene, camera):
    vertices = np.zeros((3, 3), dtype=np.float32)
    with pytest.raises(TypeError, match="vertices must have dtype float32, got float64"):
        scene.add_mesh(vertices.astype(np.float64), np.array([[0, 1, 2]], dtype=np.uint32), 2)
    with pytest.raises(TypeError, match="triangles must have dtype uint32, got int64"):
        scene.add_mesh(vertices, np.array([[0, 1, 2]], dtype=np.int64), 2)
    with pytest.raises(ValueError, match=r"triangles must have shape \(N, 3\)"):
        scene.add_mesh(vertices, np.array([0, 1, 2], dtype=np.uint32), 2)
    with pytest.raises(ValueError, match="vertices must be C-contiguous"):
        scene.add_mesh(np.zeros((3, 6), dtype=np.float32)[:, ::2], np.array([[0, 1, 2]], dtype=np.uint32), 2)
    with pytest.raises(raypick.InvalidArgumentError, match=r"mesh.indices\[2\] \(triangle 0\) is 3"):
        scene.add_mesh(vertices, np.array([[0, 1, 3]], dtype=np.uint32), 2)
    scene.add_mesh(vertices, np.array([[0, 1, 2]], dtype=np.uint32), 2)  # id 2 was never taken


def test_shape_arrays_must_match_in_length_and_kind(scene, camera):
    with pytest.raises(ValueError, match="radii has 2 rows; the other arrays have 1"):
        scene.add_spheres(np.array([[0, 0, 0]]), np.array([1.0, 2.0]), np.array([5]))
    with pytest.raises(ValueError, match="ids holds a negative value"):
        scene.add_spheres(np.array([[0, 0, 0]]), np.array([1.0]), np.array([-5]))
    with pytest.raises(TypeError, match="ids must hold integers, got dtype float64"):
        scene.add_spheres(np.array([[0, 0, 0]]), np.array([1.0]), np.array([5.0]))
    with pytest.raises(TypeError, match="centers must hold real numbers"):
        scene.add_spheres(np.array([["a", "b", "c"]]), np.array([1.0]), np.array([5]))
    with pytest.raises(ValueError, match=r"maxs must have shape \(N, 3\)"):
        scene.add_aabbs(np.zeros((1, 3)), np.zeros((1, 2)), np.array([5]))
    with pytest.raises(ValueError, match=r"rotations must have shape \(N, 4\)"):
        scene.add_obbs(np.zeros((1, 3)), np.ones((1, 3)), np.zeros((1, 3)), np.array([5]))
    scene.commit()
    assert ids_seen(scene, camera) == [1]


def test_the_library_refusals_raise_its_error_with_its_message(scene, camera, tmp_path):
    with pytest.raises(raypick.InvalidOperationError) as caught:
        scene.add_spheres(np.array([[0, 0, -5], [0, 0, -3]]), np.array([1.0, 1.0]), np.array([7, 1]))
    assert caught.value.result == 2 and "spheres[1].id 1 (0x1) is already used" in str(caught.value)
    with pytest.raises(raypick.InvalidArgumentError) as caught:
        scene.add_spheres(np.array([[0, 0, -5]]), np.array([math.nan]), np.array([7]))
    assert isinstance(caught.value, ValueError) and "spheres[0].radius" in str(caught.value)
    with pytest.raises(raypick.InvalidArgumentError, match="pick_radius"):
        scene.pick(camera, clicks(50, 50), pick_radius=100)
    with pytest.raises(raypick.InvalidArgumentError, match="max_distance"):
        scene.pick(camera, clicks(50, 50), max_distance=-1)
    with pytest.raises(raypick.InvalidOperationError, match="42"):
        scene.remove(42)
    with pytest.raises(raypick.IoError) as caught:
        scene.add_gltf(tmp_path / "absent.gltf")
    assert "absent.gltf" in str(caught.value) and isinstance(caught.value, OSError)
    (tmp_path / "broken.gltf").write_text('{"asset": {"version": "2.0"}, "nodes": 3}')
    with pytest.raises(raypick.ParseError, match="nodes"):
        scene.add_gltf(tmp_path / "broken.gltf")
    singular = raypick.Camera(np.zeros((4, 4)), camera.projection, camera.viewport)
    with pytest.raises(raypick.InvalidArgumentError):
        scene.pick(singular, clicks(50, 50))
    with pytest.raises(raypick.InvalidArgumentError):
        singular.ray(50, 50)
    with pytest.raises(raypick.InvalidArgumentError):
        raypick.Camera(camera.view, camera.projection, camera.viewport, 64).ray(50, 50)
    with pytest.raises(raypick.InvalidArgumentError, match="plane"):
        raypick.pick_plane(camera, (0, 0, 0, 1), clicks(50, 50))
    # After all of that, the scene holds and answers exactly what it did.
    scene.commit()
    assert ids_seen(scene, camera) == [1]
    scene.add_spheres(np.array([[0, 0, -5]]), np.array([1.0]), np.array([7]))  # 7 is still free
    scene.commit()
    assert ids_seen(scene, camera) == [7]


def test_arguments_of_the_wrong_type(scene, camera):
    with pytest.raises(TypeError, match="camera must be a raypick.Camera"):
        scene.pick("camera", clicks(50, 50))
    with pytest.raises(ValueError, match=r"view must have shape \(4, 4\)"):
        raypick.Camera(np.identity(3), camera.projection, camera.viewport)
    with pytest.raises(ValueError, match=r"viewport must have shape \(4,\)"):
        raypick.Camera(camera.view, camera.projection, (0, 0, 100))
    with pytest.raises(TypeError, match="id must be an int"):
        scene.remove("1")
    with pytest.raises(ValueError, match="id must be in 0..2"):
        scene.remove(-1)
    with pytest.raises(ValueError, match="mode must be one of"):
        scene.select_rect(camera, (0, 0, 10, 10), "inside")
    with pytest.raises(ValueError, match="max_hits must be at least 1"):
        scene.pick_all(camera, clicks(50, 50), 0)
    with pytest.raises(TypeError, match="prototype must be a raypick.Prototype"):
        scene.add_instance(scene, np.identity(4), 5)
    with pytest.raises(ValueError, match="look_at needs"):
        raypick.Camera.look_at((0, 0, 0), (0, 0, 0), (0, 1, 0), 60, 10, 10, 0.1, 10)
    with pytest.raises(ValueError, match="look_at needs 0 < fov_y < 180"):
        raypick.Camera.look_at((0, 0, 0), (0, 0, -1), (0, 1, 0), 200, 10, 10, 0.1, 10)


def test_closed_handles_refuse_every_call(context, camera):
    with context.scene() as scene:
        pass
    with pytest.raises(ValueError, match="this raypick.Scene is closed"):
        scene.pick(camera, clicks(50, 50))
    with pytest.raises(ValueError, match="closed"):
        scene.commit()
    scene.close()  # twice is harmless
    other = raypick.Context(threads=1)
    kept = other.scene()
    other.close()  # a scene keeps what it needs of its context
    kept.add_spheres(np.array([[0, 0, -10]]), np.array([1.0]), np.array([1]))
    kept.commit()
    assert ids_seen(kept, camera) == [1]
    with pytest.raises(ValueError, match="this raypick.Context is closed"):
        other.scene()
    kept.close()


def test_the_context_runs_on_the_threads_and_isa_asked_for():
    with raypick.Context(threads=1, embree_config="isa=sse4.2") as ctx:
        assert ctx.info == {"thread_count": 1, "isa": "sse4.2", "memory_limit": 0}
        assert ctx.memory_usage >= 0


@pytest.mark.parametrize(
    "call, error, words",
    [
        # ctypes truncated these silently: mode 2**40 and 1.5 ran as TOUCHING, 2**32 + 1 threads
        # as one, a memory limit of 2**64 + 64 as 64 bytes.
        (lambda s, c: s.select_rect(c, (0, 0, 10, 10), 2**40), ValueError, "mode must be SELECT_TOUCHING"),
        (lambda s, c: s.select_rect(c, (0, 0, 10, 10), 1.5), TypeError, "mode must be an int, got float"),
        (lambda s, c: s.select_rect(c, (0, 0, 10, 10), -1), ValueError, "mode must be"),
        (lambda s, c: s.select_rect(c, (0, 0, 10, 10), True), TypeError, "mode must be an int, got bool"),
        (lambda s, c: raypick.Context(threads=2**32 + 1), ValueError, r"threads must be in 0..1024"),
        (lambda s, c: raypick.Context(threads=1025), ValueError, r"threads must be in 0..1024"),
        (lambda s, c: raypick.Context(threads=-1), ValueError, "threads must be"),
        (lambda s, c: raypick.Context(threads=2.0), TypeError, "threads must be an int, got float"),
        (lambda s, c: raypick.Context(memory_limit=2**64 + 64), ValueError, r"memory_limit must be in 0..2\*\*64-1"),
        (lambda s, c: raypick.Context(memory_limit=-1), ValueError, "memory_limit must be"),
        (lambda s, c: raypick.Context(memory_limit=1e9), TypeError, "memory_limit must be an int, got float"),
        (lambda s, c: s.pick_all(c, clicks(50, 50), 2**64), ValueError, "max_hits must be at least 1"),
        (lambda s, c: s.pick_all(c, clicks(50, 50), 2.0), TypeError, "max_hits must be an int"),
        (lambda s, c: s.pick(c, clicks(50, 50), mask=2**32), ValueError, "mask must fit in 32 bits"),
        (lambda s, c: s.pick(c, clicks(50, 50), flags=1.0), TypeError, "flags must be an int"),
        (lambda s, c: s.set_mask(1, 2**40), ValueError, "mask must fit in 32 bits"),
        (lambda s, c: s.remove(2**64), ValueError, "id must be in 0..2"),
        (lambda s, c: s.add_gltf("x.gltf", base_id=-5), ValueError, "base_id must be in 0..2"),
        (lambda s, c: raypick.Camera(c.view, c.projection, c.viewport, flags=2**33), ValueError, "flags must fit"),
    ],
)
def test_integers_out_of_range_or_of_the_wrong_type_are_refused_naming_the_argument(scene, camera, call, error, words):
    with pytest.raises(error, match=words):
        call(scene, camera)
    assert ids_seen(scene, camera) == [1]


def test_integers_at_the_edges_of_their_range_are_taken():
    with raypick.Context(threads=1024, memory_limit=2**64 - 1) as ctx:
        assert ctx.info["thread_count"] == 1024
        assert ctx.info["memory_limit"] == 2**64 - 1
    with raypick.Context(threads=np.uint32(1)) as ctx:
        assert ctx.info["thread_count"] == 1
