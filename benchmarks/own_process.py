"""A benchmark's run in a fresh Python process: Taichi never frees a finished simulation's
fields, so runs in one process grow and slow. The script is called with ``--one JSON`` and
prints its result as JSON on its last line."""

import json
import subprocess
import sys
from pathlib import Path


class RunFailed(RuntimeError):
    """The run stopped (a blow-up the retries did not cure): its last line of stderr."""


def run_one(script: str | Path, job: dict) -> dict:
    """``python SCRIPT --one JSON(job)``; its last line of stdout, parsed."""
    command = [sys.executable, str(Path(script).resolve()), "--one", json.dumps(job)]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        raise RunFailed(done.stderr.strip().splitlines()[-1])
    return json.loads(done.stdout.strip().splitlines()[-1])
