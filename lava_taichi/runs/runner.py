"""Run a scene to its end time: snapshots on schedule, diagnostics, checkpoints, a progress bar.

A run writes ``checkpoint.nc`` every ``checkpoint_interval`` seconds of wall time, when it ends,
and on SIGINT or SIGTERM (then it stops cleanly); ``resume(DIR)`` rebuilds the scene from
``run.json`` and continues from the checkpoint, writing the snapshots still due. With
``deterministic`` set the resumed run repeats the uninterrupted one bit for bit; otherwise they
agree to round-off (threads add floating-point sums in varying order).
"""

from __future__ import annotations

import json
import signal
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from .. import parameters
from ..errors import RunDirectoryError, RunInterrupted, SimulationError
from ..setup.scene import Scene, load_script
from ..setup.solids import describe
from ..setup.terrain import terrain_dataset
from ..solver.simulation import Simulation
from . import health
from .run_directory import RunDirectory, read_snapshot, snapshot_times, write_dataset, write_text


def run(scene: Scene, out: str | Path, progress: bool = True, script: str | Path | None = None,
        overrides: dict | None = None) -> Simulation:
    """Simulate ``scene`` from 0 to ``end_time``, writing the run directory ``out``."""
    p = scene.params
    directory = RunDirectory(out, p)
    if len(scene.positions):
        extent = 4.0 * float(np.ptp(scene.positions, axis=0).max() + p.particle_diameter)
    else:
        extent = 2.0 * float(p.domain_half_width) if "domain_half_width" in p else 10.0
    info = describe(scene.planes, extent)
    if scene.vents:
        info["vent"] = scene.vents[0].describe()
    (directory.path / "solids.json").write_text(json.dumps(info))
    if scene.terrain is not None:
        write_dataset(terrain_dataset(scene.terrain), directory.path / "terrain.nc")
    write_text(directory.path / "run.json", json.dumps(
        {"scene": str(Path(script).resolve()) if script else None, "overrides": overrides or {}}))
    simulation = Simulation(scene)
    return _advance(simulation, directory, first_snapshot=0, progress=progress)


def resume(out: str | Path, progress: bool = True) -> Simulation:
    """Continue the run in ``out`` from its last checkpoint."""
    directory = RunDirectory(out)
    checkpoint_path = directory.path / "checkpoint.nc"
    if not checkpoint_path.is_file() or not (directory.path / "run.json").is_file():
        raise RunDirectoryError(f"{directory.path} holds no checkpoint to resume from")
    run_info = json.loads((directory.path / "run.json").read_text())
    if not run_info["scene"]:
        raise RunDirectoryError(f"{directory.path} was not started from a scene script")
    script = load_script(run_info["scene"])
    params = parameters.resolve(script.PARAMETERS, run_info["overrides"])
    checkpoint = read_snapshot(checkpoint_path)
    simulation = Simulation(script.build(params), checkpoint=checkpoint)
    done = [ds for ds in map(read_snapshot, directory.snapshot_paths())
            if float(ds["time"]) <= simulation.time + 1e-12]
    simulation.records = [rec for rec in _records(directory) if rec.time <= simulation.time + 1e-12]
    return _advance(simulation, directory, first_snapshot=len(done), progress=progress,
                    snapshot_speeds=[fastest_speed(ds) for ds in done])


def _records(directory: RunDirectory) -> list:
    from ..solver.simulation import StepRecord

    path = directory.path / "diagnostics.nc"
    if not path.is_file():
        return []
    ds = read_snapshot(path)
    names = list(StepRecord.__dataclass_fields__)  # a field the run did not record reads 0
    return [StepRecord(**{name: ds[name].values[k].item() if name in ds else 0 for name in names})
            for k in range(ds.sizes["step"])]


def fastest_speed(ds) -> float:
    """The largest particle speed in a snapshot (m/s)."""
    speeds = np.linalg.norm(ds.velocity.values, axis=1)
    return float(speeds.max()) if len(speeds) else 0.0


def _advance(simulation: Simulation, directory: RunDirectory, first_snapshot: int,
             progress: bool, snapshot_speeds: list[float] | None = None) -> Simulation:
    p = simulation.params
    times = snapshot_times(p.end_time, p.snapshot_interval)
    stop = {"signal": None}

    def on_signal(number, _frame):
        stop["signal"] = number

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    last_checkpoint = time.monotonic()
    bar = tqdm(total=p.end_time, initial=simulation.time, unit="s sim", disable=not progress,
               dynamic_ncols=True,
               bar_format="{l_bar}{bar}| {n:.4g}/{total:.4g} s [{elapsed}<{remaining}] {postfix}")

    def on_step(record):
        nonlocal last_checkpoint
        bar.update(record.dt)
        bar.set_postfix_str(f"step {simulation.steps}, dt {record.dt:.2g} s, "
                            f"{record.particles} particles", refresh=False)
        if stop["signal"] is not None:
            _save(simulation, directory)
            raise RunInterrupted(
                f"stopped by signal {stop['signal']} at t = {simulation.time:.6g} s after a "
                f"checkpoint; continue with: lava-taichi run --resume {directory.path}")
        if p.checkpoint_interval and time.monotonic() - last_checkpoint >= p.checkpoint_interval:
            _save(simulation, directory)
            last_checkpoint = time.monotonic()

    snapshot_speeds = list(snapshot_speeds or [])
    try:
        for index in range(first_snapshot, len(times)):
            simulation.run(times[index], on_step)
            snapshot = simulation.dataset()
            directory.write_snapshot(snapshot, index)
            snapshot_speeds.append(fastest_speed(snapshot))
            directory.write_diagnostics(simulation.records)
        _save(simulation, directory)
    except SimulationError as error:
        kept = "and the last checkpoint " if (directory.path / "checkpoint.nc").is_file() else ""
        raise SimulationError(f"{error}. The snapshots {kept}in {directory.path} are kept "
                              "(diagnostics.nc holds every step)") from error
    finally:
        bar.close()
        for number, handler in previous.items():
            signal.signal(number, handler)
        if simulation.records:
            directory.write_diagnostics(simulation.records)
        simulation.health = health.summarize(simulation.records, p, snapshot_speeds)
        _record_health(directory, simulation.health)
    if p.render_every:
        render_every(directory, p.render_every, progress)
    return simulation


def _record_health(directory: RunDirectory, summary: dict) -> None:
    """Add the run's health (health.py) to its run.json."""
    path = directory.path / "run.json"
    info = json.loads(path.read_text()) if path.is_file() else {}
    info["health"] = {**summary, "warnings": health.warnings(summary)}
    write_text(path, json.dumps(info, indent=2))


def _save(simulation: Simulation, directory: RunDirectory) -> None:
    write_dataset(simulation.checkpoint(), directory.path / "checkpoint.nc")


def render_every(directory: RunDirectory, every: int, progress: bool) -> None:
    """Render every n-th snapshot with one colour range and camera for all of them."""
    from ..viz.render import frame_for, render_dataset, run_info

    paths = directory.snapshot_paths()[::every]
    datasets = [read_snapshot(p) for p in paths]
    frame = frame_for(datasets, None, run_info(directory))
    for path, ds in tqdm(list(zip(paths, datasets)), unit="frame", disable=not progress,
                         desc="renders"):
        render_dataset(ds, frame, directory.path / "renders" / f"{path.stem}.png")
