"""The pressure's corrected kernel gradient (dfsph.py, ``gradient_correction``) in a sheared
lattice: a hydrostatic pressure pushes the interior straight up, exactly, and its pair forces
stay equal and opposite; uncorrected, the same pressure pushes the lattice along its shear."""

from functools import cache

import numpy as np
import pytest
import taichi as ti

import lava_taichi as lt
from lava_taichi.discretization import bcc_cube_edge, support_radius
from lava_taichi.setup import sampling
from lava_taichi.setup.scene import Scene
from lava_taichi.setup.solids import floor

D = 0.01
G = 9.81
RHO = 1000.0
LAYERS = 20
SHEAR = 0.3  # x displacement per unit height of the lattice


@ti.kernel
def pressure_acceleration(solver: ti.template(), pressure: ti.template(), n: ti.i32):
    """v_i = dv_i / dt, the acceleration the pressure P gives (dfsph.correct_velocity)."""
    for i in range(n):
        solver.state.v[i] = ti.Vector([0.0, 0.0, 0.0])
    for i in range(n):
        solver.correct_velocity(i, pressure, 1.0)


@cache  # one simulation per setting, shared by the tests
def hydrostatic_push(correct: bool):
    """The pressure acceleration of the hydrostatic pressure p = rho g (H - z) in a lattice
    sheared along x, its positions, and the solid's part of it (rho0 P grad psi)."""
    edge = bcc_cube_edge(D)
    length, depth = 5 * edge, LAYERS * 0.5 * edge
    params = lt.resolve({}, {"particle_diameter": D, "density": RHO, "viscosity": 100.0,
                             "gradient_correction": correct})
    lattice = sampling.box((0, 0, 0), (length, length, depth), D)
    simulation = lt.Simulation(Scene("sheared block", params, lattice, planes=[floor(0.0)],
                                     period=(length, length, 0.0)))
    state, grid, solver = simulation.state, simulation.grid, simulation.pressure_solver
    n = state.n
    sheared = lattice.copy()
    sheared[:, 0] = (sheared[:, 0] + SHEAR * sheared[:, 2]) % length
    x = state.x.to_numpy()
    x[:n] = sheared
    state.x.from_numpy(x)
    grid.sort(state.x, state.alive, n)
    state.permute(grid.order)
    grid.forget_order(n)
    grid.search(state.x, n)
    simulation.boundary.compute(n)
    solver.compute_density_and_factor(n)
    z = state.to_numpy(state.x)[:, 2]
    P = solver.pressure.to_numpy()
    P[:n] = G * (depth - z) / RHO  # p / rho0^2
    solver.pressure.from_numpy(P)
    pressure_acceleration(solver, solver.pressure, n)
    solid = RHO * P[:n, None] * state.to_numpy(simulation.boundary.grad)
    return state.to_numpy(state.v), state.to_numpy(state.x), solid, depth


@pytest.mark.parametrize("correct", [False, True])
def test_a_hydrostatic_pressure_pushes_a_sheared_lattice_up(correct):
    push, x, solid, depth = hydrostatic_push(correct)
    r = support_radius(D)
    interior = (x[:, 2] > 2 * r) & (x[:, 2] < depth - 2 * r)  # neighbours' neighbours inside
    assert interior.sum() >= 75
    along, up = push[interior, 0] / G, push[interior, 2] / G
    if correct:
        np.testing.assert_allclose(along, 0.0, atol=1e-9)
        np.testing.assert_allclose(up, 1.0, atol=1e-9)
    else:  # the lattice's moment is not the identity: the push leans along the shear
        assert np.abs(along).min() > 1e-3
        assert np.abs(up - 1.0).min() > 1e-3


def test_the_corrected_pairs_stay_equal_and_opposite():
    push, _, solid, _ = hydrostatic_push(True)
    pairs = push.sum(axis=0) + solid.sum(axis=0)  # what the pairs add up to: nothing
    assert np.abs(pairs).max() < 1e-10 * np.abs(push).sum()
