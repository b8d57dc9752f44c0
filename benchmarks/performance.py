"""Where the time goes: per-phase timing, scaling with N, memory, compile time, pair throughput.

    python benchmarks/performance.py [--sizes 1e4 3e4 1e5 3e5 1e6]

* per-phase wall time and solver iterations on the dam break (steps from t = 1 s; d = 0.05 m,
  ``--particle-diameter`` for others, 0.025 m for the 5e4 particles of the reference table);
* time per step against particle count N (a cylinder of lava on a floor, particle diameter
  chosen for N, medians over steps after a warm-up) and the fitted exponent of t ~ N^k;
* bytes per particle by component; Taichi compile time with a cold and a warm offline cache;
* neighbour-pair evaluations per second per core (every neighbour pass of a step counted);
* Taichi's kernel profiler over the same steps: device time per step by kernel, and kernel
  launches per step;
* the thread pool's hand-over: a kernel of four trivial loops over 731 particles, parallel and
  serialized, and the dam break's step at several sizes with every loop serial and with every
  loop parallel (``threads.SERIAL_BELOW`` set either way; each run a process of its own, the
  two alternating, ``--repeats`` pairs).
``--sections`` picks some of: phases, compile, scaling, kernels, threads (default all). Writes
benchmarks/results/performance.json (merged into an earlier one when only some sections run or
another diameter; phases and kernels are kept per diameter) and performance.png.
"""

from __future__ import annotations

import argparse
import json
import os
import re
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
    """Neighbour passes of one step: density and factors (1), divergence iterations (2 each and
    the pass that finds it converged, when it iterates), density warm start (2), the density
    iterations before and after the viscosity (2 each and one such pass per solve), viscosity
    set-up (2) and iterations (1 each)."""
    divergence = 2 * record.divergence_iterations + 1 if record.divergence_iterations else 0
    density = 2 * (record.density_iterations + record.balance_iterations) + 2
    viscosity = 2 + record.viscosity_iterations if record.viscosity_iterations else 0
    return 1 + divergence + 2 + density + viscosity


def phases(particle_diameter: float, steps: int = 40) -> dict:
    script = lt.load_script(SCENE)
    parameters = lt.resolve(script.PARAMETERS, {"particle_diameter": particle_diameter})
    simulation = lt.Simulation(script.build(parameters))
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
                       for name in ("divergence", "viscosity", "balance", "density")},
        "passes_per_step": statistics.mean(passes(r) for r in records),
        "neighbour_pairs": pairs,
        "pair_evaluations_per_second_per_core": evaluations / wall / (os.cpu_count() or 1),
        "bytes_per_particle": per_particle_bytes(simulation),
    }


def cylinder_diameter(particles: float) -> float:
    """The particle diameter at which the dam break's column, a cylinder of aspect 1 with
    D = 1 m, holds about ``particles``: n d^3 = pi/4 D^3."""
    return (np.pi / 4 / particles) ** (1 / 3)


def scaling(sizes: list[float], steps: int = 6) -> list[dict]:
    """Time per step and per neighbour pass against N. Solver iterations grow with resolution
    (a Jacobi pressure solve needs more sweeps across more layers), so the cost of one pass over
    all particles and their neighbours is what must stay linear in N."""
    rows = []
    script = lt.load_script(SCENE)
    for n in sizes:
        d = cylinder_diameter(n)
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


KERNELS = """
import json, taichi as ti, lava_taichi as lt
from taichi.lang import impl, kernel_impl
script = lt.load_script({scene!r})
parameters = lt.resolve(script.PARAMETERS, {{'particle_diameter': {particle_diameter!r}}})
simulation = lt.Simulation(script.build(parameters))
simulation.run(1.0)
ti.sync()
ti.profiler.clear_kernel_profiler_info()
launches = [0]
launch = kernel_impl.Kernel.launch_kernel
def counted(kernel, *args):
    launches[0] += 1
    return launch(kernel, *args)
kernel_impl.Kernel.launch_kernel = counted
for _ in range({steps}):
    simulation.step()
program = impl.get_runtime().prog
program.sync_kernel_profiler()
program.update_kernel_profiler()
print(json.dumps([launches[0], [[r.name, r.kernel_time]
                                for r in program.get_kernel_profiler_records()]]))
"""

# what each kernel does, by the name of its Python function
KERNEL_ROLES = {
    "_chunk": "viscosity: CG iterations", "_setup": "viscosity: couplings, preconditioner",
    "_remember_start": "viscosity: first guess", "_finish": "viscosity: first guess",
    "_density_chunk": "density: iterations", "_warm_start": "density: warm start",
    "_divergence_chunk": "divergence: iterations",
    "_density_and_factor": "density and factors, listing the pairs", "_compute": "solid terms",
    "_search": "neighbours: search", "_count_and_sum": "neighbours: sort",
    "_scatter": "neighbours: sort", "_permute": "neighbours: reorder the state",
    "_identity": "neighbours: reorder the state",
}


def kernels(particle_diameter: float, steps: int = 30) -> dict:
    """Taichi's kernel profiler (a run of its own, the profiler on) over ``steps`` steps of the
    dam break from t = 1 s: device time per step by role, and kernel launches per step (counted
    at Taichi's Python launch call)."""
    env = dict(os.environ, TI_KERNEL_PROFILER="1")
    code = KERNELS.format(scene=str(SCENE), steps=steps, particle_diameter=particle_diameter)
    out = subprocess.run([sys.executable, "-c", code],
                         env=env, check=True, capture_output=True, text=True).stdout
    launches, records = json.loads(out.strip().splitlines()[-1])
    roles: dict[str, float] = {}
    for name, milliseconds in records:
        match = re.match(r"(.*)_c\d+_\d+_kernel_", name)
        function = match.group(1) if match else name
        role = KERNEL_ROLES.get(function, "other (advection, gravity, rheology, backup)")
        roles[role] = roles.get(role, 0.0) + milliseconds / steps
    return {"steps": steps, "ms_per_step": dict(sorted(roles.items(), key=lambda kv: -kv[1])),
            "launches_per_step": launches / steps}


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


SECTIONS = ("phases", "compile", "scaling", "kernels", "threads")


HANDOVER = """
import json, statistics, time, taichi as ti
ti.init(arch=ti.cpu, log_level=ti.WARN)
v = ti.Vector.field(3, float, 731)
def loops(serial):
    @ti.kernel
    def four():
        for _ in ti.static(range(4)):
            ti.loop_config(serialize=serial)
            for i in range(731):
                v[i] += ti.Vector([0.0, 0.0, -1e-3])
    four()
    times = []
    for _ in range(2000):
        started = time.perf_counter()
        four()
        times.append(time.perf_counter() - started)
    return statistics.median(times)
print(json.dumps({"parallel": loops(False), "serial": loops(True)}))
"""

THREADED_STEP = """
import json, statistics, lava_taichi as lt
from lava_taichi.solver import threads
threads.SERIAL_BELOW = {below}
script = lt.load_script({scene!r})
simulation = lt.Simulation(script.build(lt.resolve(script.PARAMETERS,
                                                   {{'particle_diameter': {d!r}}})))
simulation.run(0.5)
records = [simulation.step() for _ in range({steps})]
print(json.dumps([simulation.particle_count, statistics.median(r.wall_time for r in records)]))
"""


def thread_handover(diameters: list[float], repeats: int) -> dict:
    """The thread pool's cost per loop, and the dam break's step serial against parallel."""
    def last_json(code: str):
        with tempfile.TemporaryDirectory() as folder:  # Taichi reads a kernel's source file
            script = Path(folder) / "measure.py"
            script.write_text(code)
            out = subprocess.run([sys.executable, str(script)], check=True,
                                 capture_output=True, text=True).stdout
        return json.loads(out.strip().splitlines()[-1])

    loop = last_json(HANDOVER)
    rows = []
    for d in diameters:
        steps = 100 if d >= 0.05 else 20
        times = {"serial": [], "parallel": []}
        for _ in range(repeats):
            for mode, below in (("serial", 10**9), ("parallel", 0)):
                code = THREADED_STEP.format(below=below, scene=str(SCENE), d=d, steps=steps)
                particles, step = last_json(code)
                times[mode].append(step)
        rows.append({"particle_diameter": d, "particles": particles, "steps": steps,
                     **{f"{mode}_step": statistics.median(t) for mode, t in times.items()},
                     **{f"{mode}_steps": t for mode, t in times.items()}})
        print(f"d = {d:g} m ({particles} particles): serial {1e3 * rows[-1]['serial_step']:.2f} "
              f"ms, parallel {1e3 * rows[-1]['parallel_step']:.2f} ms a step", flush=True)
    return {"four_loops_over_731": loop, "repeats": repeats, "steps": rows}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", type=float, nargs="+", default=[1e4, 3e4, 1e5, 3e5, 1e6])
    parser.add_argument("--sections", nargs="+", choices=SECTIONS, default=list(SECTIONS))
    parser.add_argument("--particle-diameter", type=float, default=0.05,
                        help="the dam break's particle diameter (m) for phases and kernels")
    parser.add_argument("--thread-diameters", type=float, nargs="+",
                        default=[0.1, 0.07, 0.05, 0.04, 0.025],
                        help="the dam break's particle diameters (m) for threads")
    parser.add_argument("--repeats", type=int, default=3, help="pairs of runs for threads")
    args = parser.parse_args()
    d = args.particle_diameter
    out = ROOT / "benchmarks" / "results"
    out.mkdir(parents=True, exist_ok=True)
    path = out / "performance.json"
    result = json.loads(path.read_text()) if path.is_file() else {}
    if "phases" in args.sections:
        p = result.setdefault("phases", {})[f"{d:g}"] = phases(d)
        print(f"\nper phase, dam break d = {d:g} m ({p['particles']} particles, "
              f"{1e3 * p['wall_per_step']:.1f} ms per step):")
        print("| phase | ms per step | share |\n|---|---|---|")
        total = sum(p["phases"].values())
        for name, value in sorted(p["phases"].items(), key=lambda kv: -kv[1]):
            print(f"| {name} | {1e3 * value:.2f} | {100 * value / total:.0f} % |")
        its = p["iterations"]
        print(f"\nmean iterations: divergence {its['divergence']:.2f}, viscosity "
              f"{its['viscosity']:.2f}, balancing {its['balance']:.2f}, density "
              f"{its['density']:.2f}; {p['passes_per_step']:.1f} neighbour passes per step, "
              f"{p['pair_evaluations_per_second_per_core'] / 1e6:.0f} M pair evaluations per "
              f"second per core; {sum(p['bytes_per_particle'].values())} bytes per particle "
              f"{p['bytes_per_particle']}")
    if "compile" in args.sections:
        result["compile"] = c = compile_times()
        print(f"compile and first step: cold cache {c['cold_cache']:.1f} s, warm "
              f"{c['warm_cache']:.1f} s")
    if "kernels" in args.sections:
        k = result.setdefault("kernels", {})[f"{d:g}"] = kernels(d)
        total = sum(k["ms_per_step"].values())
        print(f"\nkernel time per step, d = {d:g} m ({k['launches_per_step']:.0f} launches "
              "per step):\n| kernels | ms per step | share |\n|---|---|---|")
        for role, value in k["ms_per_step"].items():
            print(f"| {role} | {value:.2f} | {100 * value / total:.0f} % |")
    if "scaling" in args.sections:
        rows = scaling(args.sizes)
        n = np.array([r["particles"] for r in rows])
        exponent = float(np.polyfit(np.log(n), np.log([r["time_per_pass"] for r in rows]), 1)[0])
        step_exponent = float(np.polyfit(np.log(n), np.log([r["time_per_step"] for r in rows]),
                                         1)[0])
        result.update(scaling=rows, scaling_exponent=exponent, step_exponent=step_exponent)
        plot(rows, out / "performance.png", exponent, step_exponent)
        print(f"exponent per pass {exponent:.3f}, per step {step_exponent:.3f}")
        print("| N | ms per step | passes per step | ms per pass | bytes per particle |")
        print("|---|---|---|---|---|")
        for r in rows:
            print(f"| {r['particles']} | {1e3 * r['time_per_step']:.1f} | "
                  f"{r['passes_per_step']:.0f} | {1e3 * r['time_per_pass']:.2f} | "
                  f"{r['bytes_per_particle']} |")
    if "threads" in args.sections:
        result["threads"] = t = thread_handover(args.thread_diameters, args.repeats)
        loop = t["four_loops_over_731"]
        print(f"four loops over 731 particles: {1e6 * loop['parallel']:.0f} us parallel, "
              f"{1e6 * loop['serial']:.0f} us serial")
        print("| d (m) | particles | ms per step, serial | parallel |\n|---|---|---|---|")
        for r in t["steps"]:
            print(f"| {r['particle_diameter']:g} | {r['particles']} | "
                  f"{1e3 * r['serial_step']:.2f} | {1e3 * r['parallel_step']:.2f} |")
    path.write_text(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
