"""Terrain heightfields, DEM files, the vent emitter, particle removal, checkpoints and resume."""

import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from helpers import scene

from lava_taichi.errors import SimulationError, TerrainError
from lava_taichi.parameters import resolve
from lava_taichi.setup.dem import read_dem, write_esri_ascii
from lava_taichi.setup.scene import load_script, vent_scene
from lava_taichi.setup.solids import tilted_plane
from lava_taichi.setup.synthetic_volcanoes import inclined_plane, shield_volcano, volcano_flank
from lava_taichi.setup.terrain import Heightfield
from lava_taichi.setup.vents import Emission, Vent
from lava_taichi.solver.simulation import Simulation

ROOT = Path(__file__).resolve().parents[1]
DEM = ROOT / "data" / "dem"
VENT = {name: None for name in ("vent_x", "vent_y", "vent_radius", "vent_velocity",
                                "slope_angle", "domain_half_width")}


def test_emission_keeps_the_emitted_volume_at_flux_times_time(rng):
    vent = Vent(0, 0, 0, radius=0.5, velocity=0.3)
    emission = Emission(vent, 0.05)
    t, placed = 0.0, 0
    for dt in rng.uniform(0.001, 0.02, 2000):
        t += dt
        for sites, release in emission.due(t):
            assert release - emission.rise_time <= t + 1e-12 < release + 1e-12
            assert np.all(sites[:, 2] <= 0.25 * (2 * 0.05**3) ** (1 / 3) + 1e-12)
            placed += len(sites)
        emitted = emission.emitted_volume(t)
        assert vent.flux * t - max(map(len, emission.layers)) * 0.05**3 <= emitted <= vent.flux * t
    assert emission.emitted_volume(t) / emission.layer_volume(0) > 100
    assert emission.emitted_volume(t) == pytest.approx(vent.flux * t, rel=0.01)
    # particles placed = those released + those still rising in the conduit
    assert placed * 0.05**3 > emission.emitted_volume(t)


@pytest.mark.parametrize("slope", [0.0, 15.0])
def test_vent_emits_flux_times_time_on_flat_and_sloping_planes(slope):
    params = resolve(VENT, {"particle_diameter": 0.1, "vent_radius": 0.3, "vent_velocity": 0.5,
                          "slope_angle": slope, "domain_half_width": 20.0, "viscosity": 1e3})
    simulation = Simulation(vent_scene("vent", params, planes=[tilted_plane(slope)]))
    positions = []
    for k in range(5):
        simulation.run(0.8 * (k + 1))
        positions.append(simulation.positions())
    flux = 0.5 * np.pi * 0.3**2
    emitted = simulation.emitted_volume
    assert emitted == pytest.approx(flux * simulation.time, rel=0.01)
    lava = len(simulation.dataset().id)  # particles out of the conduit
    assert lava * 0.1**3 == pytest.approx(emitted, rel=1e-12)
    record = simulation.records[-1]
    assert record.emitted_volume == emitted and record.removed == 0
    if slope > 0:  # the flow runs downslope (+x) and its front only advances
        fronts = [p[:, 0].max() for p in positions]
        assert np.all(np.diff(fronts) > 0)
        assert positions[-1][:, 0].mean() > 0.15  # its centre of mass 0.20 m downslope


def test_no_particle_ends_below_a_rough_terrain():
    terrain = volcano_flank(size=400.0, cell=4.0, relief=60.0, roughness=0.3, seed=7)
    params = resolve(VENT, {"particle_diameter": 0.5, "vent_radius": 2.0, "vent_velocity": 0.5,
                          "vent_x": 200.0, "vent_y": 150.0, "domain_half_width": 60.0,
                          "max_time_step": 0.05})
    simulation = Simulation(vent_scene("rough", params, terrain=terrain))
    simulation.run(8.0)
    x = simulation.dataset().position.values  # the lava, without the conduit below the vent
    assert len(x) > 100
    ground = simulation.scene.terrain.height(x[:, 0], x[:, 1])
    assert (x[:, 2] - ground).min() > -0.2 * 0.5
    # centres put back on the surface are counted; with the approach limited to the contact
    # distance this rough 4 m grid needs it in 3e-4 of the particle-steps (15 of 58 733; 9 %
    # before), so a regression shows as a jump
    pushed = np.array([r.pushed_out for r in simulation.records])
    assert np.all(np.diff(pushed) >= 0)
    assert pushed[-1] < 1e-2 * sum(r.particles for r in simulation.records)


def test_capacity_grows_without_losing_state():
    params = resolve(VENT, {"particle_diameter": 0.1, "vent_radius": 0.3, "vent_velocity": 0.5,
                            "slope_angle": 0.0, "domain_half_width": 20.0})
    scene = vent_scene("grow", params, planes=[tilted_plane(0.0)])
    scene.capacity = 150  # far too small for 2 s of eruption
    simulation = Simulation(scene)
    simulation.run(1.0)
    ids = set(simulation.dataset().id.values)
    simulation.run(2.0)
    assert simulation.state.capacity > 150
    assert ids <= set(simulation.dataset().id.values)
    assert simulation.emitted_volume == pytest.approx(0.5 * np.pi * 0.09 * 2.0, rel=0.05)
    assert len(simulation.records) == simulation.steps


def test_particles_leaving_the_window_are_removed_and_counted():
    params = resolve(VENT, {"particle_diameter": 0.1, "vent_radius": 0.3, "vent_velocity": 1.0,
                          "slope_angle": 30.0, "domain_half_width": 0.8, "viscosity": 10.0})
    simulation = Simulation(vent_scene("spill", params, planes=[tilted_plane(30.0)]))
    simulation.run(4.0)
    assert simulation.removed > 0
    lava = len(simulation.dataset().id)
    assert (lava + simulation.removed) * 0.1**3 == pytest.approx(simulation.emitted_volume,
                                                                  rel=1e-12)
    assert np.abs(simulation.positions()[:, :2]).max() <= 0.8 + 1e-9


def test_cost_grows_with_the_lava_not_with_the_map():
    """The same lava on a map 100 times larger: identical particle state, same boundary cost."""
    from lava_taichi.solver.profiling import per_particle_bytes

    costs = []
    for size in (200.0, 2000.0):
        terrain = inclined_plane(size, 2.0, 10.0)
        params = resolve(VENT, {"particle_diameter": 0.5, "vent_radius": 2.0, "vent_x": 0.0,
                              "vent_y": 0.0, "domain_half_width": 0.5 * size})
        simulation = Simulation(vent_scene("map", params, terrain=terrain))
        simulation.run(2.0)
        costs.append((per_particle_bytes(simulation), simulation.particle_count,
                      simulation.boundary.terrain.shape))
    assert costs[0][0] == costs[1][0] and costs[0][1] == costs[1][1]
    # the only map-sized storage is the raster itself, 3 numbers per node, and no particles
    assert np.prod(costs[1][2]) == pytest.approx(100 * np.prod(costs[0][2]), rel=0.03)


def test_dem_round_trips_and_bad_dems_fail_clearly(tmp_path):
    terrain = shield_volcano(size=500.0, cell=10.0, relief=100.0, seed=5)
    path = tmp_path / "shield.asc"
    write_esri_ascii(terrain, path)
    again = read_dem(path)
    np.testing.assert_allclose(again.z, terrain.z, atol=1e-6)
    assert (again.x0, again.y0, again.dx) == (terrain.x0, terrain.y0, terrain.dx)
    import rioxarray  # noqa: F401

    grid = xr.DataArray(terrain.z[::-1], dims=("y", "x"),
                        coords={"y": terrain.y0 + terrain.dy * np.arange(terrain.shape[0])[::-1],
                                "x": terrain.x0 + terrain.dx * np.arange(terrain.shape[1])})
    grid.rio.to_raster(tmp_path / "shield.tif")
    np.testing.assert_allclose(read_dem(tmp_path / "shield.tif").z, terrain.z, atol=1e-3)
    with pytest.raises(TerrainError, match="does not exist"):
        read_dem(tmp_path / "missing.asc")
    (tmp_path / "bad.asc").write_text("not a dem\n")
    with pytest.raises(TerrainError, match="cannot be read"):
        read_dem(tmp_path / "bad.asc")
    z = terrain.z.copy()
    z[10, 10] = np.nan
    with pytest.raises(TerrainError, match="NODATA"):
        Heightfield(0, 0, 10, 10, z)


def test_the_real_dems_shipped_with_the_project_load():
    helens = read_dem(DEM / "mount_st_helens_1980_30m.asc", window=(562200.0, 5116400.0, 900.0))
    assert helens.dx == 30.0 and 900 < helens.z.min() < helens.z.max() < 2600
    with pytest.raises(TerrainError, match="NODATA"):
        read_dem(DEM / "mount_st_helens_1980_30m.asc")  # its corners hold no data
    colima = read_dem(DEM / "volcan_de_colima_5m_utm13n.tif", window=(645172.0, 2158032.0, 100))
    assert colima.dx == pytest.approx(5.0) and colima.z.max() == pytest.approx(3870, abs=5)


def test_vent_off_the_terrain_is_refused_before_any_work():
    terrain = inclined_plane(100.0, 5.0, 10.0)
    params = resolve(VENT, {"vent_x": 500.0, "vent_y": 0.0})
    with pytest.raises(ValueError, match="off the terrain"):
        vent_scene("off", params, terrain=terrain)


@pytest.mark.parametrize("name", ["vent_on_plane", "model1_constant_viscosity",
                                  "model2_age_viscosity", "model3_crystal_dome", "real_dem_dome"])
def test_every_scene_builds_with_its_defaults_and_preview(name):
    script = load_script(ROOT / "scenes" / f"{name}.py")
    for overrides in ({}, script.PRESETS["preview"]):
        scene = script.build(resolve(script.PARAMETERS, overrides))
        assert scene.vents and scene.vents[0].flux > 0


def test_interrupted_run_resumes_to_the_uninterrupted_result(tmp_path):
    """Deterministic mode: SIGINT mid-run, --resume, and the end state is bit-identical."""
    command = [sys.executable, "-m", "lava_taichi.cli", "run", str(ROOT / "scenes" / "vent_on_plane.py"),
               "--quiet", "--set", "deterministic=true", "--set", "end_time=3",
               "--set", "snapshot_interval=0.5"]
    whole, broken = tmp_path / "whole", tmp_path / "broken"
    subprocess.run(command + ["--out", str(whole)], check=True, timeout=600)
    process = subprocess.Popen(command + ["--out", str(broken)])
    deadline = time.time() + 300
    while not (broken / "snapshots" / "000002.nc").exists():
        assert time.time() < deadline and process.poll() is None
        time.sleep(0.05)
    process.send_signal(signal.SIGINT)
    assert process.wait(timeout=120) == 130
    assert (broken / "checkpoint.nc").exists()
    assert not (broken / "snapshots" / "000006.nc").exists()
    subprocess.run([sys.executable, "-m", "lava_taichi.cli", "run", "--resume", str(broken),
                    "--quiet"], check=True, timeout=600)
    a = xr.open_dataset(whole / "snapshots" / "000006.nc")
    b = xr.open_dataset(broken / "snapshots" / "000006.nc")
    assert float(a.time) == float(b.time) == 3.0
    np.testing.assert_array_equal(a.id.values, b.id.values)
    np.testing.assert_array_equal(a.position.values, b.position.values)
    np.testing.assert_array_equal(a.velocity.values, b.velocity.values)


def test_a_checkpoint_without_the_viscosity_guess_resumes_and_one_without_pressure_is_refused():
    # checkpoints written before the viscosity solve kept its acceleration (its next first guess)
    # lack that field: it starts at zero; a field every run needs is a clear error
    dam_break = scene("dam_break", particle_diameter=0.2)
    simulation = Simulation(dam_break)
    for _ in range(3):
        simulation.step()
    ds = simulation.checkpoint()
    assert np.abs(ds.viscous_acceleration.values).max() > 0
    older = Simulation(dam_break, checkpoint=ds.drop_vars("viscous_acceleration"))
    record = older.step()
    assert record.viscosity_iterations > 0 and not record.unconverged
    assert np.abs(older.checkpoint().viscous_acceleration.values).max() > 0
    with pytest.raises(SimulationError, match="lacks the particle field 'pressure'"):
        Simulation(dam_break, checkpoint=ds.drop_vars("pressure"))
