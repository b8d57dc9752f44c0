"""A resumed run is the run that was started: its scene script and parameters, fingerprinted.

A run records in ``run.json`` the path and SHA-256 of its scene script and the overrides it was
given, and in ``params.json`` every resolved parameter. A resume rebuilds the scene from those,
and refuses (naming what changed) when the script's content differs or the parameters resolve
differently (an edited default, a new version of the package): continuing would mix two runs in
one folder. The one change a resume may make is a later ``end_time``, which is recorded.
"""

from __future__ import annotations

import hashlib
import json
import time
from importlib.metadata import version
from pathlib import Path

from ..errors import RunDirectoryError, UsageError
from ..parameters import CATALOGUE, Params

EXTENDABLE = "end_time"


def script_hash(path: str | Path) -> str:
    """The SHA-256 of a scene script's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def start_record(script: str | Path | None, overrides: dict | None) -> dict:
    """What run.json records of a new run's inputs."""
    return {"scene": str(Path(script).resolve()) if script else None,
            "scene_sha256": script_hash(script) if script else None,
            "overrides": dict(overrides or {}), "lava_taichi": version("lava_taichi")}


def check_resume_overrides(assignments: dict, params: dict) -> float | None:
    """The later end_time among ``--set`` on a resume, or None; anything else (another
    parameter, an earlier end_time) is refused."""
    others = sorted(set(assignments) - {EXTENDABLE})
    if others:
        fixed = ", ".join(f"{name} = {_value(params, name)}" for name in others)
        raise UsageError(f"on --resume only {EXTENDABLE} may be set (to run longer); this run's "
                         f"{fixed} stays as it started: start a new run with another --out to "
                         "change it")
    if EXTENDABLE not in assignments:
        return None
    value, declared = assignments[EXTENDABLE], CATALOGUE[EXTENDABLE]
    end_time = declared.parse(value) if isinstance(value, str) else declared.validate(value)
    current = params[EXTENDABLE]["value"]
    if end_time < current:
        raise UsageError(f"--resume can run longer, not shorter: end_time = {end_time:g} s is "
                         f"before this run's {current:g} s")
    return end_time


def _value(params: dict, name: str) -> str:
    entry = params.get(name)
    if not isinstance(entry, dict):
        return "(not a parameter of this run)"
    unit = f" {entry['unit']}" if entry.get("unit") else ""
    return f"{entry['value']!r}{unit}"


def check_same_run(directory: Path, record: dict, script: Path, params: Params) -> None:
    """Refuse a resume whose script content or resolved parameters differ from the start."""
    recorded = json.loads((directory / "params.json").read_text())
    # an end_time among the overrides is run.json's to say: a kill between the two files'
    # writes on an extension leaves params.json's behind, and the resume rewrites it
    changed = [line for line in differences(recorded, params)
               if not (line.startswith(f"{EXTENDABLE} ") and EXTENDABLE in record["overrides"])]
    edited = record.get("scene_sha256") not in (None, script_hash(script))
    if not changed and not edited:
        return
    where = f"the scene script {script} has changed since the run started" if edited else \
        "the parameters resolve differently now than when the run started (a new version of " \
        "lava_taichi?)"
    what = f": {'; '.join(changed)}" if changed else \
        " (its content differs; its parameters resolve the same)"
    raise RunDirectoryError(f"cannot resume {directory}: {where}{what}; restore it, or start "
                            "a new run with another --out")


def differences(recorded: dict, params: Params) -> list[str]:
    """``name: old -> new`` for each parameter that differs from params.json's."""
    now = json.loads(json.dumps(params.as_json()))
    found = []
    for name in sorted(set(recorded) | set(now)):
        old = recorded.get(name, {}).get("value", "(absent)")
        new = now.get(name, {}).get("value", "(absent)")
        if old != new:
            found.append(f"{name} {old!r} -> {new!r}")
    return found


def record_extension(record: dict, old: float, new: float, at: float) -> dict:
    """run.json with a resume's later end_time: in its overrides (which then decide the run's
    end_time), and in its history."""
    extended = list(record.get("end_time_extended", []))
    extended.append({"from": old, "to": new, "at_simulated_time": at, "when": time.time()})
    return {**record, "overrides": {**record.get("overrides", {}), EXTENDABLE: new},
            "end_time_extended": extended}
