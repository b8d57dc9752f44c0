"""One run (or one sweep) at a time in a folder: an OS lock on ``DIR/.lava-taichi.lock``.

Two runs writing into one folder mix their snapshots, checkpoints and parameters without a
word, so a run holds an exclusive ``fcntl.flock`` on the folder's lock file for as long as it
writes there. The kernel drops the lock when the process ends, however it ends (a crash,
SIGKILL), so a killed run never leaves a folder locked. The file keeps the holder's process id
and command, for the message a second run gets; it stays behind when the lock is released, and
a stale one means nothing.
"""

from __future__ import annotations

import fcntl
import json
import os
import sys
import time
from pathlib import Path

from ..errors import RunDirectoryError

LOCK_NAME = ".lava-taichi.lock"


def make_folder(path: Path, what: str = "run folder") -> None:
    """Create ``path`` and its parents, or say in one line why it cannot be written there."""
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise RunDirectoryError(f"cannot use {path} as the {what}: it is a file, not a folder; "
                                "choose another --out") from None
    except NotADirectoryError:
        blocker = next((p for p in path.parents if p.is_file()), path.parent)
        raise RunDirectoryError(f"cannot create the {what} {path}: {blocker} is a file, not a "
                                "folder; choose another --out") from None
    except OSError as error:
        raise RunDirectoryError(f"cannot create the {what} {path} ({error.strerror}): choose "
                                "another --out, in a place you can write to") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise RunDirectoryError(f"cannot write into the {what} {path} (permission denied); "
                                "choose another --out")


class FolderLock:
    """``with FolderLock(path, "run"):`` holds the folder for this process, or raises
    RunDirectoryError naming the process that holds it."""

    def __init__(self, path: str | Path, holder: str = "run"):
        self.path = Path(path)
        self.holder = holder
        self._handle = None

    def __enter__(self) -> "FolderLock":
        make_folder(self.path, "sweep folder" if self.holder == "sweep" else "run folder")
        handle = open(self.path / LOCK_NAME, "a+")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            owner = _describe_owner(handle)
            handle.close()
            raise RunDirectoryError(
                f"{self.path} is in use by another {owner}; wait for it to end, or choose "
                "another --out") from None
        handle.seek(0)
        handle.truncate()
        handle.write(json.dumps({"holder": self.holder, "pid": os.getpid(),
                                 "since": time.time(), "command": sys.argv}))
        handle.flush()
        self._handle = handle
        return self

    def __exit__(self, *_exc) -> None:
        fcntl.flock(self._handle, fcntl.LOCK_UN)
        self._handle.close()
        self._handle = None


def _describe_owner(handle) -> str:
    """``run (process 1234, for 12 s)`` from the lock file, as far as it can be read."""
    handle.seek(0)
    try:
        owner = json.loads(handle.read())
        age = time.time() - float(owner["since"])
        return f"{owner['holder']} (process {owner['pid']}, for {age:.0f} s)"
    except (ValueError, KeyError, TypeError):  # the holder is between open and write
        return "run"
