"""Model 3 of the paper: crystallizing lava filling a summit crater of a Hawaiian-type shield.

Paper values (its section 4.3): vent 5.5 m across in the crater, u_c = 2e-4 m/s
(~4.75e-3 m^3/s), d = 0.25 m, the Costa et al. (2009) law (eq. 11) with crystallization
(eq. 12, phi0 = 0.6 -> phi_eq = 0.83 over 3 days), mu* = 1e3 Pa s by default (1e2, 1e4, 1e5 with
--set viscosity=...), up to 36 h (~615 m^3 of lava, most of what the summit crater of 12 m
radius and 4 m depth, ~1000 m^3, holds); the lava flows at low mu* or builds a dome with a dark,
crystal-rich carapace at high mu*. The preview emits 5x faster with coarser particles and
fills the crater in its 12 h (~1020 m^3).
"""

from lava_taichi.parameters import declare
from lava_taichi.setup.scene import vent_scene
from lava_taichi.setup.synthetic_volcanoes import shield_volcano

PARAMETERS = {
    "particle_diameter": 0.25,
    "rheology": "crystal",
    "viscosity": 1e3,
    "vent_radius": 2.75,
    "vent_velocity": 2e-4,
    "vent_x": 0.0,
    "vent_y": 0.0,
    "domain_half_width": 100.0,
    "terrain_size": 3000.0,
    "terrain_cell": 2.0,
    "terrain_relief": 400.0,
    "terrain_roughness": 0.02,
    "terrain_seed": 3,
    "crater_radius": declare("crater_radius", "m", 12.0, "radius of the shield's summit crater",
                             low=0.0, low_open=True),
    "crater_depth": declare("crater_depth", "m", 4.0, "depth of the shield's summit crater",
                            low=0.0),
    "end_time": 36 * 3600.0,
    "snapshot_interval": 3600.0,
    "max_time_step": 50.0,
}
PRESETS = {"preview": {"particle_diameter": 0.5, "vent_radius": 2.75, "vent_velocity": 1e-3,
                       "end_time": 12 * 3600.0, "snapshot_interval": 1800.0,
                       "domain_half_width": 60.0}}


def build(params):
    terrain = shield_volcano(params.terrain_size, params.terrain_cell, params.terrain_relief,
                             params.crater_radius, params.crater_depth,
                             roughness=params.terrain_roughness, seed=params.terrain_seed)
    return vent_scene("model3_crystal_dome", params, terrain=terrain)


if __name__ == "__main__":
    from lava_taichi.cli import run_script

    run_script(__file__)
