"""Views per second of fiatlux's render_views (colour + depth) against pyrender on OSMesa, the
usual headless choice, on the same mesh, size and cameras, in one run, rounds interleaved.

    bash scripts/bench_python.sh [MESH] [--width 640 --height 480 --views 32 --rounds 3]

(the script makes a venv of its own with pyrender, PyOpenGL >= 3.1.7 and this checkout's
fiatlux, and installs Debian's libosmesa6; pyrender is never a dependency of fiatlux).  Both
renderers run on the CPU here: fiatlux on Mesa's lavapipe, pyrender on Mesa's OSMesa (llvmpipe),
both with LP_NUM_THREADS threads.  Besides the speed it reports how far each frame is from
exact: fiatlux's coverage against its CPU reference, and the share of pixels where the two
renderers' silhouettes differ (so the views are the same views).
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")

import numpy as np  # noqa: E402

import fiatlux  # noqa: E402


def look_at_pose(eye, target, up):
    """Camera-to-world matrix of a camera at `eye` looking at `target` (OpenGL: -z forward)."""
    eye, target, up = (np.asarray(v, dtype=np.float64) for v in (eye, target, up))
    f = target - eye
    f /= np.linalg.norm(f)
    s = np.cross(f, up)
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2], pose[:3, 3] = s, u, -f, eye
    return pose


def time_views(render_all, rounds):
    """Median seconds of `render_all()` over `rounds` calls."""
    times = []
    for _ in range(rounds):
        t = time.perf_counter()
        render_all()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("mesh")
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    p.add_argument("--views", type=int, default=32)
    p.add_argument("--rounds", type=int, default=3)
    a = p.parse_args()
    w, h, n = a.width, a.height, a.views

    scene = fiatlux.Scene.load(a.mesh, aspect=w / h)
    cams = fiatlux.orbit(scene, n)
    gpu = fiatlux.Renderer(w, h)

    import pyrender
    import trimesh

    mesh = trimesh.load(a.mesh, force="mesh")
    ps = pyrender.Scene(ambient_light=np.full(3, 0.2))
    ps.add(pyrender.Mesh.from_trimesh(mesh, smooth=True))
    c0 = cams[0]
    camera = pyrender.PerspectiveCamera(yfov=np.radians(c0.fov_y_degrees), aspectRatio=w / h, znear=c0.near, zfar=c0.far)
    cam_node = ps.add(camera, pose=look_at_pose(c0.eye, c0.target, c0.up))
    light_node = ps.add(pyrender.DirectionalLight(intensity=3.0), pose=look_at_pose(c0.eye, c0.target, c0.up))
    offscreen = pyrender.OffscreenRenderer(w, h)
    poses = [look_at_pose(c.eye, c.target, c.up) for c in cams]

    def fiatlux_all():
        for out in gpu.render_views(scene, cams, outputs=("color", "depth")):
            assert out.color.shape == (h, w, 3)

    def pyrender_all():
        for pose in poses:
            ps.set_pose(cam_node, pose)
            ps.set_pose(light_node, pose)
            color, depth = offscreen.render(ps)
            assert color.shape == (h, w, 3)

    # Warm-up (pipelines, uploads, shader compiles), then interleaved rounds.
    fiatlux_all()
    pyrender_all()
    f_times, p_times = [], []
    for _ in range(a.rounds):
        f_times.append(time_views(fiatlux_all, 1))
        p_times.append(time_views(pyrender_all, 1))
    f, pr = statistics.median(f_times), statistics.median(p_times)

    # What each frame is worth: fiatlux's view 0 against its CPU reference, and the two
    # renderers' silhouettes against each other.
    ours = gpu.render(scene, camera=cams[0], outputs=("color", "ids"))
    ref = fiatlux.Renderer(w, h, backend="cpu").render(scene, camera=cams[0], outputs=("color", "ids"))
    coverage = int(((ours.ids == 0xFFFFFFFF) != (ref.ids == 0xFFFFFFFF)).sum())
    ps.set_pose(cam_node, poses[0])
    _, depth = offscreen.render(ps)
    silhouette = float(((depth > 0) != (ours.ids != 0xFFFFFFFF)).mean())

    threads = os.environ.get("LP_NUM_THREADS", "all cores")
    print(f"views of {os.path.basename(a.mesh)} ({scene.triangle_count} triangles) at {w}x{h}, colour + depth, "
          f"{n} orbit views a round, median of {a.rounds} interleaved rounds after a warm-up; "
          f"fiatlux on {gpu.device}, pyrender {pyrender.__version__} on OSMesa; LP_NUM_THREADS={threads}\n")
    print("| renderer | views/s | ms/view | exactness |")
    print("|---|---:|---:|---|")
    print(f"| fiatlux render_views | {n / f:.1f} | {1000 * f / n:.1f} | coverage of view 0 = the CPU reference's ({coverage} px differ) |")
    print(f"| pyrender, OSMesa | {n / pr:.1f} | {1000 * pr / n:.1f} | no reference; silhouette differs from fiatlux's on {100 * silhouette:.2f}% of pixels |")
    print(f"\nfiatlux / pyrender: {pr / f:.2f}x the views per second")


if __name__ == "__main__":
    main()
