"""Model 2 of the paper: viscosity growing with the lava's age, mu = mu* + alpha t.

Paper values (SPEC section 7): the flank and vent of model 1; mu* = 1e4 Pa s with
alpha = 100 Pa to 8000 s, or mu* = 1e5 Pa s with alpha = 10, 100, 500 Pa to 2000 s. The flow
splits into two streams; channels and a tube form where the margins stiffen.
"""

from lava_taichi.scene import vent_scene
from lava_taichi.terrain import volcano_flank

PARAMETERS = {
    "particle_diameter": 0.5,
    "rheology": "age",
    "viscosity": 1e4,
    "viscosity_rate": 100.0,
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
    "end_time": 8000.0,
    "snapshot_interval": 200.0,
    "max_time_step": 0.01,
}
PRESETS = {"preview": {"particle_diameter": 2.5, "vent_radius": 12.5, "end_time": 240.0,
                       "snapshot_interval": 20.0, "max_time_step": 0.1,
                       "domain_half_width": 600.0}}


def build(params):
    terrain = volcano_flank(params.terrain_size, params.terrain_cell, params.terrain_relief,
                            params.terrain_roughness, seed=params.terrain_seed)
    return vent_scene("model2_age_viscosity", params, terrain=terrain)


if __name__ == "__main__":
    from lava_taichi.cli import run_script

    run_script(__file__)
