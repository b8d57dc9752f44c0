"""A scene's report, drawn by a process of its own that starts with the run.

A report's plot and render import matplotlib and pyvista, which take most of a report's time. In
the run's own process those imports would wait for the last step; a worker started with the run
makes them while the run steps (on the core a small run leaves idle: ``solver/threads.py``),
then loads the scene script afresh and draws ``report(out)`` from the run folder when the run
has ended. The worker is spawned, not forked: the run's process holds Taichi's threads. It
ignores Ctrl-C, which is the run's to handle, and it ends once the pipe to it closes.
"""

from __future__ import annotations

import multiprocessing
import os
import pickle
import signal
import sys
import traceback
from pathlib import Path


def _serve(connection) -> None:
    """The worker: import what a report draws with, then draw the one report it is sent and
    send back None or (the exception pickled, or None, and its traceback)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        from ..viz.figures import pyplot
        from ..viz.render import _pyvista

        pyplot()
        _pyvista()
    except Exception:  # a report that needs them meets the error again, and it is told then
        pass
    try:
        script_path, out = connection.recv()
    except EOFError:
        os._exit(0)
    failure = None
    try:
        from ..setup.scene import load_script

        load_script(script_path).report(out)
    except BaseException as error:  # sent back to the run's process, which raises it there
        text = traceback.format_exc()
        try:
            failure = (pickle.dumps(error), text)
        except Exception:  # an exception that does not pickle: its text alone
            failure = (None, text)
    sys.stdout.flush()
    sys.stderr.flush()
    connection.send(failure)
    os._exit(0)  # skip the interpreter's teardown (VTK's and matplotlib's took 0.8 s)


class ReportWorker:
    """A process that will draw the report of a scene script's run."""

    def __init__(self) -> None:
        context = multiprocessing.get_context("spawn")
        self._connection, child = context.Pipe()
        # not a daemon: a report may start processes of its own (render_run's pool)
        self._process = context.Process(target=_serve, args=(child,), name="lava_taichi report")
        self._process.start()
        child.close()

    def draw(self, script_path: str | Path, out: str | Path) -> None:
        """Draw ``report(out)`` of the scene script at ``script_path``; raise what it raised."""
        sys.stdout.flush()  # what the run printed comes before what the report prints
        sys.stderr.flush()
        try:
            self._connection.send((str(script_path), str(out)))
            answer = self._connection.recv()
        except (EOFError, OSError):
            answer = (None, "the report's process ended before it answered")
        finally:
            self.close()
        if answer is not None:
            payload, text = answer
            try:
                error = pickle.loads(payload)
            except Exception:  # no payload, or a class this process cannot rebuild
                error = RuntimeError(f"the scene's report failed:\n{text}")
            raise error from RuntimeError(f"in the report's process:\n{text}")

    def close(self, wait: bool = True) -> None:
        """End the worker: it exits by itself once the pipe closes (``wait``: let it finish
        its imports first; otherwise stop it now, as after a run that failed)."""
        self._connection.close()
        if not wait:
            self._process.terminate()
        self._process.join(timeout=10)
        if self._process.is_alive():
            self._process.kill()
            self._process.join()
