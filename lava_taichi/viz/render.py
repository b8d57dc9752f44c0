"""Offscreen pyvista renders of a run's snapshots: frames, sliced cross-sections and movies.

Renders read snapshots only (no Taichi), so a run can be rendered later or elsewhere. Particles
are shaded spheres of the particle diameter, or the lava's reconstructed free surface
(``surface.lava_surface``), coloured by a field with one colour range for the whole sequence
(the field's 2nd to 98th percentile, so that no single spike sets it, or the user's); the
solids of the run (``solids.json``) are drawn as shaded surfaces and the vent is marked. The
camera frames the lava over the whole sequence and stays fixed. A slice shows the slab's
particles; with the surface, the surface is cut at the slab's face and its outline drawn there.
"""

from __future__ import annotations

import json
import os
import sys
import warnings
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import xarray as xr

from ..analysis.slice_plane import SlicePlane, slab_mask
from ..errors import RenderError, RunDirectoryError
from ..progress import progress_bar
from ..runs.run_directory import RunDirectory, read_snapshot
from .surface import lava_surface

FIELDS = {
    # name: (label with unit, colour map: dark = high for crystal content as in the paper)
    "crystal_fraction": ("crystal fraction", "bone_r"),
    "viscosity": ("log10 viscosity (Pa s)", "magma_r"),
    "age": ("age (s)", "viridis"),
    "speed": ("speed (m/s)", "inferno"),
    "height": ("height (m)", "cividis"),
}
VIEWS = ("oblique", "top", "side")
CLIM_PERCENTILES = (2.0, 98.0)  # the default colour range, over every particle of the sequence


def default_field(ds: xr.Dataset) -> str:
    return "crystal_fraction" if "crystal_fraction" in ds else "speed"


def field_values(ds: xr.Dataset, name: str) -> np.ndarray:
    """Per-particle values of a colouring field (derived speed and height included)."""
    if name == "speed":
        return np.linalg.norm(ds["velocity"].values, axis=1)
    if name == "height":
        return ds["position"].values[:, 2]
    if name not in ds:
        available = sorted(set(ds.data_vars) - {"position", "velocity", "id", "time"}
                           | {"speed", "height"})
        raise RenderError(f"the run has no field {name!r}; it has: {', '.join(available)}")
    values = ds[name].values
    return np.log10(values) if name == "viscosity" else values


def surface_values(mesh, name: str) -> np.ndarray:
    """Per-vertex values of a colouring field on a lava surface, as ``field_values`` gives them
    per particle (log10 viscosity, height from the vertices)."""
    if name == "height":
        return mesh.points[:, 2]
    if name not in mesh.point_data:
        raise RenderError(f"the lava's surface has no field {name!r}; it has: "
                          f"{', '.join(sorted(set(mesh.point_data) | {'height'}))}")
    values = mesh.point_data[name]
    return np.log10(values) if name == "viscosity" else values


def display_problem() -> str | None:
    """Why no window can open on screen here, or None: on Linux both pyvista's VTK and Taichi's
    GGUI open X11 windows, so they need DISPLAY (which XWayland sets on a Wayland desktop)."""
    if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
        return "DISPLAY is not set"
    return None


def _pyvista(off_screen: bool = True):
    """pyvista, set up for offscreen rendering (EGL when there is no display) unless a window
    is wanted."""
    if display_problem():
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    import pyvista as pv

    if off_screen:
        pv.OFF_SCREEN = True
    return pv


@dataclass
class Frame:
    """Everything fixed over a sequence: field, colour range, camera, solids, slab."""

    field: str
    clim: tuple[float, float]
    bounds: np.ndarray  # (2, 3) box framing the lava over the sequence
    particle_diameter: float
    view: str = "oblique"
    window_size: tuple[int, int] = (1200, 800)
    planes: list = field(default_factory=list)
    terrain: xr.Dataset | None = None
    vent: dict | None = None
    slice_plane: SlicePlane | None = None
    surface: bool = False  # the reconstructed free surface instead of the particles
    lattice: str = "bcc"  # the lattice the fluid was sampled on: sets the surface's iso-level

    def camera(self):
        lo, hi = self.bounds
        centre = 0.5 * (lo + hi)
        size = float(max(np.max(hi - lo), 10 * self.particle_diameter))
        if self.slice_plane is not None:
            n = np.asarray(self.slice_plane.normal)
            return [tuple(centre + 1.6 * size * n), tuple(centre), (0, 0, 1)]
        if self.view == "top":
            return [tuple(centre + (0, 0, 1.8 * size)), tuple(centre), (0, 1, 0)]
        if self.view == "side":
            return [tuple(centre + (0, -1.8 * size, 0.15 * size)), tuple(centre), (0, 0, 1)]
        return [tuple(centre + np.array([0.9, -1.4, 0.9]) * size), tuple(centre), (0, 0, 1)]

    def point_pixels(self) -> float:
        """The particle diameter in pixels at this camera (vtk's view angle of 30 degrees)."""
        position, focus, _ = self.camera()
        visible = 2.0 * np.linalg.norm(np.subtract(position, focus)) * np.tan(np.radians(15.0))
        return max(2.0, self.window_size[1] * self.particle_diameter / visible)


def frame_for(datasets: list[xr.Dataset], field_name: str | None, run_info: dict,
              view: str = "oblique", window_size=(1200, 800),
              slice_plane: SlicePlane | None = None, surface: bool = False,
              clim: tuple[float, float] | None = None) -> Frame:
    """A Frame whose camera covers every dataset of the sequence, with the colour range
    ``clim`` (low, high) or else ``colour_range`` of the field over the whole sequence."""
    if view not in VIEWS:
        raise RenderError(f"view must be one of {', '.join(VIEWS)}, not {view!r}")
    name = field_name or default_field(datasets[0])
    values = np.concatenate([field_values(ds, name) for ds in datasets])
    if not values.size:
        raise RenderError("the snapshots hold no particles")
    clim = colour_range(values) if clim is None else checked_clim(clim)
    positions = np.concatenate([ds["position"].values for ds in datasets])
    d = float(datasets[0].attrs.get("particle_diameter", run_info.get("particle_diameter", 0.05)))
    bounds = np.stack([positions.min(0) - d, positions.max(0) + d])
    return Frame(name, clim, bounds, d, view, tuple(window_size), run_info.get("planes", []),
                 run_info.get("terrain"), run_info.get("vent"), slice_plane, surface,
                 run_info.get("particle_lattice", "bcc"))


def colour_range(values: np.ndarray) -> tuple[float, float]:
    """The colour range of a field's values: their ``CLIM_PERCENTILES``, so that a few outliers
    (the pop of a vent's rim, a particle flung at ten times the flow's speed) do not squeeze the
    rest of the lava into one end of the colour map; values beyond it take the end colours. Where
    those percentiles meet (a field uniform but for a few particles) the full range, and around
    a single value a range 1 % wide (or of 1 about 0)."""
    low, high = (float(v) for v in np.percentile(values, CLIM_PERCENTILES))
    if low == high:
        low, high = float(values.min()), float(values.max())
    if low == high:
        return (low - 0.5, high + 0.5) if low == 0 else \
            (low * 0.99, high * 1.01) if low > 0 else (low * 1.01, high * 0.99)
    return low, high


def checked_clim(clim) -> tuple[float, float]:
    """``clim`` as two floats, low < high; an error naming the option otherwise."""
    try:
        low, high = (float(v) for v in clim)
    except (TypeError, ValueError):
        low = high = None
    if low is None or not low < high:
        raise RenderError(f"clim (--clim LOW HIGH) must be two numbers with low < high, not "
                          f"{clim!r}")
    return low, high


POINT_STYLES = ("gaussian", "spheres")


def lava_points(ds: xr.Dataset, frame: Frame) -> tuple[np.ndarray, np.ndarray]:
    """Positions and colouring values of the particles drawn: those in the slab when sliced.
    A snapshot without lava (a vent's first) draws none; a slab that misses the lava is an
    error."""
    positions = ds["position"].values
    values = field_values(ds, frame.field)
    if frame.slice_plane is not None:
        keep = slab_mask(positions, frame.slice_plane)
        if len(positions) and not keep.any():
            raise RenderError(f"the slice {frame.slice_plane} holds no particle at "
                              f"t = {float(ds['time']):g} s")
        positions, values = positions[keep], values[keep]
    return positions, values


def scalar_bar(title: str) -> dict:
    """The colour bar's settings: horizontal, black on a white box, so that its title and labels
    stay legible where the lava under them is dark (a top view fills the frame with lava)."""
    return {"title": title, "color": "black", "vertical": False, "fmt": "%.3g",
            "background_color": "white", "fill": True}


def add_lava(plotter, pv, positions: np.ndarray, values: np.ndarray, frame: Frame,
             points: str = "gaussian", name: str | None = None):
    """The particles as spheres coloured by the frame's field; ``name`` replaces an earlier
    actor of that name. ``points="gaussian"`` draws spheres of the particle diameter (sharp at
    any zoom); ``"spheres"`` draws round points of a fixed pixel size, the style that
    exporting to HTML (vtk.js) keeps."""
    if points not in POINT_STYLES:
        raise RenderError(f"points must be one of {', '.join(POINT_STYLES)}, not {points!r}")
    label, cmap = FIELDS.get(frame.field, (frame.field, "viridis"))
    cloud = pv.PolyData(positions)
    cloud[label] = values
    style = {"style": "points_gaussian", "emissive": False} if points == "gaussian" else \
        {"style": "points", "point_size": frame.point_pixels()}
    actor = plotter.add_mesh(cloud, scalars=label, render_points_as_spheres=True, cmap=cmap,
                             clim=frame.clim, name=name, **style,
                             scalar_bar_args=scalar_bar(label))
    if points == "gaussian":
        actor.mapper.scale_factor = 0.5 * frame.particle_diameter
    return actor


def add_surface(plotter, surface, frame: Frame, name: str | None = None) -> None:
    """The lava's surface (``surface.lava_surface``) coloured by the frame's field. With a
    slice, the surface is cut at the slab's face toward the camera: the part beyond it is drawn,
    and its outline in that face, in red, around the slab's particles (which carry the colour
    bar then). ``name`` replaces an earlier actor of that name (the outline's is NAME_outline)."""
    if not surface.n_points:
        return
    label, cmap = FIELDS.get(frame.field, (frame.field, "viridis"))
    surface[label] = surface_values(surface, frame.field)
    plane = frame.slice_plane
    if plane is not None:
        normal = np.asarray(plane.normal)
        face = np.asarray(plane.point) + 0.5 * plane.thickness * normal
        outline = surface.slice(normal=normal, origin=face)
        surface = surface.clip(normal=normal, origin=face)  # keeps the side away from the camera
        if outline.n_points:  # lifted by a particle radius, so the slab's spheres never hide it
            plotter.add_mesh(outline.translate(0.5 * frame.particle_diameter * normal),
                             color="#d62728", line_width=3, render_lines_as_tubes=True,
                             name=f"{name}_outline" if name else None)
        if not surface.n_points:
            return
    plotter.add_mesh(surface, scalars=label, cmap=cmap, clim=frame.clim, smooth_shading=True,
                     name=name, show_scalar_bar=plane is None,
                     scalar_bar_args=scalar_bar(label))


def build_plotter(ds: xr.Dataset, frame: Frame, off_screen: bool = True,
                  points: str = "gaussian"):
    """The pyvista Plotter of one snapshot with a fixed Frame (solids, lava, vent, time,
    camera), built once, to be screenshotted, shown or exported."""
    pv = _pyvista(off_screen)
    positions, values = lava_points(ds, frame)
    plotter = pv.Plotter(off_screen=off_screen, window_size=list(frame.window_size))
    plotter.set_background("white")
    _add_solids(plotter, pv, frame)
    surface = lava_surface(ds, frame.particle_diameter, lattice=frame.lattice) \
        if frame.surface else None
    if surface is not None:
        add_surface(plotter, surface, frame)
    # a vent's first snapshot may hold no lava yet: terrain and vent only
    if len(positions) and (surface is None or frame.slice_plane is not None):
        add_lava(plotter, pv, positions, values, frame, points)
    if frame.vent:
        _add_vent(plotter, pv, frame)
    add_time(plotter, float(ds["time"]))
    plotter.camera_position = frame.camera()
    return plotter


def add_time(plotter, t: float) -> None:
    """The snapshot's time in the top-left corner (replacing an earlier one)."""
    plotter.add_text(f"t = {_format_time(t)}", color="black", font_size=11, name="time")


def render_dataset(ds: xr.Dataset, frame: Frame, path: str | Path) -> Path:
    """Render one snapshot with a fixed Frame to a PNG."""
    plotter = build_plotter(ds, frame)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(f".{path.name}.tmp.png")
    plotter.screenshot(str(temporary))
    plotter.close()
    os.replace(temporary, path)
    return path


def _format_time(t: float) -> str:
    if t >= 2 * 86400:
        return f"{t / 86400:.2f} d"
    if t >= 2 * 3600:
        return f"{t / 3600:.2f} h"
    return f"{t:.3f} s"


def _add_solids(plotter, pv, frame: Frame) -> None:
    lo, hi = frame.bounds
    extent = hi - lo
    centre = 0.5 * (lo + hi)
    if frame.terrain is not None:
        _add_terrain(plotter, pv, frame)
    for plane in frame.planes:
        normal = np.asarray(plane["normal"], dtype=float)
        point = np.asarray(plane["point"], dtype=float)
        if abs(normal[2]) < 0.5 and frame.view != "top" and frame.slice_plane is None:
            continue  # vertical walls would hide the lava; the floor frames it
        foot = centre - ((centre - point) @ normal) * normal
        size = 1.6 * float(np.max(extent[:2]))
        surface = pv.Plane(center=foot, direction=normal, i_size=size, j_size=size,
                           i_resolution=1, j_resolution=1)
        plotter.add_mesh(surface, color="#9c8f7f", ambient=0.25, diffuse=0.8, specular=0.0)


def _add_terrain(plotter, pv, frame: Frame) -> None:
    """The terrain around the lava as a lit surface (light and shade from the relief)."""
    lo, hi = frame.bounds
    margin = 0.6 * float(np.max(hi[:2] - lo[:2]))
    terrain = frame.terrain.sel(x=slice(lo[0] - margin, hi[0] + margin),
                                y=slice(lo[1] - margin, hi[1] + margin))
    if frame.slice_plane is not None or terrain.sizes["x"] < 2 or terrain.sizes["y"] < 2:
        return
    x, y = np.meshgrid(terrain.x.values, terrain.y.values)
    surface = pv.StructuredGrid(x, y, terrain.z.values)
    plotter.add_mesh(surface, color="#b9ad9b", ambient=0.2, diffuse=0.9, specular=0.05,
                     smooth_shading=True)


def _add_vent(plotter, pv, frame: Frame) -> None:
    vent = frame.vent
    disc = pv.Disc(center=(vent["x"], vent["y"], vent.get("z", 0.0) + 0.01 * frame.particle_diameter),
                   inner=0.0, outer=vent["radius"], normal=(0, 0, 1), c_res=48)
    plotter.add_mesh(disc, color="#d62728", opacity=0.8)


# --- sequences ------------------------------------------------------------------------------
def run_info(directory: RunDirectory) -> dict:
    """What a renderer needs from the run folder besides snapshots: solids, vent, diameter,
    lattice."""
    info = {}
    solids = directory.path / "solids.json"
    if solids.is_file():
        info.update(json.loads(solids.read_text()))
    if (directory.path / "terrain.nc").is_file():
        info["terrain"] = read_snapshot(directory.path / "terrain.nc")
    if (directory.path / "params.json").is_file():
        params = directory.params()
        info["particle_diameter"] = params.get("particle_diameter", {}).get("value", 0.05)
        info["particle_lattice"] = params.get("particle_lattice", {}).get("value", "bcc")
    return info


def scene_info(scene) -> dict:
    """What ``run_info`` reads from a run folder, taken from a Scene in memory instead (a
    simulation's scene, before anything is written)."""
    from ..setup.terrain import terrain_dataset

    info = {**scene.solids_record(), "particle_diameter": scene.params.particle_diameter,
            "particle_lattice": scene.params.particle_lattice}
    if scene.terrain is not None:
        info["terrain"] = terrain_dataset(scene.terrain)
    return info


def readable_snapshots(directory: RunDirectory) -> tuple[list[tuple[Path, xr.Dataset]], dict]:
    """The run's snapshots that can be read, as (path, dataset), and the reason for each
    other one; an error when none can."""
    paths = directory.snapshot_paths()
    if not paths:
        raise RenderError(f"{directory.path} holds no snapshots")
    readable, failures = [], {}
    for p in paths:
        try:
            readable.append((p, read_snapshot(p)))
        except RunDirectoryError as error:
            failures[p.name] = str(error)
    if not readable:
        raise RenderError(f"no snapshot of {directory.path} can be read: {failures}")
    return readable, failures


def _render_job(job) -> tuple[str, str | None]:
    path, frame, out = job
    try:
        render_dataset(read_snapshot(path), frame, out)
        return str(out), None
    except (RenderError, RunDirectoryError) as error:
        return str(out), str(error)


def render_run(run: str | Path, out: str | Path | None = None, field_name: str | None = None,
               view: str = "oblique", window_size=(1200, 800), slice_plane: SlicePlane | None = None,
               movie: bool = True, workers: int | None = None, progress: bool = True,
               fps: int = 10, surface: bool = False,
               clim: tuple[float, float] | None = None) -> dict:
    """Render every readable snapshot of a run; a bad snapshot is reported, the rest render.
    ``surface`` draws the lava's reconstructed surface instead of its particles (frames
    NNNNNN_surface.png); ``clim`` (low, high) sets the colour range (``frame_for``)."""
    directory = RunDirectory(run)
    readable, failures = readable_snapshots(directory)
    out = Path(out) if out else directory.path / "renders"
    info = run_info(directory)
    frame = frame_for([ds for _, ds in readable], field_name, info, view, window_size, slice_plane,
                      surface, clim)
    suffix = ("_surface" if surface else "") + ("_slice" if slice_plane is not None else "")
    jobs = [(p, frame, out / f"{p.stem}{suffix}.png") for p, _ in readable]
    workers = workers or min(len(jobs), os.cpu_count() or 1)
    written = []
    with progress_bar(desc="render", total=len(jobs), unit="frame", disable=not progress) as bar:
        if workers > 1 and len(jobs) > 1:
            with ProcessPoolExecutor(workers) as pool:
                for name, error in pool.map(_render_job, jobs):
                    _collect(name, error, written, failures)
                    bar.update()
        else:
            for job in jobs:
                _collect(*_render_job(job), written, failures)
                bar.update()
    result = {"frames": written, "failures": failures, "field": frame.field,
              "clim": frame.clim}
    if movie and len(written) > 1:
        result["movie"] = str(write_movie([Path(w) for w in written],
                                          out / f"movie{suffix}", fps))
    return result


def _collect(name, error, written, failures):
    if error is None:
        written.append(name)
    else:
        failures[Path(name).name] = error
        warnings.warn(f"{name}: {error}", stacklevel=2)


def write_movie(frames: list[Path], stem: Path, fps: int = 10) -> Path:
    """MP4 through imageio-ffmpeg; a GIF when no ffmpeg can be found."""
    import imageio.v2 as imageio

    images = [imageio.imread(f) for f in frames]
    try:
        path = stem.with_suffix(".mp4")
        with imageio.get_writer(path, fps=fps, codec="libx264", quality=8,
                                macro_block_size=8) as writer:
            for image in images:
                writer.append_data(image[:, :, :3])
    except (ImportError, RuntimeError, OSError):
        path = stem.with_suffix(".gif")
        imageio.mimsave(path, images, duration=1.0 / fps)
    return path
