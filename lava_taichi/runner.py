"""Run a scene to its end time: snapshots on schedule, diagnostics, a progress bar."""

from __future__ import annotations

import math
from pathlib import Path

from tqdm import tqdm

from .output import RunDirectory
from .scene import Scene
from .simulation import Simulation


def snapshot_times(end_time: float, interval: float) -> list[float]:
    """0, interval, 2 interval, ... and exactly end_time last."""
    count = int(math.floor(end_time / interval + 1e-9))
    times = [k * interval for k in range(count + 1)]
    if end_time - times[-1] > 1e-9 * max(1.0, end_time):
        times.append(end_time)
    else:
        times[-1] = end_time
    return times


def run(scene: Scene, out: str | Path, progress: bool = True) -> Simulation:
    """Simulate ``scene`` from 0 to ``end_time``, writing the run directory ``out``."""
    p = scene.params
    directory = RunDirectory(out, p)
    simulation = Simulation(scene)
    times = snapshot_times(p.end_time, p.snapshot_interval)
    bar = tqdm(total=p.end_time, unit="s sim", disable=not progress, dynamic_ncols=True,
               bar_format="{l_bar}{bar}| {n:.3g}/{total:.3g} s [{elapsed}<{remaining}] {postfix}")

    def on_step(record):
        bar.update(record.dt)
        bar.set_postfix_str(f"step {simulation.steps}, dt {record.dt:.2g} s, "
                            f"{record.particles} particles", refresh=False)

    try:
        for index, t in enumerate(times):
            simulation.run(t, on_step)
            directory.write_snapshot(simulation.dataset(), index)
            directory.write_diagnostics(simulation.records)
    finally:
        bar.close()
        if simulation.records:
            directory.write_diagnostics(simulation.records)
    return simulation
