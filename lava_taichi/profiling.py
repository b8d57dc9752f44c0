"""Wall time per phase of the step, collected only when asked for."""

import time
from contextlib import contextmanager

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
