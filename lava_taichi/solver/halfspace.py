"""What a solid half-space contributes to one SPH particle, as functions of its signed distance s.

A particle at distance s from a plane (s > 0 on the fluid side) with support radius r sees the
solid z < 0 as a continuum of rest density rho0 at rest, the analytic form of a volume map
(Bender et al. 2019). With q = |y| / r and the dimensionless cubic spline w (sph_kernel.w_np):

* volume fraction  psi(s) = integral over the solid of W            (density += rho0 psi)
* its gradient     d psi/ds = -A(s/r)/r, A(t) = 2 pi int_|t|^1 w(q) q dq
* friction integrals of the viscosity term over the solid,
      G(s) = int_solid w'(q) / (q (q^2 + 0.01)) y y^T dV_y   (in units of r),
  split into the tangential G_t and normal G_n parts of the tensor (both <= 0). The viscosity
  pair term (Brookshaw-Morris, viscosity.py) reads its trace: the boundary acceleration is
  a_i = 2 mu_b / (rho_i r^2) (2 G_t + G_n) v_i.

The tables are computed once with NumPy on a fine grid and sampled on ``TABLE_SIZE`` points
over s/r in [-1, 1]; s < 0 (a particle centre inside the solid) stays defined, so a particle
pushed into a wall feels a density excess that pushes it out.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..discretization import REGULARIZATION
from .sph_kernel import dw_np, w_np

TABLE_SIZE = 1025
_FINE = 40001


def _friction_weight(q: np.ndarray) -> np.ndarray:
    """w'(q) / (q (q^2 + 0.01)), finite at q = 0 (w'(q)/q -> -96/pi)."""
    q = np.asarray(q, dtype=float)
    safe = np.where(q > 0, q, 1.0)
    slope_over_q = np.where(q > 0, dw_np(q) / safe, -96.0 / np.pi)
    return slope_over_q / (q * q + REGULARIZATION)


def _integral_from(values: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Trapezoidal integral of values from each grid point to the grid's end."""
    steps = 0.5 * (values[1:] + values[:-1]) * np.diff(grid)
    return np.concatenate([np.cumsum(steps[::-1])[::-1], [0.0]])


@lru_cache(maxsize=1)
def tables() -> np.ndarray:
    """Array (TABLE_SIZE, 5): sigma = s/r, psi, A, G_t, G_n."""
    q = np.linspace(0.0, 1.0, _FINE)
    f = _friction_weight(q)
    w0 = _integral_from(w_np(q) * q, q)
    f1 = _integral_from(f * q, q)
    f3 = _integral_from(f * q**3, q)
    t = np.linspace(-1.0, 1.0, 2 * _FINE - 1)
    a = np.abs(t)
    area = 2.0 * np.pi * np.interp(a, q, w0)
    h_t = np.pi * (np.interp(a, q, f3) - t * t * np.interp(a, q, f1))
    h_n = 2.0 * np.pi * t * t * np.interp(a, q, f1)
    psi = _integral_from(area, t)
    g_t = _integral_from(h_t, t)
    g_n = _integral_from(h_n, t)
    sigma = np.linspace(-1.0, 1.0, TABLE_SIZE)
    columns = [sigma] + [np.interp(sigma, t, c) for c in (psi, area, g_t, g_n)]
    return np.stack(columns, axis=1)


# --- two and three perpendicular planes (box edges and corners) ----------------------------
# The solid of a box is the union of half-spaces. Where a particle's support reaches two (three)
# mutually perpendicular walls, their overlap was counted twice (three times); inclusion-exclusion
# subtracts the wedge integrals (and adds back the corner's octant volume).
WEDGE_SIZE = 129
CORNER_SIZE = 33


def _line_integrals(rho: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Integrals along a line at distance rho from the particle: of w, of f and of f t^2."""
    t = np.linspace(0.0, 1.0, 801)[None, :] * np.sqrt(np.clip(1.0 - rho**2, 0.0, None))[:, None]
    q = np.sqrt(rho[:, None] ** 2 + t**2)
    f = _friction_weight(q)
    integrate = lambda values: 2.0 * np.trapezoid(values, t, axis=1)  # noqa: E731
    return integrate(w_np(q)), integrate(f), integrate(f * t**2)


@lru_cache(maxsize=1)
def wedge_tables() -> np.ndarray:
    """Array (WEDGE_SIZE, WEDGE_SIZE, 7) over (s1/r, s2/r) in [-1, 1]^2 of the wedge integrals
    psi12, d psi12/d sigma1, d psi12/d sigma2, O11, O22, O12, Ott (friction tensor in the frame
    n1, n2, t = n1 x n2)."""
    fine = np.linspace(-1.0, 1.0, 4 * (WEDGE_SIZE - 1) + 1)
    radial = np.linspace(0.0, np.sqrt(2.0), 1201)
    l0, lf, lft = _line_integrals(radial)
    u, w = np.meshgrid(fine, fine, indexing="ij")
    rho = np.sqrt(u * u + w * w)
    line_w, line_f, line_ft = (np.interp(rho, radial, c) for c in (l0, lf, lft))

    def wedge(values):
        return _cumulative_2d(values, fine)

    psi = wedge(line_w)
    d1 = -np.stack([_integral_from(row, fine) for row in line_w])          # along w at u = s1
    d2 = -np.stack([_integral_from(col, fine) for col in line_w.T]).T      # along u at w = s2
    columns = [psi, d1, d2, wedge(line_f * u * u), wedge(line_f * w * w), wedge(line_f * u * w),
               wedge(line_ft)]
    return np.stack([c[::4, ::4] for c in columns], axis=-1)


@lru_cache(maxsize=1)
def corner_tables() -> np.ndarray:
    """Array (CORNER_SIZE,)*3 + (4,) over (s1, s2, s3)/r: octant volume psi123 and its gradient."""
    fine = np.linspace(-1.0, 1.0, 5 * (CORNER_SIZE - 1) + 1)
    u, w, t = np.meshgrid(fine, fine, fine, indexing="ij")
    values = w_np(np.sqrt(u * u + w * w + t * t))
    psi = values
    for axis in range(3):
        psi = np.flip(_cumulative_trapezoid(np.flip(psi, axis), -np.flip(fine), axis), axis)
    grads = np.gradient(psi, fine, fine, fine, edge_order=2)
    return np.stack([c[::5, ::5, ::5] for c in [psi, *grads]], axis=-1)


def _cumulative_trapezoid(values: np.ndarray, grid: np.ndarray, axis: int) -> np.ndarray:
    """Cumulative trapezoid along axis, starting at zero (grid increasing in |step|)."""
    values = np.moveaxis(values, axis, 0)
    steps = np.abs(np.diff(grid)).reshape((-1,) + (1,) * (values.ndim - 1))
    total = np.concatenate([np.zeros_like(values[:1]),
                            np.cumsum(0.5 * (values[1:] + values[:-1]) * steps, axis=0)])
    return np.moveaxis(total, 0, axis)


def _cumulative_2d(values: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Integral over u > u0, w > w0 at every grid point (u0, w0)."""
    inner = np.stack([_integral_from(row, grid) for row in values])
    return np.stack([_integral_from(col, grid) for col in inner.T]).T
