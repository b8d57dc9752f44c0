"""A run directory: params.json, snapshots/NNNNNN.nc, diagnostics.nc, checkpoint.nc, run.json.

Every file is written to a temporary name in its final folder and renamed into place, so a crash
never leaves a half-written file, and nothing already written is overwritten by a new run.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import fields
from pathlib import Path

import numpy as np
import xarray as xr

from ..errors import RunDirectoryError
from ..parameters import Params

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
    """0, interval, 2 interval, ... and exactly end_time last."""
    count = int(math.floor(end_time / interval + 1e-9))
    times = [k * interval for k in range(count + 1)]
    if end_time - times[-1] > 1e-9 * max(1.0, end_time):
        times.append(end_time)
    else:
        times[-1] = end_time
    return times


def _replace_atomically(path: Path, write) -> None:
    temporary = path.with_name(f".{path.name}.tmp")
    write(temporary)
    os.replace(temporary, path)


def write_text(path: Path, text: str) -> None:
    _replace_atomically(Path(path), lambda tmp: tmp.write_text(text))


def write_dataset(ds: xr.Dataset, path: Path) -> None:
    _replace_atomically(Path(path), lambda tmp: ds.to_netcdf(tmp, engine="netcdf4"))


class RunDirectory:
    """The folder a run writes into."""

    def __init__(self, path: str | Path, params: Params | None = None, resume: bool = False):
        self.path = Path(path)
        self.snapshots = self.path / "snapshots"
        if params is not None and not resume and self.snapshot_paths():
            raise RunDirectoryError(
                f"{self.path} already holds the snapshots of a run; choose another --out or "
                "continue it with --resume")
        if params is not None:  # a run writes here; reading a folder creates nothing
            self.snapshots.mkdir(parents=True, exist_ok=True)
        if params is not None and not resume:
            write_text(self.path / "params.json",
                       json.dumps(params.as_json(), indent=2, sort_keys=True))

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


def diagnostics_dataset(records) -> xr.Dataset:
    """Per-step records (StepRecord) as a Dataset along dimension ``step``."""
    names = [f.name for f in fields(records[0])] if records else list(DIAGNOSTIC_UNITS)
    columns = {name: np.array([getattr(r, name) for r in records]) for name in names}
    return xr.Dataset({name: ("step", values, {"units": DIAGNOSTIC_UNITS.get(name, "1")})
                       for name, values in columns.items()},
                      coords={"step": np.arange(1, len(records) + 1)})


def read_snapshot(path: str | Path) -> xr.Dataset:
    """Open one snapshot fully into memory, with a clear error if it is missing or corrupt."""
    path = Path(path)
    if not path.is_file():
        raise RunDirectoryError(f"snapshot {path} does not exist")
    try:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            return ds.load()
    except (OSError, ValueError) as error:
        raise RunDirectoryError(f"snapshot {path} cannot be read: {error}") from error

