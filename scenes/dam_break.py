"""Cylindrical dam break (the paper's section 3, fig. 1): a 1 m x 1 m cylinder of lava released on a
no-slip floor.

Validation against the axisymmetric viscous gravity current of Huppert (1982) at t = 2.915 s.
Run it with ``lava-taichi run scenes/dam_break.py`` or ``python scenes/dam_break.py``.
"""

from lava_taichi.parameters import declare
from lava_taichi.setup import sampling
from lava_taichi.setup.scene import Scene
from lava_taichi.setup.solids import floor

PARAMETERS = {
    "particle_diameter": 0.05,
    "viscosity": 1e3,
    "density": 2600.0,
    "end_time": 2.915,
    "snapshot_interval": 0.5,
    "column_height": declare("column_height", "m", 1.0, "height of the fluid cylinder", low=0.0,
                             low_open=True),
    "column_diameter": declare("column_diameter", "m", 1.0, "diameter of the fluid cylinder",
                               low=0.0, low_open=True),
    "profile_time": declare("profile_time", "s", 2.915, "time at which the profile is compared "
                            "with Huppert (1982)", low=0.0, low_open=True),
    "annulus_width": declare("annulus_width", "m", 0.1, "width of the annuli over which column "
                             "height is measured", low=0.0, low_open=True),
}


def build(params) -> Scene:
    positions = sampling.cylinder(0.5 * params.column_diameter, params.column_height,
                                  params.particle_diameter, params.particle_lattice)
    return Scene("dam_break", params, positions, planes=[floor(0.0)])


def report(out):
    """Compare the final snapshot with Huppert (1982); write the profile plot and a render."""
    from lava_taichi.analysis.dam_break_report import write_report

    write_report(out)


if __name__ == "__main__":
    from lava_taichi.cli import run_script

    run_script(__file__)
