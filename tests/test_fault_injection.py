"""A run SIGKILLed at any moment resumes to the snapshots of an uninterrupted run, bit for bit.

The kills land half way through a file's write (``LAVA_TAICHI_KILL_WRITING``, run_directory.py):
the first checkpoint (before any snapshot: the resume starts the run again), a snapshot, a
checkpoint in mid-run, and a write drawn at random among all the files a run writes; the last
resume also extends end_time. Between two writes the files on disk are those after the earlier
one, so these kills cover every state a kill can leave. Kills at wall-clock times are not used:
one landing while Taichi writes its kernel cache would leave that cache locked for minutes.
"""

import os
import signal
import subprocess
import sys

import numpy as np
import xarray as xr

from helpers import ROOT

DAM_BREAK = str(ROOT / "scenes" / "dam_break.py")
SETTINGS = ["--quiet", "--set", "particle_diameter=0.1", "--set", "deterministic=true",
            "--set", "snapshot_interval=0.05", "--set", "checkpoint_interval=1e-9"]


def lava_taichi(*arguments, kill_writing=None):
    env = {**os.environ, "LAVA_TAICHI_KILL_WRITING": kill_writing or ""}
    return subprocess.run([sys.executable, "-m", "lava_taichi.cli", *arguments], env=env,
                          capture_output=True, text=True, timeout=300)


def test_a_run_killed_at_any_write_resumes_to_the_uninterrupted_snapshots(tmp_path, rng):
    scene = tmp_path / "dam_break_without_report.py"  # the report's renders cost seconds
    scene.write_text("from lava_taichi.setup.scene import load_script\n"
                     f"base = load_script({DAM_BREAK!r})\n"
                     "PARAMETERS, build = base.PARAMETERS, base.build\n")
    whole, broken = tmp_path / "whole", tmp_path / "broken"
    assert lava_taichi("run", str(scene), "--out", str(whole), *SETTINGS,
                       "--set", "end_time=0.2").returncode == 0

    first = lava_taichi("run", str(scene), "--out", str(broken), *SETTINGS,
                        "--set", "end_time=0.15", kill_writing="checkpoint.nc#1")
    assert first.returncode == -signal.SIGKILL
    assert not (broken / "checkpoint.nc").exists() and (broken / ".checkpoint.nc.tmp").exists()
    kills = ["000002.nc", "checkpoint.nc#3", f"#{rng.integers(1, 12)}"]
    outputs = []
    for kill in kills:
        resumed = lava_taichi("run", "--resume", str(broken), "--quiet", kill_writing=kill)
        assert resumed.returncode in (-signal.SIGKILL, 0), resumed.stderr  # 0: past its writes
        outputs.append(resumed.stdout)
    assert "starts again from t = 0" in outputs[0]
    assert "resuming" in outputs[1] and "from its checkpoint at t =" in outputs[1]
    last = lava_taichi("run", "--resume", str(broken), "--quiet", "--set", "end_time=0.2")
    assert last.returncode == 0, last.stderr
    assert "end_time extended from 0.15 s to 0.2 s" in last.stdout

    names = sorted(p.name for p in (whole / "snapshots").iterdir())
    assert names == sorted(p.name for p in (broken / "snapshots").iterdir()) and len(names) == 5
    for name in names:
        a = xr.open_dataset(whole / "snapshots" / name)
        b = xr.open_dataset(broken / "snapshots" / name)
        assert float(a.time) == float(b.time)
        for field in ("id", "position", "velocity"):
            np.testing.assert_array_equal(a[field].values, b[field].values)
    assert not list(broken.glob(".*.tmp")) and not list(broken.glob("snapshots/.*.tmp"))
