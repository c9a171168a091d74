"""bench/run's Python row: the raypick package against Open3D's RaycastingScene on the benchmark's
terrain (bench/scenes.cpp's grid, 1,000,000 triangles and more) and the same 1,048,576 rays.

raypick's scene.pick takes the clicks and the camera; scene.intersect and Open3D's cast_rays take
the very rays pick traces (unprojected here in double, checked against Camera.ray). Each call is
timed five times, alternating, after one warm-up that lets Open3D build its BVH; medians.
Usage: python_bench.py [--out DIR] [--grid N]
"""
import argparse
import json
import math
import os
import platform
import statistics
import time

import numpy as np

# Open3D's OpenMP threads otherwise spin for a while after each call, taking the cores from the
# raypick call that runs next in this process.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
import open3d as o3d  # noqa: E402

import raypick  # noqa: E402


def terrain(columns, size=1000.0, height=20.0):
    """bench/scenes.cpp's make_grid(columns, 1000, 20, 0), in float32 as there."""
    i = np.arange(columns, dtype=np.float32)
    x = size * (2.0 * i / (columns - 1) - 1)
    xx, zz = np.meshgrid(x, x)  # row j is z, column i is x
    u, w = xx * 1000 / size, zz * 1000 / size
    y = height * (-1 + 0.6 * np.sin(u * 0.013) * np.cos(w * 0.017) + 0.2 * np.sin(u * 0.07 + w * 0.05))
    vertices = np.stack([xx, y.astype(np.float32), zz], axis=-1).reshape(-1, 3).astype(np.float32)
    a = (np.arange(columns - 1)[:, None] * columns + np.arange(columns - 1)[None, :]).ravel().astype(np.uint32)
    b, c = a + 1, a + columns
    d = c + 1
    triangles = np.stack([a, c, b, b, c, d], axis=-1).reshape(-1, 3).astype(np.uint32)
    return vertices, triangles


def rays_of(camera, xy):
    """Each click's ray as raypick traces it: from the near plane towards the far one, unit length."""
    clip_to_world = np.linalg.inv(camera.projection.astype(np.float64) @ camera.view.astype(np.float64))
    x0, y0, width, height = camera.viewport.astype(np.float64)
    nx = 2 * (xy[:, 0] - x0) / width - 1
    ny = 1 - 2 * (xy[:, 1] - y0) / height

    def unproject(depth):
        h = np.stack([nx, ny, np.full_like(nx, depth), np.ones_like(nx)], axis=1) @ clip_to_world.T
        return h[:, :3] / h[:, 3:]

    near, far = unproject(-1.0), unproject(1.0)
    direction = far - near
    length = np.linalg.norm(direction, axis=1, keepdims=True)
    return near.astype(np.float32), (direction / length).astype(np.float32), length[:, 0]


def cpu_name():
    try:
        with open("/proc/cpuinfo") as cpuinfo:
            for line in cpuinfo:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", default="build/bench-report")
    parser.add_argument("--grid", type=int, default=708)
    parser.add_argument("--clicks", type=int, default=1048576)
    parser.add_argument("--closest", type=int, default=100000)
    args = parser.parse_args()

    vertices, triangles = terrain(args.grid)
    camera = raypick.Camera.look_at((0, 450, 650), (0, 0, -50), (0, 1, 0), 60, 1920, 1080, 0.5, 5000)
    rng = np.random.default_rng(7)
    xy = np.ascontiguousarray(rng.uniform((0, 0), (1920, 1080), (args.clicks, 2)).astype(np.float32))
    origins, directions, lengths = rays_of(camera, xy)
    for i in range(0, args.clicks, args.clicks // 16):  # the unprojection is raypick's
        ray = camera.ray(*xy[i])
        assert np.allclose(ray.origin, origins[i], atol=1e-3) and np.allclose(ray.direction, directions[i], atol=1e-5)
    tmax = lengths.astype(np.float32)

    with raypick.Context() as ctx, ctx.scene() as scene:
        start = time.perf_counter()
        scene.add_mesh(vertices, triangles, 1)
        scene.commit()
        raypick_build = time.perf_counter() - start
        o3d_scene = o3d.t.geometry.RaycastingScene()
        start = time.perf_counter()
        o3d_scene.add_triangles(o3d.core.Tensor(vertices), o3d.core.Tensor(triangles))
        o3d_rays = o3d.core.Tensor(np.concatenate([origins, directions], axis=1))
        o3d_scene.cast_rays(o3d_rays[:1])  # Open3D builds its BVH on the first cast
        o3d_build = time.perf_counter() - start

        packed = np.zeros(args.clicks, dtype=raypick.RAY_DTYPE)  # rp_ray records, read in place
        packed["origin"], packed["direction"], packed["tmax"] = origins, directions, tmax
        calls = {
            "raypick scene.pick": lambda: scene.pick(camera, xy),
            "raypick scene.intersect": lambda: scene.intersect(origins, directions, tmax=tmax),
            "raypick intersect(RAY_DTYPE)": lambda: scene.intersect(packed),
            "Open3D cast_rays": lambda: o3d_scene.cast_rays(o3d_rays),
        }
        results = {name: call() for name, call in calls.items()}  # warm-up, and the answers compared below
        assert results["raypick intersect(RAY_DTYPE)"].tobytes() == results["raypick scene.intersect"].tobytes()
        seconds = {name: [] for name in calls}
        for _ in range(5):
            for name, call in calls.items():
                start = time.perf_counter()
                call()
                seconds[name].append(time.perf_counter() - start)

        # The nearest surface: the same points to both, near and above the terrain.
        points = np.ascontiguousarray(
            rng.uniform((-990, -25, -990), (990, 40, 990), (args.closest, 3)).astype(np.float32))
        o3d_points = o3d.core.Tensor(points)
        nearest = {
            "raypick scene.closest_points": lambda: scene.closest_points(points),
            "Open3D compute_closest_points": lambda: o3d_scene.compute_closest_points(o3d_points),
        }
        nearest_results = {name: call() for name, call in nearest.items()}
        nearest_seconds = {name: [] for name in nearest}
        for _ in range(5):
            for name, call in nearest.items():
                start = time.perf_counter()
                call()
                nearest_seconds[name].append(time.perf_counter() - start)

    picked = results["raypick scene.pick"]
    o3d_t = results["Open3D cast_rays"]["t_hit"].numpy()
    o3d_t = np.where(o3d_t <= tmax, o3d_t, np.inf)  # raypick stops at the far plane
    both = (picked["id"] != raypick.INVALID_ID) & np.isfinite(o3d_t)
    agree_hit = float(np.mean((picked["id"] != raypick.INVALID_ID) == np.isfinite(o3d_t)))
    close = float(np.mean(np.abs(picked["distance"][both] - o3d_t[both]) <= 1e-3 * (1 + o3d_t[both])))

    medians = {name: statistics.median(s) for name, s in seconds.items()}
    baseline = medians["Open3D cast_rays"]
    rows = []
    cpu = cpu_name()
    print(f"Python: the raypick package against Open3D {o3d.__version__} ({cpu}, {os.cpu_count()} threads), "
          f"terrain of {len(triangles):,} triangles, {args.clicks:,} rays, medians of 5")
    for name, value in medians.items():
        rate = args.clicks / value / 1e6
        ratio = baseline / value
        rows.append({"name": name, "mrays_per_s": rate, "seconds": value, "vs_open3d": ratio})
        print(f"  {name:<28} {rate:8.2f} Mray/s   {1e3 * value:8.1f} ms   x{ratio:.2f} Open3D cast_rays")
    world_vs_clicks = medians["raypick scene.pick"] / medians["raypick scene.intersect"]
    packed_vs_clicks = medians["raypick scene.pick"] / medians["raypick intersect(RAY_DTYPE)"]
    print(f"  scene.intersect of the clicks' own rays x{world_vs_clicks:.3f} scene.pick of the clicks; "
          f"of them packed as RAY_DTYPE x{packed_vs_clicks:.3f}")
    print(f"  build: raypick add_mesh + commit {1e3 * raypick_build:.0f} ms, Open3D add_triangles + first cast "
          f"{1e3 * o3d_build:.0f} ms")
    print(f"  answers: hit or miss agree on {100 * agree_hit:.3f}% of rays; distances within 1e-3 relative on "
          f"{100 * close:.3f}% of the {int(both.sum()):,} both hit")
    ours = nearest_results["raypick scene.closest_points"]
    theirs = np.linalg.norm(nearest_results["Open3D compute_closest_points"]["points"].numpy() - points, axis=1)
    nearest_close = float(np.mean(np.abs(ours["distance"] - theirs) <= 1e-5 * np.maximum(1.0, theirs)))
    # Open3D measures in float: near the surface, at coordinates of 1000, that is 1e-4 or so.
    nearest_worst = float(np.max(np.abs(ours["distance"] - theirs)))
    nearest_medians = {name: statistics.median(s) for name, s in nearest_seconds.items()}
    nearest_base = nearest_medians["Open3D compute_closest_points"]
    print(f"  closest points, {args.closest:,} points:")
    for name, value in nearest_medians.items():
        rate = args.closest / value / 1e6
        rows.append({"name": name, "mpoints_per_s": rate, "seconds": value, "vs_open3d": nearest_base / value})
        print(f"  {name:<30} {rate:8.2f} Mpoint/s {1e3 * value:8.1f} ms   x{nearest_base / value:.2f} Open3D "
              f"compute_closest_points")
    print(f"  answers: distances within 1e-5 relative on {100 * nearest_close:.3f}% of the points; the largest "
          f"difference {nearest_worst:.2g} (Open3D's float, at coordinates of 1,000)")
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "python.json"), "w") as out:
        json.dump({"cpu": cpu, "open3d": o3d.__version__, "triangles": int(len(triangles)), "rays": args.clicks,
                   "rows": rows, "raypick_build_s": raypick_build, "open3d_build_s": o3d_build,
                   "hit_agreement": agree_hit, "distance_agreement": close,
                   "closest_distance_agreement": nearest_close, "closest_largest_difference": nearest_worst}, out,
                  indent=1)


if __name__ == "__main__":
    main()
