"""The Taichi GPU backend against the CPU: the same dam break, the scaling table, a paper-size
step rate. One short script for a machine with a GPU (under 10 minutes on one H100).

    python benchmarks/gpu.py [--arch cuda] [--sizes 1e4 3e4 1e5 3e5 1e6] [--quick]

1. the d = 0.05 m dam break to t = 2.915 s on the CPU and on ``--arch``, each in its own
   process (Taichi keeps one runtime per process): front and profile errors against Huppert
   (1982) and their differences, to compare with the CPU's repeat noise (~1 % in the front);
2. ms per step against N (a lava cylinder on a floor: medians over steps after a warm-up);
3. model 1 at the paper's d = 0.5 m with ~1e6 particles: a slab of lava laid on the synthetic
   flank around the vent, stepped at the paper's dt <= 0.01 s; its step rate against the paper's
   (10 h for 2000 s on 18 Xeon cores, i.e. 0.18 s per step at ~5e5 particles on average).
Writes benchmarks/results/gpu_<arch>.json. ``--quick`` shrinks everything to check the script on
a CPU (``--arch cpu --quick`` runs in a minute or two on two cores).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
PAPER_SECONDS_PER_STEP = 10 * 3600 / (2000 / 0.01)  # model 1, 18 cores (its section 4.1)

DAM_BREAK = """
import json, sys
import lava_taichi as lt
from lava_taichi.analysis import huppert
script = lt.load_script({scene!r})
params = lt.resolve(script.PARAMETERS, {overrides!r})
simulation = lt.Simulation(script.build(params))
simulation.run(params.end_time)
profile = huppert.measure(simulation.positions(), simulation.time, params.particle_diameter,
                          params.density, params.viscosity, params.gravity, params.annulus_width)
print(json.dumps({{"arch": params.arch, "particles": simulation.particle_count,
                   "steps": simulation.steps, "front_error": profile.front_error,
                   "profile_error": profile.profile_error,
                   "wall_time": sum(r.wall_time for r in simulation.records[1:])}}))
"""

SCALING = """
import json, statistics
import numpy as np
import lava_taichi as lt
script = lt.load_script({scene!r})
rows = []
for n in {sizes!r}:
    d = (np.pi / 4 / n) ** (1 / 3)  # a cylinder of 1 m x 1 m holding ~n particles
    simulation = lt.Simulation(script.build(lt.resolve(script.PARAMETERS, {{
        "particle_diameter": d, "arch": {arch!r}}})))
    for _ in range(2):  # compilation and a first step
        simulation.step()
    records = [simulation.step() for _ in range({steps})]
    rows.append({{"particles": simulation.particle_count,
                  "ms_per_step": 1e3 * statistics.median(r.wall_time for r in records)}})
print(json.dumps(rows))
"""

PAPER_SIZE = """
import json, statistics
import numpy as np
import lava_taichi as lt
from lava_taichi.setup import sampling
from lava_taichi.setup.scene import Scene
script = lt.load_script({scene!r})
params = lt.resolve(script.PARAMETERS, {{"arch": {arch!r}, "end_time": 1.0}})
flank = script.build(params)
terrain, d = flank.terrain, params.particle_diameter
half = 0.5 * ({particles} * d**3 / {thickness}) ** 0.5  # a square slab of lava {thickness} m thick
box = sampling.box((params.vent_x - half, params.vent_y - half, 0.0),
                   (params.vent_x + half, params.vent_y + half, {thickness}), d)
ground = terrain.height(box[:, 0], box[:, 1])
box[:, 2] += ground + 0.5 * sampling.layer_spacing(d) - box[:, 2].min()
simulation = lt.Simulation(Scene("model1 slab", params, box, terrain=terrain,
                                 domain=flank.domain))
for _ in range(2):
    simulation.step()
records = [simulation.step() for _ in range({steps})]
print(json.dumps({{"particles": simulation.particle_count,
                   "ms_per_step": 1e3 * statistics.median(r.wall_time for r in records),
                   "dt": statistics.median(r.dt for r in records)}}))
"""


def in_process(code: str) -> object:
    """Run ``code`` in a fresh Python (its own Taichi runtime); return what it printed (JSON)."""
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True, cwd=ROOT / "benchmarks")
    return json.loads(result.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--arch", default="cuda", choices=["cuda", "vulkan", "gpu", "cpu"])
    parser.add_argument("--sizes", type=float, nargs="+", default=[1e4, 3e4, 1e5, 3e5, 1e6])
    parser.add_argument("--quick", action="store_true", help="small sizes, to check the script")
    args = parser.parse_args()
    dam_break = str(ROOT / "scenes" / "dam_break.py")
    model1 = str(ROOT / "scenes" / "model1_constant_viscosity.py")
    sizes = [int(n) for n in ([3e3, 1e4] if args.quick else args.sizes)]
    overrides = {"particle_diameter": 0.1} if args.quick else {}
    started = time.perf_counter()
    result = {"arch": args.arch, "quick": args.quick}
    runs = {arch: in_process(DAM_BREAK.format(scene=dam_break, overrides={**overrides,
                                                                          "arch": arch}))
            for arch in ("cpu", args.arch)}
    result["dam_break"] = {**runs, "front_difference": runs[args.arch]["front_error"]
                           - runs["cpu"]["front_error"],
                           "profile_difference": runs[args.arch]["profile_error"]
                           - runs["cpu"]["profile_error"]}
    print(f"dam break: front {100 * runs['cpu']['front_error']:+.2f} % (cpu) vs "
          f"{100 * runs[args.arch]['front_error']:+.2f} % ({args.arch}); profile "
          f"{100 * runs['cpu']['profile_error']:.2f} % vs {100 * runs[args.arch]['profile_error']:.2f} %",
          flush=True)
    result["scaling"] = in_process(SCALING.format(scene=dam_break, sizes=sizes, arch=args.arch,
                                                  steps=4 if args.quick else 10))
    for row in result["scaling"]:
        print(f"N = {row['particles']}: {row['ms_per_step']:.1f} ms per step", flush=True)
    particles, thickness = (2e4, 1.0) if args.quick else (1e6, 4.0)
    paper = in_process(PAPER_SIZE.format(scene=model1, arch=args.arch, particles=particles,
                                         thickness=thickness, steps=3 if args.quick else 10))
    paper["paper_ms_per_step"] = 1e3 * PAPER_SECONDS_PER_STEP
    result["paper_size"] = paper
    print(f"model 1 slab, {paper['particles']} particles at d = 0.5 m: {paper['ms_per_step']:.0f} "
          f"ms per step (the paper: {paper['paper_ms_per_step']:.0f} ms at ~5e5 particles on 18 "
          "cores)", flush=True)
    result["wall_time"] = time.perf_counter() - started
    RESULTS.mkdir(parents=True, exist_ok=True)
    name = f"gpu_{args.arch}{'_quick' if args.quick else ''}.json"
    (RESULTS / name).write_text(json.dumps(result, indent=2))
    print(f"{result['wall_time']:.0f} s; {RESULTS / name}")


if __name__ == "__main__":
    main()
