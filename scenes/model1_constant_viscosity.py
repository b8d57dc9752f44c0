"""Model 1 of the paper: constant viscosity lava from a vent on a synthetic volcano flank.

Paper values (its section 4.1): 8 km x 8 km flank, vent of radius 15 m, u_c = 0.1 m/s
(~71 m^3/s), rho = 2600 kg/m^3, d = 0.5 m, mu = 1e3 Pa s (also 1e5 and 1e7 with
--set viscosity=...), 2000 s, time step at most 0.01 s. The lava runs down the steepest path;
at 1e7 Pa s it first builds a dome. ``--preset preview`` coarsens the particles and shortens
the time so that the flow down the steepest path shows in minutes.
"""

from lava_taichi.setup.scene import FLANK_PARAMETERS, FLANK_PREVIEW, flank_scene

PARAMETERS = {**FLANK_PARAMETERS, "viscosity": 1e3, "end_time": 2000.0,
              "snapshot_interval": 100.0}
PRESETS = {"preview": FLANK_PREVIEW}


def build(params):
    return flank_scene("model1_constant_viscosity", params)


if __name__ == "__main__":
    from lava_taichi.cli import run_script

    run_script(__file__)
