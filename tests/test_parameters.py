"""Parameters: validation before any work, with messages naming parameter, unit and range."""

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from lava_taichi.parameters import CATALOGUE, ParameterError, parse_assignments, resolve

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("name, value, fragment", [
    ("viscosity", "-1", "viscosity must be [0, 1e+13] Pa s"),
    ("particle_diameter", "0", "particle_diameter must be (0, inf) m"),
    ("cfl_number", "2", "cfl_number must be (0, 1]"),
    ("precision", "f16", "one of f32, f64"),
])
def test_out_of_range_values_are_refused_with_a_clear_message(name, value, fragment):
    with pytest.raises(ParameterError, match="is not allowed") as info:
        resolve({}, {name: value})
    assert fragment in str(info.value)


@pytest.mark.parametrize("name, value, kind", [
    ("density", "abc", "a number"), ("end_time", "1,5", "a number"),
    ("max_viscosity_iterations", "2.5", "a whole number"), ("deterministic", "maybe", "true or false"),
])
def test_values_that_are_not_numbers_are_told_so_not_out_of_range(name, value, kind):
    with pytest.raises(ParameterError) as info:
        resolve({}, {name: value})
    assert f"{name} = {value!r} is not {kind}: {name} must be" in str(info.value)
    assert "not allowed" not in str(info.value)


def test_unknown_parameter_lists_the_known_ones():
    with pytest.raises(ParameterError, match="unknown parameter 'viscosty'.*viscosity"):
        resolve({}, {"viscosty": "1"})


def test_scene_defaults_and_overrides_combine():
    params = resolve({"vent_radius": None, "particle_diameter": 0.1}, {"vent_radius": "2"})
    assert params.vent_radius == 2.0 and params.particle_diameter == 0.1
    assert params.viscosity == CATALOGUE["viscosity"].default
    assert json.loads(json.dumps(params.as_json()))["viscosity"]["unit"] == "Pa s"


def test_assignments_need_an_equals_sign():
    assert parse_assignments(["a=1", " b = x "]) == {"a": "1", "b": "x"}
    with pytest.raises(ParameterError, match="NAME=VALUE"):
        parse_assignments(["viscosity"])


@pytest.mark.parametrize("setting, name", [("viscosity=-1", "viscosity"),
                                           ("particle_diameter=0", "particle_diameter")])
def test_command_line_fails_at_once_naming_the_parameter(tmp_path, setting, name):
    out = tmp_path / "run"
    result = subprocess.run(
        [sys.executable, "-m", "lava_taichi.cli", "run", str(ROOT / "scenes" / "dam_break.py"),
         "--out", str(out), "--set", setting], capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert name in result.stderr and "must be" in result.stderr
    assert not out.exists(), "nothing may be written before the parameters are valid"


def test_a_scene_whose_neighbour_lists_an_int32_cannot_index_is_refused(monkeypatch):
    # 4e7 particles at 64 slots: 2.6e9 list entries, however much memory the host has
    from lava_taichi import capacity
    monkeypatch.setattr(capacity, "available_memory", lambda: 2**50)
    capacity.check(3e7, 0.5, "a test", 64)  # 1.9e9 entries fit
    with pytest.raises(ParameterError, match=r"max_neighbours = 64, 2.56e\+09 neighbour-list "
                                             r"entries, more than the 2147483647"):
        capacity.check(4e7, 0.5, "a test", 64)


@pytest.mark.parametrize("script, settings, message", [
    ("dam_break.py", ["particle_diameter=1e-9"],
     r"particle_diameter = 1e-09 m gives about 1e\+27 particles .* GiB .* use "
     r"particle_diameter >= \S+ m"),
    ("vent_on_plane.py", ["particle_diameter=1e-6"],
     r"particle_diameter = 1e-06 m gives about .* particles \(one layer of a vent"),
    ("real_dem_dome.py", ["dem=no_such_dem.tif"], r"dem = no_such_dem.tif: no such file"),
    ("real_dem_dome.py", ["vent_x=0"],
     r"the vent \(vent_x, vent_y\) is not on the DEM volcan_de_colima_5m_utm13n.tif: "
     r"\(0.0, 2158032.0\) m lies off the map, which covers x 641502.5 \.\. 645997.5 m"),
])
def test_impossible_scenes_are_refused_in_one_line_before_any_work(tmp_path, script, settings,
                                                                  message):
    out = tmp_path / "run"
    command = [sys.executable, "-m", "lava_taichi.cli", "run", str(ROOT / "scenes" / script),
               "--out", str(out)]
    for setting in settings:
        command += ["--set", setting]
    result = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    lines = [line for line in result.stderr.splitlines() if line.startswith("lava-taichi")]
    assert len(lines) == 1 and re.search(message, lines[0]), result.stderr
    assert "Taichi" not in result.stderr and not out.exists()


def test_the_memory_estimate_matches_the_fields_a_simulation_allocates():
    from lava_taichi import capacity
    from lava_taichi.setup.scene import vent_scene
    from lava_taichi.setup.solids import tilted_plane
    from lava_taichi.solver.profiling import per_particle_bytes
    from lava_taichi.solver.simulation import Simulation

    names = ("vent_x", "vent_y", "vent_radius", "vent_velocity", "slope_angle",
             "domain_half_width")
    measured = {}
    for corrected in (False, True):
        params = resolve(dict.fromkeys(names), {
            "particle_diameter": 0.1, "vent_radius": 0.3, "rheology": "crystal",
            "end_time": 0.5, "gradient_correction": corrected})
        simulation = Simulation(vent_scene("vent", params, planes=[tilted_plane(0.0)]))
        slots = simulation.state.capacity
        table = 2 * 4 * simulation.grid.table_capacity / slots  # the hash table's two int32s
        measured[corrected] = sum(per_particle_bytes(simulation).values()) + table
        estimate = capacity.slot_bytes(params.max_neighbours, corrected)
        assert estimate == pytest.approx(measured[corrected], rel=0.15)
    # the correction's fields are what the estimate adds for it, to the byte
    assert measured[True] - measured[False] == capacity.CORRECTION_BYTES_PER_SLOT


@pytest.mark.parametrize("arguments, message", [
    (["render", "{run}", "--size", "1200"], "--size takes 2 numbers separated by 'x', got '1200'"),
    (["render", "{run}", "--size", "wide x high"], "--size takes 2 numbers"),
])
def test_bad_command_line_options_are_named_in_one_line(tmp_path, capsys, arguments, message):
    from lava_taichi import cli

    assert cli.main([a.format(run=tmp_path) for a in arguments]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err


def test_a_folder_without_params_is_not_taken_for_a_run(tmp_path):
    from lava_taichi.errors import RunDirectoryError
    from lava_taichi.runs.run_directory import RunDirectory

    with pytest.raises(RunDirectoryError, match="no params.json"):
        RunDirectory(tmp_path).params()


def test_a_scene_declares_its_own_parameters():
    from lava_taichi.parameters import declare, markdown_table

    gap = declare("gap", "m", 0.2, "width of the gap", low=0.0, low_open=True)
    params = resolve({"gap": gap, "viscosity": 1e5}, {"gap": "0.5"})
    assert params.gap == 0.5 and params.viscosity == 1e5
    assert params.as_json()["gap"] == {"value": 0.5, "unit": "m", "doc": "width of the gap"}
    assert "| `gap` | m | 0.5 | (0, inf) m | width of the gap |" in markdown_table(params)
    assert "gap" not in CATALOGUE and "`gap`" not in markdown_table()
    with pytest.raises(ParameterError, match=r"gap = 0.0 m is not allowed"):
        resolve({"gap": gap}, {"gap": 0.0})
    with pytest.raises(ParameterError, match="redeclares 'viscosity'"):
        resolve({"viscosity": declare("viscosity", "Pa s", 1.0, "again")})
    with pytest.raises(ParameterError, match="unknown parameter 'gap'"):
        resolve({}, {"gap": 0.5})


def test_parameters_of_a_scene_lists_what_each_preset_sets(tmp_path, capsys):
    from lava_taichi import cli
    from lava_taichi.setup.scene import load_script

    scene = ROOT / "scenes" / "model3_crystal_dome.py"
    script = load_script(scene)
    defaults = resolve(script.PARAMETERS)
    assert cli.main(["parameters", str(scene)]) == 0
    text = capsys.readouterr().out
    assert f"lava-taichi run {scene} --preset NAME" in text
    preview = resolve(script.PARAMETERS, script.PRESETS["preview"])
    for name in script.PRESETS["preview"]:
        assert f"| preview | `{name}` | {CATALOGUE[name].unit} | {defaults[name]:g} | " \
               f"{preview[name]:g} |" in text
    assert cli.main(["parameters", str(ROOT / "scenes" / "dam_break.py")]) == 0
    assert "The scene has no presets." in capsys.readouterr().out
    bad = tmp_path / "bad.py"
    bad.write_text(f"from lava_taichi.setup.scene import load_script\n"
                   f"base = load_script({str(scene)!r})\n"
                   "PARAMETERS, build = base.PARAMETERS, base.build\n"
                   "PRESETS = {'fast': {'cfl_number': 5.0}}\n")
    assert cli.main(["parameters", str(bad)]) == 2  # told as --preset fast would tell it
    assert "cfl_number = 5.0 is not allowed" in capsys.readouterr().err
    assert cli.main(["run", str(bad), "--preset", "slow"]) == 2
    assert "has no preset 'slow'; it has: fast" in capsys.readouterr().err
