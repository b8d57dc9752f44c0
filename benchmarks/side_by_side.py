"""This checkout against an earlier commit, both stepping the same dam break in one process.

    python benchmarks/side_by_side.py --against COMMIT [--particle-diameter D | --particles N]
                                      [--set NAME=VALUE ...] [--steps 8] [--output side_by_side]

The host this project runs on is shared, and its speed swings twofold within minutes, so two runs
of different code an hour apart (or a minute apart) do not compare. Here both codes run in one
process and alternate step by step: the earlier commit's ``lava_taichi`` (and its dam-break
scene), taken out with ``git archive`` and renamed ``lava_taichi_then``, steps its own simulation
next to this checkout's, on one Taichi runtime. ``--particle-diameter`` sets the dam break's d;
``--particles`` a lava cylinder of aspect 1 holding about N particles (the scaling table's, in
``performance.py``); ``--set`` overrides a parameter of both. After two warm-up steps each
(compilation) it times ``--steps`` steps of each and reports the medians, their ratio, whether
the solvers took the same iterations at every step, and the largest difference of a particle's
position at the end (in d; 0 when the change only reorders memory). Writes
benchmarks/results/STEM.json and STEM.png (the step times).
"""

from __future__ import annotations

import argparse
import io
import json
import re
import statistics
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

import numpy as np

from dam_break import RESULTS, ROOT, SCENE
from performance import cylinder_diameter

import lava_taichi as lt
from lava_taichi.viz.figures import pyplot, save

THEN = "lava_taichi_then"


def export(commit: str, into: Path) -> Path:
    """The commit's package as ``THEN`` and its dam-break scene under ``into``; the scene's
    path."""
    archive = subprocess.run(["git", "archive", commit, "lava_taichi", "scenes/dam_break.py"],
                             cwd=ROOT, check=True, capture_output=True).stdout
    with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
        tar.extractall(into, filter="data")
    (into / "lava_taichi").rename(into / THEN)
    word = re.compile(r"\blava_taichi\b")
    for path in [*(into / THEN).rglob("*.py"), into / "scenes" / "dam_break.py"]:
        path.write_text(word.sub(THEN, path.read_text()))
    return into / "scenes" / "dam_break.py"


def simulation(package, scene: Path, particle_diameter: float, overrides: dict):
    script = package.load_script(scene)
    params = package.resolve(script.PARAMETERS,
                             {**overrides, "particle_diameter": particle_diameter})
    return package.Simulation(script.build(params))


def compare(commit: str, particle_diameter: float, steps: int, overrides: dict) -> dict:
    import lava_taichi as now
    from lava_taichi import backend

    with tempfile.TemporaryDirectory() as folder:
        then_scene = export(commit, Path(folder))
        sys.path.insert(0, folder)
        then = __import__(THEN)
        then_backend = __import__(f"{THEN}.backend", fromlist=["backend"])
        backend.ensure("cpu", "f64")
        then_backend._current = backend._current  # one runtime: the old code must not re-init
        runs = {"then": simulation(then, then_scene, particle_diameter, overrides),
                "now": simulation(now, SCENE, particle_diameter, overrides)}
        for run in runs.values():
            run.step()
            run.step()
        records = {name: [] for name in runs}
        for _ in range(steps):
            for name, run in runs.items():
                records[name].append(run.step())
        positions = {}
        for name, run in runs.items():
            order = np.argsort(run.state.to_numpy(run.state.id))
            positions[name] = run.state.to_numpy(run.state.x)[order]
    iterations = {name: [(r.divergence_iterations, r.viscosity_iterations, r.balance_iterations,
                          r.density_iterations) for r in rs] for name, rs in records.items()}
    walls = {name: [r.wall_time for r in rs] for name, rs in records.items()}
    medians = {name: statistics.median(w) for name, w in walls.items()}
    return {"against": commit, "particle_diameter": particle_diameter, "overrides": overrides,
            "particles": runs["now"].particle_count, "steps": steps,
            "step_times": walls, "median_step": medians,
            "ratio": medians["now"] / medians["then"],
            "step_ratios": [a / b for a, b in zip(walls["now"], walls["then"])],
            "same_iterations": iterations["now"] == iterations["then"],
            "largest_position_difference_in_d":
                float(np.abs(positions["now"] - positions["then"]).max() / particle_diameter)}


def plot(result: dict, path: Path) -> None:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4))
    for name, times in result["step_times"].items():
        label = f"{name} ({result['against']})" if name == "then" else "this checkout"
        ax.plot(1e3 * np.array(times), "o-", label=label)
    ax.set_xlabel("step (alternating)")
    ax.set_ylabel("ms a step")
    ax.set_title(f"{result['particles']} particles: ratio of medians {result['ratio']:.2f}")
    ax.legend()
    save(fig, path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--against", required=True, help="the earlier commit")
    size = parser.add_mutually_exclusive_group()
    size.add_argument("--particle-diameter", type=float, default=0.05)
    size.add_argument("--particles", type=float, help="a cylinder of about N particles")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="override a parameter of both codes' runs")
    parser.add_argument("--steps", type=int, default=8)
    parser.add_argument("--output", default="side_by_side", help="result file stem")
    args = parser.parse_args()
    d = cylinder_diameter(args.particles) if args.particles else args.particle_diameter
    result = compare(args.against, d, args.steps, lt.parameters.parse_assignments(args.set))
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / f"{args.output}.json").write_text(json.dumps(result, indent=2))
    plot(result, RESULTS / f"{args.output}.png")
    print(f"{result['particles']} particles, {args.steps} steps each: "
          f"{1e3 * result['median_step']['then']:.2f} ms a step at {args.against}, "
          f"{1e3 * result['median_step']['now']:.2f} ms now, ratio {result['ratio']:.3f}; "
          f"same iterations: {result['same_iterations']}; largest position difference "
          f"{result['largest_position_difference_in_d']:.3g} d")


if __name__ == "__main__":
    main()
