"""Export a run for other tools: ParaView time series (.pvd) of .vtp files, and the solids.

``run.pvd`` holds the particles (a point set per snapshot, every particle field); with the
surface, ``surface.pvd`` beside it holds the lava's reconstructed free surface (a closed triangle
mesh per snapshot, ``viz.surface.lava_surface``, with crystal fraction, viscosity, age and speed at
its vertices). Both list the terrain and the solids as a second part. A snapshot without lava (a
vent's first) is written as an empty time step holding the same arrays, so that every snapshot
of a run has its file.
"""

from __future__ import annotations

import json
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from ..errors import RunDirectoryError
from .run_directory import RunDirectory, read_snapshot


def export_vtk(run: str | Path, out: str | Path | None = None) -> Path:
    """Write DIR/vtk/NNNNNN.vtp (every particle field), solids.vtp and run.pvd; return the .pvd."""
    from ..viz.render import _pyvista

    pv = _pyvista()
    directory = RunDirectory(run)
    out = _output_folder(directory, out)
    entries = []
    for path in directory.snapshot_paths():
        ds = read_snapshot(path)
        cloud = pv.PolyData(ds["position"].values)
        for name, variable in ds.data_vars.items():
            if variable.dims and variable.dims[0] == "particle" and name != "position":
                _add_point_array(cloud, name, np.asarray(variable.values))
        target = out / f"{path.stem}.vtp"
        cloud.save(target)
        entries.append((float(ds["time"]), target.name))
    return _write_collection(out / "run.pvd", entries, _write_solids(pv, directory, out))


def export_surface_vtk(run: str | Path, out: str | Path | None = None) -> Path:
    """Write DIR/vtk/surface_NNNNNN.vtp (the lava's surface with its point data), the solids and
    surface.pvd; return the .pvd. A snapshot without lava gives an empty mesh at its time."""
    from ..viz.render import _pyvista
    from ..viz.surface import lava_surface

    pv = _pyvista()
    directory = RunDirectory(run)
    out = _output_folder(directory, out)
    params = _params(directory)
    lattice = params.get("particle_lattice", {}).get("value", "bcc")
    diameter = params.get("particle_diameter", {}).get("value")  # for snapshots without one
    entries = []
    for path in directory.snapshot_paths():
        ds = read_snapshot(path)
        target = out / f"surface_{path.stem}.vtp"
        lava_surface(ds, ds.attrs.get("particle_diameter", diameter), lattice=lattice).save(target)
        entries.append((float(ds["time"]), target.name))
    return _write_collection(out / "surface.pvd", entries, _write_solids(pv, directory, out))


def _add_point_array(cloud, name: str, values: np.ndarray) -> None:
    """``cloud.point_data[name] = values``, also for no points: pyvista refuses an empty
    array, VTK itself keeps one with its components (a vector field stays a vector field)."""
    if len(values):
        cloud.point_data[name] = values
        return
    from vtkmodules.util.numpy_support import numpy_to_vtk

    array = numpy_to_vtk(values, deep=True)
    array.SetName(name)
    cloud.GetPointData().AddArray(array)


def _output_folder(directory: RunDirectory, out: str | Path | None) -> Path:
    """The export's folder (created), once the run is known to hold snapshots."""
    if not directory.snapshot_paths():
        raise RunDirectoryError(f"{directory.path} holds no snapshots yet: nothing to export")
    out = Path(out) if out else directory.path / "vtk"
    out.mkdir(parents=True, exist_ok=True)
    return out


def _params(directory: RunDirectory) -> dict:
    """The run's params.json, or nothing for a folder of snapshots without one."""
    return directory.params() if (directory.path / "params.json").is_file() else {}


def _write_solids(pv, directory: RunDirectory, out: Path) -> list[str]:
    """terrain.vtp and solids.vtp where the run has them; their file names."""
    solids = directory.path / "solids.json"
    written = []
    if (directory.path / "terrain.nc").is_file():
        terrain = read_snapshot(directory.path / "terrain.nc")
        x, y = np.meshgrid(terrain.x.values, terrain.y.values)
        pv.StructuredGrid(x, y, terrain.z.values).extract_surface().save(out / "terrain.vtp")
        written.append("terrain.vtp")
    if solids.is_file():
        surface = _solid_surfaces(pv, json.loads(solids.read_text()))
        if surface is not None:
            surface.save(out / "solids.vtp")
            written.append("solids.vtp")
    return written


def _write_collection(pvd: Path, entries: list[tuple[float, str]], solids: list[str]) -> Path:
    """A ParaView collection: the lava's files at their times (part 0), the solids (part 1)."""
    lines = ['<?xml version="1.0"?>',
             '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
             "  <Collection>"]
    lines += [f'    <DataSet timestep="{t!r}" group="lava" part="0" file={quoteattr(name)}/>'
              for t, name in entries]
    lines += [f'    <DataSet timestep="0" group="solids" part="1" file={quoteattr(name)}/>'
              for name in solids]
    lines += ["  </Collection>", "</VTKFile>"]
    pvd.write_text("\n".join(lines) + "\n")
    return pvd


def _solid_surfaces(pv, info: dict):
    meshes = []
    extent = float(info.get("extent", 10.0))
    for plane in info.get("planes", []):
        meshes.append(pv.Plane(center=plane["point"], direction=plane["normal"],
                               i_size=extent, j_size=extent))
    if not meshes:
        return None
    merged = meshes[0]
    for mesh in meshes[1:]:
        merged = merged.merge(mesh)
    return merged
