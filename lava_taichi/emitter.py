"""Vent emitter (SPEC section 4): lava enters through a disk at a prescribed velocity.

On the vent the velocity is prescribed, u = u_c n (n the vent's unit normal, upward), so the
volume flux is u_c times the vent area. New lava enters as layers of particles one diameter
thick: each layer is a hexagonal lattice of areal density 1/d^2 on the disk, and a layer is
added whenever the emitted volume falls one layer behind u_c A t, so that the particle volume
emitted follows u_c A t to within one layer. Freshly emitted particles keep the prescribed
velocity until they have risen one support radius above the vent (the inflow region), and
then join the flow.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Vent:
    """A circular vent; lava rises through it along ``normal`` (vertical, as a conduit)."""

    x: float
    y: float
    z: float                      # height of the vent's centre on the surface
    radius: float                 # m
    velocity: float               # u_c, m/s
    normal: tuple[float, float, float] = (0.0, 0.0, 1.0)
    surface: Callable | None = field(default=None, compare=False, repr=False)  # z(x, y)

    @property
    def area(self) -> float:
        return math.pi * self.radius**2

    @property
    def flux(self) -> float:
        """Volume flux u_c A (m^3/s)."""
        return self.velocity * self.area

    def describe(self) -> dict:
        return {"x": self.x, "y": self.y, "z": self.z, "radius": self.radius,
                "velocity": self.velocity, "normal": list(self.normal)}


def layer_sites(vent: Vent, d: float) -> np.ndarray:
    """One emission layer: a hexagonal lattice of area d^2 per site inside the vent disk, half a
    diameter above the vent surface (above the local ground where the vent knows its surface,
    so a vent on a slope follows it), in world coordinates."""
    spacing = d * math.sqrt(2.0 / math.sqrt(3.0))  # hexagon cell area = d^2
    rows = np.arange(-vent.radius, vent.radius + spacing, spacing * math.sqrt(3.0) / 2.0)
    sites = []
    for k, v in enumerate(rows):
        shift = 0.5 * spacing if k % 2 else 0.0
        u = np.arange(-vent.radius - shift, vent.radius + spacing, spacing) + shift
        sites.extend((a, v) for a in u)
    sites = np.array(sites)
    sites = sites[np.hypot(sites[:, 0], sites[:, 1]) <= vent.radius]
    if len(sites) == 0:
        raise ValueError(f"vent_radius = {vent.radius:g} m is smaller than a particle: the vent "
                         f"holds no particle at particle_diameter = {d:g} m")
    n = np.asarray(vent.normal, dtype=float)
    n /= np.linalg.norm(n)
    e1 = np.cross(n, (0.0, 1.0, 0.0) if abs(n[1]) < 0.9 else (1.0, 0.0, 0.0))
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    centre = np.array([vent.x, vent.y, vent.z]) + 0.5 * d * n
    points = centre + sites[:, :1] * e1 + sites[:, 1:2] * e2
    if vent.surface is not None:
        points[:, 2] = vent.surface(points[:, 0], points[:, 1]) + 0.5 * d
    return points


class Emission:
    """How many layers are due: the schedule that keeps emitted volume at u_c A t."""

    def __init__(self, vent: Vent, d: float):
        self.vent = vent
        self.d = d
        self.sites = layer_sites(vent, d)
        self.layer_volume = len(self.sites) * d**3
        self.emitted_volume = 0.0

    def layers_due(self, t: float) -> int:
        """Layers to add so that emitted volume stays within one layer of the flux times t."""
        target = self.vent.flux * t
        due = int(math.floor((target - self.emitted_volume) / self.layer_volume + 1e-9))
        return max(due, 0)

    def take(self, layers: int, t: float) -> np.ndarray:
        """Sites of ``layers`` new layers, stacked one diameter apart along the vent normal,
        the oldest highest (it would have risen that far since it was due)."""
        n = np.asarray(self.vent.normal) / np.linalg.norm(self.vent.normal)
        stack = [self.sites + (layers - 1 - k) * self.d * n for k in range(layers)]
        self.emitted_volume += layers * self.layer_volume
        return np.concatenate(stack) if stack else np.zeros((0, 3))

    def expected_particles(self, duration: float) -> int:
        return int(math.ceil(self.vent.flux * duration / self.layer_volume) + 1) * len(self.sites)
