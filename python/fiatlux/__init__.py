"""fiatlux: headless, exact triangle rendering in Vulkan compute shaders, into numpy arrays.

    import fiatlux
    scene = fiatlux.Scene.load("bunny.obj")
    r = fiatlux.Renderer(640, 480)
    out = r.render(scene, outputs=("color", "depth"))
    out.color   # (480, 640, 3) uint8
    out.depth   # (480, 640) float32, z/w in [0, 1], inf where nothing is drawn

Rendering runs on any Vulkan device, a CPU one (lavapipe) included, with no display and no GL;
``backend="cpu"`` runs the library's independent CPU reference instead, which the compute path
matches pixel by pixel.  Bad input raises :class:`Error` (a ``ValueError``) with the library's
one-line message.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable, Iterator, Optional, Sequence

import numpy as np

from . import _fiatlux
from ._fiatlux import Camera, Error, Material

__all__ = [
    "Camera",
    "DirectionalLight",
    "Error",
    "Material",
    "PointLight",
    "Renderer",
    "Result",
    "Scene",
    "SpotLight",
    "orbit",
]

OUTPUTS = ("color", "depth", "normals", "ids", "object_ids", "material_ids")


@dataclass
class PointLight:
    """A point light at ``position`` with rgb ``intensity`` and attenuation 1/(a + b d + c d^2)."""

    position: Sequence[float]
    intensity: Sequence[float] = (1.0, 1.0, 1.0)
    attenuation: Sequence[float] = (1.0, 0.0, 0.0)


@dataclass
class SpotLight:
    """A spot light at ``position`` aimed along ``direction``, a cone of half-angle
    ``cutoff_degrees`` with the falloff (s . v)^exponent inside it."""

    position: Sequence[float]
    direction: Sequence[float]
    intensity: Sequence[float] = (1.0, 1.0, 1.0)
    cutoff_degrees: float = 30.0
    exponent: float = 1.0
    attenuation: Sequence[float] = (1.0, 0.0, 0.0)


@dataclass
class DirectionalLight:
    """A directional light travelling along ``direction``."""

    direction: Sequence[float]
    intensity: Sequence[float] = (1.0, 1.0, 1.0)


def _vec3(v, what: str):
    a = np.asarray(v, dtype=np.float64)
    if a.shape != (3,):
        raise Error(f"{what} must have 3 components, not shape {a.shape}")
    return [float(x) for x in a]


def _array(a, shape_tail: tuple, dtype, what: str):
    """``a`` as a C-contiguous array of ``dtype`` with trailing shape ``shape_tail``; integers
    are checked to fit (no negative index becomes a huge one)."""
    arr = np.asarray(a)
    if arr.ndim != 1 + len(shape_tail) or arr.shape[1:] != shape_tail:
        want = "(N, " + ", ".join(str(s) for s in shape_tail) + ")"
        raise Error(f"{what} must have shape {want}, not {arr.shape}")
    if np.issubdtype(dtype, np.integer):
        if not np.issubdtype(arr.dtype, np.integer):
            raise Error(f"{what} must be integers, not {arr.dtype}")
        if arr.size and (arr.min() < 0 or arr.max() > np.iinfo(np.uint32).max):
            raise Error(f"{what} holds an index outside 0..2^32")
    elif not (np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer)):
        raise Error(f"{what} must be numbers, not {arr.dtype}")
    return np.ascontiguousarray(arr, dtype=dtype)


class Scene:
    """A scene: objects (meshes with materials and transforms), lights and a camera.

    ``Scene()`` is empty; :meth:`Scene.load` reads an OBJ or glTF file (framed and lit as
    ``fiatlux render FILE`` does) or a scene file (``.json``).
    """

    def __init__(self, _inner: Optional[_fiatlux.Scene] = None):
        self._inner = _inner if _inner is not None else _fiatlux.Scene()

    @staticmethod
    def load(path, aspect: float = 4.0 / 3.0) -> "Scene":
        """Loads ``path``; a mesh file is framed for the image aspect ratio ``aspect``."""
        return Scene(_fiatlux.Scene.load(str(path), aspect))

    @property
    def warnings(self) -> list:
        """What loading reported, one line each."""
        return self._inner.warnings

    @property
    def camera(self) -> Camera:
        return self._inner.camera

    @camera.setter
    def camera(self, camera: Camera) -> None:
        self._inner.camera = camera

    @property
    def ambient(self):
        return self._inner.ambient

    @ambient.setter
    def ambient(self, rgb) -> None:
        self._inner.ambient = _vec3(rgb, "ambient")

    @property
    def triangle_count(self) -> int:
        return self._inner.triangle_count

    @property
    def object_count(self) -> int:
        return self._inner.object_count

    def add_mesh(self, vertices, faces, normals=None, uvs=None, material=None, transform=None) -> int:
        """Adds a triangle mesh: ``vertices`` (N, 3), ``faces`` (M, 3) indices, counter-clockwise
        seen from the front (a ``trimesh.Trimesh``'s ``vertices`` and ``faces`` as they are);
        ``normals`` (N, 3) or None (computed from the faces as for an OBJ file); ``uvs`` (N, 2);
        a :class:`Material`; a 4x4 ``transform`` (row-major, object to world).  Returns the
        object's index."""
        v = _array(vertices, (3,), np.float32, "vertices")
        f = _array(faces, (3,), np.uint32, "faces")
        n = None if normals is None else _array(normals, (3,), np.float32, "normals")
        t = None if uvs is None else _array(uvs, (2,), np.float32, "uvs")
        m = None
        if transform is not None:
            m = np.ascontiguousarray(np.asarray(transform, dtype=np.float32))
            if m.shape != (4, 4):
                raise Error(f"transform must have shape (4, 4), not {m.shape}")
        return self._inner._add_mesh(v, f, n, t, material, m)

    def add_light(self, light) -> None:
        """Adds a :class:`PointLight`, :class:`SpotLight` or :class:`DirectionalLight`."""
        if isinstance(light, PointLight):
            self._inner._add_light(
                "point",
                _vec3(light.intensity, "intensity"),
                position=_vec3(light.position, "position"),
                attenuation=_vec3(light.attenuation, "attenuation"),
            )
        elif isinstance(light, SpotLight):
            self._inner._add_light(
                "spot",
                _vec3(light.intensity, "intensity"),
                position=_vec3(light.position, "position"),
                direction=_vec3(light.direction, "direction"),
                attenuation=_vec3(light.attenuation, "attenuation"),
                cutoff_degrees=float(light.cutoff_degrees),
                exponent=float(light.exponent),
            )
        elif isinstance(light, DirectionalLight):
            self._inner._add_light(
                "directional",
                _vec3(light.intensity, "intensity"),
                direction=_vec3(light.direction, "direction"),
            )
        else:
            raise Error(f"not a light: {light!r}")

    def __repr__(self) -> str:
        return repr(self._inner)


def orbit(scene: Scene, n: int) -> list:
    """The cameras of ``fiatlux render --orbit n``: ``n`` views around the vertical axis
    through the scene camera's target; view 0 is the scene's own camera."""
    return _fiatlux.orbit(scene._inner, n)


@dataclass
class Result:
    """One rendered view: the requested outputs as numpy arrays (None where not requested).

    ``color`` (H, W, 3) uint8 is a view of the frame's RGBA buffer (``rgba``); ``depth``
    (H, W) float32 is z/w, inf where nothing is drawn; ``normals`` (H, W, 3) float32 unit world
    normals, 0 where nothing is drawn; ``ids``, ``object_ids``, ``material_ids`` (H, W) uint32,
    0xFFFFFFFF where nothing is drawn.
    """

    rgba: Optional[np.ndarray] = None
    depth: Optional[np.ndarray] = None
    normals: Optional[np.ndarray] = None
    ids: Optional[np.ndarray] = None
    object_ids: Optional[np.ndarray] = None
    material_ids: Optional[np.ndarray] = None
    camera: Optional[Camera] = field(default=None, repr=False)

    @property
    def color(self) -> Optional[np.ndarray]:
        return None if self.rgba is None else self.rgba[..., :3]

    def _repr_png_(self) -> Optional[bytes]:
        if self.rgba is None:
            return None
        return _png(self.rgba)


def _png(rgba: np.ndarray) -> bytes:
    """A PNG of an (H, W, 4) uint8 image, written with zlib alone (no imaging dependency)."""
    import struct
    import zlib

    h, w, _ = rgba.shape
    raw = b"".join(b"\x00" + rgba[y].tobytes() for y in range(h))

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    header = struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


class Renderer:
    """Renders scenes at ``width`` x ``height`` on the compute path (``backend="gpu"``, any
    Vulkan device) or the CPU reference (``"cpu"``), ``samples`` per pixel (1, 2, 4, 8, 16).

    One renderer keeps the scene's geometry and textures on the device between frames, so
    rendering many views of one scene uploads it once.  The GIL is released while a frame
    renders.
    """

    def __init__(self, width: int, height: int, backend: str = "gpu", samples: int = 1):
        self._inner = _fiatlux.Renderer(width, height, backend, samples)

    width = property(lambda self: self._inner.width)
    height = property(lambda self: self._inner.height)
    backend = property(lambda self: self._inner.backend)
    device = property(lambda self: self._inner.device, doc="The device, in words.")

    def render(self, scene: Scene, camera: Optional[Camera] = None, outputs: Iterable[str] = ("color",)) -> Result:
        """Renders ``scene`` through ``camera`` (the scene's own by default); ``outputs`` is
        any of "color", "depth", "normals", "ids", "object_ids", "material_ids"."""
        if isinstance(outputs, str):
            outputs = (outputs,)
        names = list(outputs)
        arrays = self._inner._render(scene._inner, camera, names)
        return Result(camera=camera, **arrays)

    def render_views(
        self, scene: Scene, cameras: Iterable[Camera], outputs: Iterable[str] = ("color",)
    ) -> Iterator[Result]:
        """Renders ``scene`` through each camera in turn, yielding one :class:`Result` per view;
        the scene is uploaded once."""
        names = [outputs] if isinstance(outputs, str) else list(outputs)
        for camera in cameras:
            yield self.render(scene, camera, names)

    def __repr__(self) -> str:
        return f"Renderer({self.width}, {self.height}, backend={self.backend!r}, device={self.device!r})"
