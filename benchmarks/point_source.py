"""A viscous current from a point source on a slope (Lister 1992), against the lubrication equation.

    python benchmarks/point_source.py [--diameters 0.0015 0.00075] [--time-steps cfl 0.002]
                                      [--end 80] [--output point_source]

The laboratory regime of the slope issue: a fluid of nu = 1e-3 m^2/s (a glycerol) fed at
Q = 1 ml/s through a vent of radius 4 mm in a plane inclined by 4 degrees (the floor with gravity
turned, which the turned-scene test shows is the same run). Its depth scale h0 = (3 nu Q / g)^(1/4)
is 4.2 mm, so d = 1.5 mm puts 2.8 particles through it; its length scale h0 / tan(theta) is
6.0 cm and its time scale 15 s (setup/similarity.py). The reference is the lubrication equation
with the same flux spread over the vent's disk (analysis/lubrication.spread, on a grid of
``--cell``), read at the same times: the front (downslope-most), rear and full width of the
lava, the particles' outermost centres plus half a diameter against the film's wet extent.

Each run is in its own process, at the CFL time step of the scene (``cfl``) or with
``max_time_step`` capped (a number, s). Writes benchmarks/results/OUTPUT.json and OUTPUT.png.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import time
from pathlib import Path

import numpy as np

from own_process import RunFailed, run_one

ROOT = Path(__file__).resolve().parents[1]

DENSITY = 1000.0
SLOPE = 4.0            # degrees
NU = 1e-3              # m^2/s
FLUX = 1e-6            # m^3/s
VENT_RADIUS = 0.004    # m
WINDOW = (-0.1, 0.45, -0.15, 0.15)  # x_min, x_max, y_min, y_max of the reference grid (m)


def sample_times(end: float, samples: int) -> np.ndarray:
    return np.linspace(end / samples, end, samples)


def run(d: float, end: float, samples: int, max_time_step: float | None) -> dict:
    """The SPH current: its front, rear, width and health at ``samples`` even times."""
    import lava_taichi as lt
    from lava_taichi.setup.scene import Scene
    from lava_taichi.setup.solids import floor
    from lava_taichi.setup.vents import Vent

    velocity = FLUX / (math.pi * VENT_RADIUS**2)
    overrides = {"particle_diameter": d, "viscosity": NU * DENSITY, "density": DENSITY,
                 "end_time": end}
    if max_time_step is not None:
        overrides["max_time_step"] = max_time_step
    params = lt.resolve({"vent_radius": VENT_RADIUS, "vent_velocity": velocity}, overrides)
    angle = math.radians(SLOPE)
    vent = Vent(0.0, 0.0, 0.0, VENT_RADIUS, velocity, surface=lambda x, y: 0.0 * x)
    x_min, x_max, y_min, y_max = WINDOW
    scene = Scene("point_source", params, np.zeros((0, 3)), planes=[floor(0.0)], vents=[vent],
                  domain=(x_min, x_max, y_min, y_max, -0.1),
                  gravity_direction=(math.sin(angle), 0.0, -math.cos(angle)))
    started = time.perf_counter()
    simulation = lt.Simulation(scene)
    rows = []
    for t in sample_times(end, samples):
        simulation.run(until=float(t))
        x = simulation.positions()
        rows.append({"time": float(t), "particles": len(x),
                     "front": float(x[:, 0].max() + 0.5 * d),
                     "rear": float(x[:, 0].min() - 0.5 * d),
                     "width": float(x[:, 1].max() - x[:, 1].min() + d),
                     "top_in_d": float(x[:, 2].max() / d)})
    records = simulation.records
    dts = [r.dt for r in records]
    return {"particle_diameter": d, "max_time_step": max_time_step, "times": rows,
            "steps": simulation.steps, "median_dt": float(np.median(dts)),
            "max_speed": max(r.max_speed for r in records),
            "unconverged": sum(r.unconverged for r in records),
            "pushed_out": records[-1].pushed_out, "removed": simulation.removed,
            "wall_time": time.perf_counter() - started}


def reference(end: float, samples: int, cell: float) -> list[dict]:
    """The lubrication equation's front, rear and width at the same times."""
    from lava_taichi.analysis import lubrication

    x_min, x_max, y_min, y_max = WINDOW
    x = np.arange(x_min, x_max, cell) + 0.5 * cell
    y = np.arange(y_min, y_max, cell) + 0.5 * cell
    xx, yy = np.meshgrid(x, y)
    source = np.where(xx**2 + yy**2 < VENT_RADIUS**2, 1.0, 0.0)
    source *= FLUX / (source.sum() * cell * cell)
    films = lubrication.spread(np.zeros_like(xx), x, y, sample_times(end, samples), SLOPE, NU,
                               source=source)
    rows = []
    for film in films:
        front, rear, width = film.extent(0.0)
        rows.append({"time": film.t, "front": front, "rear": rear, "width": width,
                     "volume": film.volume()})
    return rows


def in_own_process(**kwargs) -> dict:
    """Each SPH run in a fresh process (own_process.py); a run that stops is recorded with its
    message."""
    try:
        return run_one(__file__, kwargs)
    except RunFailed as failed:
        return {**kwargs, "failed": str(failed)}


def plot(results: dict, path: Path) -> None:
    from lava_taichi.viz.figures import pyplot, save

    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    lub = results["lubrication"]
    t = [r["time"] for r in lub]
    axes[0].plot(t, [100 * r["front"] for r in lub], "k-", lw=2, label="lubrication, front")
    axes[0].plot(t, [-100 * r["rear"] for r in lub], "k:", lw=2, label="lubrication, -rear")
    axes[1].plot(t, [100 * r["width"] for r in lub], "k-", lw=2, label="lubrication")
    for run_ in results["runs"]:
        if "failed" in run_:
            continue
        cap = run_["max_time_step"]
        label = (f"d = {1e3 * run_['particle_diameter']:g} mm, "
                 + ("CFL step" if cap is None else f"dt <= {1e3 * cap:g} ms")
                 + f" (median {1e3 * run_['median_dt']:.1f} ms)")
        rows = run_["times"]
        ts = [r["time"] for r in rows]
        line, = axes[0].plot(ts, [100 * r["front"] for r in rows], "o-", label=label)
        axes[0].plot(ts, [-100 * r["rear"] for r in rows], "o:", color=line.get_color())
        axes[1].plot(ts, [100 * r["width"] for r in rows], "o-", label=label)
    axes[0].set_ylabel("distance from the vent (cm)")
    axes[1].set_ylabel("width (cm)")
    axes[0].set_title(f"point source on a {SLOPE:g} deg slope: front and rear")
    axes[1].set_title("width across the slope")
    for ax in axes:
        ax.set_xlabel("t (s)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    save(fig, path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--diameters", type=float, nargs="+", default=[0.0015])
    parser.add_argument("--time-steps", nargs="+", default=["cfl", "0.002"],
                        help="'cfl' (the scene's own step) or a max_time_step in s")
    parser.add_argument("--end", type=float, default=80.0, help="s")
    parser.add_argument("--samples", type=int, default=8)
    parser.add_argument("--cell", type=float, default=0.0015, help="reference grid cell (m)")
    parser.add_argument("--output", default="point_source")
    parser.add_argument("--one", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        print(json.dumps(run(**json.loads(args.one))))
        return
    from lava_taichi.setup.similarity import flow_scales

    scales = flow_scales(FLUX, NU * DENSITY, 0.0, DENSITY, 9.81, math.tan(math.radians(SLOPE)),
                         VENT_RADIUS, args.end)
    started = time.perf_counter()
    lubrication_rows = reference(args.end, args.samples, args.cell)
    print(f"lubrication on a {args.cell * 1e3:g} mm grid: {time.perf_counter() - started:.0f} s; "
          f"h0 {1e3 * scales.depth:.2f} mm, l {1e2 * scales.length:.1f} cm, t0 "
          f"{scales.time:.1f} s, Re {scales.reynolds:.3f}", flush=True)
    runs = []
    for d in args.diameters:
        for step in args.time_steps:
            cap = None if step == "cfl" else float(step)
            row = in_own_process(d=d, end=args.end, samples=args.samples, max_time_step=cap)
            runs.append(row)
            print_run(row, lubrication_rows, scales.depth)
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                            capture_output=True, text=True).stdout.strip()
    results = {"commit": commit, "slope": SLOPE, "nu": NU, "flux": FLUX,
               "vent_radius": VENT_RADIUS, "cell": args.cell, "depth_scale": scales.depth,
               "length_scale": scales.length, "time_scale": scales.time,
               "reynolds": scales.reynolds, "lubrication": lubrication_rows, "runs": runs}
    out = ROOT / "benchmarks" / "results"
    out.mkdir(parents=True, exist_ok=True)
    (out / f"{args.output}.json").write_text(json.dumps(results, indent=2))
    plot(results, out / f"{args.output}.png")


def print_run(row: dict, lubrication_rows: list[dict], depth: float) -> None:
    if "failed" in row:
        print(f"d {row['d']:g} cap {row['max_time_step']}: failed: {row['failed']}", flush=True)
        return
    d = row["particle_diameter"]
    cap = "CFL" if row["max_time_step"] is None else f"<= {1e3 * row['max_time_step']:g} ms"
    print(f"\nd = {1e3 * d:g} mm (h0 = {depth / d:.1f} d), dt {cap}, median "
          f"{1e3 * row['median_dt']:.2f} ms: {row['steps']} steps in {row['wall_time']:.0f} s, "
          f"fastest {100 * row['max_speed']:.1f} cm/s, {row['unconverged']} unconverged, "
          f"{row['pushed_out']} pushed out, {row['removed']} removed", flush=True)
    print("| t (s) | front (cm) | lubrication | error | width (cm) | lubrication | error |")
    print("|---|---|---|---|---|---|---|")
    for ours, ref in zip(row["times"], lubrication_rows):
        print(f"| {ours['time']:g} | {100 * ours['front']:.2f} | {100 * ref['front']:.2f} | "
              f"{100 * (ours['front'] / ref['front'] - 1):+.1f} % | {100 * ours['width']:.2f} | "
              f"{100 * ref['width']:.2f} | {100 * (ours['width'] / ref['width'] - 1):+.1f} % |",
              flush=True)


if __name__ == "__main__":
    main()
