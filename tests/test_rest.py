"""A pool at rest in a box stays at rest, at the rest density, and keeps its mass."""

import numpy as np
import pytest
from helpers import pool_scene

from lava_taichi.solver.simulation import Simulation


@pytest.fixture(scope="module")
def viscous_pool():
    # mu = 1e6 Pa s (a viscous lava); test_a_runny_pool_does_not_circulate takes 1e3 Pa s
    scene = pool_scene(viscosity=1e6)
    simulation = Simulation(scene)
    simulation.run(1.0)
    return scene, simulation


def test_pool_at_rest_stays_at_rest(viscous_pool):
    scene, simulation = viscous_pool
    ds = simulation.dataset()
    x = ds.position.values
    speeds = np.linalg.norm(ds.velocity.values, axis=1)
    assert speeds.max() < 1e-3
    # density: near the tolerance one support radius away from the walls; the layer touching a
    # wall keeps the lattice-quadrature excess of the analytic wall (~2 %, docs/known-limits.md)
    r = 2 * scene.params.particle_diameter
    half = 0.5 * scene.params.box_size
    to_wall = np.minimum.reduce([x[:, 0] + half, half - x[:, 0], x[:, 1] + half,
                                 half - x[:, 1], x[:, 2]])
    excess = np.maximum(ds.density.values / scene.params.density - 1, 0)
    interior = (to_wall > r) & (x[:, 2] < scene.params.pool_depth - r)
    assert interior.sum() > 50
    # the solve stops on the mean predicted excess of all particles; the interior's measured
    # excess after the move reads 4e-5 to 1.0e-4 over t = 0.5-2 s (5e-5 to 8e-5 before the
    # density was also solved before the viscosity)
    assert excess[interior].mean() < 1.5 * scene.params.density_tolerance
    assert excess[to_wall < r].mean() < 0.03
    assert len(ds.id) == len(scene.positions)
    assert x[:, 2].min() > 0
    # the free surface stays where it was (no drift): top layer within a tenth of a particle
    assert abs(np.sort(x[:, 2])[-50:].mean()
               - np.sort(scene.positions[:, 2])[-50:].mean()) < 0.1 * scene.params.particle_diameter


def test_pool_at_rest_is_still_at_every_step(viscous_pool):
    # Every step, not only the snapshots: the lattice is 1.5 % (walls) to 12 % (corners) above
    # rho0 beside the solids, and before the initial state was settled to rho0
    # (Simulation._settle) the first step's density solve moved particles by up to 0.35 d in
    # one step, 0.86 m/s at dt = 0.02 s. Settled, the fastest particle of any step is 0.3-1.7 mm/s.
    scene, simulation = viscous_pool
    speeds = np.array([record.max_speed for record in simulation.records])
    assert len(speeds) >= 50
    assert speeds.max() < 5e-3
    assert speeds[0] < 1e-3
    # the first step starts at rho0 everywhere, corners included (measured before any solve)
    assert simulation.records[0].density_error_max <= scene.params.density_tolerance


def test_a_runny_pool_does_not_circulate():
    # At 1e3 Pa s the no-slip walls held ~58 % of the pool's weight by friction while the
    # viscosity solve ran before any density iteration: a steady circulation, the mean particle
    # at 16.6 mm/s and the fastest of a step at 48.7 mm/s. The density solved on both sides of
    # the viscosity (simulation.py) left 4.1 and 13.4 mm/s with the contact distance at a quarter
    # layer, 6.2 and 32.2 mm/s just inside half a layer, 7.3 and 31.6 mm/s just beyond it
    # (docs/design/boundary.md).
    scene = pool_scene(viscosity=1e3)
    simulation = Simulation(scene)
    simulation.run(1.5)
    settled = len(simulation.records)
    simulation.run(3.0)
    fastest = np.median([record.max_speed for record in simulation.records[settled:]])
    mean_speed = np.linalg.norm(simulation.dataset().velocity.values, axis=1).mean()
    assert fastest < 40e-3
    assert mean_speed < 8e-3
