"""Particle state in Taichi fields: preallocated to a capacity, with an active count.

Static per-particle data (id) and dynamic state (position, velocity, density, viscosity) live
here; solvers and rheology models register the extra per-particle fields they own (the pressure
warm start, age, crystal fraction). The registry says of each field what follows it: reordering
by cell and checkpoints (state that carries over between steps), the snapshot variable it
becomes (with its units), and the step backup that a retried step restores. Nothing here copies
to NumPy except ``read``, ``to_numpy``, ``save`` and ``load``, used at snapshot and checkpoint
times. ``read`` copies several fields out in one kernel: Taichi's own ``to_numpy`` is a kernel
per field and type, and loading those cost a run 0.4 s at its first snapshot.
"""

from dataclasses import dataclass

import numpy as np
import taichi as ti

from ..errors import SimulationError
from .threads import serial_for


@dataclass(frozen=True)
class Registered:
    """A per-particle field and what follows it."""

    field: object
    carried: bool = True            # reordered with the particles and checkpointed
    snapshot: str | None = None     # its variable in snapshots (None: not exported)
    attrs: tuple = ()               # (key, value) attributes of that variable (units, long_name)
    backup: bool = False            # restored when a step is retried with a smaller dt
    optional: bool = False          # may be missing from older checkpoints (then starts at zero)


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

    def hold(self, start: int, stop: int, until: float, vx: float, vy: float, vz: float) -> None:
        """Particles [start, stop) move at (vx, vy, vz) until time ``until``."""
        self._hold(start, stop, until, vx, vy, vz, serial_for(self.n))

    @ti.kernel
    def _hold(self, start: ti.i32, stop: ti.i32, until: float, vx: float, vy: float, vz: float,
              serial: ti.template()):
        ti.loop_config(serialize=serial)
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
        fields = tuple(self.carried.values())
        scratches = tuple(self._scratch[(f.dtype, getattr(f, "n", 1))] for f in fields)
        _permute(fields, scratches, order, self.n, serial_for(self.n))

    def add(self, positions: np.ndarray, velocities: np.ndarray, viscosity: float) -> slice:
        """Append particles (fresh ids); returns the index range they occupy."""
        count = len(positions)
        if self.n + count > self.capacity:
            raise SimulationError(
                f"particle capacity {self.capacity} exceeded ({self.n} + {count})")
        if count == 0:
            return slice(self.n, self.n)
        start = self.n
        serial = serial_for(self.n + count)  # as the steps of this state go (threads.py)
        for f, values in ((self.x, positions), (self.v, velocities)):
            _fill_slice(f, np.ascontiguousarray(values, dtype=np.float64), start, count, serial)
        _fill_scalar(self.mu, viscosity, start, count, serial)
        _fill_int(self.alive, 1, start, count, serial)
        ids = np.arange(self.next_id, self.next_id + count, dtype=np.int32)
        _fill_slice_int(self.id, ids, start, count, serial)
        self.next_id += count
        self.n += count
        return slice(start, start + count)

    def to_numpy(self, f) -> np.ndarray:
        """The active part of a per-particle field as a NumPy array."""
        return f.to_numpy()[: self.n]

    def read(self, fields: dict) -> dict[str, np.ndarray]:
        """The active part of each of ``fields`` (name -> per-particle field), in its own dtype,
        copied out by one kernel (compiled once per set of fields)."""
        widths = tuple(getattr(f, "n", 0) for f in fields.values())  # 0: a scalar field
        columns = [max(w, 1) for w in widths]
        offsets = tuple(int(o) for o in np.cumsum([0] + columns[:-1]))
        packed = np.empty((self.n, sum(columns)), dtype=np.float64)
        if self.n:
            _pack(tuple(fields.values()), widths, offsets, packed, self.n,
                  serial_for(self.n))
        return {name: (packed[:, o:o + w] if w else packed[:, o]).astype(
                    ti.lang.util.to_numpy_type(f.dtype))
                for (name, f), w, o in zip(fields.items(), widths, offsets)}

    def save(self) -> dict[str, np.ndarray]:
        """Every carried field's active part (a checkpoint)."""
        return self.read(self.carried)

    def load(self, arrays: dict[str, np.ndarray], next_id: int) -> None:
        """Restore registered fields saved by ``save`` (into a state of at least that size)."""
        n = len(arrays["x"])
        if n > self.capacity:
            raise SimulationError(f"a checkpoint of {n} particles does not fit capacity {self.capacity}")
        for name, f in self.carried.items():
            if name not in arrays:
                if not self.registered[name].optional:
                    raise SimulationError(f"the checkpoint lacks the particle field {name!r}")
                f.fill(0)
                continue
            full = f.to_numpy()
            full[:n] = arrays[name]
            f.from_numpy(full)
        self.n = n
        self.next_id = next_id


@ti.kernel
def _permute(fields: ti.template(), scratches: ti.template(), order: ti.template(), n: ti.i32,
             serial: ti.template()):
    """fields[f][k] <- fields[f][order[k]] for every field f, through its scratch field (fields
    of one type share a scratch: the loops of a kernel run one after the other)."""
    for f in ti.static(range(len(fields))):
        ti.loop_config(serialize=serial)
        for k in range(n):
            scratches[f][k] = fields[f][order[k]]
        ti.loop_config(serialize=serial)
        for k in range(n):
            fields[f][k] = scratches[f][k]


@ti.kernel
def _pack(fields: ti.template(), widths: ti.template(), offsets: ti.template(),
          packed: ti.types.ndarray(), n: ti.i32, serial: ti.template()):
    """Columns offsets[k] (and on, widths[k] of them for a vector field) of ``packed`` <- field k."""
    ti.loop_config(serialize=serial)
    for i in range(n):
        for k in ti.static(range(len(fields))):
            if ti.static(widths[k] == 0):
                packed[i, offsets[k]] = ti.cast(fields[k][i], ti.f64)
            else:
                for c in ti.static(range(widths[k])):
                    packed[i, offsets[k] + c] = ti.cast(fields[k][i][c], ti.f64)


def twin(f, capacity: int):
    """A new field of ``f``'s type and shape."""
    return ti.Vector.field(f.n, f.dtype, capacity) if hasattr(f, "n") else ti.field(f.dtype, capacity)


@ti.kernel
def _copy(sources: ti.template(), targets: ti.template(), n: ti.i32, serial: ti.template()):
    """targets[f][k] <- sources[f][k] for every pair of fields f."""
    for f in ti.static(range(len(sources))):
        ti.loop_config(serialize=serial)
        for k in range(n):
            targets[f][k] = sources[f][k]


@ti.kernel
def _fill_slice(f: ti.template(), values: ti.types.ndarray(), start: ti.i32, count: ti.i32,
                serial: ti.template()):
    ti.loop_config(serialize=serial)
    for k in range(count):
        for a in ti.static(range(3)):
            f[start + k][a] = values[k, a]


@ti.kernel
def _fill_slice_int(f: ti.template(), values: ti.types.ndarray(), start: ti.i32, count: ti.i32,
                    serial: ti.template()):
    ti.loop_config(serialize=serial)
    for k in range(count):
        f[start + k] = values[k]


@ti.kernel
def _fill_scalar(f: ti.template(), value: ti.f64, start: ti.i32, count: ti.i32,
                 serial: ti.template()):
    ti.loop_config(serialize=serial)
    for k in range(count):
        f[start + k] = value


@ti.kernel
def _fill_int(f: ti.template(), value: ti.i32, start: ti.i32, count: ti.i32,
              serial: ti.template()):
    ti.loop_config(serialize=serial)
    for k in range(count):
        f[start + k] = value


class StepBackup:
    """The fields registered with ``backup`` (velocities, the pressure warm start) at the start of
    a step, to retry it with a smaller dt."""

    def __init__(self, state):
        self.fields = tuple(r.field for r in state.registered.values() if r.backup)
        self.copies = tuple(twin(f, state.capacity) for f in self.fields)

    def save(self, n: int) -> None:
        if self.fields:
            _copy(self.fields, self.copies, n, serial_for(n))

    def restore(self, n: int) -> None:
        if self.fields:
            _copy(self.copies, self.fields, n, serial_for(n))
