"""Model 2 of the paper: viscosity growing with the lava's age, mu = mu* + alpha t.

Paper values (its section 4.2): the flank and vent of model 1; mu* = 1e4 Pa s with
alpha = 100 Pa to 8000 s, or mu* = 1e5 Pa s with alpha = 10, 100, 500 Pa to 2000 s
(--set viscosity=1e5 --set viscosity_rate=500 --set end_time=2000). The flow splits into two
streams; channels and a tube form where the margins stiffen.
"""

from lava_taichi.setup.scene import FLANK_PARAMETERS, FLANK_PREVIEW, flank_scene

PARAMETERS = {**FLANK_PARAMETERS, "rheology": "age", "viscosity": 1e4, "viscosity_rate": 100.0,
              "end_time": 8000.0, "snapshot_interval": 200.0}
PRESETS = {"preview": FLANK_PREVIEW}


def build(params):
    return flank_scene("model2_age_viscosity", params)


if __name__ == "__main__":
    from lava_taichi.cli import run_script

    run_script(__file__)
