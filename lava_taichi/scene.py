"""A scene: what is built once before a run (parameters, fluid, solids), in plain Python.

Scene scripts in ``scenes/`` declare ``PARAMETERS`` (the names they use, with their defaults)
and ``build(params) -> Scene``; ``Simulation(scene)`` allocates exactly the Taichi fields
that scene needs. A scene never touches Taichi.
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType

import numpy as np

from .solids import Plane
from .parameters import Params


@dataclass
class Scene:
    name: str
    params: Params
    positions: np.ndarray
    velocities: np.ndarray | None = None
    planes: list[Plane] = field(default_factory=list)
    capacity: int | None = None

    def __post_init__(self):
        self.positions = np.ascontiguousarray(self.positions, dtype=np.float64).reshape(-1, 3)
        if self.velocities is None:
            self.velocities = np.zeros_like(self.positions)
        self.velocities = np.ascontiguousarray(self.velocities, dtype=np.float64).reshape(-1, 3)
        if self.velocities.shape != self.positions.shape:
            raise ValueError("velocities must have the shape of positions")
        if len(self.positions) == 0:
            raise ValueError(f"scene {self.name!r} holds no fluid particles: check its "
                             "geometry against particle_diameter")
        for plane in self.planes:
            inside = plane.signed_distance(self.positions) < 0
            if inside.any():
                raise ValueError(f"scene {self.name!r}: {int(inside.sum())} fluid particles "
                                 f"start inside the solid {plane}")


def load_script(path: str | Path) -> ModuleType:
    """Import a scene script (a file declaring PARAMETERS and build)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"scene script {path} does not exist")
    spec = importlib.util.spec_from_file_location(f"lava_taichi_scene_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    for name in ("PARAMETERS", "build"):
        if not hasattr(module, name):
            raise ValueError(f"scene script {path} lacks {name}")
    return module
