"""Fill shapes with particles on a lattice of one particle volume d^3 per site.

``bcc`` (body-centred cubic, the default) gives a shear response of the viscosity operator within
a few per cent of the continuum in every direction; the simple ``cubic`` lattice under-resolves
shear between its layers by ~30 % (see tests/test_sph_kernel.py). Sites sit at least half a
layer spacing inside the shape's faces.
"""

from __future__ import annotations

import numpy as np

from .. import capacity
from ..discretization import bcc_cube_edge
from ..errors import SceneError


def lattice(lower, upper, d: float, kind: str = "bcc") -> np.ndarray:
    """Sites of a lattice of volume d^3 per site inside the box [lower, upper].

    Along x and y the layers are centred in the box; along z the lowest layer lies half a layer
    spacing above ``lower``, so a fluid sampled on a floor rests on it.
    """
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    if kind == "cubic":
        spacing, offsets = d, [np.zeros(3)]
    elif kind == "bcc":
        spacing = 0.5 * bcc_cube_edge(d)  # layer spacing: half the two-site cube
        offsets = [np.zeros(3), np.ones(3)]
    else:
        raise SceneError(f"particle_lattice = {kind!r}: use bcc or cubic")
    extents = (upper - lower) / spacing + 1e-9
    layers = np.prod(np.floor(np.maximum(extents, 0.0)))  # checked before any array exists
    capacity.check(layers / 4.0 if kind == "bcc" else layers, d,
                   f"a box of {' x '.join(f'{e:.3g}' for e in upper - lower)} m filled")
    counts = np.floor(extents).astype(int)
    start = lower + 0.5 * spacing + 0.5 * ((upper - lower) - counts * spacing) * np.array([1, 1, 0])
    stride = 2 if kind == "bcc" else 1
    sites = []
    for offset in offsets:
        axes = [start[a] + spacing * np.arange(offset[a], counts[a], stride) for a in range(3)]
        sites.append(np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3))
    return np.concatenate(sites)


def layer_spacing(d: float, kind: str = "bcc") -> float:
    """Distance between neighbouring lattice layers along an axis."""
    return d if kind == "cubic" else 0.5 * bcc_cube_edge(d)


def cylinder(radius: float, height: float, d: float, kind: str = "bcc",
             centre=(0.0, 0.0), z_base: float = 0.0) -> np.ndarray:
    """Sites inside an upright cylinder standing on z = z_base."""
    cx, cy = centre
    box = lattice((cx - radius, cy - radius, z_base), (cx + radius, cy + radius, z_base + height),
                  d, kind)
    inside = (box[:, 0] - cx) ** 2 + (box[:, 1] - cy) ** 2 <= radius**2
    return box[inside]


def box(lower, upper, d: float, kind: str = "bcc") -> np.ndarray:
    return lattice(lower, upper, d, kind)
