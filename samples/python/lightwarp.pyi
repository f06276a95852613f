"""lightwarp: light warping (Vergne et al. 2009) and its render graph, headless, from Python.

Type stub of the compiled module (samples/python/module.cpp); docs/python.md.
"""
import os
from typing import Any, Iterable, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

PathLike = Union[str, os.PathLike]
Vec3 = Sequence[float]

class Error(RuntimeError):
    """Bad input or a failed render: the one-line message `lightwarp render` prints."""

class Mesh:
    """A triangle mesh from numpy arrays, checked when made."""
    def __init__(self, positions: npt.ArrayLike, indices: npt.ArrayLike, normals: Optional[npt.ArrayLike] = None,
                 colors: Optional[npt.ArrayLike] = None) -> None: ...
    @property
    def vertex_count(self) -> int: ...
    @property
    def triangle_count(self) -> int: ...

class Result:
    """What a render returns; every array is float32 and owned by Python."""
    image: npt.NDArray[np.float32]            # (H, W, 4) in [0, 1], tone mapped
    aovs: dict[str, npt.NDArray[np.float32]]  # (H, W, 4) linear, by the names asked for
    report: dict[str, Any]                    # the `render --report` JSON
    compare: Optional[dict[str, Any]]         # its compare section, keyed by technique, when comparing

class Session:
    """A device, a scene and a graph kept between renders."""
    def __init__(self, model: Union[PathLike, Mesh] = "default", env: Union[None, PathLike, npt.ArrayLike] = None,
                 width: int = 800, height: int = 600, *, camera: Optional[str] = None, eye: Optional[Vec3] = None,
                 target: Optional[Vec3] = None, fov: Optional[float] = None, ortho_height: Optional[float] = None,
                 up: Optional[str] = None, params: Optional[dict[str, Any]] = None,
                 graph: Union[None, PathLike, dict[str, Any]] = None, vertex_colors: bool = True,
                 compare: Union[bool, Sequence[str]] = False, matched: bool = False,
                 target_contrast: Optional[float] = None, validation: bool = False,
                 device: Optional[str] = None) -> None: ...
    def render(self, frames: int = 1, aovs: Iterable[str] = (), accumulate: bool = False) -> Result: ...
    def set(self, name: str, value: Any) -> None: ...
    def get(self, name: str) -> Any: ...
    def camera(self, *, eye: Optional[Vec3] = None, target: Optional[Vec3] = None, fov: Optional[float] = None,
               ortho_height: Optional[float] = None) -> dict[str, Any]: ...
    @property
    def stats(self) -> dict[str, int]: ...
    @property
    def closed(self) -> bool: ...
    def close(self) -> None: ...
    def __enter__(self) -> "Session": ...
    def __exit__(self, *exc: object) -> None: ...

def render(model: Union[PathLike, Mesh] = "default", env: Union[None, PathLike, npt.ArrayLike] = None, width: int = 800,
           height: int = 600, frames: int = 1, *, camera: Optional[str] = None, eye: Optional[Vec3] = None,
           target: Optional[Vec3] = None, fov: Optional[float] = None, ortho_height: Optional[float] = None,
           up: Optional[str] = None, params: Optional[dict[str, Any]] = None,
           graph: Union[None, PathLike, dict[str, Any]] = None, aovs: Iterable[str] = (),
           compare: Union[bool, Sequence[str]] = False, matched: bool = False, target_contrast: Optional[float] = None,
           vertex_colors: bool = True, validation: bool = False, device: Optional[str] = None) -> Result: ...

def nodes() -> list[dict[str, Any]]: ...
