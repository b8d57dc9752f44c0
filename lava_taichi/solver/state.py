"""Particle state in Taichi fields: preallocated to a capacity, with an active count.

Static per-particle data (id) and dynamic state (position, velocity, density, viscosity) live
here; solvers and rheology models register the extra per-particle fields they own (the pressure
warm start, age, crystal fraction). The registry says of each field what follows it: reordering
by cell and checkpoints (state that carries over between steps), the snapshot variable it
becomes (with its units), and the step backup that a retried step restores. Nothing here copies
to NumPy except ``to_numpy``, ``save`` and ``load``, used at snapshot and checkpoint times.
"""

from dataclasses import dataclass

import numpy as np
import taichi as ti

from ..errors import SimulationError


@dataclass(frozen=True)
class Registered:
    """A per-particle field and what follows it."""

    field: object
    carried: bool = True            # reordered with the particles and checkpointed
    snapshot: str | None = None     # its variable in snapshots (None: not exported)
    attrs: tuple = ()               # (key, value) attributes of that variable (units, long_name)
    backup: bool = False            # restored when a step is retried with a smaller dt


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
        self.registered: dict[str, Registered] = {}
        self._scratch: dict = {}
        self.register("x", self.x, snapshot="position", attrs=(("units", "m"),))
        self.register("v", self.v, snapshot="velocity", attrs=(("units", "m s-1"),), backup=True)
        self.register("rho", self.rho, carried=False, snapshot="density",
                      attrs=(("units", "kg m-3"),))  # recomputed every step
        self.register("mu", self.mu, snapshot="viscosity", attrs=(("units", "Pa s"),))
        self.register("id", self.id, snapshot="id")
        self.register("alive", self.alive)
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

    def register(self, name: str, f, **what) -> None:
        """Register ``f`` (a per-particle field); ``what`` as in ``Registered``."""
        self.registered[name] = Registered(f, **what)
        key = (f.dtype, getattr(f, "n", 1))
        if key not in self._scratch:
            self._scratch[key] = twin(f, self.capacity)

    @property
    def carried(self) -> dict:
        """The fields that carry over between steps: name -> field."""
        return {name: r.field for name, r in self.registered.items() if r.carried}

    def permute(self, order) -> None:
        """Reorder every carried field so that new index k holds old particle order[k]."""
        for f in self.carried.values():
            scratch = self._scratch[(f.dtype, getattr(f, "n", 1))]
            _gather(f, scratch, order, self.n)
            copy(scratch, f, self.n)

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
        """Every carried field's active part (a checkpoint)."""
        return {name: self.to_numpy(f) for name, f in self.carried.items()}

    def load(self, arrays: dict[str, np.ndarray], next_id: int) -> None:
        """Restore registered fields saved by ``save`` (into a state of at least that size)."""
        n = len(arrays["x"])
        if n > self.capacity:
            raise SimulationError(f"a checkpoint of {n} particles does not fit capacity {self.capacity}")
        for name, f in self.carried.items():
            full = f.to_numpy()
            full[:n] = arrays[name]
            f.from_numpy(full)
        self.n = n
        self.next_id = next_id


@ti.kernel
def _gather(src: ti.template(), dst: ti.template(), order: ti.template(), n: ti.i32):
    for k in range(n):
        dst[k] = src[order[k]]


def twin(f, capacity: int):
    """A new field of ``f``'s type and shape."""
    return ti.Vector.field(f.n, f.dtype, capacity) if hasattr(f, "n") else ti.field(f.dtype, capacity)


@ti.kernel
def copy(src: ti.template(), dst: ti.template(), n: ti.i32):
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


class StepBackup:
    """The fields registered with ``backup`` (velocities, the pressure warm start) at the start of
    a step, to retry it with a smaller dt."""

    def __init__(self, state):
        self.pairs = [(r.field, twin(r.field, state.capacity))
                      for r in state.registered.values() if r.backup]

    def save(self, n: int) -> None:
        for field, saved in self.pairs:
            copy(field, saved, n)

    def restore(self, n: int) -> None:
        for field, saved in self.pairs:
            copy(saved, field, n)
