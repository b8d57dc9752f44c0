"""Sliced cross-sections and the carapace analysis of domes and tubes (paper fig. 8e-f).

A slice is the slab of particles within half a thickness of a vertical plane. By default the
plane passes through the vent (or, without a vent, the lava's centre) and contains the main
flow direction (the principal horizontal axis of the lava). In the slab each particle is carapace
or core by a threshold on crystal fraction or log10 viscosity; the carapace thickness is measured
normal to the surface: in each angular sector around the dome axis, the median over the outer
layer of particles (within half a diameter of the outermost) of the distance to the nearest
core particle.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr

from ..errors import UsageError
from ..viz.figures import pyplot, save


@dataclass(frozen=True)
class SlicePlane:
    point: tuple[float, float, float]
    normal: tuple[float, float, float]
    thickness: float

    def __post_init__(self):
        n = np.asarray(self.normal, dtype=float)
        if np.linalg.norm(n) == 0 or self.thickness <= 0:
            raise UsageError("a slice needs a non-zero normal and a positive thickness")
        object.__setattr__(self, "normal", tuple(float(v) for v in n / np.linalg.norm(n)))
        object.__setattr__(self, "point", tuple(float(v) for v in self.point))

    def __str__(self) -> str:
        point = ", ".join(f"{v:g}" for v in self.point)
        normal = ", ".join(f"{v + 0.0:.3g}" for v in self.normal)
        return f"plane through ({point}) m with normal ({normal}), {self.thickness:g} m thick"

    def in_plane_axis(self) -> np.ndarray:
        """Horizontal unit vector lying in the plane (the section's abscissa)."""
        n = np.asarray(self.normal)
        axis = np.cross((0.0, 0.0, 1.0), n)
        if np.linalg.norm(axis) < 1e-9:  # a horizontal plane: use x
            axis = np.array([1.0, 0.0, 0.0])
        return axis / np.linalg.norm(axis)

    def coordinates(self, positions: np.ndarray) -> np.ndarray:
        """(u, z): distance along the plane's horizontal axis from ``point``, and height."""
        relative = np.asarray(positions) - np.asarray(self.point)
        return np.stack([relative @ self.in_plane_axis(), np.asarray(positions)[:, 2]], axis=1)


def slab_mask(positions: np.ndarray, plane: SlicePlane) -> np.ndarray:
    """Particles within half the slab thickness of the plane (inclusive)."""
    distance = (np.asarray(positions) - np.asarray(plane.point)) @ np.asarray(plane.normal)
    return np.abs(distance) <= 0.5 * plane.thickness


def default_plane(ds: xr.Dataset, thickness: float, vent: dict | None = None) -> SlicePlane:
    """Vertical plane through the vent (or the lava's centre) along the main flow direction."""
    xy = ds["position"].values[:, :2]
    centre = np.array([vent["x"], vent["y"]]) if vent else xy.mean(axis=0)
    spread = np.cov((xy - centre).T) if len(xy) > 2 else np.eye(2)
    values, vectors = np.linalg.eigh(spread)
    flow = vectors[:, np.argmax(values)]
    normal = (-flow[1], flow[0], 0.0)
    return SlicePlane((float(centre[0]), float(centre[1]), 0.0), normal, thickness)


def classify(ds: xr.Dataset, field: str, threshold: float) -> np.ndarray:
    """True for carapace particles: crystal fraction or log10 viscosity at or above threshold."""
    values = ds[field].values
    values = np.log10(values) if field == "viscosity" else values
    return values >= threshold


def default_threshold(ds: xr.Dataset, field: str, params: dict | None = None) -> float:
    """Midway between vent and equilibrium crystal fraction, or the middle of log10 mu."""
    if field == "crystal_fraction" and params and "crystal_fraction_initial" in params:
        return 0.5 * (params["crystal_fraction_initial"]["value"]
                      + params["crystal_fraction_equilibrium"]["value"])
    values = ds[field].values
    values = np.log10(values) if field == "viscosity" else values
    return float(0.5 * (values.min() + values.max()))


def analyse(ds: xr.Dataset, plane: SlicePlane, field: str, threshold: float,
            particle_diameter: float, sector_degrees: float = 5.0) -> xr.Dataset:
    """Carapace thickness against angle from the dome axis (sectors of at least
    ``sector_degrees``), core extent, and horizontal and vertical profiles of the field."""
    positions = ds["position"].values
    keep = slab_mask(positions, plane)
    if keep.sum() < 3:
        raise UsageError(f"the slice {plane} holds {int(keep.sum())} particles: it misses the lava")
    section = plane.coordinates(positions[keep])
    carapace = classify(ds, field, threshold)[keep]
    raw = ds[field].values[keep]
    u, z = section[:, 0], section[:, 1]
    base = z.min() - 0.5 * particle_diameter
    structured = carapace.any() and (~carapace).any()
    angle = np.degrees(np.arctan2(u, z - base))
    radius = np.hypot(u, z - base)
    # sectors at least 2.5 diameters wide at the surface, so each holds its surface particles
    width = max(sector_degrees, np.degrees(2.5 * particle_diameter / radius.max()))
    edges = np.linspace(-90.0, 90.0, int(180.0 // width) + 1)
    thickness = np.full(len(edges) - 1, np.nan)
    surface = np.full((len(edges) - 1, 2), np.nan)
    core = section[~carapace]
    for k in range(len(edges) - 1):
        inside = (angle >= edges[k]) & (angle < edges[k + 1])
        if not inside.any():
            continue
        members = np.flatnonzero(inside)
        outer = members[radius[members] >= radius[members].max() - 0.5 * particle_diameter]
        surface[k] = np.median(section[outer], axis=0)
        if structured:  # median over the outer layer of each sector: robust to lattice steps
            depth = [np.min(np.hypot(*(core - section[j]).T)) if carapace[j] else 0.0
                     for j in outer]
            thickness[k] = float(np.median(depth))
    values = np.log10(raw) if field == "viscosity" else raw
    profile_edges = np.arange(u.min(), u.max() + particle_diameter, particle_diameter)
    height_edges = np.arange(z.min(), z.max() + particle_diameter, particle_diameter)

    def binned(coordinate, bin_edges):
        index = np.clip(np.digitize(coordinate, bin_edges) - 1, 0, len(bin_edges) - 2)
        counts = np.bincount(index, minlength=len(bin_edges) - 1)
        sums = np.bincount(index, weights=values, minlength=len(bin_edges) - 1)
        with np.errstate(invalid="ignore", divide="ignore"):
            return sums / counts

    label = "log10 viscosity" if field == "viscosity" else field
    result = xr.Dataset(
        {
            "carapace_thickness": ("angle", thickness, {"units": "m", "long_name":
                                   "carapace thickness normal to the surface"}),
            "surface_u": ("angle", surface[:, 0], {"units": "m"}),
            "surface_z": ("angle", surface[:, 1], {"units": "m"}),
            "horizontal_profile": ("u", binned(u, profile_edges), {"long_name": f"mean {label}"}),
            "vertical_profile": ("z", binned(z, height_edges), {"long_name": f"mean {label}"}),
            "section_u": ("slab_particle", u, {"units": "m"}),
            "section_z": ("slab_particle", z, {"units": "m"}),
            "section_value": ("slab_particle", values, {"long_name": label}),
            "is_carapace": ("slab_particle", carapace.astype(np.int8)),
        },
        coords={"angle": ("angle", 0.5 * (edges[1:] + edges[:-1]), {"units": "degree",
                          "long_name": "angle from the dome axis"}),
                "u": 0.5 * (profile_edges[1:] + profile_edges[:-1]),
                "z": 0.5 * (height_edges[1:] + height_edges[:-1])},
        attrs={"time": float(ds["time"]), "field": field, "threshold": threshold,
               "has_carapace": int(structured), "plane_point": list(plane.point),
               "plane_normal": list(plane.normal), "slab_thickness": plane.thickness,
               "core_half_width": float(np.abs(core[:, 0]).max()) if len(core) else 0.0,
               "core_top": float(core[:, 1].max()) if len(core) else float("nan"),
               "particle_diameter": particle_diameter},
    )
    return result


def plot_analysis(result: xr.Dataset, path) -> None:
    plt = pyplot()

    fig, (section, profile) = plt.subplots(1, 2, figsize=(12, 4.5),
                                           gridspec_kw={"width_ratios": [2, 1]})
    u, z, value = result.section_u.values, result.section_z.values, result.section_value.values
    d = result.attrs["particle_diameter"]
    cmap = "bone_r" if result.attrs["field"] == "crystal_fraction" else "magma_r"
    points = section.scatter(u, z, c=value, s=max(2.0, 400 * d / max(np.ptp(u), d)), cmap=cmap)
    fig.colorbar(points, ax=section, label=result.section_value.attrs["long_name"])
    if result.attrs["has_carapace"] and len(u) > 3:
        section.tricontour(u, z, result.is_carapace.values.astype(float), levels=[0.5],
                           colors="C3", linewidths=1.5)
    section.set_aspect("equal")
    section.set_xlabel("distance along the section (m)")
    section.set_ylabel("height (m)")
    section.set_title(f"slice at t = {result.attrs['time']:.4g} s; red: carapace / core")
    profile.plot(result.angle, result.carapace_thickness / d, "o-")
    profile.set_xlabel("angle from the dome axis (degree)")
    profile.set_ylabel("carapace thickness (particle diameters)")
    profile.set_title("no carapace" if not result.attrs["has_carapace"] else "carapace thickness")
    profile.grid(alpha=0.3)
    save(fig, path)
