"""A scene's report, drawn by a process of its own that starts with the run.

A report's plot and render import matplotlib and pyvista (0.8 s here, most of the 1.3 s the
dam break's report took after its run). In the run's own process those imports wait for the
last step; a worker started with the run makes them on the other core while the run steps
(below 5 000 particles a step uses one thread, ``solver/threads.py``), then draws the report
when the run has ended. The worker is spawned, not forked: the run's process holds Taichi's
threads. It is a daemon and reads one request; if the run ends without one (an error, an
interruption), the closed pipe ends it.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
import traceback
from pathlib import Path


def _serve(connection) -> None:
    """The worker: import what a report draws with, then draw the one report it is sent and
    send back None or (the exception, its traceback)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the run's: it closes the pipe
    failure = None
    try:
        from ..viz.figures import pyplot
        from ..viz.render import _pyvista

        pyplot()
        _pyvista()
    except Exception as error:  # told when the report is asked for, as the report's failure
        failure = (error, traceback.format_exc())
    try:
        script_path, out = connection.recv()
    except EOFError:
        os._exit(0)
    if failure is None:
        try:
            from ..setup.scene import load_script

            load_script(script_path).report(out)
        except Exception as error:  # sent back to the run's process, which raises it there
            failure = (error, traceback.format_exc())
    sys.stdout.flush()
    sys.stderr.flush()
    try:
        connection.send(failure)
    except Exception:  # an exception that does not pickle: its text
        connection.send((RuntimeError(failure[1]), failure[1]))
    os._exit(0)  # skip the interpreter's teardown (VTK's and matplotlib's took 0.8 s)


class ReportWorker:
    """A process that will draw the report of a scene script's run."""

    def __init__(self) -> None:
        context = multiprocessing.get_context("spawn")
        self._connection, child = context.Pipe()
        self._process = context.Process(target=_serve, args=(child,), daemon=True,
                                        name="lava_taichi report")
        self._process.start()
        child.close()

    def draw(self, script_path: str | Path, out: str | Path) -> None:
        """Draw ``report(out)`` of the scene script at ``script_path``; raise what it raised."""
        self._connection.send((str(script_path), str(out)))
        try:
            answer = self._connection.recv()
        except EOFError:
            answer = (RuntimeError("the report's process ended before it answered"), "")
        self.close()
        if answer is not None:
            error, text = answer
            raise error from RuntimeError(f"in the report's process:\n{text}")

    def close(self) -> None:
        """End the worker (it exits by itself once the pipe closes)."""
        self._connection.close()
        self._process.join(timeout=10)
