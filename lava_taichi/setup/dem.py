"""Reading digital elevation models: ESRI ASCII grids, GeoTIFFs (through rioxarray), netCDF.

A DEM becomes a ``Heightfield`` (terrain.py) with row 0 at the south edge; a window around a
point is cropped before its holes and the plausibility of its cells (dem_plausibility.py) are
checked, so a DEM with NODATA corners can be used away from them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import TerrainError
from .dem_plausibility import check_plausible
from .terrain import Heightfield


def read_dem(path: str | Path, window: tuple[float, float, float] | None = None) -> Heightfield:
    """Read an ESRI ASCII grid (.asc) or a raster xarray opens (GeoTIFF via rioxarray, netCDF).

    ``window = (x, y, half_width)`` crops around a point before holes are checked, so a DEM
    with NODATA corners can still be used away from them.
    """
    path = Path(path)
    if not path.is_file():
        raise TerrainError(f"DEM file {path} does not exist")
    try:
        if path.suffix.lower() == ".asc":
            x0, y0, dx, dy, z = _read_esri_ascii(path)
        else:
            x0, y0, dx, dy, z = _read_raster(path)
    except TerrainError:
        raise
    except Exception as error:  # any reader failure becomes one clear message
        raise TerrainError(f"DEM file {path} cannot be read: {_reason(error)}") from error
    if window is None:
        terrain = Heightfield(x0, y0, dx, dy, z)
    else:
        x, y, half = window
        terrain = _Unchecked(x0, y0, dx, dy, z).crop(x, y, half)
    check_plausible(terrain, path)
    return terrain


def _reason(error: BaseException) -> str:
    """What went wrong, from the whole chain of causes: GDAL's reader says only "Read failed.
    See previous exception for details." and keeps the real reason (a file cut short) in its
    cause."""
    texts, kind = [], type(error).__name__
    while error is not None:
        text = str(error).strip().rstrip(".")
        if text and "previous exception" not in text.lower() \
                and not any(text in earlier for earlier in texts):
            texts.append(text)
        error = error.__cause__ or error.__context__
    return "; ".join(texts) or kind


class _Unchecked:
    """A grid that may hold holes, only to be cropped (holes are checked on the result)."""

    def __init__(self, x0, y0, dx, dy, z):
        self.x0, self.y0, self.dx, self.dy, self.z = x0, y0, dx, dy, z

    bounds = Heightfield.bounds
    crop = Heightfield.crop


def _read_esri_ascii(path: Path):
    header = {}
    with path.open() as handle:
        for _ in range(6):
            key, value = handle.readline().split()[:2]
            header[key.lower()] = float(value)
        data = np.loadtxt(handle, dtype=np.float64, ndmin=2)
    ncols, nrows, cell = int(header["ncols"]), int(header["nrows"]), header["cellsize"]
    if data.shape != (nrows, ncols):
        raise TerrainError(f"{path}: the header announces {nrows} x {ncols} values, the file "
                           f"holds {data.shape[0]} x {data.shape[1]}")
    if "xllcenter" in header:
        x0, y0 = header["xllcenter"], header["yllcenter"]
    else:
        x0, y0 = header["xllcorner"] + 0.5 * cell, header["yllcorner"] + 0.5 * cell
    nodata = header.get("nodata_value")
    if nodata is not None:
        data[data == nodata] = np.nan
    return x0, y0, cell, cell, data[::-1].copy()


def _read_raster(path: Path):
    import rioxarray  # noqa: F401  (registers the engine and the .rio accessor)
    import xarray as xr

    if path.suffix.lower() in (".nc", ".nc4", ".netcdf"):
        ds = xr.open_dataset(path)
        name = next(iter(ds.data_vars))
        grid = ds[name]
    else:
        grid = xr.open_dataarray(path, engine="rasterio").squeeze(drop=True)
        if "_FillValue" in grid.attrs:
            grid = grid.where(grid != grid.attrs["_FillValue"])
    x_name = next(n for n in grid.dims if n.lower() in ("x", "lon", "longitude", "easting"))
    y_name = next(n for n in grid.dims if n.lower() in ("y", "lat", "latitude", "northing"))
    grid = grid.transpose(y_name, x_name).sortby(y_name).sortby(x_name)
    x, y = grid[x_name].values, grid[y_name].values
    return float(x[0]), float(y[0]), float(x[1] - x[0]), float(y[1] - y[0]), \
        grid.values.astype(np.float64)


def write_esri_ascii(terrain: Heightfield, path: str | Path) -> None:
    ny, nx = terrain.z.shape
    if terrain.dx != terrain.dy:
        raise TerrainError("the ESRI ASCII grid needs square cells")
    header = (f"ncols {nx}\nnrows {ny}\nxllcenter {terrain.x0!r}\nyllcenter {terrain.y0!r}\n"
              f"cellsize {terrain.dx!r}\nNODATA_value -9999\n")
    body = "\n".join(" ".join(f"{v:.6f}" for v in row) for row in terrain.z[::-1])
    Path(path).write_text(header + body + "\n")
