"""A reference for a viscous column's collapse with inertia: depth-averaged shallow water.

Huppert's (1982) similarity solution (``huppert``) is the viscous limit, Re -> 0. A runnier
current (the dam break at mu = 1e2 Pa s) keeps some of the momentum of its first, inertial
slump. This module estimates how much, by the axisymmetric shallow-water equations with the
wall friction of a parabolic (lubrication) velocity profile:

    h_t + (1/r) (r h u)_r = 0,
    u_t + u u_r = -g h_r - 3 nu u / h^2,

for the depth h(r, t) and the depth-averaged speed u(r, t). With u_t + u u_r dropped they are
the lubrication equation q = -g h^3 / (3 nu) h_r of Huppert's solution, so the difference
between a run at the current's Reynolds number and one at a hundredth of it (nu and g scaled
together keep g / nu, and with it the viscous limit) is inertia's share of the front. It is an
estimate: the profile is taken parabolic (its momentum factor 6/5 taken as 1) and the pressure
hydrostatic, which the first instants of a column as tall as it is wide are not.

Staggered finite differences: h at cell centres, u at faces; momentum upwinded in u, the
pressure gradient centred, the friction implicit; continuity in flux form with h upwinded, so
the volume sum(2 pi r h dr) is conserved to round-off. Explicit steps at 0.3 of the wave limit
dr / (|u| + sqrt(g h)) and 0.2 of the diffusive one dr^2 / (g h^3 / (3 nu)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass
class Collapse:
    """The depth h (m) on cells centred at ``radius`` (m) at ``time`` (s), after ``steps``."""

    radius: np.ndarray
    height: np.ndarray
    time: float
    steps: int

    def front(self, threshold: float = 1e-3) -> float:
        """The outer edge (m) of the cells deeper than ``threshold`` m."""
        cell = self.radius[1] - self.radius[0]
        return float(self.radius[self.height > threshold].max() + 0.5 * cell)

    def volume(self) -> float:
        """sum(2 pi r h dr), m^3."""
        cell = self.radius[1] - self.radius[0]
        return float((2 * math.pi * self.radius * self.height * cell).sum())


def collapse(column_radius: float, column_height: float, density: float, viscosity: float,
             time: float, g: float = 9.81, extent: float | None = None,
             cells: int = 500) -> Collapse:
    """A column of lava (m), released at rest on a no-slip floor, at ``time`` s: the
    equations of the module on ``cells`` cells out to ``extent`` m (default five column
    radii), for lava of ``density`` kg/m^3 and ``viscosity`` Pa s."""
    nu = viscosity / density
    extent = 5 * column_radius if extent is None else extent
    dr = extent / cells
    r = (np.arange(cells) + 0.5) * dr
    faces = np.arange(1, cells) * dr
    h = np.where(r < column_radius, column_height, 0.0)
    u = np.zeros(cells - 1)
    t, steps = 0.0, 0
    while t < time:
        deepest = np.maximum(h[:-1], h[1:])
        wave = np.abs(u) + np.sqrt(g * deepest)
        diffusion = g * deepest**3 / (3 * nu)
        dt = min(0.3 * dr / max(wave.max(), 1e-12), 0.2 * dr**2 / max(diffusion.max(), 1e-12),
                 time - t)
        padded = np.concatenate([[0.0], u, [0.0]])
        advection = u * np.where(u > 0, u - padded[:-2], padded[2:] - u) / dr
        mean = 0.5 * (h[:-1] + h[1:])
        u = u - dt * (advection + g * (h[1:] - h[:-1]) / dr)
        u = np.where(mean > 0, u / (1 + 3 * nu * dt / np.maximum(mean, 1e-100)**2), 0.0)
        flux = np.concatenate([[0.0], faces * np.where(u > 0, h[:-1], h[1:]) * u, [0.0]])
        h = h - dt / (r * dr) * (flux[1:] - flux[:-1])
        t += dt
        steps += 1
    return Collapse(radius=r, height=h, time=t, steps=steps)
