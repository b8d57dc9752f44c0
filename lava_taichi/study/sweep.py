"""Run a parameter study on Dask: each run an ordinary run directory, in its own process.

``DIR/sweep.json`` records the study, ``DIR/runs/NAME/`` holds each run (NAME from its swept
values) with its console output in ``log.txt`` (its progress a line every 5 %), ``DIR/status.json``
each run's state (done, failed with its error, wall time), and ``DIR/summary.nc`` what the runs
are compared by (summary.py). A run is a ``lava-taichi run``
subprocess started by a Dask task: Taichi keeps one runtime per process, and ``ti.init`` in a
forked worker hangs (taichi-dev/taichi#6725). Running the same study again skips finished runs
(and failed ones, unless asked to retry), resumes interrupted ones from their checkpoints, and
starts again a run that was killed before its first checkpoint (written before its first
snapshot, so such a folder holds no result). A folder with snapshots but no checkpoint (an
older version's) is kept aside as ``NAME.incomplete-K``. The sweep holds its folder's lock
while it runs, so a second sweep on the same folder is refused.

Without a scheduler address a ``LocalCluster`` is started with one single-threaded worker
process per ``cores_per_run`` cores, and each run's Taichi gets that many threads, so runs do
not fight over the cores.
"""

from __future__ import annotations

import importlib.util
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from ..errors import RunDirectoryError, UsageError
from ..progress import progress_bar
from ..runs.folder_lock import FolderLock
from ..runs.run_directory import RunDirectory, snapshot_times, write_text
from .spec import SweepSpec, run_name, same_study


# exit statuses of a run stopped by SIGINT or SIGTERM: after its checkpoint (``lava-taichi run``
# says 130), or before its handlers were set (killed while Taichi starts)
INTERRUPTED = (130, -signal.SIGINT, -signal.SIGTERM)


@dataclass(frozen=True)
class PlannedRun:
    name: str
    point: dict
    overrides: dict
    expected_snapshots: int


class Study:
    """A sweep folder: its spec, its runs and their states."""

    def __init__(self, out: str | Path, spec: SweepSpec | None = None):
        self.path = Path(out).resolve()  # workers elsewhere read the same absolute paths
        recorded = self.path / "sweep.json"
        if spec is None:
            if not recorded.is_file():
                raise RunDirectoryError(f"{self.path} is not a sweep folder: it has no sweep.json")
            spec = SweepSpec.from_json(json.loads(recorded.read_text()))
        elif recorded.is_file() and not same_study(json.loads(recorded.read_text()), spec):
            raise RunDirectoryError(
                f"{self.path} holds another study (its sweep.json differs); choose another --out")
        self.spec = spec
        self.runs = [PlannedRun(run_name(point), point, spec.overrides(point),
                                len(snapshot_times(p.end_time, p.snapshot_interval)))
                     for point, p in zip(spec.points(), spec.resolved())]

    def run_path(self, run: PlannedRun) -> Path:
        return self.path / "runs" / run.name

    def status(self) -> dict:
        path = self.path / "status.json"
        return json.loads(path.read_text()) if path.is_file() else {}

    def record(self, name: str, entry: dict) -> None:
        status = self.status()
        status[name] = entry
        write_text(self.path / "status.json", json.dumps(status, indent=2, sort_keys=True))

    def state(self, run: PlannedRun) -> str:
        """done, failed, interrupted (a checkpoint to resume from), stale (no checkpoint) or new."""
        directory = RunDirectory(self.run_path(run)) if self.run_path(run).is_dir() else None
        if directory is None:
            return "new"
        snapshots = len(directory.snapshot_paths())
        if snapshots >= run.expected_snapshots and (directory.path / "checkpoint.nc").is_file():
            return "done"
        if self.status().get(run.name, {}).get("status") == "failed":
            return "failed"
        if (directory.path / "checkpoint.nc").is_file():
            return "interrupted"
        return "stale" if snapshots else "new"


def command(study: Study, run: PlannedRun, state: str, cpu_threads: int) -> list[str]:
    """The ``lava-taichi run`` command line of one run (a resume where a checkpoint exists);
    its log is no terminal, so its progress comes as a line every 5 % (progress.py)."""
    out = str(study.run_path(run))
    if state == "interrupted":
        return ["-m", "lava_taichi.cli", "run", "--resume", out]
    assignments = [f"{k}={_exact(v)}" for k, v in run.overrides.items()]
    if cpu_threads:
        assignments.append(f"cpu_threads={cpu_threads}")
    return ["-m", "lava_taichi.cli", "run", str(study.spec.scene), "--out", out,
            *[arg for a in assignments for arg in ("--set", a)]]


def _exact(value) -> str:
    return repr(value) if isinstance(value, float) else str(value)


def execute(arguments: list[str], log: str) -> dict:
    """Run one ``python -m lava_taichi.cli run ...`` on a Dask worker; stdout and stderr go to
    ``log``. Returns the exit status, its wall time and, on failure, the error line."""
    started = time.perf_counter()
    Path(log).parent.mkdir(parents=True, exist_ok=True)
    with open(log, "a") as stream:
        stream.write(f"$ python {' '.join(arguments)}\n")
        stream.flush()
        begin = stream.tell()
        completed = subprocess.run([sys.executable, *arguments], stdout=stream,
                                   stderr=subprocess.STDOUT)
    result = {"returncode": completed.returncode, "wall_time": time.perf_counter() - started}
    if completed.returncode != 0:
        with open(log) as stream:  # this attempt's output only
            stream.seek(begin)
            lines = [line.strip() for line in stream if line.strip()]
        errors = [line for line in lines if "error" in line.lower()]
        result["error"] = (errors or lines or [f"exit status {completed.returncode}"])[-1]
    return result


def sweep(spec: SweepSpec, out: str | Path, scheduler: str | None = None,
          cores_per_run: int | None = None, retry_failed: bool = False,
          progress: bool = True) -> Study:
    """Run every unfinished run of ``spec`` into ``out`` and write the summary; return the Study."""
    if importlib.util.find_spec("distributed") is None:
        raise UsageError("a sweep runs its runs on Dask, which is not installed here: "
                         "pip install 'lava_taichi[sweep]' (from a checkout: pip install "
                         "'.[sweep]')")
    cores = os.cpu_count() or 1
    if cores_per_run is not None and scheduler is not None:
        raise UsageError("--cores-per-run sizes the LocalCluster; with --scheduler the cluster's "
                         "workers set their own threads")
    if cores_per_run is not None and not 1 <= cores_per_run <= cores:
        raise UsageError(f"--cores-per-run must be between 1 and {cores} (this machine's cores), "
                         f"got {cores_per_run}")
    study = Study(out, spec.typed())
    with FolderLock(study.path, "sweep"):
        _sweep_locked(study, scheduler, cores_per_run, retry_failed, progress)
    return study


def _sweep_locked(study: Study, scheduler: str | None, cores_per_run: int | None,
                  retry_failed: bool, progress: bool) -> None:
    """The sweep, once this process holds its folder."""
    from .summary import write_summary

    write_text(study.path / "sweep.json", json.dumps(study.spec.as_json(), indent=2))
    states = {run.name: study.state(run) for run in study.runs}
    todo = [run for run in study.runs
            if states[run.name] in ("new", "stale", "interrupted")
            or (retry_failed and states[run.name] == "failed")]
    for run in todo:
        if states[run.name] == "failed" and (study.run_path(run) / "checkpoint.nc").is_file():
            states[run.name] = "interrupted"
        elif states[run.name] in ("stale", "failed"):
            _set_aside(study.run_path(run))
            states[run.name] = "new"
    if todo:
        _run_on_dask(study, todo, states, scheduler, cores_per_run, progress)
    write_summary(study)


def _set_aside(path: Path) -> None:
    """Keep a run folder that cannot be resumed as NAME.incomplete-K, so nothing is lost."""
    if path.exists():
        k = 1
        while path.with_name(f"{path.name}.incomplete-{k}").exists():
            k += 1
        shutil.move(str(path), str(path.with_name(f"{path.name}.incomplete-{k}")))


def _run_on_dask(study: Study, todo: list[PlannedRun], states: dict, scheduler: str | None,
                 cores_per_run: int | None, progress: bool) -> None:
    from distributed import Client, LocalCluster, as_completed

    cores = os.cpu_count() or 1
    per_run = cores_per_run or cores
    cluster = None
    if scheduler is None:
        cluster = LocalCluster(n_workers=max(1, min(len(todo), cores // per_run)),
                               threads_per_worker=1, processes=True, dashboard_address=":0")
    threads = per_run if scheduler is None and per_run < cores else 0
    try:
        with Client(scheduler or cluster) as client:
            futures = {}
            for run in todo:
                log = str(study.run_path(run) / "log.txt")
                arguments = command(study, run, states[run.name], threads)
                future = client.submit(execute, arguments, log, key=f"run-{run.name}-{time.time()}",
                                       pure=False)
                futures[future] = run
            _collect(study, futures, as_completed(futures), client, progress)
    finally:
        if cluster is not None:
            cluster.close()


def _outcome(study: Study, run: PlannedRun, returncode: int) -> str:
    """done; interrupted (stopped by a signal after a checkpoint: resumed next time); or failed."""
    if returncode == 0 and study.state(run) == "done":
        return "done"
    return "interrupted" if returncode in INTERRUPTED else "failed"


def _collect(study: Study, futures: dict, completed, client, progress: bool) -> None:
    counts = {"done": 0, "failed": 0}
    with progress_bar(desc="sweep", total=len(futures), unit="run", disable=not progress) as bar:
        for future in completed:
            run = futures[future]
            try:
                result = future.result()
            except Exception as error:  # a worker lost or a task that could not start
                result = {"returncode": -1, "wall_time": math.nan,
                          "error": f"the Dask task failed: {type(error).__name__}: {error}"}
            entry = {"status": _outcome(study, run, result["returncode"]),
                     "wall_time": result["wall_time"]}
            if entry["status"] != "done":
                entry["error"] = result.get("error", "the run ended before its end time")
            study.record(run.name, entry)
            counts["done" if entry["status"] == "done" else "failed"] += 1
            workers = len(client.scheduler_info().get("workers", {})) or 1
            left = len(futures) - sum(counts.values())
            bar.set_postfix_str(f"done {counts['done']}, running {min(left, workers)}, "
                                f"failed {counts['failed']}", refresh=False)
            bar.update()
