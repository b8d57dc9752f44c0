"""Particle state in Taichi fields: preallocated to a capacity, with an active count.

Static per-particle data (id) and dynamic state (position, velocity, density, viscosity) live
here; solvers and rheology models register the extra per-particle fields they own (warm starts,
age, crystal fraction) so that reordering by cell permutes them together. Nothing here copies
to NumPy except ``to_numpy``/``load``, used at snapshot and checkpoint times.
"""


import numpy as np
import taichi as ti


@ti.data_oriented
class ParticleState:
    def __init__(self, capacity: int):
        self.capacity = capacity
        self.n = 0
        self.next_id = 0
        self.x = ti.Vector.field(3, float, capacity)
        self.v = ti.Vector.field(3, float, capacity)
        self.rho = ti.field(float, capacity)
        self.mu = ti.field(float, capacity)
        self.id = ti.field(ti.i32, capacity)
        self._permuted: list = []
        self._scratch: dict = {}
        for f in (self.x, self.v, self.mu, self.id):
            self.register(f)

    def register(self, f) -> None:
        """Have ``f`` (a per-particle field) reordered with the particles."""
        self._permuted.append(f)
        key = (f.dtype, getattr(f, "n", 1))
        if key not in self._scratch:
            self._scratch[key] = (ti.Vector.field(f.n, f.dtype, self.capacity)
                                  if hasattr(f, "n") else ti.field(f.dtype, self.capacity))

    def permute(self, order) -> None:
        """Reorder every registered field so that new index k holds old particle order[k]."""
        for f in self._permuted:
            scratch = self._scratch[(f.dtype, getattr(f, "n", 1))]
            _gather(f, scratch, order, self.n)
            _copy(scratch, f, self.n)

    def add(self, positions: np.ndarray, velocities: np.ndarray, viscosity: float) -> slice:
        """Append particles (fresh ids); returns the index range they occupy."""
        count = len(positions)
        if self.n + count > self.capacity:
            raise RuntimeError(
                f"particle capacity {self.capacity} exceeded ({self.n} + {count})")
        start = self.n
        _fill_slice(self.x, np.ascontiguousarray(positions, dtype=np.float64), start, count)
        _fill_slice(self.v, np.ascontiguousarray(velocities, dtype=np.float64), start, count)
        _fill_scalar(self.mu, viscosity, start, count)
        ids = np.arange(self.next_id, self.next_id + count, dtype=np.int32)
        _fill_slice_int(self.id, ids, start, count)
        self.next_id += count
        self.n += count
        return slice(start, start + count)

    def to_numpy(self, f) -> np.ndarray:
        """The active part of a per-particle field as a NumPy array."""
        return f.to_numpy()[: self.n]


@ti.kernel
def _gather(src: ti.template(), dst: ti.template(), order: ti.template(), n: ti.i32):
    for k in range(n):
        dst[k] = src[order[k]]


@ti.kernel
def _copy(src: ti.template(), dst: ti.template(), n: ti.i32):
    for k in range(n):
        dst[k] = src[k]


@ti.kernel
def _fill_slice(f: ti.template(), values: ti.types.ndarray(), start: ti.i32, count: ti.i32):
    for k in range(count):
        for a in ti.static(range(3)):
            f[start + k][a] = values[k, a]


@ti.kernel
def _fill_slice_int(f: ti.template(), values: ti.types.ndarray(), start: ti.i32, count: ti.i32):
    for k in range(count):
        f[start + k] = values[k]


@ti.kernel
def _fill_scalar(f: ti.template(), value: ti.f64, start: ti.i32, count: ti.i32):
    for k in range(count):
        f[start + k] = value
