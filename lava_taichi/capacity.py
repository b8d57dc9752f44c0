"""How many particles fit in this machine's memory, checked before anything is allocated.

A particle slot costs about BYTES_PER_SLOT + BYTES_PER_NEIGHBOUR * max_neighbours bytes over
all the Taichi fields of a simulation (state, neighbour lists and their hash table, solid terms,
both pressure solvers, the viscosity solver, the step backup, the rheology; 1.7 kB with the
default 64 neighbours; ``tests/test_parameters.py`` holds the estimate to the fields actually
allocated), and CORRECTION_BYTES_PER_SLOT more with ``gradient_correction`` (its 3x3 L_i). A
scene whose particles cannot fit in the memory available now is refused with the numbers and
the finest particle size that would fit.
"""

from __future__ import annotations

import os

from .errors import ParameterError

BYTES_PER_SLOT = 644
# a pair's slot in the build's rows, its neighbour index, kernel slope and viscous coupling
BYTES_PER_NEIGHBOUR = 16
CORRECTION_BYTES_PER_SLOT = 9 * 8  # the pressure gradients' correction L_i (dfsph.py), float64
MAX_LIST_ENTRIES = 2**31 - 1  # the neighbour lists are one array, indexed by int32


def slot_bytes(max_neighbours: int, gradient_correction: bool = False) -> int:
    return (BYTES_PER_SLOT + BYTES_PER_NEIGHBOUR * max_neighbours
            + (CORRECTION_BYTES_PER_SLOT if gradient_correction else 0))


def available_memory() -> int:
    """Bytes of memory available now (MemAvailable on Linux, else the physical memory)."""
    try:
        with open("/proc/meminfo") as info:
            for line in info:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")


def check(particles: float, particle_diameter: float, what: str, max_neighbours: int = 64,
          gradient_correction: bool = False) -> None:
    """Refuse ``particles`` (a count or an estimate) that would not fit in memory, or whose
    neighbour lists (``max_neighbours`` slots a particle, one array) an int32 cannot index."""
    slot = slot_bytes(max_neighbours, gradient_correction)
    needed = particles * slot
    available = available_memory()
    if needed > available:
        _refuse(particles, particle_diameter, what, needed / available,
                f", {needed / 2**30:.3g} GiB at {slot} bytes each, but "
                f"{available / 2**30:.3g} GiB of memory is available", "or a smaller scene")
    entries = particles * max_neighbours
    if entries > MAX_LIST_ENTRIES:
        _refuse(particles, particle_diameter, what, entries / MAX_LIST_ENTRIES,
                f" and, at max_neighbours = {max_neighbours}, {entries:.3g} neighbour-list "
                f"entries, more than the {MAX_LIST_ENTRIES} an int32 indexes",
                "a smaller scene, or a smaller max_neighbours")


def _refuse(particles: float, particle_diameter: float, what: str, excess: float, why: str,
            otherwise: str) -> None:
    """Raise the refusal: ``excess`` times too many particles, so a particle size excess^(1/3)
    times larger would fit."""
    finest = particle_diameter * excess ** (1.0 / 3.0)
    raise ParameterError(
        f"particle_diameter = {particle_diameter:g} m gives about {particles:.2g} particles "
        f"({what}){why}: use particle_diameter >= {finest:.2g} m, {otherwise}")
