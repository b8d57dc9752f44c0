"""A scene's report is drawn by a process started with the run (runs/report_worker.py): the
report's files and words arrive as if drawn in the run's process, and its errors too."""

import multiprocessing
import os

import pytest

from lava_taichi import cli

from helpers import ROOT

POOL = ROOT / "scenes" / "resting_pool.py"
TINY = ["--quiet", "--set", "particle_diameter=0.1", "--set", "box_size=0.3",
        "--set", "end_time=0.04", "--set", "snapshot_interval=0.02"]
SCRIPT = """
from pathlib import Path
from lava_taichi.errors import RenderError
from lava_taichi.setup.scene import load_script

_pool = load_script({pool!r})
PARAMETERS = _pool.PARAMETERS
build = _pool.build


def report(out):
    import os
    snapshots = len(list(Path(out, "snapshots").iterdir()))
    Path(out, "report.txt").write_text(f"{{os.getpid()}} {{snapshots}}")
    print("the report was drawn")
    if {fail!r} == "render":
        raise RenderError("no field 'crystals' in this run")
    if {fail!r} == "unpicklable":
        raise OnlyHere("a bug in the report: 1 2")


class OnlyHere(Exception):
    pass  # an exception class of the script, which the run's process has not loaded
"""


def scene_with_report(tmp_path, fail=""):
    path = tmp_path / "pool_with_report.py"
    path.write_text(SCRIPT.format(pool=str(POOL), fail=fail))
    return str(path)


def test_the_report_is_drawn_in_another_process_after_the_last_snapshot(tmp_path, capfd):
    out = tmp_path / "run"
    assert cli.main(["run", scene_with_report(tmp_path), "--out", str(out), *TINY]) == 0
    pid, snapshots = (int(word) for word in (out / "report.txt").read_text().split())
    assert pid != os.getpid() and snapshots == 3  # t = 0, 0.02, 0.04: all written before it
    printed = capfd.readouterr().out
    assert printed.index("the report was drawn") < printed.index("steps to t = 0.04 s")


def test_an_error_in_the_report_reaches_the_command_line_as_one_line(tmp_path, capfd):
    out = tmp_path / "run"
    assert cli.main(["run", scene_with_report(tmp_path, fail="render"), "--out", str(out),
                     *TINY]) == 2
    assert "error: no field 'crystals' in this run" in capfd.readouterr().err
    assert (out / "report.txt").exists() and len(list((out / "snapshots").iterdir())) == 3


def test_a_bug_in_the_report_is_raised_with_its_text_even_if_it_cannot_travel(tmp_path):
    """An exception whose class the run's process cannot rebuild (it lives in the script the
    report's process loaded) comes back as a RuntimeError holding the report's traceback."""
    with pytest.raises(RuntimeError, match="a bug in the report: 1 2"):
        cli.main(["run", scene_with_report(tmp_path, fail="unpicklable"), "--out",
                  str(tmp_path / "run"), *TINY])


def test_a_run_that_cannot_start_stops_its_report_process(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "something.txt").write_text("not a run folder")
    assert cli.main(["run", scene_with_report(tmp_path), "--out", str(out), *TINY]) == 2
    assert not multiprocessing.active_children()
