"""Particle state in Taichi fields: preallocated to a capacity, with an active count.

Static per-particle data (id) and dynamic state (position, velocity, density, viscosity) live
here; solvers and rheology models register the extra per-particle fields they own (warm starts,
age, crystal fraction) under a name, so that reordering by cell permutes them together and a
checkpoint saves them all. Nothing here copies to NumPy except ``to_numpy``, ``save`` and
``load``, used at snapshot and checkpoint times.
"""


import numpy as np
import taichi as ti

from ..errors import SimulationError


@ti.data_oriented
class ParticleState:
    def __init__(self, capacity: int, inflow: bool = False):
        self.capacity = capacity
        self.inflow = inflow
        self.n = 0
        self.next_id = 0
        self.x = ti.Vector.field(3, float, capacity)
        self.v = ti.Vector.field(3, float, capacity)
        self.rho = ti.field(float, capacity)
        self.mu = ti.field(float, capacity)
        self.id = ti.field(ti.i32, capacity)
        self.alive = ti.field(ti.i32, capacity)  # 0 once a particle left the domain
        self.registered: dict = {}
        self._scratch: dict = {}
        for name in ("x", "v", "mu", "id", "alive"):
            self.register(name, getattr(self, name))
        if inflow:  # lava rising in a vent's conduit moves at a prescribed velocity until released
            self.hold_until = ti.field(float, capacity)
            self.hold_velocity = ti.Vector.field(3, float, capacity)
            self.held = ti.field(ti.i32, capacity)
            for name in ("hold_until", "hold_velocity", "held"):
                self.register(name, getattr(self, name))

    @ti.func
    def is_held(self, i):
        """A particle whose velocity is prescribed: the solvers leave it alone."""
        result = False
        if ti.static(self.inflow):
            result = self.held[i] == 1
        return result

    @ti.kernel
    def hold(self, start: ti.i32, stop: ti.i32, until: float, vx: float, vy: float, vz: float):
        """Particles [start, stop) move at (vx, vy, vz) until time ``until``."""
        for i in range(start, stop):
            self.hold_until[i] = until
            self.hold_velocity[i] = ti.Vector([vx, vy, vz])
            self.held[i] = 1
            self.v[i] = ti.Vector([vx, vy, vz])

    def register(self, name: str, f) -> None:
        """Have ``f`` (a per-particle field) reordered with the particles and checkpointed."""
        self.registered[name] = f
        key = (f.dtype, getattr(f, "n", 1))
        if key not in self._scratch:
            self._scratch[key] = (ti.Vector.field(f.n, f.dtype, self.capacity)
                                  if hasattr(f, "n") else ti.field(f.dtype, self.capacity))

    def permute(self, order) -> None:
        """Reorder every registered field so that new index k holds old particle order[k]."""
        for f in self.registered.values():
            scratch = self._scratch[(f.dtype, getattr(f, "n", 1))]
            _gather(f, scratch, order, self.n)
            _copy(scratch, f, self.n)

    def add(self, positions: np.ndarray, velocities: np.ndarray, viscosity: float) -> slice:
        """Append particles (fresh ids); returns the index range they occupy."""
        count = len(positions)
        if self.n + count > self.capacity:
            raise SimulationError(
                f"particle capacity {self.capacity} exceeded ({self.n} + {count})")
        if count == 0:
            return slice(self.n, self.n)
        start = self.n
        _fill_slice(self.x, np.ascontiguousarray(positions, dtype=np.float64), start, count)
        _fill_slice(self.v, np.ascontiguousarray(velocities, dtype=np.float64), start, count)
        _fill_scalar(self.mu, viscosity, start, count)
        _fill_int(self.alive, 1, start, count)
        ids = np.arange(self.next_id, self.next_id + count, dtype=np.int32)
        _fill_slice_int(self.id, ids, start, count)
        self.next_id += count
        self.n += count
        return slice(start, start + count)

    def to_numpy(self, f) -> np.ndarray:
        """The active part of a per-particle field as a NumPy array."""
        return f.to_numpy()[: self.n]

    def save(self) -> dict[str, np.ndarray]:
        """Every registered field's active part (a checkpoint)."""
        return {name: self.to_numpy(f) for name, f in self.registered.items()}

    def load(self, arrays: dict[str, np.ndarray], next_id: int) -> None:
        """Restore registered fields saved by ``save`` (into a state of at least that size)."""
        n = len(arrays["x"])
        if n > self.capacity:
            raise SimulationError(f"a checkpoint of {n} particles does not fit capacity {self.capacity}")
        for name, f in self.registered.items():
            full = f.to_numpy()
            full[:n] = arrays[name]
            f.from_numpy(full)
        self.n = n
        self.next_id = next_id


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


@ti.kernel
def _fill_int(f: ti.template(), value: ti.i32, start: ti.i32, count: ti.i32):
    for k in range(count):
        f[start + k] = value


@ti.data_oriented
class StepBackup:
    """Velocities and the pressure warm start at the start of a step, to retry it with a
    smaller dt."""

    def __init__(self, state, pressure):
        self.state = state
        self.pressure = pressure.pressure
        self.v = ti.Vector.field(3, float, state.capacity)
        self.p = ti.field(float, state.capacity)

    @ti.kernel
    def _copy(self, n: ti.i32, forward: ti.i32):
        for i in range(n):
            if forward:
                self.v[i] = self.state.v[i]
                self.p[i] = self.pressure[i]
            else:
                self.state.v[i] = self.v[i]
                self.pressure[i] = self.p[i]

    def save(self, n: int) -> None:
        self._copy(n, 1)

    def restore(self, n: int) -> None:
        self._copy(n, 0)
