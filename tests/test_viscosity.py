"""Implicit viscosity (Weiler et al. 2018): analytic decay of a shear wave, no-slip walls."""

import numpy as np
import pytest

from lava_taichi.parameters import resolve
from lava_taichi.setup import sampling
from lava_taichi.setup.scene import Scene
from lava_taichi.solver.simulation import Simulation


def test_shear_wave_decays_as_exp_minus_nu_k2_t():
    """u_x = A cos(k z) in a free block without gravity: amplitude ~ exp(-nu k^2 t).

    The wavelength spans 20 particles; stress-free top and bottom faces fit cos(kz). With
    backward Euler the exact discrete decay per step is 1 / (1 + nu k^2 dt).
    """
    d, length, amplitude = 0.05, 1.0, 0.01
    k = 2 * np.pi / length
    params = resolve({}, {"particle_diameter": d, "gravity": 0.0, "viscosity": 100.0,
                          "density": 1000.0, "max_time_step": 1e-3, "viscosity_tolerance": 1e-8})
    x = sampling.box((0, 0, 0), (length, length, length), d)
    v = np.zeros_like(x)
    v[:, 0] = amplitude * np.cos(k * x[:, 2])
    simulation = Simulation(Scene("shear wave", params, x, v))
    simulation.run(0.1)
    ds = simulation.dataset()
    x, v = ds.position.values, ds.velocity.values
    interior = (np.abs(x[:, :2] - 0.5 * length) < 0.3 * length).all(axis=1)
    mode = np.cos(k * x[interior, 2])
    measured = (v[interior, 0] * mode).sum() / (mode * mode).sum() / amplitude
    nu = params.viscosity / params.density
    backward_euler = (1 + nu * k * k * params.max_time_step) ** -simulation.steps
    assert simulation.steps == 100
    assert measured == pytest.approx(backward_euler, rel=0.02)
    assert measured == pytest.approx(np.exp(-nu * k * k * 0.1), rel=0.03)


@pytest.mark.parametrize("mu", [1e2, 1e12])
def test_extreme_viscosity_stays_bounded(mu):
    """A jet of fluid across a floor: no NaN, no speed-up, for mu = 1e2 and 1e12 Pa s."""
    from lava_taichi.setup.solids import floor

    d = 0.05
    params = resolve({}, {"particle_diameter": d, "viscosity": mu, "max_time_step": 0.01})
    x = sampling.box((-0.2, -0.2, 0.0), (0.2, 0.2, 0.2), d)
    v = np.zeros_like(x)
    v[:, 0] = 0.5
    simulation = Simulation(Scene("jet", params, x, v, planes=[floor()]))
    simulation.run(0.2)
    speeds = np.linalg.norm(simulation.dataset().velocity.values, axis=1)
    assert np.isfinite(speeds).all() and speeds.max() < 2.0
    if mu >= 1e12:
        assert speeds.max() < 0.05, "a near-rigid lava on a no-slip floor must stop"
