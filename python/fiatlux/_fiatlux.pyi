"""Type stubs of the extension module behind the fiatlux package (see fiatlux/__init__.py)."""

from typing import Optional, Sequence

import numpy as np

class Error(ValueError):
    """A scene, mesh, camera or size that fiatlux refuses, with the library's one-line message."""

class Camera:
    def __init__(
        self,
        eye: Sequence[float] = ...,
        target: Sequence[float] = ...,
        up: Sequence[float] = ...,
        fov_y_degrees: float = 45.0,
        near: float = 0.1,
        far: float = 100.0,
        ortho_half_height: Optional[float] = None,
    ) -> None: ...
    @property
    def eye(self) -> list[float]: ...
    @property
    def target(self) -> list[float]: ...
    @property
    def up(self) -> list[float]: ...
    @property
    def fov_y_degrees(self) -> float: ...
    @property
    def near(self) -> float: ...
    @property
    def far(self) -> float: ...
    @property
    def ortho_half_height(self) -> Optional[float]: ...

class Material:
    def __init__(
        self,
        diffuse: Sequence[float] = ...,
        ambient: Optional[Sequence[float]] = None,
        specular: Sequence[float] = ...,
        shininess: float = 32.0,
        shading: str = "phong",
        two_sided: bool = False,
    ) -> None: ...

class Scene:
    def __init__(self) -> None: ...
    @staticmethod
    def load(path: str, aspect: float = ...) -> "Scene": ...
    @property
    def warnings(self) -> list[str]: ...
    camera: Camera
    ambient: list[float]
    @property
    def triangle_count(self) -> int: ...
    @property
    def object_count(self) -> int: ...
    def _add_mesh(
        self,
        vertices: np.ndarray,
        faces: np.ndarray,
        normals: Optional[np.ndarray] = None,
        uvs: Optional[np.ndarray] = None,
        material: Optional[Material] = None,
        transform: Optional[np.ndarray] = None,
    ) -> int: ...
    def _add_light(
        self,
        kind: str,
        intensity: Sequence[float],
        position: Optional[Sequence[float]] = None,
        direction: Optional[Sequence[float]] = None,
        attenuation: Sequence[float] = ...,
        cutoff_degrees: float = 30.0,
        exponent: float = 1.0,
    ) -> None: ...

class Renderer:
    def __init__(self, width: int, height: int, backend: str = "gpu", samples: int = 1) -> None: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def backend(self) -> str: ...
    @property
    def device(self) -> str: ...
    def _render(self, scene: Scene, camera: Optional[Camera] = None, outputs: list[str] = ...) -> dict[str, np.ndarray]: ...

def orbit(scene: Scene, n: int) -> list[Camera]: ...
