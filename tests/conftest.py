"""Shared helpers: scenes built in code, run through the public API."""

import numpy as np
import pytest

from lava_taichi import sampling
from lava_taichi.solids import box_walls
from lava_taichi.parameters import resolve
from lava_taichi.scene import Scene


def pool_scene(viscosity=1e6, d=0.05, layers=16, depth=0.3, **overrides):
    """A pool resting in a square box whose width holds a whole number of lattice layers."""
    half = 0.5 * layers * sampling.layer_spacing(d)
    params = resolve({"box_size": 2 * half, "pool_depth": depth},
                     {"particle_diameter": d, "viscosity": viscosity, **overrides})
    positions = sampling.box((-half, -half, 0.0), (half, half, depth), d)
    return Scene("pool", params, positions, planes=box_walls(-half, half, -half, half))


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
