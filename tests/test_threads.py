"""A step's loops run on the calling thread below threads.SERIAL_BELOW particles and on Taichi's
thread pool above it: both variants of every kernel must compute the same step."""

import numpy as np

from lava_taichi.solver import threads
from lava_taichi.solver.simulation import Simulation

from helpers import scene


def test_serial_and_parallel_loops_give_the_same_run(monkeypatch):
    """The d = 0.1 m dam break to 0.3 s (21 steps), once with every loop serial and once with
    every loop parallel: the same iterations in every solve and the same positions, but for
    the order in which parallel sums add (5e-10 d measured)."""
    runs = []
    for below in (10**9, 0):
        monkeypatch.setattr(threads, "SERIAL_BELOW", below)
        simulation = Simulation(scene("dam_break", particle_diameter=0.1))
        assert threads.serial_for(simulation.particle_count) == (below > 0)
        simulation.run(0.3)
        order = np.argsort(simulation.state.to_numpy(simulation.state.id))
        iterations = [(r.divergence_iterations, r.density_iterations, r.balance_iterations,
                       r.viscosity_iterations) for r in simulation.records]
        runs.append((simulation.positions()[order], iterations))
    (serial, serial_iterations), (parallel, parallel_iterations) = runs
    assert len(serial_iterations) > 10 and serial_iterations == parallel_iterations
    assert np.abs(serial - parallel).max() < 1e-6 * 0.1
