"""A run directory: params.json, snapshots/NNNNNN.nc, diagnostics.nc, checkpoint.nc, run.json.

Every file is written to a temporary name in its final folder, flushed to disk and renamed into
place, so a crash or a SIGKILL never leaves a half-written file under its final name. A new run
starts only in a folder that is new, empty or holds nothing but what a run writes before its
first checkpoint (``check_new_run_folder``): a user's files and an earlier run's results are
never overwritten. ``run.json`` carries ``"format": "lava-taichi run"``, which tells this
package's params.json and run.json from a user's files of the same names.

``LAVA_TAICHI_KILL_WRITING=NAME[#K]`` (a fault-injection hook for the tests) SIGKILLs the
process half way through its K-th write of the file NAME (default the first), e.g.
``checkpoint.nc#2`` or ``000003.nc``, or with ``#K`` alone through its K-th write of any file:
the temporary file is left cut in half. The next run on the folder removes such leftovers.
"""

from __future__ import annotations

import json
import math
import os
import signal
from collections import Counter
from dataclasses import fields
from pathlib import Path

import numpy as np
import xarray as xr

from ..errors import RunDirectoryError
from ..parameters import Params
from .folder_lock import LOCK_NAME

RUN_FORMAT = "lava-taichi run"
# what a run writes before its first checkpoint (a sweep adds its log): a folder holding only
# these holds no result, and a new run may start there
STARTING_FILES = {"params.json", "run.json", "solids.json", "terrain.nc", "snapshots",
                  "log.txt", LOCK_NAME}
KILL_HOOK = "LAVA_TAICHI_KILL_WRITING"
_writes = Counter()  # writes of each file name by this process, for the kill hook

SNAPSHOT_DIGITS = 6
DIAGNOSTIC_UNITS = {
    "time": "s", "dt": "s", "particles": "1", "max_speed": "m s-1", "kinetic_energy": "J",
    "density_error_mean": "1", "density_error_max": "1", "divergence_iterations": "1",
    "viscosity_iterations": "1", "density_iterations": "1", "balance_iterations": "1",
    "viscosity_capped": "1",
    "removed": "1", "removed_below": "1", "pushed_out": "1", "emitted_volume": "m3", "rejected_steps": "1",
    "unconverged": "1", "wall_time": "s",
}


def snapshot_times(end_time: float, interval: float) -> list[float]:
    """0, interval, 2 interval, ... and exactly end_time last. Each time is rounded to 12
    significant digits (3 x 0.05 is 0.15, not 0.15000000000000002), so that a run extended on
    resume past an end_time on the schedule keeps the schedule of a run that went on."""
    count = int(math.floor(end_time / interval + 1e-9))
    times = [float(f"{k * interval:.12g}") for k in range(count + 1)]
    if end_time - times[-1] > 1e-9 * max(1.0, end_time):
        times.append(end_time)
    else:
        times[-1] = end_time
    return times


def _replace_atomically(path: Path, write) -> None:
    temporary = path.with_name(f".{path.name}.tmp")
    write(temporary)
    _writes[path.name] += 1
    _kill_if_asked(path.name, temporary)
    with open(temporary, "rb+") as handle:  # on disk before the rename, so a crash keeps one
        os.fsync(handle.fileno())
    os.replace(temporary, path)


def _kill_if_asked(name: str, temporary: Path) -> None:
    """The fault-injection hook (see the module): SIGKILL half way through this write."""
    target, _, count = os.environ.get(KILL_HOOK, "").partition("#")
    writes = _writes[name] if target else sum(_writes.values())
    if target in (name, "") and (target or count) and writes == int(count or 1):
        os.truncate(temporary, temporary.stat().st_size // 2)
        os.kill(os.getpid(), signal.SIGKILL)


def write_text(path: Path, text: str) -> None:
    _replace_atomically(Path(path), lambda tmp: tmp.write_text(text))


def write_dataset(ds: xr.Dataset, path: Path) -> None:
    _replace_atomically(Path(path), lambda tmp: ds.to_netcdf(tmp, engine="netcdf4"))


class RunDirectory:
    """The folder of a run, to read; ``RunDirectory.start`` makes one for a new run."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.snapshots = self.path / "snapshots"
        if not self.path.exists():
            raise RunDirectoryError(f"{self.path} does not exist: give the folder of a run "
                                    "(its --out)")
        if not self.path.is_dir():
            raise RunDirectoryError(f"{self.path} is a file, not a run folder")

    @classmethod
    def start(cls, path: str | Path, params: Params, record: dict | None = None
              ) -> "RunDirectory":
        """Begin a new run in ``path`` (checked with ``check_new_run_folder``): run.json (the
        marker, with ``record``), then params.json and the snapshot folder."""
        path = Path(path)
        path.mkdir(parents=True, exist_ok=True)
        check_new_run_folder(path)
        write_text(path / "run.json", json.dumps({"format": RUN_FORMAT, **(record or {})},
                                                 indent=2))
        write_text(path / "params.json", json.dumps(params.as_json(), indent=2, sort_keys=True))
        (path / "snapshots").mkdir(exist_ok=True)
        return cls(path)

    def remove_temporaries(self) -> None:
        """Delete the temporary files of writes a killed run left unfinished (its run's lock
        held: no other process is writing them)."""
        for folder in (self.path, self.snapshots):
            for leftover in folder.glob(".*.tmp") if folder.is_dir() else ():
                leftover.unlink()

    def snapshot_paths(self) -> list[Path]:
        return sorted(self.snapshots.glob("[0-9]" * SNAPSHOT_DIGITS + ".nc")) \
            if self.snapshots.is_dir() else []

    def write_snapshot(self, ds: xr.Dataset, index: int) -> Path:
        path = self.snapshots / f"{index:0{SNAPSHOT_DIGITS}d}.nc"
        write_dataset(ds, path)
        return path

    def write_diagnostics(self, records) -> Path:
        path = self.path / "diagnostics.nc"
        write_dataset(diagnostics_dataset(records), path)
        return path

    def params(self) -> dict:
        path = self.path / "params.json"
        if not path.is_file():
            raise RunDirectoryError(f"{self.path} is not a run directory: it has no params.json")
        return json.loads(path.read_text())

    def record(self) -> dict:
        """run.json, where this package wrote it (empty for a folder that is not a run's)."""
        return read_record(self.path)


def read_record(path: Path) -> dict:
    """``path/run.json`` if this package wrote it, else an empty dict."""
    try:
        record = json.loads((Path(path) / "run.json").read_text())
    except (OSError, ValueError):
        return {}
    return record if isinstance(record, dict) and record.get("format") == RUN_FORMAT else {}


def check_new_run_folder(path: Path) -> None:
    """Refuse, in one line, a folder holding a run's results or anything not a run's own."""
    snapshots = sorted((path / "snapshots").glob("*.nc")) if (path / "snapshots").is_dir() \
        else []
    if snapshots or (path / "checkpoint.nc").exists():
        held = f"{len(snapshots)} snapshots" + (" and a checkpoint"
                                                if (path / "checkpoint.nc").exists() else "")
        raise RunDirectoryError(f"{path} already holds a run ({held}); continue it with "
                                f"lava-taichi run --resume {path}, or choose another --out")
    ours = bool(read_record(path))
    foreign = sorted(entry.name for entry in path.iterdir()
                     if not (entry.name in STARTING_FILES or _is_temporary(entry.name))
                     or (entry.name in ("params.json", "run.json") and not ours)
                     or (entry.name == "snapshots" and not entry.is_dir()))
    if foreign:
        shown = ", ".join(foreign[:3]) + (f" and {len(foreign) - 3} more" if len(foreign) > 3
                                          else "")
        raise RunDirectoryError(f"{path} holds files that are not a run's ({shown}); a run "
                                "starts only in a new or empty folder: choose another --out")


def _is_temporary(name: str) -> bool:
    return name.startswith(".") and name.endswith(".tmp")


def diagnostics_dataset(records) -> xr.Dataset:
    """Per-step records (StepRecord) as a Dataset along dimension ``step``."""
    names = [f.name for f in fields(records[0])] if records else list(DIAGNOSTIC_UNITS)
    columns = {name: np.array([getattr(r, name) for r in records]) for name in names}
    return xr.Dataset({name: ("step", values, {"units": DIAGNOSTIC_UNITS.get(name, "1")})
                       for name, values in columns.items()},
                      coords={"step": np.arange(1, len(records) + 1)})


def read_snapshot(path: str | Path) -> xr.Dataset:
    """Open one netCDF file of a run (a snapshot, the checkpoint, the diagnostics, the terrain)
    fully into memory, with a clear error naming it if it is missing or corrupt."""
    path = Path(path)
    what = _kind_of_file(path)
    if not path.is_file():
        raise RunDirectoryError(f"{what} {path} does not exist")
    try:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            return ds.load()
    except (OSError, ValueError) as error:
        raise RunDirectoryError(f"{what} {path} cannot be read: {error}") from error


def _kind_of_file(path: Path) -> str:
    return {"checkpoint.nc": "the checkpoint", "diagnostics.nc": "the diagnostics file",
            "terrain.nc": "the terrain file"}.get(path.name, "snapshot")
