"""Scenes the tests build from the project's own scene scripts, and run folders written from
snapshot datasets."""

import json
from pathlib import Path

from lava_taichi.parameters import resolve
from lava_taichi.runs.run_directory import RunDirectory
from lava_taichi.setup import sampling
from lava_taichi.setup.scene import load_script

ROOT = Path(__file__).resolve().parents[1]


def scene(name: str, **overrides):
    """The scene script ``scenes/NAME.py`` built with these parameter values."""
    script = load_script(ROOT / "scenes" / f"{name}.py")
    return script.build(resolve(script.PARAMETERS, overrides))


def pool_scene(viscosity=1e6, d=0.05, layers=16, depth=0.3, **overrides):
    """The resting pool in a box ``layers`` lattice layers wide."""
    return scene("resting_pool", particle_diameter=d, viscosity=viscosity,
                 box_size=layers * sampling.layer_spacing(d), pool_depth=depth, **overrides)


def make_run(path, particle_diameter, datasets):
    """A run folder holding these snapshots, on a floor at z = 0, as a renderer reads it."""
    directory = RunDirectory.start(path, resolve({}, {"particle_diameter": particle_diameter}))
    for k, ds in enumerate(datasets):
        directory.write_snapshot(ds, k)
    (path / "solids.json").write_text(json.dumps(
        {"planes": [{"point": [0, 0, 0], "normal": [0, 0, 1]}], "extent": 4.0}))
    return directory
