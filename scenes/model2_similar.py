"""Model 2 on its own flank, made similar and smaller: the paper's relief at 8 particles deep.

The flank and vent of models 1 and 2, scaled by the flow's own scales (lava_taichi/setup/
similarity.py): lengths across the ground by l / l_paper = 0.0283 and heights by
h0 / h0_paper = 0.133, so the relief is the paper's in units of the flow's length and depth,
and its slope below the vent is 20 degrees instead of 4.4. The lava is the channel scene's
(scenes/channel_on_slope.py: mu* = 1e3 Pa s, alpha = 300 Pa, 0.22 m^3/s from a vent of 0.42 m,
particles of 0.05 m), which shares model 2's tau/t0 = 1.5 and r/l = 0.38 (mu* = 1e4 Pa s,
alpha = 100 Pa). 90 s here are 41 t0, the paper's 2700 s of its 8000.
"""

from lava_taichi.setup.scene import SIMILAR_MODEL2_LAVA, flank_scene

LENGTH_SCALE = 0.028299  # l / l_paper: 1.104 m against 39.01 m
DEPTH_SCALE = 0.13307  # h0 / h0_paper: 0.402 m against 3.020 m

PARAMETERS = {
    **SIMILAR_MODEL2_LAVA,
    "vent_x": 4000.0 * LENGTH_SCALE,
    "vent_y": 1200.0 * LENGTH_SCALE,
    "domain_half_width": 1500.0 * LENGTH_SCALE,
    "terrain_size": 8000.0 * LENGTH_SCALE,
    "terrain_cell": 20.0 * LENGTH_SCALE,
    "terrain_relief": 800.0 * DEPTH_SCALE,
    "terrain_roughness": 0.08,
    "terrain_seed": 1,
    "max_time_step": 0.02,
}
PRESETS = {"preview": {"particle_diameter": 0.1}}


def build(params):
    return flank_scene("model2_similar", params)


if __name__ == "__main__":
    from lava_taichi.cli import run_script

    run_script(__file__)
