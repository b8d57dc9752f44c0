"""Stability stress tests: extreme and jumping viscosity, CFL, quiescence, degenerate positions,
non-convergence, and instabilities reported with the step and the particle."""

import numpy as np
import pytest
from helpers import pool_scene

from lava_taichi.parameters import resolve
from lava_taichi.runs.runner import run
from lava_taichi.setup import sampling
from lava_taichi.setup.scene import Scene
from lava_taichi.setup.solids import floor
from lava_taichi.solver.simulation import Simulation, SimulationError

D = 0.05


def block_positions():
    return sampling.box((-0.3, -0.15, 0.0), (0.3, 0.15, 0.3), D)


def block_scene(velocity=(0.0, 0.0, 0.0), **overrides):
    params = resolve({}, {"particle_diameter": D, **overrides})
    x = block_positions()
    return Scene("block", params, x, np.tile(velocity, (len(x), 1)), planes=[floor()])


def test_a_viscosity_jump_of_1e8_between_neighbours_stays_bounded():
    simulation = Simulation(block_scene(viscosity=1e3))
    x = simulation.positions()
    mu = np.where(x[:, 0] < 0, 1e3, 1e11)  # two halves side by side, touching
    simulation.state.mu.from_numpy(np.pad(mu, (0, simulation.state.capacity - len(mu))))
    simulation.run(0.5)
    ds = simulation.dataset()
    speed = np.linalg.norm(ds.velocity.values, axis=1)
    assert np.isfinite(ds.position.values).all() and np.isfinite(speed).all()
    assert speed.max() < np.sqrt(2 * 9.81 * 0.3)  # slower than a free fall from the top
    stiff = ds.position.values[ds.viscosity.values > 1e10]
    assert np.abs(stiff[:, 0] - x[x[:, 0] >= 0][:, 0].mean()).max() < 0.4  # the stiff half holds
    assert len(ds.id) == len(x) and ds.position.values[:, 2].min() > 0


def test_the_step_follows_the_cfl_limit_of_a_fast_flow():
    simulation = Simulation(block_scene(velocity=(4.0, 0.0, 0.0), viscosity=1e3))
    speeds = [4.0]
    for _ in range(20):
        record = simulation.step()
        assert record.dt <= 0.1 * 2 * D / speeds[-1] * (1 + 1e-9)
        speeds.append(record.max_speed)
    assert max(speeds) < 8.0


def test_an_exploding_particle_stops_the_run_naming_it_and_keeps_the_output(tmp_path):
    scene = block_scene(min_time_step=1e-5, end_time=0.1, snapshot_interval=0.05)
    scene.velocities[17] = (0.0, 0.0, 5e3)  # CFL would need dt = 2e-6 s
    with pytest.raises(SimulationError, match=r"particle id 17.*unstable"):
        run(scene, tmp_path, progress=False)
    assert (tmp_path / "snapshots" / "000000.nc").is_file()
    assert (tmp_path / "params.json").is_file()


def test_a_particle_off_the_lava_falls_at_g_at_the_dt_of_its_fall():
    """A particle three support radii over a block of 1e10 Pa s gains g dt in a step: at the
    block's 20 s step three halvings would still leave it 24.5 m/s, over the scene's bound of
    6.9 m/s, and stop the run. The retry takes the dt its fall allows (Simulation._retry_dt),
    once."""
    params = resolve({}, {"particle_diameter": D, "viscosity": 1e10, "max_time_step": 20.0})
    x = block_positions()
    lone = [0.0, 0.0, 0.6]  # 0.3 m, three support radii, over the block's top
    simulation = Simulation(Scene("block", params, np.vstack([x, lone]), planes=[floor()]))
    record = simulation.step()
    assert record.rejected_steps == 1
    ds = simulation.dataset()
    fall = ds.sel(particle=ds.id == len(x))
    g = params.gravity
    assert np.allclose(fall.velocity.values[0], [0.0, 0.0, -g * record.dt], rtol=1e-9)
    reach = simulation.support_radius  # MAX_STEP_DISPLACEMENT = 1 support radius
    assert record.dt <= np.sqrt(0.5 * reach / g) * (1 + 1e-9)
    for _ in range(60):  # it lands on the block, and the step grows back
        record = simulation.step()
    ds = simulation.dataset()
    landed = ds.sel(particle=ds.id == len(x))
    assert 0.3 < float(landed.position[0, 2]) < 0.3 + 2 * D
    assert record.max_speed < 1e-3 and record.dt > 1.0


def test_a_non_finite_velocity_is_reported_with_step_and_particle():
    simulation = Simulation(block_scene())
    v = simulation.state.v.to_numpy()
    v[5] = np.nan
    simulation.state.v.from_numpy(v)
    with pytest.raises(SimulationError, match=r"step 1.*particle id .*non-finite"):
        simulation.step()


def test_a_resting_pool_keeps_still_for_a_thousand_steps():
    scene = pool_scene(viscosity=1e6, layers=10, depth=0.2)
    simulation = Simulation(scene)
    simulation.run(0.5)  # settle the start
    top = np.sort(simulation.positions()[:, 2])[-30:].mean()
    for _ in range(1000):
        simulation.step()
    energies = np.array([r.kinetic_energy for r in simulation.records[-1000:]])
    mass = simulation.particle_count * scene.params.density * D**3
    # no energy gain: the last steps are as quiet as the first, and never a mm/s of motion
    assert np.median(energies[-200:]) <= 2 * np.median(energies[:200])
    assert energies.max() < 0.5 * mass * 1e-3**2
    assert abs(np.sort(simulation.positions()[:, 2])[-30:].mean() - top) < 0.02 * D


def test_particles_on_cell_faces_and_on_the_floor_surface_stay_finite():
    r = 2 * D
    grid = np.arange(-2, 3) * r
    x = np.stack(np.meshgrid(grid, grid, np.arange(0, 3) * D, indexing="ij"), -1).reshape(-1, 3)
    params = resolve({}, {"particle_diameter": D, "viscosity": 1e4})
    simulation = Simulation(Scene("degenerate", params, x, planes=[floor()]))
    for _ in range(50):
        simulation.step()
    ds = simulation.dataset()
    assert np.isfinite(ds.position.values).all()
    assert ds.position.values[:, 2].min() >= 0.0
    assert np.linalg.norm(ds.velocity.values, axis=1).max() < 1.0


def test_a_solver_at_its_cap_makes_the_step_retry_smaller_and_is_reported():
    # stiff lava: four iterations meet neither of the viscosity solve's tests (its error bound
    # is loose at this stiffness, its estimate needs eight iterations)
    simulation = Simulation(block_scene(viscosity=1e8, max_viscosity_iterations=4))
    records = [simulation.step() for _ in range(10)]
    assert all(r.rejected_steps == 3 and r.unconverged for r in records)
    assert records[0].dt == pytest.approx(0.02 / 8)  # retried three times with half the dt
    assert max(r.max_speed for r in records) < 1.0  # bounded: an unconverged step is kept
