"""Is every cell of a DEM a height the map can have? Undeclared voids, spikes and pits.

A void value the header does not declare NODATA (-9999, -32767 in another file's convention)
or a corrupt block reads as terrain: a pit kilometres deep beside a vent swallows the lava and
the run reports nothing wrong. Two robust tests, whose statistics a few bad cells cannot move,
refuse such a DEM before any work:

* the map's range: every cell within 4 interquartile ranges of heights below the first quartile
  and above the third (the range counts at least 5 cells' width of relief, for flat maps);
* the neighbourhood: every cell within the larger of 10 times the 90th percentile of the map's
  deviations from the median of each cell's 5 x 5 neighbourhood, and one interquartile range.

On the shipped DEMs, whole and in windows of 30 m to 3 km, the farthest cells use at most 41 %
of the range's margin beyond the quartiles and 22 % of the neighbourhood's limit.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import TerrainError
from .terrain import Heightfield

FENCE_IQRS = 4.0            # the map's range: quartiles -/+ this many interquartile ranges
MIN_RELIEF_CELLS = 5.0      # the interquartile range counts at least this many cell widths
NEIGHBOURHOOD = 5           # cells on a side of the neighbourhood whose median a cell is held to
DEVIATION_FACTOR = 10.0     # times the 90th percentile of the deviations from that median


def check_plausible(terrain: Heightfield, path: str | Path) -> None:
    """Raise TerrainError naming the first implausible cell of ``terrain`` (read from ``path``):
    its position, its value and the range it should lie in."""
    from scipy.ndimage import median_filter

    z = terrain.z
    q1, q3 = np.percentile(z, [25, 75])
    spread = max(q3 - q1, MIN_RELIEF_CELLS * max(terrain.dx, terrain.dy))
    low, high = q1 - FENCE_IQRS * spread, q3 + FENCE_IQRS * spread
    outside = (z < low) | (z > high)
    if outside.any():
        raise TerrainError(_message(terrain, path, outside, f"outside the map's plausible range "
                                    f"{low:.1f} to {high:.1f} m"))
    around = median_filter(z, size=NEIGHBOURHOOD, mode="nearest")
    deviation = np.abs(z - around)
    limit = max(DEVIATION_FACTOR * float(np.percentile(deviation, 90)), spread)
    jumps = deviation > limit
    if jumps.any():
        i, j = _worst(deviation, jumps)
        side = "above" if z[i, j] > around[i, j] else "below"
        raise TerrainError(_message(terrain, path, jumps, f"{deviation[i, j]:.1f} m {side} the "
                                    f"median of its {NEIGHBOURHOOD} x {NEIGHBOURHOOD} "
                                    f"neighbourhood ({around[i, j]:.1f} m), where this map's "
                                    f"cells stray at most {limit:.1f} m: a spike or a pit",
                                    (i, j)))


def _worst(score: np.ndarray, mask: np.ndarray) -> tuple[int, int]:
    index = np.argmax(np.where(mask, score, -np.inf))
    return tuple(int(k) for k in np.unravel_index(index, score.shape))


def _message(terrain: Heightfield, path, mask: np.ndarray, why: str,
             cell: tuple[int, int] | None = None) -> str:
    z = terrain.z
    if cell is None:  # the farthest out of the map's range
        cell = _worst(np.abs(z - np.median(z)), mask)
    i, j = cell
    x, y = terrain.x0 + j * terrain.dx, terrain.y0 + i * terrain.dy
    others = int(mask.sum()) - 1
    more = f" (and {others} more such cells)" if others else ""
    return (f"DEM file {path}: the cell at x = {x:.10g}, y = {y:.10g} holds {z[i, j]:.6g} m, "
            f"{why}{more}; declare such values NODATA (a void the header does not name) or "
            "correct the cells")
