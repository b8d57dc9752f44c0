"""Wall time per phase of the step, collected only when asked for."""

import time
from contextlib import contextmanager

import numpy as np
import taichi as ti


class PhaseTimer:
    """``with timer("phase"): ...`` adds the phase's wall time when ``enabled`` (syncing Taichi)."""

    def __init__(self):
        self.enabled = False
        self.totals: dict[str, float] = {}
        self.steps = 0

    @contextmanager
    def __call__(self, phase: str):
        if not self.enabled:
            yield
            return
        ti.sync()
        started = time.perf_counter()
        yield
        ti.sync()
        self.totals[phase] = self.totals.get(phase, 0.0) + time.perf_counter() - started

    def reset(self) -> None:
        self.totals.clear()


def per_particle_bytes(simulation) -> dict[str, int]:
    """Bytes each particle slot costs, by component, counting every Taichi field whose first
    dimension is the particle capacity, or a 1-D field of one more (the lists' starts) or of the
    capacity times the slots of a neighbour list (the lists and the pairs' couplings), once, with
    the first component that holds it (state, solvers, neighbour lists, rheology, the step
    backup's copies)."""
    capacity = simulation.state.capacity
    slots = simulation.grid.max_neighbours
    per_slot = {capacity: 1, capacity + 1: 1, capacity * slots: slots}
    components = {"state": simulation.state, "neighbours": simulation.grid,
                  "solids": simulation.boundary, "pressure": simulation.pressure_solver,
                  "viscosity": simulation.viscosity_solver, "rheology": simulation.rheology,
                  "step backup": simulation.backup}
    sizes = {}
    seen = set()
    for name, component in components.items():
        total = 0
        values = list(vars(component).values()) if component is not None else []
        values += [v for d in values if isinstance(d, dict) for v in d.values()]
        values += [v for d in values if isinstance(d, list) for v in d]
        values += [v for d in values if isinstance(d, tuple) for v in d]
        for value in values:
            shape = value.shape if isinstance(value, ti.Field) else ()
            per_particle = shape and (shape[0] == capacity
                                      or len(shape) == 1 and shape[0] in per_slot)
            if per_particle and id(value) not in seen:
                seen.add(id(value))
                elements = per_slot[value.shape[0]] * int(np.prod(value.shape[1:]))
                per_entry = getattr(value, "n", 1) * getattr(value, "m", 1)
                total += elements * per_entry * np.dtype(_numpy_dtype(value.dtype)).itemsize
        sizes[name] = total
    return sizes


def _numpy_dtype(dtype):
    return {ti.f32: np.float32, ti.f64: np.float64, ti.i32: np.int32, ti.u32: np.uint32,
            ti.i64: np.int64}[dtype]
