"""The Python package against the command line and the library's own rules: the same pixels
as the CLI's files, scenes from arrays equal to scenes from files, errors instead of crashes,
the GIL released during a frame, and no memory growth.

The CLI comparisons need the `fiatlux` binary: FIATLUX_CLI names it (scripts/test.sh sets it).
"""

import os
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import fiatlux

REPO = Path(__file__).resolve().parents[2]
PYRAMID = REPO / "scenes" / "pyramid.obj"
LECTURE = REPO / "scenes" / "lecture-diffuse.json"
W, H = 160, 120


def cli():
    path = os.environ.get("FIATLUX_CLI")
    if not path or not Path(path).exists():
        pytest.skip("FIATLUX_CLI does not name the fiatlux binary")
    return path


def png_rgb(path):
    """The RGB pixels of an 8-bit RGBA PNG written by the CLI, decoded with zlib alone."""
    import struct
    import zlib

    data = Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, w, h = 8, b"", 0, 0
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos : pos + 4])
        kind, body = data[pos + 4 : pos + 8], data[pos + 8 : pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, colour = struct.unpack(">IIBB", body[:10])
            assert (depth, colour) == (8, 6), "an RGBA8 PNG"
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    stride = 4 * w
    out = np.zeros((h, stride), dtype=np.uint8)
    prev = np.zeros(stride, dtype=np.int32)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = np.frombuffer(raw, dtype=np.uint8, count=stride, offset=y * (stride + 1) + 1).astype(np.int32)
        cur = np.zeros(stride, dtype=np.int32)
        for x in range(stride):
            a = cur[x - 4] if x >= 4 else 0
            b = prev[x]
            c = prev[x - 4] if x >= 4 else 0
            if f == 0:
                p = 0
            elif f == 1:
                p = a
            elif f == 2:
                p = b
            elif f == 3:
                p = (a + b) // 2
            else:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            cur[x] = (line[x] + p) & 0xFF
        out[y] = cur
        prev = cur
    return out.reshape(h, w, 4)[..., :3]


@pytest.fixture(scope="module")
def gpu():
    return fiatlux.Renderer(W, H)


def test_the_arrays_are_the_cli_outputs_byte_for_byte(tmp_path, gpu):
    exe = cli()
    for source in (["--scene", str(LECTURE)], [str(PYRAMID)]):
        out = tmp_path / "c.png"
        args = [exe, "render", *source, "--width", str(W), "--height", str(H), "--out", str(out)]
        args += ["--depth", str(tmp_path / "d.npy"), "--normals", str(tmp_path / "n.npy"), "--ids", str(tmp_path / "i.npy")]
        subprocess.run(args, check=True, capture_output=True)
        path = source[-1]
        scene = fiatlux.Scene.load(path, aspect=W / H)
        r = gpu.render(scene, outputs=("color", "depth", "normals", "ids"))
        assert r.color.shape == (H, W, 3) and r.color.dtype == np.uint8
        assert np.array_equal(r.color, png_rgb(out)), path
        depth = np.load(tmp_path / "d.npy")
        assert r.depth.dtype == np.float32 and r.depth.tobytes() == depth.tobytes(), path
        normals = np.load(tmp_path / "n.npy")
        assert r.normals.shape == (H, W, 3) and r.normals.tobytes() == normals.tobytes(), path
        ids = np.load(tmp_path / "i.npy")
        assert r.ids.dtype == np.uint32 and np.array_equal(r.ids, ids), path


def obj_arrays(path):
    """Vertices and fan-triangulated faces of a plain OBJ file."""
    v, f = [], []
    for line in Path(path).read_text().splitlines():
        parts = line.split("#")[0].split()
        if parts and parts[0] == "v":
            v.append([float(x) for x in parts[1:4]])
        elif parts and parts[0] == "f":
            idx = [int(p.split("/")[0]) - 1 for p in parts[1:]]
            f += [[idx[0], idx[k], idx[k + 1]] for k in range(1, len(idx) - 1)]
    return np.array(v), np.array(f)


def test_a_mesh_from_arrays_renders_as_the_same_mesh_from_a_file(tmp_path, gpu):
    # A plain OBJ (no MTL) placed by a scene file, against the same arrays given to add_mesh
    # with the same default material, camera and light.
    v, f = obj_arrays(PYRAMID)
    obj = tmp_path / "p.obj"
    obj.write_text("".join(f"v {a} {b} {c}\n" for a, b, c in v) + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in f))
    camera = {"eye": [1.5, 2.0, 4.0], "target": [0, 0.5, 0], "up": [0, 1, 0], "fov_y_degrees": 45, "near": 0.1, "far": 50}
    light = {"type": "point", "position": [2, 4, 3], "intensity": [1, 1, 1], "attenuation": [1, 0, 0]}
    scene_file = tmp_path / "s.json"
    import json

    scene_file.write_text(json.dumps({
        "camera": camera, "ambient": [0.2, 0.2, 0.2], "lights": [light],
        "materials": {"m": {}}, "objects": [{"mesh": {"obj": str(obj)}, "material": "m"}],
    }))
    from_file = gpu.render(fiatlux.Scene.load(scene_file), outputs=("color", "ids"))
    s = fiatlux.Scene()
    s.camera = fiatlux.Camera(eye=camera["eye"], target=camera["target"], fov_y_degrees=45, near=0.1, far=50)
    s.ambient = (0.2, 0.2, 0.2)
    s.add_light(fiatlux.PointLight(position=light["position"]))
    s.add_mesh(v, f, material=fiatlux.Material())
    from_arrays = gpu.render(s, outputs=("color", "ids"))
    assert (from_file.ids != 0xFFFFFFFF).sum() > 1000
    assert np.array_equal(from_arrays.ids, from_file.ids)
    assert np.array_equal(from_arrays.color, from_file.color)


def test_the_gpu_and_the_cpu_reference_agree(gpu):
    scene = fiatlux.Scene.load(LECTURE)
    cpu = fiatlux.Renderer(W, H, backend="cpu")
    a = gpu.render(scene, outputs=("color", "ids"))
    b = cpu.render(scene, outputs=("color", "ids"))
    assert (a.ids != b.ids).mean() < 1e-3
    same = a.ids == b.ids
    assert np.abs(a.color.astype(int) - b.color.astype(int))[same].max() <= 1


def test_render_views_renders_each_camera_as_render_does(gpu):
    scene = fiatlux.Scene.load(PYRAMID, aspect=W / H)
    cams = fiatlux.orbit(scene, 4)
    assert len(cams) == 4 and cams[0].eye == scene.camera.eye
    views = list(gpu.render_views(scene, cams, outputs=("color", "depth")))
    assert len(views) == 4
    for cam, view in zip(cams, views):
        one = gpu.render(scene, camera=cam, outputs=("color", "depth"))
        assert np.array_equal(one.color, view.color) and one.depth.tobytes() == view.depth.tobytes()
    assert not np.array_equal(views[0].color, views[1].color)


def test_object_and_material_ids_and_png(gpu):
    scene = fiatlux.Scene.load(PYRAMID, aspect=W / H)
    r = gpu.render(scene, outputs=("color", "object_ids", "material_ids"))
    drawn = r.material_ids != 0xFFFFFFFF
    assert set(np.unique(r.material_ids[drawn])) <= {0, 1} and drawn.sum() > 100
    png = r._repr_png_()
    assert png.startswith(b"\x89PNG") and len(png) > 100
    assert r.depth is None


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: fiatlux.Scene.load("/nonexistent/model.obj"), "model.obj"),
        (lambda: fiatlux.Renderer(0, 10), "width"),
        (lambda: fiatlux.Renderer(10, 10, samples=3), "samples"),
        (lambda: fiatlux.Renderer(10, 10, backend="opengl"), "backend"),
        (lambda: fiatlux.Scene().add_mesh(np.zeros((3, 2)), [[0, 1, 2]]), "shape"),
        (lambda: fiatlux.Scene().add_mesh(np.eye(3), [[0.0, 1.0, 2.0]]), "integers"),
        (lambda: fiatlux.Scene().add_mesh(np.eye(3), [[0, 1, 3]]), "uses vertex 3"),
        (lambda: fiatlux.Scene().add_mesh(np.eye(3), [[0, -1, 2]]), "index"),
        (lambda: fiatlux.Scene().add_mesh(np.full((3, 3), np.nan), [[0, 1, 2]]), "finite"),
        (lambda: fiatlux.Scene().add_mesh(np.eye(3), np.zeros((0, 3), dtype=int)), "triangle"),
        (lambda: fiatlux.Scene().add_mesh(np.eye(3), [[0, 1, 2]], transform=np.eye(3)), "transform"),
        (lambda: fiatlux.Material(shading="glossy"), "shading"),
        (lambda: fiatlux.Scene().add_light("sun"), "light"),
    ],
)
def test_bad_input_raises_fiatlux_error(call, message):
    with pytest.raises(fiatlux.Error) as e:
        call()
    assert isinstance(e.value, ValueError)
    text = str(e.value)
    assert message in text and "\n" not in text, text


def test_an_unknown_output_is_an_error(gpu):
    with pytest.raises(fiatlux.Error, match="output"):
        gpu.render(fiatlux.Scene.load(PYRAMID), outputs=("colour",))


def test_the_gil_is_released_while_a_frame_renders():
    scene = fiatlux.Scene.load(LECTURE)
    slow = fiatlux.Renderer(1280, 960, backend="cpu")
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    start = time.perf_counter()
    t.start()
    slow.render(scene)
    end = time.perf_counter()
    done.set()
    t.join()
    during = [x for x in ticks if start < x < end]
    # A thread blocked on the GIL could not tick at all while the frame renders (the render is
    # one call into the extension); a free one ticks every millisecond it gets a core.
    assert len(during) >= 3, f"{len(during)} ticks in a {end - start:.3f} s render"


def rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def test_no_memory_growth_over_200_renders():
    scene = fiatlux.Scene.load(PYRAMID, aspect=4 / 3)
    r = fiatlux.Renderer(64, 48)
    for _ in range(20):
        r.render(scene, outputs=("color", "depth", "ids"))
    before = rss_bytes()
    for _ in range(200):
        r.render(scene, outputs=("color", "depth", "ids"))
    grown = rss_bytes() - before
    assert grown < 8 << 20, f"resident memory grew by {grown} bytes"
