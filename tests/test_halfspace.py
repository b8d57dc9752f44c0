"""Solid half-space, wedge and corner tables against brute-force integrals of the kernel."""

import numpy as np
import pytest

from lava_taichi.solver.halfspace import _friction_weight, corner_tables, tables, wedge_tables
from lava_taichi.solver.sph_kernel import w_np


def quadrature_grid(lower=(-1.0, -1.0, -1.0), h=1 / 80):
    """Midpoint grid over [lower, 1]^3, aligned with the lower faces (no cut cells there)."""
    axes = [lo + h * (np.arange(int(round((1 - lo) / h))) + 0.5) for lo in lower]
    return np.meshgrid(*axes, indexing="ij"), h**3


def test_volume_fraction_symmetry_and_limits():
    sigma, psi = tables()[:, 0], tables()[:, 1]
    assert np.interp(0.0, sigma, psi) == pytest.approx(0.5, abs=1e-6)
    np.testing.assert_allclose(psi + psi[::-1], 1.0, atol=1e-6)
    assert psi[0] == pytest.approx(1.0) and psi[-1] == pytest.approx(0.0)
    assert np.all(np.diff(psi) <= 1e-12)


@pytest.mark.parametrize("s", [-0.6, -0.2, 0.1, 0.35, 0.7])
def test_half_space_integrals_match_brute_force(s):
    # relative vector y = x_i - x_b: the solid below a particle at height s is y_z > s
    (x, y, z), dv = quadrature_grid(lower=(-1, -1, s))
    q = np.sqrt(x * x + y * y + z * z)
    solid = q < 1
    table = tables()
    psi, area, g_t, g_n = (np.interp(s, table[:, 0], table[:, c]) for c in (1, 2, 3, 4))
    assert (w_np(q) * solid).sum() * dv == pytest.approx(psi, abs=1e-3)
    f = _friction_weight(q) * solid
    assert (f * x * x).sum() * dv == pytest.approx(g_t, rel=2e-2, abs=2e-2)
    assert (f * z * z).sum() * dv == pytest.approx(g_n, rel=2e-2, abs=2e-2)
    # d psi / d sigma = -A: compare with a finite difference of the table
    h = 1e-3
    slope = (np.interp(s + h, table[:, 0], table[:, 1]) - np.interp(s - h, table[:, 0], table[:, 1])) / (2 * h)
    assert slope == pytest.approx(-area, rel=1e-3)


def test_wedge_and_corner_reduce_to_the_half_space():
    table, wedge, corner = tables(), wedge_tables(), corner_tables()
    sigma = np.linspace(-1, 1, wedge.shape[0])
    psi = np.interp(sigma, table[:, 0], table[:, 1])
    np.testing.assert_allclose(wedge[0, :, 0], psi, atol=1e-4)       # first plane far behind
    np.testing.assert_allclose(wedge[0, :, 4], np.interp(sigma, table[:, 0], table[:, 4]), atol=1e-3)
    np.testing.assert_allclose(corner[0, 0, :, 0], np.interp(np.linspace(-1, 1, corner.shape[0]),
                                                             table[:, 0], table[:, 1]), atol=1e-4)
    assert wedge[64, 64, 0] == pytest.approx(0.25, abs=1e-4)
    assert corner[16, 16, 16, 0] == pytest.approx(0.125, abs=1e-4)


def test_wedge_matches_brute_force_quarter_space():
    wedge = wedge_tables()
    k = [40, 70]  # sigma = -0.375 and 0.09375
    s1, s2 = np.linspace(-1, 1, wedge.shape[0])[k]
    (x, y, z), dv = quadrature_grid(lower=(s1, s2, -1))
    assert w_np(np.sqrt(x * x + y * y + z * z)).sum() * dv == pytest.approx(
        wedge[k[0], k[1], 0], abs=1e-3)
