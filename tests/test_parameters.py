"""Parameters: validation before any work, with messages naming parameter, unit and range."""

import json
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
    ("max_viscosity_iterations", "2.5", "max_viscosity_iterations"),
    ("precision", "f16", "one of f32, f64"),
    ("density", "abc", "density"),
])
def test_out_of_range_values_are_refused_with_a_clear_message(name, value, fragment):
    with pytest.raises(ParameterError, match="is not allowed") as info:
        resolve({}, {name: value})
    assert fragment in str(info.value)


def test_unknown_parameter_lists_the_known_ones():
    with pytest.raises(ParameterError, match="unknown parameter 'viscosty'.*viscosity"):
        resolve({}, {"viscosty": "1"})


def test_scene_defaults_and_overrides_combine():
    params = resolve({"column_height": None, "particle_diameter": 0.1}, {"column_height": "2"})
    assert params.column_height == 2.0 and params.particle_diameter == 0.1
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
