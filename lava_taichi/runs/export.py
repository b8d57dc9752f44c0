"""Export a run for other tools: a ParaView time series (.pvd of .vtp point sets) and the solids."""

from __future__ import annotations

import json
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from .run_directory import RunDirectory, read_snapshot


def export_vtk(run: str | Path, out: str | Path | None = None) -> Path:
    """Write DIR/vtk/NNNNNN.vtp (every particle field), solids.vtp and run.pvd; return the .pvd."""
    from ..viz.render import _pyvista

    pv = _pyvista()
    directory = RunDirectory(run)
    out = Path(out) if out else directory.path / "vtk"
    out.mkdir(parents=True, exist_ok=True)
    entries = []
    for path in directory.snapshot_paths():
        ds = read_snapshot(path)
        cloud = pv.PolyData(ds["position"].values)
        for name, variable in ds.data_vars.items():
            if variable.dims and variable.dims[0] == "particle" and name != "position":
                cloud.point_data[name] = np.asarray(variable.values)
        target = out / f"{path.stem}.vtp"
        cloud.save(target)
        entries.append((float(ds["time"]), target.name))
    solids = directory.path / "solids.json"
    extra = []
    if (directory.path / "terrain.nc").is_file():
        terrain = read_snapshot(directory.path / "terrain.nc")
        x, y = np.meshgrid(terrain.x.values, terrain.y.values)
        pv.StructuredGrid(x, y, terrain.z.values).extract_surface().save(out / "terrain.vtp")
        extra.append("terrain.vtp")
    if solids.is_file():
        surface = _solid_surfaces(pv, json.loads(solids.read_text()))
        if surface is not None:
            surface.save(out / "solids.vtp")
            extra.append("solids.vtp")
    lines = ['<?xml version="1.0"?>',
             '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
             "  <Collection>"]
    lines += [f'    <DataSet timestep="{t!r}" group="lava" part="0" file={quoteattr(name)}/>'
              for t, name in entries]
    lines += [f'    <DataSet timestep="0" group="solids" part="1" file={quoteattr(name)}/>'
              for name in extra]
    lines += ["  </Collection>", "</VTKFile>"]
    pvd = out / "run.pvd"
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
