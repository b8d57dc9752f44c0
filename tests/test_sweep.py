"""Parameter studies on Dask: run directories, the summary, reruns, failures and interruptions."""

import json
import os
import signal
import subprocess
import sys
import time

import imageio.v2 as imageio
import numpy as np
import pytest
import xarray as xr

from lava_taichi import cli
from lava_taichi.errors import ParameterError, RunDirectoryError, UsageError
from lava_taichi.runs.run_directory import RunDirectory, read_snapshot
from lava_taichi.study import spec as sweep_spec
from lava_taichi.study.sweep import Study

from helpers import ROOT

POOL = str(ROOT / "scenes" / "resting_pool.py")
SMALL = ["--set", "particle_diameter=0.1", "--set", "box_size=0.3", "--quiet", "--cores-per-run",
         "1"]
TINY = SMALL + ["--set", "end_time=0.04", "--set", "snapshot_interval=0.02"]
LONGER = SMALL + ["--set", "end_time=2", "--set", "snapshot_interval=0.1"]


def sweep(*arguments):
    return cli.main(["sweep", *arguments])


def test_grid_sweep_writes_runs_and_a_summary_that_matches_them(tmp_path):
    out = tmp_path / "study"
    assert sweep(POOL, "--grid", "viscosity=1e5,1e6", "--grid", "pool_depth=0.15,0.3",
                 "--out", str(out), *TINY) == 0
    study = Study(out)
    assert sorted(p.name for p in (out / "runs").iterdir()) == sorted(r.name for r in study.runs)
    assert len(study.runs) == 4
    summary = xr.open_dataset(out / "summary.nc")
    assert summary.viscosity.values.tolist() == [1e5, 1e6]
    assert dict(summary.sizes) == {"viscosity": 2, "pool_depth": 2, "time": 3}
    assert (summary.status.values == "done").all()
    for run in study.runs:
        at = summary.sel(viscosity=run.point["viscosity"], pool_depth=run.point["pool_depth"])
        for k, path in enumerate(RunDirectory(study.run_path(run)).snapshot_paths()):
            ds = read_snapshot(path)
            z = ds.position.values[:, 2]
            assert at.particles.values[k] == len(z)
            assert at.lava_volume.values[k] == pytest.approx(len(z) * 0.1**3)
            assert at.max_thickness.values[k] == pytest.approx(z.max() + 0.05)  # floor at z = 0
            assert at.max_viscosity.values[k] == pytest.approx(ds.viscosity.values.max())
        assert at.max_thickness.values[0] == pytest.approx(run.point["pool_depth"], abs=0.1)
    logs = {run.name: (study.run_path(run) / "log.txt").read_text() for run in study.runs}
    for log in logs.values():  # no terminal: the run's progress in a few whole lines, no bar
        assert "\r" not in log and "run: t = 0.04 of 0.04 s (100 %)" in log
        assert len(log.splitlines()) < 40, log
    status = json.loads((out / "status.json").read_text())

    assert sweep(POOL, "--grid", "viscosity=1e5,1e6", "--grid", "pool_depth=0.15,0.3",
                 "--out", str(out), *TINY) == 0  # the same study again: nothing runs
    assert json.loads((out / "status.json").read_text()) == status
    assert {run.name: (study.run_path(run) / "log.txt").read_text()
            for run in study.runs} == logs

    tiles = {}
    for field in ("speed", "viscosity"):  # a second montage draws its own field, not old tiles
        assert cli.main(["montage", str(out), "--field", field, "--no-movie", "--quiet",
                         "--size", "240x160"]) == 0
        tiles[field] = imageio.imread(out / "montage" / "tiles" / study.runs[0].name /
                                      "000002.png")
        assert tiles[field].shape[:2] == (160, 240) and tiles[field].std() > 5
    assert (out / "montage" / "montage_0.04s.png").is_file()
    assert not np.array_equal(tiles["speed"], tiles["viscosity"])


def test_a_failed_run_is_recorded_and_the_others_finish(tmp_path):
    scene = tmp_path / "fragile_pool.py"
    scene.write_text(
        "from lava_taichi.errors import SceneError\n"
        "from lava_taichi.setup.scene import load_script\n"
        f"base = load_script({POOL!r})\n"
        "PARAMETERS = base.PARAMETERS\n"
        "def build(params):\n"
        "    if params.viscosity > 5e5:\n"
        "        raise SceneError('this pool breaks on purpose')\n"
        "    return base.build(params)\n")
    out = tmp_path / "study"
    assert sweep(str(scene), "--grid", "viscosity=1e5,1e6", "--out", str(out), *TINY) == 1
    status = json.loads((out / "status.json").read_text())
    assert status["viscosity=100000"]["status"] == "done"
    assert status["viscosity=1e+06"]["status"] == "failed"
    assert "breaks on purpose" in status["viscosity=1e+06"]["error"]
    summary = xr.open_dataset(out / "summary.nc")
    assert summary.status.values.tolist() == ["done", "failed"]
    assert np.isnan(summary.particles.sel(viscosity=1e6)).all()
    assert (summary.particles.sel(viscosity=1e5) > 0).all()


def test_an_interrupted_sweep_resumes_from_its_checkpoints(tmp_path):
    out = tmp_path / "study"
    arguments = [sys.executable, "-m", "lava_taichi.cli", "sweep", POOL, "--grid",
                 "viscosity=1e6", "--out", str(out), *LONGER]
    first = out / "runs" / "viscosity=1e+06" / "snapshots"
    process = subprocess.Popen(arguments, start_new_session=True, stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while not (first / "000002.nc").is_file() and time.monotonic() < deadline:
        time.sleep(0.2)
    os.killpg(process.pid, signal.SIGINT)  # Ctrl-C at the terminal
    process.wait(timeout=60)
    study = Study(out)
    assert study.state(study.runs[0]) == "interrupted"
    written = {p.name: p.stat().st_mtime_ns for p in first.iterdir()}

    assert sweep(POOL, "--grid", "viscosity=1e6", "--out", str(out), *LONGER) == 0
    assert study.state(study.runs[0]) == "done"
    assert "resumed:" in (out / "runs" / "viscosity=1e+06" / "log.txt").read_text()
    assert len(list(first.iterdir())) == 21
    kept = {p.name: p.stat().st_mtime_ns for p in first.iterdir() if p.name in written}
    assert kept == written  # snapshots written before the interruption are not redone


def test_sweep_file_and_bad_studies(tmp_path):
    (tmp_path / "study.toml").write_text(
        f'scene = {POOL!r}\n[zip]\nviscosity = [1e5, 1e6]\npool_depth = [0.2, 0.3]\n'
        '[set]\nend_time = 0.04\n')
    spec = sweep_spec.from_file(tmp_path / "study.toml")
    assert spec.zipped and spec.points() == [{"viscosity": 1e5, "pool_depth": 0.2},
                                             {"viscosity": 1e6, "pool_depth": 0.3}]
    assert [p.end_time for p in spec.resolved()] == [0.04, 0.04]
    with pytest.raises(ParameterError, match="viscosity = -1.0"):
        sweep_spec.from_command_line(POOL, ["viscosity=1e5,-1"], [], [], None)
    with pytest.raises(UsageError, match="not a parameter"):
        sweep_spec.from_command_line(POOL, ["viscosityy=1"], [], [], None)
    with pytest.raises(UsageError, match="one length"):
        sweep_spec.from_command_line(POOL, [], ["viscosity=1,2", "pool_depth=0.1"], [], None)
    with pytest.raises(UsageError, match="both swept and set"):
        sweep_spec.from_command_line(POOL, ["viscosity=1,2"], [], ["viscosity=3"], None)
    Study(tmp_path / "a", spec).path.mkdir()
    (tmp_path / "a" / "sweep.json").write_text(json.dumps(spec.as_json()))
    other = sweep_spec.from_command_line(POOL, ["viscosity=1,2"], [], [], None)
    with pytest.raises(RunDirectoryError, match="another study"):
        Study(tmp_path / "a", other)


def test_without_dask_a_sweep_says_how_to_install_it_and_writes_nothing(tmp_path, monkeypatch,
                                                                       capsys):
    import importlib.util

    find_spec = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a, **k: None if name == "distributed"
                        else find_spec(name, *a, **k))
    out = tmp_path / "sweep"
    assert sweep(POOL, "--grid", "viscosity=1e5,1e6", "--out", str(out), *TINY) != 0
    assert "pip install 'lava_taichi[sweep]'" in capsys.readouterr().err
    assert not out.exists()
