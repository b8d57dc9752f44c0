"""Where the time goes: per-phase timing, scaling with N, memory, compile time, pair throughput.

    python benchmarks/performance.py [--sizes 1e4 3e4 1e5 3e5 1e6]

* per-phase wall time and solver iterations on the dam break at d = 0.05 m (steps from t = 1 s);
* time per step against particle count N (a cylinder of lava on a floor, particle diameter
  chosen for N, medians over steps after a warm-up) and the fitted exponent of t ~ N^k;
* bytes per particle by component; Taichi compile time with a cold and a warm offline cache;
* neighbour-pair evaluations per second per core (every neighbour pass of a step counted).
Writes benchmarks/results/performance.json and performance.png.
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

import numpy as np

import lava_taichi as lt
from lava_taichi.solver.profiling import per_particle_bytes
from lava_taichi.viz.figures import pyplot, save

ROOT = Path(__file__).resolve().parents[1]


SCENE = ROOT / "scenes" / "dam_break.py"


def passes(record) -> int:
    """Neighbour passes of one step: density, divergence (2 per iteration), density warm start
    (2) and iterations (2 each), viscosity set-up (2) and iterations (1 each)."""
    return 1 + 2 * record.divergence_iterations + 2 + 2 * record.density_iterations + \
        (2 + record.viscosity_iterations if record.viscosity_iterations else 0)


def phases(steps: int = 40) -> dict:
    script = lt.load_script(SCENE)
    simulation = lt.Simulation(script.build(lt.resolve(script.PARAMETERS, {})))
    simulation.run(1.0)
    simulation.timer.enabled = True
    first = len(simulation.records)
    started = time.perf_counter()
    for _ in range(steps):
        simulation.step()
    wall = time.perf_counter() - started
    records = simulation.records[first:]
    pairs = int(simulation.grid.count.to_numpy()[: simulation.state.n].sum())
    evaluations = sum(passes(r) for r in records) * pairs
    return {
        "particles": simulation.particle_count, "steps": steps, "wall_per_step": wall / steps,
        "phases": {k: v / steps for k, v in simulation.timer.totals.items()},
        "iterations": {name: statistics.mean(getattr(r, f"{name}_iterations") for r in records)
                       for name in ("divergence", "viscosity", "density")},
        "neighbour_pairs": pairs,
        "pair_evaluations_per_second_per_core": evaluations / wall / (os.cpu_count() or 1),
        "bytes_per_particle": per_particle_bytes(simulation),
    }


def scaling(sizes: list[float], steps: int = 6) -> list[dict]:
    """Time per step and per neighbour pass against N. Solver iterations grow with resolution
    (a Jacobi pressure solve needs more sweeps across more layers), so the cost of one pass over
    all particles and their neighbours is what must stay linear in N."""
    rows = []
    script = lt.load_script(SCENE)
    for n in sizes:
        # a cylinder of aspect 1 holding ~n particles: n d^3 = pi/4 D^3 with D = 1 m
        d = (np.pi / 4 / n) ** (1 / 3)
        params = lt.resolve(script.PARAMETERS, {"particle_diameter": d})
        simulation = lt.Simulation(script.build(params))
        simulation.step()  # compile
        simulation.step()
        records = [simulation.step() for _ in range(steps)]
        rows.append({"particles": simulation.particle_count, "particle_diameter": d,
                     "time_per_step": statistics.median(r.wall_time for r in records),
                     "time_per_pass": statistics.median(r.wall_time / passes(r) for r in records),
                     "passes_per_step": statistics.mean(passes(r) for r in records),
                     "bytes_per_particle": sum(per_particle_bytes(simulation).values())})
        print(f"N = {simulation.particle_count}: {1e3 * rows[-1]['time_per_step']:.1f} ms/step, "
              f"{1e3 * rows[-1]['time_per_pass']:.2f} ms/pass", flush=True)
    return rows


COMPILE = """
import time, lava_taichi as lt
script = lt.load_script({scene!r})
started = time.perf_counter()
simulation = lt.Simulation(script.build(lt.resolve(script.PARAMETERS, {{'particle_diameter': 0.1}})))
simulation.step()
print(time.perf_counter() - started)
"""


def compile_times() -> dict:
    """First-step time (allocation, compilation, one step) with a fresh and a warm cache."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, TI_OFFLINE_CACHE_FILE_PATH=cache)
        code = COMPILE.format(scene=str(SCENE))
        times = [float(subprocess.run([sys.executable, "-c", code], env=env, check=True,
                                      capture_output=True, text=True).stdout.split()[-1])
                 for _ in range(2)]
    return {"cold_cache": times[0], "warm_cache": times[1]}


def plot(rows: list[dict], path: Path, exponent: float, step_exponent: float) -> None:
    plt = pyplot()

    n = np.array([r["particles"] for r in rows])
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for key, label, k in (("time_per_step", "per step", step_exponent),
                          ("time_per_pass", "per neighbour pass", exponent)):
        t = 1e3 * np.array([r[key] for r in rows])
        ax.loglog(n, t, "o-", label=f"{label}: ~ N^{k:.2f}")
        ax.loglog(n, t[0] * n / n[0], "k:", lw=0.8)
    ax.set_xlabel("particles N")
    ax.set_ylabel("wall time (ms)")
    ax.set_title("Dam break column, 2 CPU cores (dotted: linear in N)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    save(fig, path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", type=float, nargs="+", default=[1e4, 3e4, 1e5, 3e5, 1e6])
    args = parser.parse_args()
    result = {"phases": phases(), "compile": compile_times()}
    rows = scaling(args.sizes)
    n = np.array([r["particles"] for r in rows])
    exponent = float(np.polyfit(np.log(n), np.log([r["time_per_pass"] for r in rows]), 1)[0])
    step_exponent = float(np.polyfit(np.log(n), np.log([r["time_per_step"] for r in rows]), 1)[0])
    result.update(scaling=rows, scaling_exponent=exponent, step_exponent=step_exponent)
    out = ROOT / "benchmarks" / "results"
    out.mkdir(parents=True, exist_ok=True)
    (out / "performance.json").write_text(json.dumps(result, indent=2))
    plot(rows, out / "performance.png", exponent, step_exponent)
    p = result["phases"]
    print(f"\nper phase, dam break d = 0.05 m ({p['particles']} particles, "
          f"{1e3 * p['wall_per_step']:.1f} ms per step):")
    print("| phase | ms per step | share |\n|---|---|---|")
    total = sum(p["phases"].values())
    for name, value in sorted(p["phases"].items(), key=lambda kv: -kv[1]):
        print(f"| {name} | {1e3 * value:.2f} | {100 * value / total:.0f} % |")
    its = p["iterations"]
    print(f"\nmean iterations: divergence {its['divergence']:.2f}, viscosity "
          f"{its['viscosity']:.2f}, density {its['density']:.2f}; "
          f"{p['pair_evaluations_per_second_per_core'] / 1e6:.0f} M pair evaluations per second "
          f"per core; {sum(p['bytes_per_particle'].values())} bytes per particle "
          f"{p['bytes_per_particle']}")
    print(f"compile and first step: cold cache {result['compile']['cold_cache']:.1f} s, warm "
          f"{result['compile']['warm_cache']:.1f} s; exponent per pass {exponent:.3f}, per step "
          f"{step_exponent:.3f}")
    print("| N | ms per step | passes per step | ms per pass | bytes per particle |")
    print("|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['particles']} | {1e3 * r['time_per_step']:.1f} | {r['passes_per_step']:.0f} | "
              f"{1e3 * r['time_per_pass']:.2f} | {r['bytes_per_particle']} |")


if __name__ == "__main__":
    main()
