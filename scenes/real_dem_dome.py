"""A crystallizing lava dome on a real DEM: ``--set dem=PATH``, the vent in the DEM's coordinates.

Defaults: Volcán de Colima (5 m GeoTIFF, UTM 13N, in data/dem/ with its provenance), whose dome growth
the paper's authors modelled, with the vent at its summit (E 645,172, N 2,158,032). Mount St.
Helens 1980 (30 m ESRI ASCII grid, UTM 10N) works too, e.g. the 1980 crater floor with
--set dem=mount_st_helens_1980_30m.asc --set vent_x=562200 --set vent_y=5116400 (a name that
is not a file here is looked up in data/dem/). Only a window of domain_half_width around the vent is
kept; a DEM that cannot be read, a vent off it or NODATA in the window is an error before any
simulation work.
"""

from pathlib import Path

from lava_taichi.errors import OffMapError, TerrainError
from lava_taichi.parameters import declare
from lava_taichi.setup.dem import read_dem
from lava_taichi.setup.scene import vent_scene

DEMS = Path(__file__).resolve().parents[1] / "data" / "dem"
COLIMA = DEMS / "volcan_de_colima_5m_utm13n.tif"

PARAMETERS = {
    "dem": declare("dem", "", str(COLIMA), "path of a DEM raster: ESRI ASCII grid (.asc), "
                   "GeoTIFF or netCDF (a name that is not a file here is looked up in data/dem/)",
                   kind=str),
    "particle_diameter": 0.5,
    "rheology": "crystal",
    "viscosity": 1e4,
    "vent_radius": 3.0,
    "vent_velocity": 1e-3,
    "vent_x": 645172.0,
    "vent_y": 2158032.0,
    "domain_half_width": 120.0,
    "end_time": 12 * 3600.0,
    "snapshot_interval": 3600.0,
    "max_time_step": 50.0,
}
PRESETS = {"preview": {"particle_diameter": 0.75, "end_time": 4 * 3600.0,
                       "snapshot_interval": 1800.0, "domain_half_width": 80.0}}


def build(params):
    dem = Path(params.dem)
    if not dem.is_file() and (DEMS / dem).is_file():
        dem = DEMS / dem
    if not dem.is_file():
        raise TerrainError(f"dem = {params.dem}: no such file, here or in {DEMS}")
    try:
        terrain = read_dem(dem, window=(params.vent_x, params.vent_y,
                                        params.domain_half_width + 10.0))
    except OffMapError as error:
        raise OffMapError(f"the vent (vent_x, vent_y) is not on the DEM {dem.name}: "
                          f"{error}") from None
    return vent_scene("real_dem_dome", params, terrain=terrain)


if __name__ == "__main__":
    from lava_taichi.cli import run_script

    run_script(__file__)
