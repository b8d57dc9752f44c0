"""The lava's free surface as a triangle mesh, reconstructed from a snapshot's particles.

The method is splashsurf's (Löschner et al., github.com/InteractiveComputerGraphics/splashsurf,
through its Python bindings ``pysplashsurf``): each particle's density is the SPH sum
rho_i = sum_j m W(x_i - x_j), and marching cubes (Lorensen & Cline 1987) extracts an iso-surface of
the colour field c(x) = sum_j (m / rho_j) W(x - x_j), about 1 inside the lava and 0 outside.
The kernel is the solver's: the cubic spline reaching 2 d. Splashsurf gives each particle the
volume of a cube of edge twice its radius, so a radius of d / 2 gives the solver's volume d^3.

The iso-level is derived, not tuned (``iso_level``): it is the level at which the surface of a
resting block of lattice particles encloses the particles' volume. The fields of the particles
reach the mesh's vertices by splashsurf's normalized (Shepard) SPH interpolation,
sum_j A_j V_j W_j / sum_j V_j W_j, a weighted mean that stays within the particles' range.

Reads a snapshot Dataset only (no solver, no Taichi), so the interactive viewers, the offscreen
renders and the ParaView export share it.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import xarray as xr

from ..discretization import SUPPORT_RADIUS_PER_DIAMETER, bcc_cube_edge
from ..errors import RenderError
from ..setup import sampling

LATTICES = ("bcc", "cubic")
CELLS_PER_DIAMETER = 4  # marching-cubes cells per particle diameter (splashsurf's cube 0.5 r)
CELLS_PER_DIAMETER_RANGE = (1, 16)


def lava_surface(ds: xr.Dataset, particle_diameter: float | None = None, *,
                 lattice: str = "bcc", cells_per_diameter: int = CELLS_PER_DIAMETER):
    """The closed surface of a snapshot's lava as a ``pyvista.PolyData`` of triangles.

    ``particle_diameter`` (m) defaults to the snapshot's attribute; ``lattice`` is the one the
    fluid was sampled on (it sets the iso-level, ``iso_level``); ``cells_per_diameter`` is the
    marching-cubes resolution. Point data: crystal_fraction, viscosity (Pa s), age (s) where the
    snapshot has them, and speed (m/s). A snapshot without particles gives an empty mesh.
    """
    import pyvista as pv

    d = _particle_diameter(ds, particle_diameter)
    _check_resolution(cells_per_diameter)
    positions = np.ascontiguousarray(ds["position"].values, dtype=np.float64)
    fields = particle_fields(ds)
    if len(positions) == 0:
        mesh = pv.PolyData()
        for name in fields:
            mesh.point_data[name] = np.zeros(0)
        return mesh
    triangulated = _reconstruct(positions, fields, d, iso_level(lattice), cells_per_diameter)
    vertices = np.asarray(triangulated.mesh.vertices, dtype=np.float64)
    triangles = np.asarray(triangulated.mesh.triangles, dtype=np.int64)
    mesh = pv.PolyData.from_regular_faces(vertices, triangles)
    for name, values in triangulated.point_attributes.items():
        mesh.point_data[name] = 10.0 ** values if name == "viscosity" else values
    return mesh


def particle_fields(ds: xr.Dataset) -> dict[str, np.ndarray]:
    """The per-particle fields a surface carries, as they are interpolated: viscosity as log10
    (it spans decades: a linear mean would be nearly the stiffest particle's), speed from the
    velocity (so it stays within the particles' speeds, unlike the norm of a mean velocity)."""
    fields = {}
    for name in ("crystal_fraction", "viscosity", "age"):
        if name in ds:
            values = np.asarray(ds[name].values, dtype=np.float64)
            fields[name] = np.log10(values) if name == "viscosity" else values
    if "velocity" in ds:
        fields["speed"] = np.linalg.norm(np.asarray(ds["velocity"].values, dtype=np.float64),
                                         axis=1)
    return fields


def _reconstruct(positions, fields, d: float, level: float, cells_per_diameter: int):
    """splashsurf's pipeline with the lengths it takes in multiples of the particle radius."""
    import pysplashsurf

    radius = 0.5 * d
    mesh, _ = pysplashsurf.reconstruction_pipeline(
        positions, attributes_to_interpolate=fields, particle_radius=radius, rest_density=1.0,
        smoothing_length=SUPPORT_RADIUS_PER_DIAMETER * d / (2.0 * radius),  # support = 2 h
        cube_size=d / cells_per_diameter / radius, iso_surface_threshold=level)
    return mesh


def _particle_diameter(ds: xr.Dataset, particle_diameter: float | None) -> float:
    if particle_diameter is None:
        if "particle_diameter" not in ds.attrs:
            raise RenderError("the snapshot has no particle_diameter attribute: pass "
                              "particle_diameter (m, > 0)")
        particle_diameter = ds.attrs["particle_diameter"]
    d = float(particle_diameter)
    if not np.isfinite(d) or d <= 0:
        raise RenderError(f"particle_diameter = {particle_diameter!r}: it must be a length "
                          "in m, > 0")
    return d


def _check_resolution(cells_per_diameter: int) -> None:
    low, high = CELLS_PER_DIAMETER_RANGE
    if not (isinstance(cells_per_diameter, (int, np.integer))
            and low <= cells_per_diameter <= high):
        raise RenderError(f"cells_per_diameter = {cells_per_diameter!r}: it must be an integer "
                          f"from {low} to {high}")


# --- the iso-level ----------------------------------------------------------------------------
def cubic_spline(r: np.ndarray, support: float) -> np.ndarray:
    """The cubic spline kernel of compact support ``support`` (splashsurf's and the solver's)."""
    q = np.asarray(r) / support
    sigma = 8.0 / (np.pi * support**3)
    inner = 6.0 * q**3 - 6.0 * q**2 + 1.0
    outer = 2.0 * np.clip(1.0 - q, 0.0, None) ** 3
    return sigma * np.where(q <= 0.5, inner, outer)


@lru_cache(maxsize=None)
def iso_level(lattice: str = "bcc") -> float:
    """The colour-field level at which the surface of resting lattice particles encloses
    their volume (0.649 on the bcc lattice, 0.586 on the cubic one).

    Each particle stands for a volume d^3 and the lattice's layers are one layer spacing s apart
    (``setup.sampling``), so the lava of a resting block ends s / 2 above its top layer. The level
    is the colour field c = sum_j W(x - x_j) / sum_k W(x_j - x_k) (splashsurf's, with m / rho_j
    written out), averaged over one lateral period of that plane above a half-space of lattice
    particles. c is free of scale, so the half-space is built at d = 1. Faces then sit where the
    particles' volume ends; edges and corners round off by about a particle.
    """
    if lattice not in LATTICES:
        raise RenderError(f"lattice = {lattice!r}: use one of {', '.join(LATTICES)}")
    support = SUPPORT_RADIUS_PER_DIAMETER
    spacing = sampling.layer_spacing(1.0, lattice)
    particles = _half_space(lattice, support)
    volumes = 1.0 / cubic_spline(_distances(particles, particles), support).sum(axis=1)
    plane = _plane_above_top_layer(particles, lattice, spacing)
    colour = cubic_spline(_distances(plane, particles), support) @ volumes
    return float(colour.mean())


def _half_space(lattice: str, support: float) -> np.ndarray:
    """Lattice particles of diameter 1 below z = 0, reaching far enough sideways and down that
    every particle near the top centre has all its neighbours (and they theirs)."""
    spacing = sampling.layer_spacing(1.0, lattice)
    half_width = 3.0 * support  # > 2 supports + the lateral period the level is averaged over
    depth = spacing * np.ceil(3.0 * support / spacing)
    return sampling.lattice((-half_width, -half_width, -depth), (half_width, half_width, 0.0),
                            1.0, lattice)


def _plane_above_top_layer(particles: np.ndarray, lattice: str, spacing: float,
                           samples: int = 16) -> np.ndarray:
    """Points covering one lateral period of the lattice, half a layer above its top layer."""
    period = bcc_cube_edge(1.0) if lattice == "bcc" else 1.0  # a layer repeats every cube edge
    top = particles[:, 2].max()
    offsets = (np.arange(samples) + 0.5) / samples * period
    u, v = np.meshgrid(offsets, offsets, indexing="ij")
    z = np.full(u.size, top + 0.5 * spacing)
    return np.stack([u.ravel(), v.ravel(), z], axis=1)


def _distances(points: np.ndarray, particles: np.ndarray) -> np.ndarray:
    return np.linalg.norm(points[:, None, :] - particles[None, :, :], axis=2)
