"""Dam break (the paper's section 3) at several particle sizes: cost against accuracy, and
SPLisHSPlasH.

    python benchmarks/dam_break.py [--diameters 0.1 0.05 0.025] [--repeats 3] [--reference [CAP ...]]
                                   [--set NAME=VALUE] [--ours-set NAME=VALUE] [--output STEM]

For each particle diameter d it runs lava_taichi (and, with --reference, SPLisHSPlasH 2.19 in a
subprocess, alternating the two codes) to t = 2.915 s and records particle count, steps, wall
time of the stepping (first step excluded: it holds Taichi's compilation, reported apart),
time per step, time per simulated second, mean solver iterations, and the front and profile
errors against Huppert (1982). Wall times are medians over the repeats (errors are the first
repeat's). Writes benchmarks/results/STEM.json and STEM.png (STEM = dam_break) and prints the
table of docs/validation/dam-break.md.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

import lava_taichi as lt
from lava_taichi.analysis import huppert
from lava_taichi.setup import sampling
from lava_taichi.viz.figures import pyplot, save
from own_process import run_one

ROOT = Path(__file__).resolve().parents[1]


RESULTS = ROOT / "benchmarks" / "results"
SCENE = ROOT / "scenes" / "dam_break.py"
REFERENCE = ROOT / "benchmarks" / "splishsplash_reference.py"
PRELOAD = "/lib/x86_64-linux-gnu/libGLdispatch.so.0"


def run_lava_taichi(d: float, overrides: dict, label: str = "lava_taichi") -> dict:
    """One run in a fresh process, as the reference runs: Taichi never frees the fields of a
    finished simulation, and the later runs of one process ran up to 20 % slower."""
    return run_one(__file__, {"particle_diameter": d, "overrides": overrides, "label": label})


def one_run(d: float, overrides: dict, label: str) -> dict:
    script = lt.load_script(SCENE)
    params = lt.resolve(script.PARAMETERS, {"particle_diameter": d, **overrides})
    simulation = lt.Simulation(script.build(params))
    simulation.run(params.end_time)
    records = simulation.records
    stepping = sum(r.wall_time for r in records[1:])
    positions = simulation.positions()
    profile = huppert.measure(positions, simulation.time, d, params.density,
                              params.viscosity, params.gravity, params.annulus_width)
    radial = np.sort(np.hypot(positions[:, 0], positions[:, 1]))[::-1]
    return {
        "code": label, "particle_diameter": d, "particles": simulation.particle_count,
        "steps": simulation.steps, "time": simulation.time,
        "wall_time": stepping, "first_step": records[0].wall_time,
        "time_per_step": stepping / (len(records) - 1),
        "time_per_simulated_second": stepping / (simulation.time - records[0].time),
        "iterations": {name: float(np.mean([getattr(r, f"{name}_iterations") for r in records]))
                       for name in ("divergence", "viscosity", "balance", "density")},
        "front_error": profile.front_error, "profile_error": profile.profile_error,
        # the rim against the bulk: the 10th and 100th outermost particles (the innermost where
        # there are fewer) and the 99th percentile (the 7th outermost at d = 0.1 m, the 62nd at
        # 0.05 m, the 498th at 0.025 m)
        "rank_10_error": radial[min(9, len(radial) - 1)] / profile.front_analytic - 1,
        "rank_100_error": radial[min(99, len(radial) - 1)] / profile.front_analytic - 1,
        "percentile_99_error": np.percentile(radial, 99) / profile.front_analytic - 1,
        "settings": {k: params[k] for k in ("max_time_step", "cfl_number", "density_tolerance",
                                             "divergence_tolerance", "viscosity_tolerance",
                                             "boundary_viscosity", "particle_lattice")},
    }


def run_splishsplash(positions: np.ndarray, params, *options: str) -> tuple[dict, np.ndarray]:
    """SPLisHSPlasH (benchmarks/splishsplash_reference.py) from this lattice with the run's
    particle size, material, tolerances, step cap and end time, and the runner's ``options``;
    its result.json and final positions."""
    with tempfile.TemporaryDirectory() as work:
        lattice = Path(work) / "fluid.npy"
        np.save(lattice, positions)
        command = [sys.executable, str(REFERENCE), work, "--positions", str(lattice),
                   "--particle-diameter", str(params.particle_diameter),
                   "--viscosity", str(params.viscosity), "--density", str(params.density),
                   "--boundary-viscosity", str(params.boundary_viscosity),
                   "--density-tolerance", str(params.density_tolerance),
                   "--divergence-tolerance", str(params.divergence_tolerance),
                   "--viscosity-tolerance", str(params.viscosity_tolerance),
                   "--max-time-step", str(params.max_time_step),
                   "--end-time", str(params.end_time), *options]
        env = dict(os.environ, LD_PRELOAD=PRELOAD, OMP_NUM_THREADS=str(os.cpu_count()))
        subprocess.run(command, check=True, env=env, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
        return (json.loads((Path(work) / "result.json").read_text()),
                np.load(Path(work) / "positions.npy"))


def run_reference(d: float, overrides: dict, max_time_step: float) -> dict:
    """SPLisHSPlasH on its usual cubic lattice of the same particle size and tolerances."""
    params = lt.resolve(lt.load_script(SCENE).PARAMETERS, {"particle_diameter": d, **overrides,
                                                          "max_time_step": max_time_step})
    result, positions = run_splishsplash(
        sampling.cylinder(0.5 * params.column_diameter, params.column_height, d, "cubic"), params)
    profile = huppert.measure(positions, result["time"], d, params.density, params.viscosity,
                              params.gravity, params.annulus_width)
    return {
        "code": f"SPLisHSPlasH 2.19, dt <= {max_time_step:g} s", "particle_diameter": d,
        "particles": result["particles"],
        "steps": result["steps"], "wall_time": result["wall_time"],
        "time_per_step": result["wall_time"] / (result["steps"] - 1),
        "time_per_simulated_second": result["wall_time"] / result["time"],
        "front_error": profile.front_error, "profile_error": profile.profile_error,
    }


def median_run(runs: list[dict]) -> dict:
    """The first run's numbers with wall times replaced by the medians over all repeats."""
    merged = dict(runs[0])
    for key in ("wall_time", "time_per_step", "time_per_simulated_second", "first_step"):
        if key in merged:
            merged[key] = statistics.median(r[key] for r in runs)
    merged["repeats"] = len(runs)
    merged["wall_time_spread"] = [min(r["wall_time"] for r in runs),
                                  max(r["wall_time"] for r in runs)]
    return merged


def table(rows: list[dict]) -> str:
    lines = ["| code | d (m) | particles | steps | wall time (s) | ms/step | s per simulated s "
             "| iterations div/visc/bal/dens | front error | profile error |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        its = r.get("iterations")
        its = "/".join(f"{its[k]:.1f}" if k in its else "–"
                       for k in ("divergence", "viscosity", "balance", "density")) if its else "–"
        lines.append(
            f"| {r['code']} | {r['particle_diameter']:g} | {r['particles']} | {r['steps']} | "
            f"{r['wall_time']:.2f} | {1e3 * r['time_per_step']:.1f} | "
            f"{r['time_per_simulated_second']:.2f} | {its} | {100 * r['front_error']:+.1f} % | "
            f"{100 * r['profile_error']:.1f} % |")
    return "\n".join(lines)


def plot(rows: list[dict], path: Path) -> None:
    plt = pyplot()

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharex=True)
    for code in sorted({r["code"] for r in rows}, key=lambda c: not c.startswith("lava_taichi")):
        marker = "o" if code.startswith("lava_taichi") else "s"
        mine = [r for r in rows if r["code"] == code and abs(r["front_error"]) < 1.0]
        failed = [r for r in rows if r["code"] == code and abs(r["front_error"]) >= 1.0]
        t = [r["wall_time"] for r in mine]
        for ax, key in zip(axes, ("front_error", "profile_error")):
            values = [100 * abs(r[key]) for r in mine]
            line, = ax.plot(t, values, marker=marker, label=code)
            for r, x, y in zip(mine, t, values):
                ax.annotate(f"d={r['particle_diameter']:g}", (x, y), fontsize=7,
                            textcoords="offset points", xytext=(4, 4))
            for r in failed:  # runs that blew up
                ax.plot(r["wall_time"], 100, "x", color=line.get_color(), ms=9)
                ax.annotate(f"d={r['particle_diameter']:g} unstable", (r["wall_time"], 100),
                            fontsize=7, textcoords="offset points", xytext=(4, -10))
    for ax, title in zip(axes, ("|front error| (%)", "profile error (%)")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time of the run (s)")
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.suptitle("Dam break at t = 2.915 s: error against run time (2 CPU cores)")
    save(fig, path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--diameters", type=float, nargs="+", default=[0.1, 0.05, 0.025])
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--reference", type=float, nargs="*", metavar="MAX_TIME_STEP",
                        help="also run SPLisHSPlasH (pip install pysplishsplash==2.19.0) with "
                             "these time-step caps (default: 0.005 s, as it was measured at first, and ours)")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="override a lava_taichi parameter for every run")
    parser.add_argument("--ours-set", action="append", default=[], metavar="NAME=VALUE",
                        help="override a parameter for lava_taichi only (on top of --set), to "
                             "compare at equal error rather than at equal settings")
    parser.add_argument("--output", default="dam_break", help="result file stem")
    parser.add_argument("--update", action="store_true", help="keep the stored JSON's rows "
                        "of the codes and diameters not run now, replace those run now")
    parser.add_argument("--replot", action="store_true", help="redraw the PNG and the table "
                        "from the stored JSON without running")
    parser.add_argument("--one", help=argparse.SUPPRESS)  # one run of ours, in this process
    args = parser.parse_args()
    if args.one:
        case = json.loads(args.one)
        print(json.dumps(one_run(case["particle_diameter"], case["overrides"], case["label"])))
        return
    if args.replot:
        rows = json.loads((RESULTS / f"{args.output}.json").read_text())
        plot(rows, RESULTS / f"{args.output}.png")
        print(table(rows))
        return
    overrides = lt.parameters.parse_assignments(args.set)
    ours_only = lt.parameters.parse_assignments(args.ours_set)
    label = ", ".join(["lava_taichi", *args.ours_set])
    ours = lt.resolve(lt.load_script(SCENE).PARAMETERS, overrides).max_time_step
    references = [] if args.reference is None else (args.reference or sorted({0.005, ours}))
    runs: dict[tuple, list] = {}
    for _ in range(args.repeats):
        for d in args.diameters:
            runs.setdefault(("lava_taichi", d), []).append(
                run_lava_taichi(d, {**overrides, **ours_only}, label))
            for cap in references:
                runs.setdefault(("reference", cap, d), []).append(run_reference(d, overrides, cap))
    rows = [median_run(v) for v in runs.values()]
    stored = RESULTS / f"{args.output}.json"
    if args.update and stored.exists():
        now = {(r["code"], r["particle_diameter"]) for r in rows}
        rows += [r for r in json.loads(stored.read_text())
                 if (r["code"], r["particle_diameter"]) not in now]
    rows.sort(key=lambda r: (-r["particle_diameter"], not r["code"].startswith("lava_taichi"),
                             r["code"]))
    RESULTS.mkdir(parents=True, exist_ok=True)
    stored.write_text(json.dumps(rows, indent=2))
    plot(rows, RESULTS / f"{args.output}.png")
    print(table(rows))


if __name__ == "__main__":
    main()
