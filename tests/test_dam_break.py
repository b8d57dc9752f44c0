"""The cylindrical dam break (the paper's section 3) against Huppert (1982), through the command
line."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from lava_taichi.analysis import huppert, shallow_water

ROOT = Path(__file__).resolve().parents[1]


def test_huppert_solution_numbers():
    volume = np.pi * 0.25
    assert huppert.front_radius(2.915, volume, 2600, 1e3) == pytest.approx(1.220, abs=1e-3)
    assert huppert.height(0.0, 2.915, volume, 2600, 1e3) == pytest.approx(0.224, abs=1e-3)
    r = np.linspace(0, huppert.front_radius(2.915, volume, 2600, 1e3), 200001)
    h = huppert.height(r, 2.915, volume, 2600, 1e3)
    assert np.trapezoid(h * 2 * np.pi * r, r) == pytest.approx(volume, rel=1e-4)


def test_shallow_water_collapse_without_inertia_is_huppert_s():
    """The viscous shallow-water reference at Re ~ 0.002 (mu and g both 100 times the mu = 1e2
    dam break's): its front and centre depth are Huppert's similarity solution, its volume
    kept to round-off. A friction other than 3 nu u / h^2 (2 nu: +5 %) fails it."""
    volume = np.pi * 0.25
    run = shallow_water.collapse(0.5, 1.0, 2600, 1e4, 2.915, g=981, extent=2.5, cells=150)
    assert run.volume() == pytest.approx(volume, rel=1e-12)
    assert run.front() == pytest.approx(huppert.front_radius(2.915, volume, 2600, 1e4, 981),
                                        rel=0.02)
    assert run.height[0] == pytest.approx(huppert.height(0.0, 2.915, volume, 2600, 1e4, 981),
                                          rel=0.02)


@pytest.fixture(scope="module")
def dam_break_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("dam_break")
    subprocess.run([sys.executable, str(ROOT / "scenes" / "dam_break.py"), "--out", str(out),
                    "--quiet"], check=True, timeout=900)
    return out


def test_dam_break_front_and_profile_match_huppert(dam_break_run):
    summary = json.loads((dam_break_run / "dam_break.json").read_text())
    assert summary["time"] == pytest.approx(2.915, abs=1e-12)
    assert abs(summary["front_error"]) < 0.05
    # the acceptance is <= 10 %; measured 4.9-6.4 % over repeats, and a biased warm start (the
    # full previous pressure) gave 10.5 %, so the test holds the profile to what the method does
    assert summary["profile_error"] <= 0.08
    for name in ("final_state.png", "profile.png"):
        assert (dam_break_run / name).stat().st_size > 10_000


def test_dam_break_output_format_and_mass(dam_break_run):
    params = json.loads((dam_break_run / "params.json").read_text())
    assert params["particle_diameter"] == {"value": 0.05, "unit": "m",
                                           "doc": params["particle_diameter"]["doc"]}
    snapshots = sorted((dam_break_run / "snapshots").glob("*.nc"))
    times = [float(xr.open_dataset(p).time) for p in snapshots]
    assert times[0] == 0.0 and times[-1] == pytest.approx(2.915, abs=1e-12)
    assert np.allclose(np.diff(times[:-1]), 0.5)
    first, last = xr.open_dataset(snapshots[0]), xr.open_dataset(snapshots[-1])
    assert last.position.dims == ("particle", "axis") and list(last.axis.values) == ["x", "y", "z"]
    assert last.position.attrs["units"] == "m" and last.viscosity.attrs["units"] == "Pa s"
    # every particle keeps its identity and mass, so total mass is constant exactly; away from
    # the free surface the lava stays at its rest density (incompressible within 0.5 %)
    assert sorted(first.id.values) == sorted(last.id.values)
    rho0 = 2600.0
    bulk = last.density.values > 0.97 * rho0
    assert bulk.mean() > 0.5
    assert last.density.values[bulk].mean() == pytest.approx(rho0, rel=5e-3)
    diagnostics = xr.open_dataset(dam_break_run / "diagnostics.nc")
    for name in ("time", "dt", "particles", "max_speed", "kinetic_energy", "density_error_mean",
                 "density_error_max", "divergence_iterations", "viscosity_iterations",
                 "density_iterations", "balance_iterations", "wall_time"):
        assert name in diagnostics
    assert float(diagnostics.time[-1]) == pytest.approx(2.915, abs=1e-12)
    cap = params["max_time_step"]["value"]
    assert (diagnostics.dt <= cap * (1 + 1e-12)).all()
    # the CFL condition on the speed at the end of the previous step
    cfl = params["cfl_number"]["value"] * 2 * 0.05 / diagnostics.max_speed.values[:-1]
    assert (diagnostics.dt.values[1:] <= cfl * (1 + 1e-9)).all()
    assert not list(dam_break_run.rglob(".*.tmp")), "no temporary file may remain"


def test_the_step_does_not_depend_on_the_particle_order(monkeypatch):
    """Sums over neighbours may change order with the memory layout, nothing else may: a run
    that reorders the state every step ends where one reordering every 16 steps does (one
    thread, so that reductions add in one order). The over-relaxed density iterations and the
    viscosity guess carried from step to step amplify that round-off to ~2e-8 m in 20 steps
    (under 1e-10 m with neither); the guess's field left out of the reorder moved them by
    4e-3 m."""
    import lava_taichi as lt
    from lava_taichi.solver import simulation as stepping

    script = lt.load_script(ROOT / "scenes" / "dam_break.py")
    params = lt.resolve(script.PARAMETERS, {"particle_diameter": 0.1, "deterministic": True})
    ends = []
    for interval in (1, 16):
        monkeypatch.setattr(stepping, "REORDER_INTERVAL", interval)
        simulation = lt.Simulation(script.build(params))
        for _ in range(20):
            simulation.step()
        ds = simulation.dataset()
        ends.append(ds.position.values[np.argsort(ds.id.values)])
    np.testing.assert_allclose(ends[0], ends[1], rtol=0, atol=1e-7)
