"""Whole-process wall time of the dam break, lava_taichi against SPLisHSPlasH, and where ours goes.

    python benchmarks/startup.py [--diameters 0.05 0.025] [--repeats 3] [--no-reference]
                                 [--environment NAME=PYTHON ...]

Each repeat runs, one after the other, ``lava-taichi run scenes/dam_break.py`` exactly as a user
does (its report included: the front against Huppert and the two PNGs) and SPLisHSPlasH 2.19's
runner (benchmarks/splishsplash_reference.py, its import and volume maps included), each in a
fresh process, timed from launch to exit. Ours is split by its ``run.json`` timing into: before
the runner (interpreter, imports, the scene), the set-up (Taichi's start, fields, the initial
settling and the kernels it compiles), the first step (the step's kernels, loaded from Taichi's
offline cache), the other steps, writing snapshots and checkpoints, and after the run (the
scene's report, exit). One more run of ours first, with an empty Taichi cache, gives the cold
start. Medians over the repeats; writes benchmarks/results/startup.json and startup.png.

``--environment NAME=PYTHON`` (repeatable) times ours with that interpreter, each environment in
turn within every repeat (the order reversed every other repeat), so that their ratios are side
by side. Each runs ``PYTHON -m lava_taichi.cli`` in the checkout, so all run this source with
their own libraries. The README's first command makes one: ``python -m venv V && V/bin/pip
install .`` (no Dask, which only ``[sweep]`` brings); the default is this interpreter, ``this``.
The cold-cache run uses the first environment.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from dam_break import RESULTS, SCENE, run_reference

from lava_taichi.viz.figures import pyplot, save

PARTS = ("before the runner", "set-up", "first step", "other steps", "writing", "after the run")


def run_ours(d: float, env: dict | None = None, python: str = sys.executable) -> dict:
    with tempfile.TemporaryDirectory() as out:
        launched = time.time()
        clock = time.perf_counter()
        subprocess.run([python, "-m", "lava_taichi.cli", "run", str(SCENE), "--quiet",
                        "--out", out, "--set", f"particle_diameter={d}"],
                       check=True, env=env, stdout=subprocess.DEVNULL, cwd=SCENE.parents[1])
        whole = time.perf_counter() - clock
        ended = launched + whole
        timing = json.loads((Path(out) / "run.json").read_text())["timing"]
    parts = dict(zip(PARTS, (
        timing["started"] - launched, timing["set_up"], timing["first_step"],
        timing["stepping"] - timing["first_step"], timing["writing"] + timing["renders"],
        ended - timing["finished"])))
    return {"whole": whole, "parts": parts,
            "time_to_first_step": parts["before the runner"] + parts["set-up"]}


def run_theirs(d: float) -> dict:
    clock = time.perf_counter()
    result = run_reference(d, {}, 0.005)
    return {"whole": time.perf_counter() - clock, "stepping": result["wall_time"]}


def has_dask(python: str) -> bool:
    """Whether xarray will import Dask in that environment (it does whenever Dask is installed:
    at the first Dataset and the first to_netcdf)."""
    probe = "import importlib.util, sys; sys.exit(importlib.util.find_spec('dask') is None)"
    return subprocess.run([python, "-c", probe]).returncode == 0


def median_parts(runs: list[dict]) -> dict:
    return {name: statistics.median(r["parts"][name] for r in runs) for name in PARTS}


def plot(rows: list[dict], path: Path) -> None:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 1.2 + 0.9 * len(rows)))
    labels = []
    for k, row in enumerate(rows):
        labels.append(f"d = {row['particle_diameter']:g} m, {row['environment']}")
        left = 0.0
        for name, colour in zip(PARTS, plt.cm.tab10.colors):
            width = row["ours"]["parts"][name]
            ax.barh(2 * k, width, left=left, color=colour, label=name if k == 0 else None)
            left += width
        if row.get("reference"):
            ax.barh(2 * k + 0.8, row["reference"]["whole"], color="0.6",
                    label="SPLisHSPlasH, whole process" if k == 0 else None)
    ax.set_yticks([2 * k + 0.4 for k in range(len(rows))], labels)
    ax.set_xlabel("wall time of the whole process (s), medians")
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title("Dam break to t = 2.915 s, 2 CPU cores")
    save(fig, path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--diameters", type=float, nargs="+", default=[0.05, 0.025])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--no-reference", action="store_true", help="time lava_taichi only")
    parser.add_argument("--output", default="startup", help="result file stem")
    parser.add_argument("--environment", action="append", default=[], metavar="NAME=PYTHON",
                        help="time ours with this interpreter (repeatable); default: this one")
    args = parser.parse_args()
    if any("=" not in e for e in args.environment):
        parser.error("--environment takes NAME=PYTHON, e.g. readme=/tmp/venv/bin/python")
    environments = dict(e.split("=", 1) for e in args.environment) or {"this": sys.executable}
    first = next(iter(environments))
    with tempfile.TemporaryDirectory() as cache:
        cold = run_ours(args.diameters[0], dict(os.environ, TI_OFFLINE_CACHE_FILE_PATH=cache),
                        environments[first])
    cold["environment"] = first
    dask = {name: has_dask(python) for name, python in environments.items()}
    rows = []
    for d in args.diameters:
        ours = {name: [] for name in environments}
        theirs = []
        for repeat in range(args.repeats):
            order = list(environments.items())
            for name, python in order[::-1] if repeat % 2 else order:
                ours[name].append(run_ours(d, python=python))
            if not args.no_reference:
                theirs.append(run_theirs(d))
            print(f"d = {d:g}: " + ", ".join(f"ours ({name}) {runs[-1]['whole']:.2f} s"
                                             for name, runs in ours.items())
                  + (f", SPLisHSPlasH {theirs[-1]['whole']:.2f} s" if theirs else ""), flush=True)
        reference = {"whole": statistics.median(r["whole"] for r in theirs),
                     "whole_each": [r["whole"] for r in theirs],
                     "stepping": statistics.median(r["stepping"] for r in theirs)} if theirs else None
        for name, runs in ours.items():
            row = {"particle_diameter": d, "repeats": args.repeats, "environment": name,
                   "python": environments[name], "dask": dask[name],
                   "ours": {"whole": statistics.median(r["whole"] for r in runs),
                            "whole_each": [r["whole"] for r in runs], "parts": median_parts(runs),
                            "time_to_first_step": statistics.median(r["time_to_first_step"]
                                                                    for r in runs)}}
            if reference:
                row["reference"] = reference
                row["ratio"] = row["ours"]["whole"] / reference["whole"]
                row["ratio_each"] = [a["whole"] / b["whole"] for a, b in zip(runs, theirs)]
            rows.append(row)
    result = {"cold_cache": cold, "rows": rows}
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / f"{args.output}.json").write_text(json.dumps(result, indent=2))
    plot(rows, RESULTS / f"{args.output}.png")
    print("| d (m) | environment | " + " | ".join(PARTS) + " | whole process | SPLisHSPlasH | ratio |")
    print("|---" * (len(PARTS) + 5) + "|")
    for row in rows:
        ref = row.get("reference")
        print(f"| {row['particle_diameter']:g} | {row['environment']}"
              f"{' (Dask installed)' if row['dask'] else ''} | "
              + " | ".join(f"{row['ours']['parts'][name]:.2f}" for name in PARTS)
              + f" | {row['ours']['whole']:.2f} | "
              + (f"{ref['whole']:.2f} | {row['ratio']:.2f} |" if ref else "– | – |"))
    print(f"cold Taichi cache, d = {args.diameters[0]:g}: whole {cold['whole']:.2f} s, to the "
          f"first step {cold['time_to_first_step']:.2f} s, first step "
          f"{cold['parts']['first step']:.2f} s")


if __name__ == "__main__":
    main()
