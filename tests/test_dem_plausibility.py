"""A DEM's cells are checked before any work: undeclared voids, pits and spikes are refused in one
line naming the file, the cell, its value and the plausible range; the shipped DEMs pass; a
reader's failure shows its real cause."""

from pathlib import Path

import pytest

from lava_taichi.errors import TerrainError
from lava_taichi.setup.dem import read_dem, write_esri_ascii
from lava_taichi.setup.terrain import Heightfield

from helpers import ROOT

DEM = ROOT / "data" / "dem"
COLIMA = DEM / "volcan_de_colima_5m_utm13n.tif"
SUMMIT = (645172.0, 2158032.0)


@pytest.fixture(scope="module")
def summit():
    """Volcán de Colima's summit, 400 m across: real terrain to spoil."""
    return read_dem(COLIMA, window=(*SUMMIT, 200.0))


def spoiled(terrain, path: Path, edit) -> Path:
    """The terrain written as an ESRI grid whose declared NODATA is -32768, after ``edit(z)``."""
    z = terrain.z.copy()
    edit(z)
    write_esri_ascii(Heightfield(terrain.x0, terrain.y0, terrain.dx, terrain.dy, z), path)
    path.write_text(path.read_text().replace("NODATA_value -9999", "NODATA_value -32768"))
    return path


def test_the_shipped_dems_and_their_windows_are_plausible():
    for half in (30.0, 300.0, 2000.0):
        read_dem(COLIMA, window=(*SUMMIT, half))
    read_dem(COLIMA)
    read_dem(DEM / "mount_st_helens_1980_30m.asc", window=(562200.0, 5116400.0, 3000.0))


def test_an_undeclared_void_is_refused_naming_cell_value_and_range(summit, tmp_path):
    x, y = summit.x0 + 7 * summit.dx, summit.y0 + 5 * summit.dy
    path = spoiled(summit, tmp_path / "void.asc", lambda z: z.__setitem__((5, 7), -9999.0))
    with pytest.raises(TerrainError) as info:
        read_dem(path)
    message = str(info.value)
    assert message.startswith(f"DEM file {path}: the cell at x = {x:.10g}, y = {y:.10g} holds "
                              "-9999 m, outside the map's plausible range ")
    low, high = (float(v) for v in message.split("range ")[1].split(" m;")[0].split(" to "))
    assert low < summit.z.min() < summit.z.max() < high < 5000
    assert "declare such values NODATA" in message


def test_a_deep_pit_beside_the_vent_is_refused(summit, tmp_path):
    path = spoiled(summit, tmp_path / "pit.asc",
                   lambda z: z.__setitem__((slice(40, 42), slice(41, 43)), -30000.0))
    with pytest.raises(TerrainError, match="holds -30000 m, outside the map's plausible range "
                                           ".* \\(and 3 more such cells\\)"):
        read_dem(path, window=(*SUMMIT, 100.0))


def test_a_spike_within_the_maps_range_is_refused_by_its_neighbourhood(summit, tmp_path):
    path = spoiled(summit, tmp_path / "spike.asc", lambda z: z.__setitem__((20, 20), z[20, 20]
                                                                           + 150.0))
    with pytest.raises(TerrainError, match="holds [0-9.]+ m, 15[0-9.]+ m above the median of its "
                                           "5 x 5 neighbourhood .* a spike or a pit"):
        read_dem(path)
    read_dem(spoiled(summit, tmp_path / "bump.asc",
                     lambda z: z.__setitem__((20, 20), z[20, 20] + 15.0)))  # a real bump


def test_a_truncated_geotiff_names_the_real_cause(tmp_path):
    cut = tmp_path / "cut.tif"
    cut.write_bytes(COLIMA.read_bytes()[: COLIMA.stat().st_size // 2])
    with pytest.raises(TerrainError) as info:
        read_dem(cut)
    assert "previous exception" not in str(info.value).lower()
    assert "Read error" in str(info.value) or "failed" in str(info.value)
