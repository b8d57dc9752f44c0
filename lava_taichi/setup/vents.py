"""Vent emitter (the paper's section 2): lava enters through a disk at a prescribed velocity.

On the vent the velocity is prescribed, u = u_c n (n the vent's unit normal, upward), so the
volume flux is u_c times the vent area. Below the vent lies a conduit one support radius deep:
the ground is open there, and conduit particles move at the prescribed velocity, so lava just
above the vent has a full kernel support of lava below it (an inflow buffer). The conduit holds
the body-centred cubic lattice the rest of the lava is sampled on (sampling.py): square layers
of spacing a = (2 d^3)^(1/3), half a layer apart and shifted by (a/2, a/2) on alternate layers,
so fluid leaving the vent stacks as the lattice does and layers cannot slip into each other's
gaps. Layer k leaves the conduit when the volume Q t (Q = u_c A) reaches the volume of the
layers 0..k, centred a/4 above the vent surface (as the lowest lattice layer above a floor),
so the emitted volume follows Q t within one layer.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .. import capacity
from ..discretization import bcc_cube_edge, support_radius
from ..errors import SceneError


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


def layer_sites(vent: Vent, d: float, parity: int = 0) -> np.ndarray:
    """Sites of one lattice layer on the vent disk, its centre a/4 above the vent surface (the
    local ground where the vent knows its surface, so a vent on a slope follows it); odd layers
    are shifted by half a lattice spacing."""
    a = bcc_cube_edge(d)
    capacity.check(math.pi * (vent.radius / a) ** 2, d, f"one layer of a vent of radius "
                   f"{vent.radius:g} m")
    shift = 0.5 * a * (parity % 2)
    grid = np.arange(-vent.radius - a, vent.radius + a, a)
    u, v = np.meshgrid(grid + shift, grid + shift, indexing="ij")
    sites = np.stack([u.ravel(), v.ravel()], axis=1)
    sites = sites[np.hypot(sites[:, 0], sites[:, 1]) <= vent.radius]
    if len(sites) == 0:
        raise SceneError(f"vent_radius = {vent.radius:g} m is smaller than a particle: the vent "
                         f"holds no particle at particle_diameter = {d:g} m")
    n = np.asarray(vent.normal, dtype=float)
    n /= np.linalg.norm(n)
    e1 = np.cross(n, (0.0, 1.0, 0.0) if abs(n[1]) < 0.9 else (1.0, 0.0, 0.0))
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    centre = np.array([vent.x, vent.y, vent.z]) + 0.25 * a * n
    points = centre + sites[:, :1] * e1 + sites[:, 1:2] * e2
    if vent.surface is not None:
        points[:, 2] = vent.surface(points[:, 0], points[:, 1]) + 0.25 * a
    return points


class Emission:
    """The conduit of one vent: which layers enter when, where they are, when they leave it."""

    def __init__(self, vent: Vent, d: float):
        self.vent = vent
        self.d = d
        self.normal = np.asarray(vent.normal, dtype=float) / np.linalg.norm(vent.normal)
        self.layers = [layer_sites(vent, d, 0), layer_sites(vent, d, 1)]
        self.spacing = 0.5 * bcc_cube_edge(d)  # between layers
        # a layer rises from one support radius below the surface to a/4 above it
        self.rise_time = (support_radius(d) + 0.5 * self.spacing) / vent.velocity
        self.entered = 0

    def layer_volume(self, k: int) -> float:
        return len(self.layers[k % 2]) * self.d**3

    def _volume_of_layers(self, count: int) -> float:
        """Volume of layers 0 .. count - 1 (they alternate between the two lattice layers)."""
        pairs, odd = divmod(count, 2)
        return pairs * (self.layer_volume(0) + self.layer_volume(1)) + odd * self.layer_volume(0)

    def release_time(self, k: int) -> float:
        """When layer k leaves the conduit: Q t reaches the volume of layers 0..k."""
        return self._volume_of_layers(k + 1) / self.vent.flux

    def due(self, t: float) -> list[tuple[np.ndarray, float]]:
        """The layers that have entered the conduit by time t and are not yet placed, as
        (sites at time t, release time); those due before t = 0 fill the conduit at the start,
        where they would be by then."""
        layers = []
        while self.release_time(self.entered) - self.rise_time <= t + 1e-12:
            release = self.release_time(self.entered)
            still_to_rise = self.vent.velocity * (release - t)
            layers.append((self.layers[self.entered % 2] - still_to_rise * self.normal, release))
            self.entered += 1
        return layers

    def emitted_volume(self, t: float) -> float:
        """Volume that has left the conduit by time t (in constant time: it is read every step)."""
        pair = self.layer_volume(0) + self.layer_volume(1)
        released = 2 * int(self.vent.flux * max(t, 0.0) / pair)  # a guess, then the exact test
        while self.release_time(released) <= t + 1e-12:
            released += 1
        while released > 0 and self.release_time(released - 1) > t + 1e-12:
            released -= 1
        return self._volume_of_layers(released)

    def expected_particles(self, duration: float) -> int:
        per_pair = len(self.layers[0]) + len(self.layers[1])
        pairs = math.ceil(self.vent.flux * duration / (per_pair * self.d**3)) + 1
        conduit = math.ceil(self.rise_time * self.vent.velocity / self.spacing) + 2
        return (pairs * 2 + conduit) * max(len(self.layers[0]), len(self.layers[1]))
