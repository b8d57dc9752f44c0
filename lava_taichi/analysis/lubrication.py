"""Reference solutions for thin viscous flows on an incline: the lubrication (thin-film) equation.

A layer of thickness h(x, y, t) on a plane inclined by theta (x downslope), slow enough that
inertia is negligible and thin enough that its pressure is hydrostatic, moves with the flux

    q = g h^3 / (3 nu) (sin(theta) e_x - cos(theta) grad h),       h_t + div q = s(x, y)

(Huppert 1982, Nature 300, 427-429, for a two-dimensional current; Lister 1992, J. Fluid Mech.
242, 631-653, for a point source on a slope), with s the volume a source adds per unit area and
time. Its exact limits, which the tests check it against:

* a steady film of thickness h moves at the mean speed g sin(theta) h^2 / (3 nu) (Nusselt);
* a two-dimensional current of cross-section A down a slope, once the pressure term is
  negligible (x_N >> h / tan(theta)), has its front at x_N = (9 A^2 g sin(theta) t / (4 nu))^(1/3)
  (``slope_current_front``);
* on a horizontal plane (theta = 0) a two-dimensional current of cross-section A spreads as
  x_N = 1.411 (g A^3 t / (3 nu))^(1/5) (Huppert 1982, J. Fluid Mech. 121).

``spread`` integrates the equation on a uniform grid by finite volumes (face fluxes with the
mobility h^3 averaged over the two cells, the slope term upwinded), explicitly in time at the
diffusive stability limit (and, fed by a source, at steps in which it adds at most a fifth of
the thickest film), over a precursor film of ``precursor`` m that carries no volume worth
measuring. A grid of one row is a two-dimensional current (no flux across y).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def nusselt_mean_speed(thickness: float, slope_degrees: float, kinematic_viscosity: float,
                       g: float = 9.81) -> float:
    """Mean speed (m/s) of a steady film of the given thickness (m) on an incline."""
    return g * math.sin(math.radians(slope_degrees)) * thickness**2 / (3.0 * kinematic_viscosity)


def nusselt_profile(z, thickness: float, slope_degrees: float, kinematic_viscosity: float,
                    g: float = 9.81):
    """u(z) = g sin(theta) (h z - z^2 / 2) / nu, the steady film's speed at height z (m/s)."""
    z = np.asarray(z, dtype=float)
    return (g * math.sin(math.radians(slope_degrees)) * (thickness * z - 0.5 * z * z)
            / kinematic_viscosity)


def slope_current_front(t: float, area: float, slope_degrees: float, kinematic_viscosity: float,
                        g: float = 9.81) -> float:
    """x_N(t) (m) of a two-dimensional current of cross-section ``area`` (m^2) down a slope,
    measured from its rear (Huppert 1982, Nature: the long-time similarity solution)."""
    return (9.0 * area**2 * g * math.sin(math.radians(slope_degrees)) * t
            / (4.0 * kinematic_viscosity)) ** (1.0 / 3.0)


@dataclass
class ThinFilm:
    """Thickness h (ny, nx) on cell centres x (nx,), y (ny,) at time t."""

    x: np.ndarray
    y: np.ndarray
    h: np.ndarray
    t: float
    precursor: float

    def extent(self, threshold: float) -> tuple[float, float, float]:
        """(front, rear, width): the downslope-most and upslope-most x and the full y-width
        of the cells thicker than ``threshold`` (m), each to the cell's outer face."""
        wet = self.h > max(threshold, 2.0 * self.precursor)
        if not wet.any():
            return math.nan, math.nan, math.nan
        dx = self.x[1] - self.x[0]
        columns = np.flatnonzero(wet.any(axis=0))
        front, rear = self.x[columns[-1]] + 0.5 * dx, self.x[columns[0]] - 0.5 * dx
        if len(self.y) == 1:
            return float(front), float(rear), math.nan
        dy = self.y[1] - self.y[0]
        rows = np.flatnonzero(wet.any(axis=1))
        return float(front), float(rear), float(self.y[rows[-1]] - self.y[rows[0]] + dy)

    def volume(self) -> float:
        """Volume (m^3), or cross-section (m^2) for a single row, above the precursor."""
        dx = self.x[1] - self.x[0]
        dy = self.y[1] - self.y[0] if len(self.y) > 1 else 1.0
        return float(np.clip(self.h - self.precursor, 0.0, None).sum() * dx * dy)


def spread(h0: np.ndarray, x: np.ndarray, y: np.ndarray, times, slope_degrees: float,
           kinematic_viscosity: float, source=None, precursor: float = 1e-6,
           g: float = 9.81, safety: float = 0.2) -> list[ThinFilm]:
    """Integrate the thin-film equation from the thickness h0 (ny, nx; m) on the cell centres
    x, y (uniform, m) and return the film at each of ``times`` (s, increasing).

    ``source``: an array (ny, nx) of the volume added per unit area and time (m/s), or None.
    Faces at the grid's edges carry no flux (make the grid larger than the flow)."""
    h = np.maximum(np.asarray(h0, dtype=float), precursor)
    if h.ndim != 2 or h.shape != (len(y), len(x)):
        raise ValueError(f"h0 must have the shape (len(y), len(x)) = {(len(y), len(x))}")
    dx = float(x[1] - x[0])
    dy = float(y[1] - y[0]) if len(y) > 1 else math.inf
    sin_t, cos_t = math.sin(math.radians(slope_degrees)), math.cos(math.radians(slope_degrees))
    coefficient = g / (3.0 * kinematic_viscosity)
    added = np.zeros_like(h) if source is None else np.asarray(source, dtype=float)
    feeding = float(added.max())
    results, t = [], 0.0
    for t_out in times:
        while t < t_out - 1e-12:
            mobility = coefficient * h**3
            diffusivity = cos_t * mobility.max()
            drift = 3.0 * sin_t * coefficient * float((h * h).max())  # d q_x / d h, the wave speed
            dt = safety * min(dx * dx, dy * dy) / max(diffusivity, 1e-300)
            if drift > 0:
                dt = min(dt, safety * dx / drift)
            if feeding > 0:  # a source fills an empty cell no faster than its film can carry
                dt = min(dt, safety * float(h.max()) / feeding)
            dt = min(dt, t_out - t)
            h = h + dt * (added - _divergence(h, mobility, dx, dy, sin_t, cos_t))
            h = np.maximum(h, precursor)
            t += dt
        results.append(ThinFilm(np.asarray(x, float), np.asarray(y, float), h.copy(), t,
                                precursor))
    return results


def _divergence(h, mobility, dx, dy, sin_t, cos_t):
    """div q over the cells, with no flux through the grid's outer faces."""
    face_x = 0.5 * (mobility[:, 1:] + mobility[:, :-1])
    upwind = mobility[:, :-1]  # the slope carries lava towards +x: the upstream cell's mobility
    qx = sin_t * upwind - cos_t * face_x * (h[:, 1:] - h[:, :-1]) / dx
    divergence = np.zeros_like(h)
    divergence[:, :-1] += qx / dx
    divergence[:, 1:] -= qx / dx
    if h.shape[0] > 1:
        face_y = 0.5 * (mobility[1:, :] + mobility[:-1, :])
        qy = -cos_t * face_y * (h[1:, :] - h[:-1, :]) / dy
        divergence[:-1, :] += qy / dy
        divergence[1:, :] -= qy / dy
    return divergence
