"""A pool of lava at rest in a square open box: what must stay still stays still.

The box's inner width is ``box_size`` rounded to a whole number of lattice layers, so the
lattice fills it without gaps at the walls; the pool is ``pool_depth`` deep. At mu = 1e6 Pa s
(the default) the fastest particle of a snapshot stays under 1 mm/s, and of every step, the
first included, under 5 mm/s (tests/test_rest.py, benchmarks/stress.py).
"""

from lava_taichi.parameters import declare
from lava_taichi.setup import sampling
from lava_taichi.setup.scene import Scene
from lava_taichi.setup.solids import box_walls

PARAMETERS = {
    "box_size": declare("box_size", "m", 0.5, "inner edge length of the square box", low=0.0,
                        low_open=True),
    "pool_depth": declare("pool_depth", "m", 0.3, "depth of the pool", low=0.0, low_open=True),
    "viscosity": 1e6,
    "end_time": 1.0,
}


def build(params) -> Scene:
    spacing = sampling.layer_spacing(params.particle_diameter, params.particle_lattice)
    half = 0.5 * max(1, round(params.box_size / spacing)) * spacing
    positions = sampling.box((-half, -half, 0.0), (half, half, params.pool_depth),
                             params.particle_diameter, params.particle_lattice)
    return Scene("resting_pool", params, positions, planes=box_walls(-half, half, -half, half))


if __name__ == "__main__":
    from lava_taichi.cli import run_script

    run_script(__file__)
