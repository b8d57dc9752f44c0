"""Seeded synthetic volcanoes for the paper's models: a flank (models 1-2), a shield with a summit
crater (model 3), and an inclined plane."""

from __future__ import annotations

import numpy as np

from .terrain import Heightfield


def _smooth_noise(rng, shape, scale_cells: float) -> np.ndarray:
    """Random field smoothed over ~scale_cells (Gaussian filter in Fourier space; at most a
    sixth of the grid), zero mean and unit standard deviation."""
    scale_cells = min(scale_cells, min(shape) / 6.0)
    noise = rng.standard_normal(shape)
    ky = np.fft.fftfreq(shape[0])[:, None]
    kx = np.fft.fftfreq(shape[1])[None, :]
    smooth = np.real(np.fft.ifft2(np.fft.fft2(noise) * np.exp(-2 * (np.pi * scale_cells) ** 2
                                                              * (kx**2 + ky**2))))
    smooth -= smooth.mean()
    return smooth / (smooth.std() or 1.0)


BUMP_SIZE = 300.0 / 8000.0  # the flank's bumps, a fraction of its size (300 m on the paper's)


def volcano_flank(size: float = 8000.0, cell: float = 20.0, relief: float = 800.0,
                  roughness: float = 0.08, valleys: int = 5, seed: int = 1) -> Heightfield:
    """A volcano flank for models 1-2: a slope falling from the summit (south) northwards,
    with radial valleys and ridges that split flows, and small-scale roughness. Its shape is
    the same at every size: scaled by ``size`` across and ``relief`` up."""
    rng = np.random.default_rng(seed)
    n = int(round(size / cell)) + 1
    y, x = np.meshgrid(np.linspace(0, size, n), np.linspace(0, size, n), indexing="ij")
    summit = np.array([0.5 * size, -0.35 * size])
    distance = np.hypot(x - summit[0], y - summit[1])
    azimuth = np.arctan2(y - summit[1], x - summit[0])
    cone = relief * np.exp(-distance / (0.55 * size))
    cone -= cone.min()
    phases = rng.uniform(0, 2 * np.pi, 2)
    corrugation = np.cos(valleys * (azimuth - np.pi / 2) * 6 + phases[0]) \
        + 0.5 * np.cos(valleys * 1.7 * (azimuth - np.pi / 2) * 6 + phases[1])
    ridges = 0.04 * relief * corrugation * np.clip(distance / size, 0, 1)
    bumps = roughness * relief * 0.25 * _smooth_noise(rng, x.shape, BUMP_SIZE * size / cell)
    return Heightfield(0.0, 0.0, cell, cell, cone + ridges + bumps)


def shield_volcano(size: float = 3000.0, cell: float = 5.0, relief: float = 400.0,
                   crater_radius: float = 60.0, crater_depth: float = 40.0,
                   side_craters: int = 2, roughness: float = 0.02, seed: int = 3) -> Heightfield:
    """A Hawaiian-type shield for model 3: gentle lower and steeper upper reaches, erosion-like
    radial gullies, a summit crater at the centre and smaller craters beside it."""
    rng = np.random.default_rng(seed)
    n = int(round(size / cell)) + 1
    y, x = np.meshgrid(np.linspace(-size / 2, size / 2, n), np.linspace(-size / 2, size / 2, n),
                       indexing="ij")
    rho = np.hypot(x, y)
    azimuth = np.arctan2(y, x)
    scale = 0.45 * size
    shield = relief * (1.0 / (1.0 + (rho / scale) ** 2) ** 1.5)
    gullies = 0.015 * relief * np.cos(23 * azimuth + rng.uniform(0, 2 * np.pi)) \
        * np.clip((rho - 2 * crater_radius) / scale, 0, 1)
    z = shield + gullies
    z -= crater_depth * np.exp(-(rho / crater_radius) ** 4)  # flat-floored summit crater
    for k in range(side_craters):
        angle = rng.uniform(0, 2 * np.pi)
        centre = (2.8 + 1.2 * k) * crater_radius * np.array([np.cos(angle), np.sin(angle)])
        r_small = crater_radius * rng.uniform(0.3, 0.5)
        z -= 0.4 * crater_depth * np.exp(-((np.hypot(x - centre[0], y - centre[1])) / r_small) ** 4)
    z += roughness * relief * _smooth_noise(rng, x.shape, 40.0 / cell)
    return Heightfield(-size / 2, -size / 2, cell, cell, z - z.min())


def inclined_plane(size: float, cell: float, slope_degrees: float) -> Heightfield:
    """A plane falling along +x at the given slope (z = 0 at x = 0)."""
    n = int(round(size / cell)) + 1
    x = np.linspace(-size / 2, size / 2, n)
    z = np.tile(-np.tan(np.radians(slope_degrees)) * x, (n, 1))
    return Heightfield(-size / 2, -size / 2, cell, cell, z)


def slope_with_runout(length: float, width: float, cell: float, slope_degrees: float,
                      runout_degrees: float, break_distance: float, break_width: float = 1.0,
                      ridge_height: float = 0.0, ridge_start: float = 0.0,
                      ridge_width: float = 1.0) -> Heightfield:
    """A flank falling along +x at ``slope_degrees`` that eases to ``runout_degrees`` around
    x = ``break_distance`` (a tanh blend ``break_width`` wide), from x = -0.1 length to 0.9
    length and y = -width/2 to width/2; z = 0 at x = 0. With ``ridge_height``, a ridge down
    the flank's centreline splits a flow from a vent on it: a tent ``ridge_width`` wide at its
    foot that rises over ``ridge_width`` from x = ``ridge_start`` to its full height."""
    nx, ny = int(round(length / cell)) + 1, int(round(width / cell)) + 1
    x = np.linspace(-0.1 * length, 0.9 * length, nx)
    y = np.linspace(-width / 2, width / 2, ny)
    steep, gentle = np.tan(np.radians(slope_degrees)), np.tan(np.radians(runout_degrees))
    blend = 0.5 * (1.0 + np.tanh((x - break_distance) / break_width))
    gradient = steep + (gentle - steep) * blend
    z = np.concatenate([[0.0], np.cumsum(0.5 * (gradient[1:] + gradient[:-1]) * np.diff(x))])
    z = -(z - np.interp(0.0, x, z))
    rise = np.clip((x - ridge_start) / ridge_width, 0.0, 1.0)
    tent = np.clip(1.0 - 2.0 * np.abs(y) / ridge_width, 0.0, None)
    return Heightfield(float(x[0]), -width / 2, cell, cell,
                       z[None, :] + ridge_height * tent[:, None] * rise[None, :])
