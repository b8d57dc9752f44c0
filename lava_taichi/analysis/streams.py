"""The streams of a section across a flow: the separate bodies of lava it cuts, each with its
stiff margins (levées), its flowing core and, where stiff lava roofs the core over, its tube.

On the section's grid (section_grid.py) the lava cells are stiff or core by their mean field (the
carapace rule of slicing.py), and so is each particle by its own. A stream is a connected region of lava cells (scipy.ndimage.label, cells
that share a side) of at least tubes.MIN_TUBE_CELLS cells; its width is its extent along the
section, its thickness its tallest column. Its core is its largest connected region of core cells
(of at least as many cells), with its area, its width, and the mean speed through the section
(the velocity along the path) and mean field of its core particles. Its levées are its cells
beside the core:
the left one at greater u (the section's u axis is z x the path's tangent: left looking down the
path), the right one at smaller u; each has a width (its columns), a height (its crest, the top of
its highest cell, above the channel floor, the bottom of the core's lowest cell) and the mean
field and mean speed down the path of its stiff particles, against the core's (a levée is a
bank: it stands while the core runs past it).

A stream is, by its core:

* ``channel``: open at the top (air beside the core) between stiff levées on both sides;
* ``open``: open at the top without stiff lava on both sides (a flow without levées);
* ``tube``: roofed (no air beside the core) over a core that flows under its crust (tubes.py),
  with the ground or stiff lava below; its roof thickness is the lava over the crown;
* ``enclosed``: roofed over a core at rest or carried along with its crust;
* ``stiff``: no core (all its lava is stiff).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from .section_grid import SectionGrid
from .slicing import CarapaceRule
from .tubes import MIN_TUBE_CELLS, flows_under_crust, is_roofed, roof_thickness

SIDES = ("left", "right")


@dataclass(frozen=True)
class Stream:
    kind: str  # channel, open, tube, enclosed or stiff (see the module)
    u: float  # centre of its extent along the section, m
    width: float  # extent along the section, m
    thickness: float  # its tallest column, m
    core_area: float  # m^2 (0 without a core)
    core_width: float  # m
    core_speed: float  # mean velocity of the core's particles down the path, m/s
    core_value: float  # mean field of the core's particles
    core_on_ground: bool  # the core rests on the ground (not on stiff lava)
    roof_thickness: float  # lava over a roofed core's crown, m (NaN: open or no core)
    levee_width: tuple[float, float]  # left, right, m
    levee_height: tuple[float, float]  # crest above the channel floor, m (NaN: none)
    levee_value: tuple[float, float]  # mean field of the levée's stiff particles
    levee_speed: tuple[float, float]  # their mean velocity down the path, m/s


def find_streams(grid: SectionGrid, rule: CarapaceRule, values: np.ndarray,
                 speeds: np.ndarray) -> list[Stream]:
    """The streams of a section whose particles hold the field ``values`` (stiff by ``rule``)
    and move at ``speeds`` down the path (m/s), in order of u."""
    bodies, count = ndimage.label(grid.lava)
    stiff = grid.lava & rule.is_carapace(grid.value)
    particles = _Particles(grid, rule.is_carapace(values), values, speeds)
    speed = grid.mean_of(speeds)
    streams = [_stream(grid, body, stiff, speed, particles)
               for body in (bodies == label for label in range(1, count + 1))
               if body.sum() >= MIN_TUBE_CELLS]
    return sorted(streams, key=lambda stream: stream.u)


@dataclass(frozen=True)
class _Particles:
    """A section's particles: which are stiff, their field and their speed down the path."""
    grid: SectionGrid
    stiff: np.ndarray
    values: np.ndarray
    speeds: np.ndarray

    def mean(self, cells: np.ndarray, quantity: np.ndarray, stiff: bool) -> float:
        """Mean of a per-particle quantity over the stiff (or the core) particles in ``cells``
        (NaN: none)."""
        chosen = self.grid.at_particles(cells) & (self.stiff == stiff)
        return float(quantity[chosen].mean()) if chosen.any() else np.nan


def _stream(grid, body, stiff, speed, particles: _Particles) -> Stream:
    columns = np.flatnonzero(body.any(axis=0))
    extent = _extent(grid, columns)
    thickness = float(body.sum(axis=0).max() * grid.cell)
    core = _largest(body & ~stiff)
    if core is None:
        none = (np.nan, np.nan)
        return Stream("stiff", *extent, thickness, core_area=0.0, core_width=0.0,
                      core_speed=np.nan, core_value=np.nan, core_on_ground=False,
                      roof_thickness=np.nan, levee_width=(0.0, 0.0), levee_height=none,
                      levee_value=none, levee_speed=none)
    core_columns = np.flatnonzero(core.any(axis=0))
    column = np.arange(body.shape[1])[None, :]
    floor = grid.origin[1] + grid.cell * np.flatnonzero(core.any(axis=1))[0]
    levees = [_levee(grid, body & (column > core_columns.max()), stiff, floor, particles),
              _levee(grid, body & (column < core_columns.min()), stiff, floor, particles)]
    roofed = is_roofed(grid, core)
    if roofed:
        kind = "tube" if flows_under_crust(core, stiff, speed) else "enclosed"
    else:
        kind = "channel" if all(np.isfinite(levee[2]) for levee in levees) else "open"
    return Stream(kind, *extent, thickness,
                  core_area=float(core.sum() * grid.cell**2),
                  core_width=_extent(grid, core_columns)[1],
                  core_speed=particles.mean(core, particles.speeds, stiff=False),
                  core_value=particles.mean(core, particles.values, stiff=False),
                  core_on_ground=bool((core & ndimage.binary_dilation(grid.ground)).any()),
                  roof_thickness=roof_thickness(grid, core) if roofed else np.nan,
                  levee_width=tuple(levee[0] for levee in levees),
                  levee_height=tuple(levee[1] for levee in levees),
                  levee_value=tuple(levee[2] for levee in levees),
                  levee_speed=tuple(levee[3] for levee in levees))


def _largest(region: np.ndarray) -> np.ndarray | None:
    """The largest connected part of a bool image, if it has MIN_TUBE_CELLS cells."""
    parts, count = ndimage.label(region)
    if not count:
        return None
    sizes = np.bincount(parts.ravel())[1:]
    return parts == 1 + np.argmax(sizes) if sizes.max() >= MIN_TUBE_CELLS else None


def _extent(grid: SectionGrid, columns: np.ndarray) -> tuple[float, float]:
    """Centre (u, m) and width (m) of a run of columns."""
    width = (columns.max() - columns.min() + 1) * grid.cell
    return float(grid.origin[0] + grid.cell * columns.min() + 0.5 * width), float(width)


def _levee(grid, side, stiff, floor, particles) -> tuple[float, float, float, float]:
    """Width (m), crest above ``floor`` (m), mean field and mean speed down the path (m/s) of
    the stiff particles of the cells ``side`` of a stream beside its core; (0, NaN, NaN, NaN)
    where there are none."""
    if not side.any():
        return 0.0, np.nan, np.nan, np.nan
    width = float(side.any(axis=0).sum() * grid.cell)
    crest = grid.origin[1] + grid.cell * (np.flatnonzero(side.any(axis=1))[-1] + 1)
    return (width, float(crest - floor), particles.mean(side & stiff, particles.values, True),
            particles.mean(side & stiff, particles.speeds, True))
