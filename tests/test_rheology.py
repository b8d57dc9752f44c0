"""Rheology (the paper's section 4.3): Costa et al. (2009) law, crystallization kinetics, age law, and a
scene paying only for the physics it uses."""

import math

import numpy as np
import pytest

from lava_taichi.parameters import ParameterError, resolve
from lava_taichi.setup import sampling
from lava_taichi.setup.scene import Scene
from lava_taichi.setup.solids import floor
from lava_taichi.solver.rheology import costa_viscosity
from lava_taichi.solver.simulation import Simulation

REFERENCE = {0.1: 1.3283, 0.3: 4.9012, 0.5: 12329.0, 0.6: 41796.0, 0.83: 4.229e5}


def block(rheology, n_side=4, **overrides):
    """A small block of lava resting on a floor, with the given law."""
    d = 0.05
    params = resolve({}, {"particle_diameter": d, "rheology": rheology, **overrides})
    positions = sampling.box((0, 0, 0), (n_side * d, n_side * d, n_side * d), d)
    return Simulation(Scene("block", params, positions, planes=[floor()]))


@pytest.fixture(scope="module")
def crystal_block():
    return block("crystal", n_side=6, viscosity=1e3, max_viscosity=1e15, crystal_growth_time=50.0)


def crystal_viscosities(simulation, phi):
    """The Taichi law evaluated at given crystal fractions (one particle per value)."""
    n = simulation.state.n
    values = np.resize(np.asarray(phi, dtype=float), n)
    simulation.rheology.phi.from_numpy(np.pad(values, (0, simulation.state.capacity - n)))
    simulation.rheology._set_viscosity(0, n, False)
    return simulation.state.to_numpy(simulation.state.mu)[: len(phi)]


def test_costa_law_matches_the_reference_values_and_is_monotonic(crystal_block):
    phi = np.array(sorted(REFERENCE))
    expected = 1e3 * np.array([REFERENCE[p] for p in phi])
    np.testing.assert_allclose(crystal_viscosities(crystal_block, phi), expected, rtol=1e-4)
    np.testing.assert_allclose(costa_viscosity(phi, 1e3), expected, rtol=1e-4)
    grid = np.linspace(0.0, 0.95, 96)
    mu = crystal_viscosities(crystal_block, grid)
    assert mu[0] == pytest.approx(1e3, rel=1e-12)
    assert np.all(np.diff(mu) > 0)
    np.testing.assert_allclose(mu, costa_viscosity(grid, 1e3), rtol=1e-5)


def test_crystallization_follows_the_exact_solution_for_varying_steps(crystal_block, rng):
    simulation = crystal_block
    rheology, n = simulation.rheology, simulation.state.n
    rheology.initialize(0, n)
    t = 0.0
    for dt in rng.uniform(0.01, 7.0, 200):
        rheology.advance(n, dt)
        t += dt
    phi = simulation.state.to_numpy(rheology.phi)
    exact = 0.83 + (0.6 - 0.83) * math.exp(-t / 50.0)
    np.testing.assert_allclose(phi, exact, rtol=1e-6)
    np.testing.assert_allclose(simulation.state.to_numpy(rheology.age), t, rtol=1e-12)


def test_age_grows_with_simulated_time_and_sets_the_viscosity():
    simulation = block("age", viscosity=1e4, viscosity_rate=100.0, max_time_step=0.01)
    simulation.run(0.25)
    ds = simulation.dataset()
    np.testing.assert_allclose(ds.age.values, 0.25, rtol=1e-12)
    np.testing.assert_allclose(ds.viscosity.values, 1e4 + 100.0 * 0.25, rtol=1e-12)
    assert "crystal_fraction" not in ds


def test_constant_scene_pays_nothing_for_age_or_crystals():
    simulation = block("constant")
    assert simulation.rheology.fields == {}
    assert not hasattr(simulation.rheology, "phi") and not hasattr(simulation.rheology, "age")
    simulation.run(0.02)
    ds = simulation.dataset()
    assert "crystal_fraction" not in ds and "age" not in ds
    crystal = block("crystal")
    crystal.run(0.02)
    assert {"crystal_fraction", "age"} <= set(crystal.dataset().data_vars)


def test_viscosity_cap_is_counted():
    simulation = block("crystal", viscosity=1e8, max_viscosity=1e11)
    record = simulation.step()
    assert record.viscosity_capped == simulation.state.n  # 1e8 x 41796 > 1e11
    assert simulation.state.to_numpy(simulation.state.mu).max() == 1e11


@pytest.mark.parametrize("name, value", [("crystal_fraction_initial", "1.0"),
                                         ("crystal_fraction_initial", "-0.1"),
                                         ("crystal_growth_time", "0"),
                                         ("viscosity_rate", "-5")])
def test_law_parameters_out_of_range_fail_at_once(name, value):
    with pytest.raises(ParameterError, match=name):
        resolve({}, {name: value})


def test_stiff_crystal_lava_stays_bounded_on_the_floor():
    """mu* = 1e5 Pa s with phi0 = 0.6 gives ~4e9 Pa s: no NaN, mass kept, nothing below the floor."""
    simulation = block("crystal", n_side=8, viscosity=1e5, max_time_step=0.01)
    for _ in range(60):
        simulation.step()
    ds = simulation.dataset()
    assert np.isfinite(ds.position.values).all() and np.isfinite(ds.velocity.values).all()
    assert len(ds.id) == simulation.state.n == len(np.unique(ds.id))
    assert ds.position.values[:, 2].min() > 0.0
    assert np.linalg.norm(ds.velocity.values, axis=1).max() < 0.1
