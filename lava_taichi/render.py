"""Offscreen pyvista renders of particle snapshots (software rendering works without a display)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import xarray as xr

FIELD_LABELS = {
    "speed": "speed (m s-1)",
    "viscosity": "log10 viscosity (Pa s)",
    "crystal_fraction": "crystal fraction",
    "age": "age (s)",
    "height": "height (m)",
}


def field_values(ds: xr.Dataset, field: str) -> np.ndarray:
    """Per-particle values of a colouring field (derived ones included)."""
    if field == "speed":
        return np.linalg.norm(ds["velocity"].values, axis=1)
    if field == "height":
        return ds["position"].values[:, 2]
    if field not in ds:
        raise KeyError(f"the snapshot has no field {field!r}; it has: "
                       f"{', '.join(sorted(list(ds.data_vars) + ['speed', 'height']))}")
    values = ds[field].values
    return np.log10(values) if field == "viscosity" else values


def _pyvista():
    """pyvista set up for offscreen rendering (EGL when there is no display)."""
    if not os.environ.get("DISPLAY"):
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    import pyvista as pv

    pv.OFF_SCREEN = True
    return pv


def render_snapshot(ds: xr.Dataset, path: str | Path, field: str = "speed",
                    window_size=(1200, 800), clim=None, floor_size: float | None = None) -> Path:
    """Render the particles of ``ds`` as shaded spheres over the floor z = 0 to a PNG."""
    pv = _pyvista()
    positions = ds["position"].values
    values = field_values(ds, field)
    cloud = pv.PolyData(positions)
    cloud[field] = values
    d = float(ds.attrs.get("particle_diameter", 0.05))
    plotter = pv.Plotter(off_screen=True, window_size=list(window_size))
    plotter.set_background("white")
    extent = float(floor_size or 1.2 * np.abs(positions[:, :2]).max() + 2 * d)
    plotter.add_mesh(pv.Plane(center=(0, 0, 0), direction=(0, 0, 1), i_size=2 * extent,
                              j_size=2 * extent), color="#b8b2a7", ambient=0.3)
    plotter.add_mesh(cloud, scalars=field, render_points_as_spheres=True, point_size=max(3, 6),
                     cmap="inferno", clim=clim,
                     scalar_bar_args={"title": FIELD_LABELS.get(field, field), "color": "black"})
    plotter.add_text(f"t = {float(ds['time']):.3f} s", color="black", font_size=12)
    plotter.camera_position = [(1.6 * extent, -2.0 * extent, 1.3 * extent), (0, 0, 0.1 * extent),
                               (0, 0, 1)]
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    plotter.screenshot(str(path))
    plotter.close()
    return path
