"""A circular vent in a tilted plane: the emitter's simplest setting, constant viscosity.

The case to test the vent and the boundary on before any terrain: lava wells up through a vent
of radius ``vent_radius`` at ``vent_velocity`` and flows down a plane inclined by
``slope_angle`` (falling along +x).
"""

from lava_taichi.setup.scene import vent_scene
from lava_taichi.setup.solids import tilted_plane

PARAMETERS = {
    "particle_diameter": 0.1,
    "viscosity": 1e3,
    "vent_radius": 0.5,
    "vent_velocity": 0.1,
    "slope_angle": 10.0,
    "vent_x": 0.0,
    "vent_y": 0.0,
    "domain_half_width": 10.0,
    "end_time": 20.0,
    "snapshot_interval": 2.0,
}
PRESETS = {"preview": {"particle_diameter": 0.1, "end_time": 10.0}}


def build(params):
    return vent_scene("vent_on_plane", params, planes=[tilted_plane(params.slope_angle)])


if __name__ == "__main__":
    from lava_taichi.cli import run_script

    run_script(__file__)
