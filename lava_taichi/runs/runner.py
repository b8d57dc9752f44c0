"""Run a scene to its end time: snapshots on schedule, diagnostics, checkpoints, a progress bar.

A run writes ``checkpoint.nc`` every ``checkpoint_interval`` seconds of wall time, when it ends,
and on SIGINT or SIGTERM (then it stops cleanly); ``resume(DIR)`` rebuilds the scene from
``run.json`` and continues from the checkpoint, writing the snapshots still due. With
``deterministic`` set the resumed run repeats the uninterrupted one bit for bit; otherwise they
agree to round-off (threads add floating-point sums in varying order).

``run.json`` also records where this process's wall time went (``timing``, in seconds): the
simulation's set-up (Taichi's start, the fields, the initial settling and the kernels it
compiles), the first step (which compiles the step's kernels) and all steps, writing the
snapshots, diagnostics and checkpoints, and the renders; ``started`` and ``finished`` are Unix
times, so a caller can tell what came before (imports) and after (a scene's report).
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
    started = time.time()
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
    clock = time.perf_counter()
    simulation = Simulation(scene)
    timing = {"started": started, "set_up": time.perf_counter() - clock}
    return _advance(simulation, directory, first_snapshot=0, progress=progress, timing=timing)


def resume(out: str | Path, progress: bool = True) -> Simulation:
    """Continue the run in ``out`` from its last checkpoint."""
    directory = RunDirectory(out)
    started = time.time()
    checkpoint_path = directory.path / "checkpoint.nc"
    if not checkpoint_path.is_file() or not (directory.path / "run.json").is_file():
        raise RunDirectoryError(f"{directory.path} holds no checkpoint to resume from")
    run_info = json.loads((directory.path / "run.json").read_text())
    if not run_info["scene"]:
        raise RunDirectoryError(f"{directory.path} was not started from a scene script")
    script = load_script(run_info["scene"])
    params = parameters.resolve(script.PARAMETERS, run_info["overrides"])
    checkpoint = read_snapshot(checkpoint_path)
    clock = time.perf_counter()
    simulation = Simulation(script.build(params), checkpoint=checkpoint)
    timing = {"started": started, "set_up": time.perf_counter() - clock}
    done = [ds for ds in map(read_snapshot, directory.snapshot_paths())
            if float(ds["time"]) <= simulation.time + 1e-12]
    simulation.records = [rec for rec in _records(directory) if rec.time <= simulation.time + 1e-12]
    return _advance(simulation, directory, first_snapshot=len(done), progress=progress,
                    snapshot_speeds=[fastest_speed(ds) for ds in done], timing=timing)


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
             progress: bool, timing: dict, snapshot_speeds: list[float] | None = None
             ) -> Simulation:
    p = simulation.params
    first_record = len(simulation.records)
    writing = 0.0
    times = snapshot_times(p.end_time, p.snapshot_interval)
    stop = {"signal": None}

    def on_signal(number, _frame):
        stop["signal"] = number

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    last_checkpoint = time.monotonic()
    bar = tqdm(total=p.end_time, initial=simulation.time, unit="s sim", disable=not progress,
               dynamic_ncols=True,
               bar_format="{l_bar}{bar}| {n:.4g}/{total:.4g} s [{elapsed}<{remaining}] {postfix}")

    def save():
        nonlocal writing
        clock = time.perf_counter()
        _save(simulation, directory)
        writing += time.perf_counter() - clock

    def on_step(record):
        nonlocal last_checkpoint
        bar.update(record.dt)
        bar.set_postfix_str(f"step {simulation.steps}, dt {record.dt:.2g} s, "
                            f"{record.particles} particles", refresh=False)
        if stop["signal"] is not None:
            save()
            raise RunInterrupted(
                f"stopped by signal {stop['signal']} at t = {simulation.time:.6g} s after a "
                f"checkpoint; continue with: lava-taichi run --resume {directory.path}")
        if p.checkpoint_interval and time.monotonic() - last_checkpoint >= p.checkpoint_interval:
            save()
            last_checkpoint = time.monotonic()

    snapshot_speeds = list(snapshot_speeds or [])
    try:
        for index in range(first_snapshot, len(times)):
            simulation.run(times[index], on_step)
            clock = time.perf_counter()
            snapshot = simulation.dataset()
            directory.write_snapshot(snapshot, index)
            snapshot_speeds.append(fastest_speed(snapshot))
            directory.write_diagnostics(simulation.records)
            writing += time.perf_counter() - clock
        save()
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
        steps = simulation.records[first_record:]
        timing.update(first_step=steps[0].wall_time if steps else 0.0,
                      stepping=sum(r.wall_time for r in steps), writing=writing, renders=0.0)
        _record(directory, health={**simulation.health,
                                   "warnings": health.warnings(simulation.health)},
                timing={**timing, "finished": time.time()})
    if p.render_every:
        clock = time.perf_counter()
        render_every(directory, p.render_every, progress)
        timing["renders"] = time.perf_counter() - clock
        _record(directory, timing={**timing, "finished": time.time()})
    return simulation


def _record(directory: RunDirectory, **entries) -> None:
    """Add entries (the run's health, health.py; its timing) to its run.json."""
    path = directory.path / "run.json"
    info = json.loads(path.read_text()) if path.is_file() else {}
    info.update(entries)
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
