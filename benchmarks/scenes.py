"""Each scene's preview: particles, steps, wall time, time per simulated second, mean time step.

    python benchmarks/scenes.py [--scenes vent_on_plane model1_constant_viscosity ...] [--keep DIR]

Runs ``lava-taichi run SCENE --preset preview`` for every scene (each in its own process, as a
user would) and reads the run's diagnostics. The paper's cost anchor (SPEC section 8): model 1
at d = 0.5 m, up to ~1e6 particles (growing from none: ~5e5 on average), 2000 s at
dt <= 0.01 s (2e5 steps) in under 10 h on 18 Xeon cores, i.e. ~6.5 core-microseconds per
particle-step; ours is reported the same way, on this machine's cores.
Writes benchmarks/results/scenes.json and scenes.png and prints the README table.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import xarray as xr

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from lava_taichi.figures import pyplot, save  # noqa: E402

SCENES = ["vent_on_plane", "model1_constant_viscosity", "model2_age_viscosity",
          "model3_crystal_dome", "real_dem_dome"]
# paper, SPEC section 8: ~1e6 particles (growing from 0: mean ~5e5), 2000 s / 0.01 s steps,
# under 10 h on 18 cores
PAPER_CORE_US_PER_PARTICLE_STEP = 10 * 3600 * 18 / (5e5 * 2000 / 0.01) * 1e6


def run(scene: str, work: Path) -> dict:
    out = work / scene
    started = time.perf_counter()
    subprocess.run([sys.executable, "-m", "lava_taichi.cli", "run", str(ROOT / "scenes" / f"{scene}.py"),
                    "--preset", "preview", "--out", str(out), "--quiet"], check=True)
    wall = time.perf_counter() - started
    d = xr.open_dataset(out / "diagnostics.nc")
    steps = d.sizes["step"]
    stepping = float(d.wall_time[1:].sum())
    particle_steps = float(d.particles[1:].sum())
    simulated = float(d.time[-1])
    cores = os.cpu_count() or 1
    return {
        "scene": scene, "particles": int(d.particles[-1]), "steps": steps,
        "simulated_time": simulated, "wall_time": wall, "stepping_time": stepping,
        "time_per_simulated_second": stepping / simulated, "mean_dt": simulated / steps,
        "removed": int(d.removed[-1]), "emitted_volume": float(d.emitted_volume[-1]),
        "core_us_per_particle_step": stepping * cores / max(particle_steps, 1) * 1e6,
    }


def plot(rows: list[dict], path: Path) -> None:
    plt = pyplot()
    fig, (cost_axis, dt_axis) = plt.subplots(1, 2, figsize=(12, 4))
    names = [r["scene"].replace("_", "\n", 1) for r in rows]
    cost_axis.bar(names, [r["core_us_per_particle_step"] for r in rows])
    cost_axis.axhline(PAPER_CORE_US_PER_PARTICLE_STEP, color="k", ls="--",
                      label="paper, model 1 on 18 Xeon cores")
    cost_axis.set_ylabel("core-µs per particle-step")
    cost_axis.legend()
    dt_axis.bar(names, [r["mean_dt"] for r in rows], color="C1")
    dt_axis.set_yscale("log")
    dt_axis.set_ylabel("mean time step (s)")
    for axis in (cost_axis, dt_axis):
        axis.tick_params(axis="x", labelsize=7)
    fig.suptitle("Scene previews (--preset preview), 2 CPU cores")
    save(fig, path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenes", nargs="+", default=SCENES)
    parser.add_argument("--keep", type=Path, help="keep the run directories here (to render them)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as work:
        rows = [run(scene, args.keep or Path(work)) for scene in args.scenes]
    out = ROOT / "benchmarks" / "results"
    out.mkdir(parents=True, exist_ok=True)
    (out / "scenes.json").write_text(json.dumps(
        {"paper_core_us_per_particle_step": PAPER_CORE_US_PER_PARTICLE_STEP, "rows": rows},
        indent=2))
    plot(rows, out / "scenes.png")
    print("| scene (preview) | particles at end | steps | simulated | wall time (s) | "
          "s per simulated s | mean dt (s) | core-µs per particle-step |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['scene']} | {r['particles']} | {r['steps']} | {r['simulated_time']:g} s | "
              f"{r['wall_time']:.0f} | {r['time_per_simulated_second']:.3g} | {r['mean_dt']:.3g} | "
              f"{r['core_us_per_particle_step']:.1f} |")
    print(f"\npaper (SPEC §8, model 1, 18 cores): ~{PAPER_CORE_US_PER_PARTICLE_STEP:.1f} "
          "core-µs per particle-step")


if __name__ == "__main__":
    main()
