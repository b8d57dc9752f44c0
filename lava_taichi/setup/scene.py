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

from .. import capacity
from ..discretization import support_radius
from ..errors import SceneError, TerrainError
from ..parameters import Params
from .solids import Plane
from .terrain import Heightfield
from .vents import Emission, Vent


@dataclass
class Scene:
    """Parameters, initial fluid, solids (planes, a terrain), vents and the domain.

    ``domain = (x_min, x_max, y_min, y_max, z_min)``: particles leaving it are removed and
    counted (a terrain scene's domain is its map window). ``gravity_direction`` is the unit
    vector gravity acts along, (0, 0, -1) in every scene script (z up); a turned one lets a test
    turn a whole scene, its gravity with it, and check that the answer turns too. ``period``
    makes the x and/or y axis periodic with that length (m; 0: open): the lava lives in
    [0, L) along it and what leaves one face enters the other (a film, a two-dimensional
    current), so it needs at least three support radii and no solid or vent facing it.
    """

    name: str
    params: Params
    positions: np.ndarray
    velocities: np.ndarray | None = None
    planes: list[Plane] = field(default_factory=list)
    terrain: Heightfield | None = None
    vents: list[Vent] = field(default_factory=list)
    domain: tuple[float, float, float, float, float] | None = None
    capacity: int | None = None
    gravity_direction: tuple[float, float, float] = (0.0, 0.0, -1.0)
    period: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self):
        direction = np.asarray(self.gravity_direction, dtype=float)
        if direction.shape != (3,) or not np.linalg.norm(direction) > 0:
            raise SceneError(f"gravity_direction = {self.gravity_direction} must be a non-zero "
                             "3-vector")
        self.gravity_direction = tuple(direction / np.linalg.norm(direction))
        self.positions = np.ascontiguousarray(self.positions, dtype=np.float64).reshape(-1, 3)
        self._check_period()
        if self.velocities is None:
            self.velocities = np.zeros_like(self.positions)
        self.velocities = np.ascontiguousarray(self.velocities, dtype=np.float64).reshape(-1, 3)
        if self.velocities.shape != self.positions.shape:
            raise SceneError("velocities must have the shape of positions")
        if len(self.positions) == 0 and not self.vents:
            raise SceneError(f"scene {self.name!r} holds no fluid particles and no vent: check "
                             "its geometry against particle_diameter")
        if self.terrain is not None and self.domain is None:
            x_min, x_max, y_min, y_max = self.terrain.bounds
            self.domain = (x_min, x_max, y_min, y_max, float(self.terrain.z.min()) - 100.0)
        for vent in self.vents:
            if self.terrain is not None and not self.terrain.contains(vent.x, vent.y):
                raise TerrainError(f"the vent at ({vent.x:g}, {vent.y:g}) m lies off the terrain "
                                 f"(x {self.terrain.bounds[0]:g}..{self.terrain.bounds[1]:g}, "
                                 f"y {self.terrain.bounds[2]:g}..{self.terrain.bounds[3]:g} m)")
        emitted = sum(Emission(vent, self.params.particle_diameter).expected_particles(
            self.params.end_time) for vent in self.vents)
        capacity.check(len(self.positions) + emitted, self.params.particle_diameter,
                       f"scene {self.name!r} to t = {self.params.end_time:g} s",
                       self.params.max_neighbours, self.params.gradient_correction)
        for plane in self.planes:
            inside = plane.signed_distance(self.positions) < 0
            if inside.any():
                raise SceneError(f"scene {self.name!r}: {int(inside.sum())} fluid particles "
                                 f"start inside the solid {plane}")

    def _check_period(self) -> None:
        period = np.asarray(self.period, dtype=float)
        if period.shape != (3,) or period[2] != 0 or (period < 0).any():
            raise SceneError(f"period = {self.period}: give (L_x, L_y, 0) with L >= 0 m (0: an "
                             "open axis; z cannot be periodic)")
        smallest = 3.0 * support_radius(self.params.particle_diameter)
        for k, (axis, length) in enumerate(zip("xy", period[:2])):
            if length == 0:
                continue
            if length < smallest:
                raise SceneError(f"period along {axis} = {length:g} m is shorter than three "
                                 f"support radii ({smallest:g} m at particle_diameter = "
                                 f"{self.params.particle_diameter:g} m)")
            if self.vents:
                raise SceneError(f"scene {self.name!r} has a vent and a periodic {axis} axis: "
                                 "a vent's conduit cannot wrap")
            outside = (self.positions[:, k] < 0) | (self.positions[:, k] >= length)
            if outside.any():
                raise SceneError(f"scene {self.name!r}: {int(outside.sum())} fluid particles lie "
                                 f"outside [0, {length:g}) m along its periodic {axis} axis")
        if period.any() and self.terrain is not None:
            raise SceneError(f"scene {self.name!r}: a terrain cannot be periodic")
        self.period = tuple(float(length) for length in period)

    def solids_record(self) -> dict:
        """The solids as ``solids.json`` records them and renderers and exporters read them:
        the planes, the size to draw them at (``extent``: four times the initial fluid, else
        the vent's window, else 10 m) and the first vent (the terrain has its own file)."""
        p = self.params
        if len(self.positions):
            extent = 4.0 * float(np.ptp(self.positions, axis=0).max() + p.particle_diameter)
        else:
            extent = 2.0 * float(p.domain_half_width) if "domain_half_width" in p else 10.0
        record = {"planes": [{"point": list(plane.point), "normal": list(plane.normal)}
                             for plane in self.planes], "extent": extent}
        if self.vents:
            record["vent"] = self.vents[0].describe()
        return record

    def source_speed(self) -> float:
        """The fastest speed the scene gives its lava: vents and initial velocities (m/s)."""
        speeds = [vent.velocity for vent in self.vents]
        if len(self.velocities):
            speeds.append(float(np.linalg.norm(self.velocities, axis=1).max()))
        return max(speeds, default=0.0)


def vent_scene(name: str, params: Params, terrain: Heightfield | None = None,
               planes: list[Plane] | None = None) -> Scene:
    """A scene fed by one vent at (vent_x, vent_y) on a terrain (cropped to the window
    domain_half_width around the vent) or on a plane (the first of ``planes``)."""
    p = params
    if terrain is not None:
        if not terrain.contains(p.vent_x, p.vent_y):
            x_min, x_max, y_min, y_max = terrain.bounds
            raise TerrainError(f"vent_x, vent_y = ({p.vent_x:g}, {p.vent_y:g}) m lies off the "
                             f"terrain (x {x_min:g}..{x_max:g} m, y {y_min:g}..{y_max:g} m)")
        terrain = terrain.crop(p.vent_x, p.vent_y, p.domain_half_width)
        surface = terrain.height
        domain = None
    else:
        surface = planes[0].height
        half = p.domain_half_width
        z = float(surface(p.vent_x, p.vent_y))
        domain = (p.vent_x - half, p.vent_x + half, p.vent_y - half, p.vent_y + half, z - half)
    vent = Vent(p.vent_x, p.vent_y, float(surface(p.vent_x, p.vent_y)), p.vent_radius,
                p.vent_velocity, surface=surface)
    return Scene(name, p, np.zeros((0, 3)), planes=list(planes or []), terrain=terrain,
                 vents=[vent], domain=domain)


# The flank and vent of the paper's models 1 and 2 (its sections 4.1-4.2): 8 km x 8 km, a vent of
# radius 15 m with u_c = 0.1 m/s (~71 m^3/s), particles of 0.5 m, dt <= 0.01 s; and the preview
# both scenes share (coarse particles, 4 minutes of eruption).
FLANK_PARAMETERS = {
    "particle_diameter": 0.5, "vent_radius": 15.0, "vent_velocity": 0.1, "vent_x": 4000.0,
    "vent_y": 1200.0, "domain_half_width": 1500.0, "terrain_size": 8000.0, "terrain_cell": 20.0,
    "terrain_relief": 800.0, "terrain_roughness": 0.08, "terrain_seed": 1, "max_time_step": 0.01,
}
FLANK_PREVIEW = {"particle_diameter": 2.5, "vent_radius": 12.5, "end_time": 240.0,
                 "snapshot_interval": 20.0, "max_time_step": 0.1, "domain_half_width": 600.0}
# Model 2's lava made similar and smaller (setup/similarity.py: its tau/t0 and r/l, 8 particles of
# 0.05 m through the depth scale h0 = 0.40 m, 90 s = 41 t0), which the scenes channel_on_slope and
# model2_similar both erupt.
SIMILAR_MODEL2_LAVA = {"particle_diameter": 0.05, "rheology": "age", "viscosity": 1e3,
                       "viscosity_rate": 300.0, "vent_radius": 0.42, "vent_velocity": 0.4,
                       "end_time": 90.0, "snapshot_interval": 3.0}


def flank_scene(name: str, params: Params) -> Scene:
    """A vent on the synthetic volcano flank of models 1 and 2."""
    from .synthetic_volcanoes import volcano_flank

    terrain = volcano_flank(params.terrain_size, params.terrain_cell, params.terrain_relief,
                            params.terrain_roughness, seed=params.terrain_seed)
    return vent_scene(name, params, terrain=terrain)


def load_script(path: str | Path) -> ModuleType:
    """Import a scene script (a file declaring PARAMETERS and build); a syntax error in it is a
    SceneError ``file:line: message``, as the command line tells a user's mistakes, not
    Python's traceback."""
    path = Path(path)
    if not path.is_file():
        raise SceneError(f"scene script {path} does not exist")
    spec = importlib.util.spec_from_file_location(f"lava_taichi_scene_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(module)
    except SyntaxError as error:
        where = f"{error.filename or path}:{error.lineno}" if error.lineno else str(path)
        line = f" ({error.text.strip()})" if error.text and error.text.strip() else ""
        raise SceneError(f"{where}: {error.msg}{line}: the scene script does not parse; fix "
                         "it and run again") from None
    for name in ("PARAMETERS", "build"):
        if not hasattr(module, name):
            raise SceneError(f"scene script {path} lacks {name}")
    return module
