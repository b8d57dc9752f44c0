"""Channels at a scale two cores resolve: model 2's flow made similar and smaller.

Lava of the age law mu = mu* + alpha t wells up through a vent on a 20 degree flank that eases
to 8 degrees 6 m downslope. The paper's model 2 (mu* = 1e4 Pa s, alpha = 100 Pa, 71 m^3/s on the
4.4 degrees of its flank below the vent) and this scene share the groups of
lava_taichi/setup/similarity.py: the stiffening time against the spreading time, tau/t0 = 1.51
here and 1.54 there, and the vent's radius against the flow's length scale, r/l = 0.38 in both;
the Reynolds number is 0.52 here and 0.47 there. The depth scale h0 = (3 mu* Q / (rho g))^(1/4)
= 0.40 m is 8 particles of 0.05 m. The run lasts T = 90 s = 41 t0 (T/tau = 27; the paper's 8000
s are 123 t0). The steeper flank is what makes it affordable: the lava erupted by T/t0 is s^-2
(T/t0) h0^3, 160 000 particles here. What it does not keep is the flow's aspect ratio, h0/l =
tan(slope). ``--set ridge_height=0.8`` puts a ridge down the flank below the vent, which splits
the flow in two. Read its levees and core with ``lava-taichi slice DIR --across N``, or all its
snapshots with ``python benchmarks/channel.py``.
"""

from lava_taichi.parameters import declare
from lava_taichi.setup.scene import SIMILAR_MODEL2_LAVA, vent_scene
from lava_taichi.setup.synthetic_volcanoes import slope_with_runout

PARAMETERS = {
    **SIMILAR_MODEL2_LAVA,
    "vent_x": 0.0,
    "vent_y": 0.0,
    "slope_angle": 20.0,
    "runout_slope_angle": declare("runout_slope_angle", "degree", 8.0, "slope the flank eases "
                                  "to downslope of break_distance", low=0.0, high=60.0),
    "break_distance": declare("break_distance", "m", 6.0, "distance downslope of the vent at "
                              "which the flank eases to runout_slope_angle", low=0.0),
    "ridge_height": declare("ridge_height", "m", 0.0, "height of a ridge down the flank's "
                            "centreline from ridge_start on, which splits the flow (0: none)",
                            low=0.0),
    "ridge_start": declare("ridge_start", "m", 1.5, "distance downslope of the vent at which "
                           "the ridge begins to rise", low=0.0),
    "terrain_size": 20.0,
    "terrain_cell": 0.1,
    "domain_half_width": 16.0,
}
PRESETS = {"preview": {"particle_diameter": 0.1}}


def build(params):
    terrain = slope_with_runout(params.terrain_size, 0.75 * params.terrain_size,
                                params.terrain_cell, params.slope_angle,
                                params.runout_slope_angle, params.break_distance,
                                ridge_height=params.ridge_height,
                                ridge_start=params.ridge_start)
    return vent_scene("channel_on_slope", params, terrain=terrain)


if __name__ == "__main__":
    from lava_taichi.cli import run_script

    run_script(__file__)
