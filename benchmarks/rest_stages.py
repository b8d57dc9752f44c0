"""Where the motion of a pool at rest comes from: the velocities after each part of a step.

    python benchmarks/rest_stages.py [--diameters 0.05 0.025] [--viscosity 1000]

The resting pool (scenes/resting_pool.py) settles for 1.5 s; over the next second the velocities
are read after each part of every step: the divergence solve, gravity with the pressure warm
start, the density solve that balances the weight, the viscosity solve, the final density solve,
and the advection's limit on the approach to the solids (what the next step starts from). Medians
over the steps of:

* the mean vertical velocity and the fastest particle after each part;
* the share of the weight the viscosity solve hands to the solids: how much of the fall it
  takes away, against g dt;
* where the 10 fastest particles after the density solve are: on the floor, on a side wall, in
  an edge or corner (two solids within 0.6 d), at the free surface (within d of the top), inside;
* the particles whose velocity the approach limit changes, and by how much.

Writes benchmarks/results/rest_stages.json and rest_stages.png (the mean vertical velocity and the
fastest particle after each part) and prints the JSON.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

import lava_taichi as lt
from lava_taichi.viz.figures import pyplot, save

ROOT = Path(__file__).resolve().parents[1]
PARTS = ("start", "after divergence", "after gravity and warm start", "after balance",
         "after viscosity", "after density")
PLACES = ("floor", "side wall", "edge or corner", "free surface", "inside")


def place(x: np.ndarray, half: float, top: float, d: float) -> str:
    near_sides = int((half - np.abs(x[:2]) < 0.6 * d).sum())
    on_floor = x[2] < 0.6 * d
    if near_sides + on_floor >= 2:
        return "edge or corner"
    if on_floor:
        return "floor"
    if near_sides:
        return "side wall"
    return "free surface" if x[2] > top - d else "inside"


def stages(d: float, viscosity: float) -> dict:
    script = lt.load_script(ROOT / "scenes" / "resting_pool.py")
    params = lt.resolve(script.PARAMETERS, {"viscosity": viscosity, "particle_diameter": d})
    scene = script.build(params)
    simulation = lt.Simulation(scene)
    simulation.run(1.5)
    state = simulation.state

    def velocities() -> np.ndarray:
        return state.read({"v": state.v})["v"][: state.n].copy()

    steps, current = [], {}

    def after(name, solve):
        def wrapped(*args, **kwargs):
            if name == "after divergence":
                current.clear()
                current["start"] = velocities()
            result = solve(*args, **kwargs)
            current[name] = velocities()
            return result
        return wrapped

    def after_density(solve):
        """The step's first density solve balances the weight; its second one ends the step."""
        def wrapped(*args, **kwargs):
            balance = "after balance" not in current
            if balance:
                current["after gravity and warm start"] = velocities()
            result = solve(*args, **kwargs)
            current["after balance" if balance else "after density"] = velocities()
            if not balance:
                current["x"] = state.read({"x": state.x})["x"][: state.n].copy()
                current["dt"] = args[1]
                steps.append(dict(current))
            return result
        return wrapped

    pressure, viscous = simulation.pressure_solver, simulation.viscosity_solver
    pressure.solve_divergence = after("after divergence", pressure.solve_divergence)
    viscous.solve = after("after viscosity", viscous.solve)
    pressure.solve_density = after_density(pressure.solve_density)
    simulation.run(2.5)
    half = max(abs(plane.point[0]) for plane in scene.planes)
    places = dict.fromkeys(PLACES, 0)
    limited, cut = [], []
    for step, following in zip(steps, steps[1:]):  # the next step starts from the advected ones
        x, v = step["x"], step["after density"]
        top = x[:, 2].max()
        for i in np.argsort(np.linalg.norm(v, axis=1))[-10:]:
            places[place(x[i], half, top, d)] += 1
        change = np.linalg.norm(following["start"] - v, axis=1)
        limited.append(float((change > 1e-9).mean()))
        cut.append(float(change[change > 1e-9].mean()) if (change > 1e-9).any() else 0.0)
    mean_vz = {p: float(np.median([s[p][:, 2].mean() for s in steps])) for p in PARTS}
    fastest = {p: float(np.median([np.linalg.norm(s[p], axis=1).max() for s in steps]))
               for p in PARTS}
    held = [(s["after viscosity"][:, 2].mean() - s["after balance"][:, 2].mean())
            / (params.gravity * s["dt"]) for s in steps]
    return {"particle_diameter": d, "viscosity": viscosity, "particles": int(state.n),
            "steps": len(steps), "mean_vz": mean_vz, "fastest": fastest,
            "weight_share_held_by_solids_in_viscosity_solve": float(np.median(held)),
            "fastest_10_after_density_by_place": places,
            "share_limited_by_approach": float(np.median(limited)),
            "mean_cut_by_approach": float(np.median(cut))}


def plot(rows: list[dict], path: Path) -> None:
    plt = pyplot()
    fig, (fall_axis, fastest_axis) = plt.subplots(1, 2, figsize=(13, 4.5))
    positions = np.arange(len(PARTS))
    width = 0.8 / len(rows)
    for k, row in enumerate(rows):
        label = f"d = {row['particle_diameter']:g} m"
        offset = positions + (k - 0.5 * (len(rows) - 1)) * width
        fall_axis.bar(offset, [1e3 * row["mean_vz"][p] for p in PARTS], width, label=label)
        fastest_axis.bar(offset, [1e3 * row["fastest"][p] for p in PARTS], width, label=label)
    for axis, title in ((fall_axis, "mean vertical velocity (mm/s)"),
                        (fastest_axis, "fastest particle (mm/s)")):
        axis.set_xticks(positions, [p.replace("after ", "") for p in PARTS], rotation=20)
        axis.set_title(title)
        axis.grid(True, axis="y", alpha=0.3)
        axis.legend()
    fig.suptitle(f"Resting pool at {rows[0]['viscosity']:g} Pa s: the velocities after each part "
                 "of a step (medians over 1 s)")
    save(fig, path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--diameters", type=float, nargs="+", default=[0.05, 0.025])
    parser.add_argument("--viscosity", type=float, default=1e3)
    args = parser.parse_args()
    rows = [stages(d, args.viscosity) for d in args.diameters]
    out = ROOT / "benchmarks" / "results"
    out.mkdir(parents=True, exist_ok=True)
    (out / "rest_stages.json").write_text(json.dumps(rows, indent=2))
    plot(rows, out / "rest_stages.png")
    print(json.dumps(rows, indent=2))


if __name__ == "__main__":
    main()
