"""Model 1 of the paper: constant viscosity lava from a vent on a synthetic volcano flank.

Paper values (SPEC section 7): 8 km x 8 km flank, vent of radius 15 m, u_c = 0.1 m/s
(~71 m^3/s), rho = 2600 kg/m^3, d = 0.5 m, mu = 1e3 Pa s (also 1e5 and 1e7 with
--set viscosity=...), 2000 s, time step at most 0.01 s. ``--preset preview`` coarsens the
particles and shortens the time so that the flow down the steepest path shows in minutes.
"""

from lava_taichi.scene import vent_scene
from lava_taichi.terrain import volcano_flank

PARAMETERS = {
    "particle_diameter": 0.5,
    "viscosity": 1e3,
    "vent_radius": 15.0,
    "vent_velocity": 0.1,
    "vent_x": 4000.0,
    "vent_y": 1200.0,
    "domain_half_width": 1500.0,
    "terrain_size": 8000.0,
    "terrain_cell": 20.0,
    "terrain_relief": 800.0,
    "terrain_roughness": 0.08,
    "terrain_seed": 1,
    "end_time": 2000.0,
    "snapshot_interval": 100.0,
    "max_time_step": 0.01,
}
PRESETS = {"preview": {"particle_diameter": 2.5, "vent_radius": 12.5, "end_time": 240.0,
                       "snapshot_interval": 20.0, "max_time_step": 0.1,
                       "domain_half_width": 600.0}}


def build(params):
    terrain = volcano_flank(params.terrain_size, params.terrain_cell, params.terrain_relief,
                            params.terrain_roughness, seed=params.terrain_seed)
    return vent_scene("model1_constant_viscosity", params, terrain=terrain)


if __name__ == "__main__":
    from lava_taichi.cli import run_script

    run_script(__file__)
