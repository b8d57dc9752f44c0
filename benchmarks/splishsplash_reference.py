"""Run the dam break in SPLisHSPlasH 2.19 (pysplishsplash) for side-by-side comparison.

Not part of the package: the benchmark starts it in a subprocess, because pysplishsplash must be
imported with LD_PRELOAD=/lib/x86_64-linux-gnu/libGLdispatch.so.0 set before Python starts
(its import segfaults on this machine otherwise). Usage:

    python benchmarks/splishsplash_reference.py OUT_DIR --particle-diameter 0.05 ...

writes OUT_DIR/result.json (steps, wall time, particle count) and OUT_DIR/positions.npy.
The scene mirrors scenes/dam_break.py: the same lattice of fluid (written as an ASCII partio
file), a floor box with volume maps (Bender et al. 2019), DFSPH and Weiler et al. 2018 with
kinematic viscosities mu/rho (SPLisHSPlasH's convention), CFL with a time-step cap.

``--walls GAP`` puts the fluid in a box instead (scenes/resting_pool.py): an inverted box, as
SPLisHSPlasH's own containers are made, whose floor and side walls stand GAP beyond the
lattice's outermost centres (its lid 1 m above the floor). ``--speeds-from T`` adds the fastest
and the mean particle speed of every step from time T on to result.json.
"""

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np
import pysplishsplash as sph  # noqa: I001 -- before NumPy, whose OpenMP runtime it must not meet first

BOX_OBJ = """v -0.5 -0.5 -0.5
v 0.5 -0.5 -0.5
v 0.5 0.5 -0.5
v -0.5 0.5 -0.5
v -0.5 -0.5 0.5
v 0.5 -0.5 0.5
v 0.5 0.5 0.5
v -0.5 0.5 0.5
f 1 3 2
f 1 4 3
f 5 6 7
f 5 7 8
f 1 2 6
f 1 6 5
f 2 3 7
f 2 7 6
f 3 4 8
f 3 8 7
f 4 1 5
f 4 5 8
"""


def write_pda(path: Path, positions: np.ndarray) -> None:
    lines = ["ATTRIBUTES", " position", "TYPES", " V", f"NUMBER_OF_PARTICLES: {len(positions)}",
             "BEGIN DATA"]
    lines += [f"{x:.9g} {y:.9g} {z:.9g}" for x, y, z in positions]
    path.write_text("\n".join(lines) + "\n")


def floor() -> dict:
    """A slab under z = 0, wider than any dam break spreads."""
    extent = 6.0
    return {"translation": [0.0, 0.0, -0.25], "scale": [extent, extent, 0.5], "isWall": False,
            "mapInvert": False, "mapResolution": [40, 40, 10]}


def container(positions: np.ndarray, gap: float) -> dict:
    """An open-topped box (an inverted one with a lid 1 m up) GAP beyond the outermost centres."""
    low, high = positions.min(axis=0) - gap, positions.max(axis=0) + gap
    width = high[:2] - low[:2]
    return {"translation": [*(0.5 * (low[:2] + high[:2])), low[2] + 0.5],
            "scale": [*width, 1.0], "isWall": True, "mapInvert": True,
            "mapResolution": [30, 30, 60]}


def scene(args, solid: dict, fluid_file: Path, box_file: Path) -> dict:
    return {
        "Configuration": {
            "particleRadius": 0.5 * args.particle_diameter,
            "simulationMethod": 4,
            "gravitation": [0.0, 0.0, -9.81],
            "timeStepSize": args.max_time_step,
            "cflMethod": 1,
            "cflFactor": 0.5,
            "cflMaxTimeStepSize": args.max_time_step,
            "stopAt": args.end_time,
            "boundaryHandlingMethod": 0 if args.boundary == "particles" else 2,
            "enableZSort": True,
        },
        "Materials": [{
            "id": "Fluid",
            "density0": args.density,
            "viscosityMethod": 6,  # Weiler et al. 2018 in 2.19
            "viscosity": args.viscosity / args.density,
            "viscosityBoundary": args.boundary_viscosity / args.density,
            "viscoMaxIter": 100,
            "viscoMaxError": args.viscosity_tolerance,
            "DFSPH": {"maxError": 100 * args.density_tolerance,
                      "maxErrorV": 100 * args.divergence_tolerance,
                      "maxIterations": 100, "maxIterationsV": 100},
            "Weiler et al. 2018": {"viscosity": args.viscosity / args.density,
                                   "viscosityBoundary": args.boundary_viscosity / args.density,
                                   "viscoMaxIter": 100,
                                   "viscoMaxError": args.viscosity_tolerance},
        }],
        "FluidModels": [{"particleFile": str(fluid_file), "translation": [0, 0, 0], "scale": [1, 1, 1]}],
        "RigidBodies": [{"geometryFile": str(box_file), "isDynamic": False, "mapThickness": 0.0,
                         "samplingMode": 1, **solid}],
    }


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("out")
    parser.add_argument("--positions", required=True, help=".npy of the initial fluid lattice")
    parser.add_argument("--particle-diameter", type=float, default=0.05)
    parser.add_argument("--viscosity", type=float, default=1e3)
    parser.add_argument("--density", type=float, default=2600.0)
    parser.add_argument("--boundary-viscosity", type=float, default=1e12)
    parser.add_argument("--density-tolerance", type=float, default=1e-4)
    parser.add_argument("--divergence-tolerance", type=float, default=1e-3)
    parser.add_argument("--viscosity-tolerance", type=float, default=1e-2)
    parser.add_argument("--max-time-step", type=float, default=0.005)
    parser.add_argument("--end-time", type=float, default=2.915)
    parser.add_argument("--boundary", choices=("maps", "particles"), default="maps")
    parser.add_argument("--walls", type=float, help="a box GAP (m) beyond the fluid, not a floor")
    parser.add_argument("--speeds-from", type=float, help="record every step's speeds from T (s)")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    positions = np.load(args.positions)
    fluid = out / "fluid.pda"
    write_pda(fluid, positions)
    box = out / "box.obj"
    box.write_text(BOX_OBJ)
    solid = floor() if args.walls is None else container(positions, args.walls)
    scene_file = out / "scene.json"
    scene_file.write_text(json.dumps(scene(args, solid, fluid, box), indent=1))

    base = sph.Exec.SimulatorBase()
    base.init(["reference", "--no-gui", "--no-cache", "--stopAt", str(args.end_time),
               "--output-dir", str(out / "splash"), str(scene_file)], "reference")
    gui = sph.GUI.Simulator_GUI_imgui(base)  # run() needs one, even without a window; keep
    base.setGui(gui)                         # a reference, or it is freed while in use
    marks = {"steps": 0, "first": None, "last": None, "max_speed": [], "mean_speed": []}

    def on_step():
        now = time.perf_counter()
        marks["first"] = marks["first"] or now
        marks["last"] = now
        marks["steps"] += 1
        t = sph.TimeManager.getCurrent().getTime()
        record_speeds = args.speeds_from is not None and t >= args.speeds_from
        last = t >= args.end_time - 1e-9 and "positions" not in marks
        if not (record_speeds or last):
            return  # the timed steps of the dam break pay nothing more
        model = sph.Simulation.getCurrent().getFluidModel(0)
        if record_speeds:
            speeds = np.linalg.norm([np.array(model.getVelocity(i))
                                     for i in range(model.numActiveParticles())], axis=1)
            marks["max_speed"].append(float(speeds.max()))
            marks["mean_speed"].append(float(speeds.mean()))
        if last:
            marks["time"] = t
            marks["positions"] = np.array([np.array(model.getPosition(i))
                                           for i in range(model.numActiveParticles())])

    base.setTimeStepCB(on_step)
    started = time.perf_counter()
    base.run()  # the simulation is torn down when run() returns: results come from on_step
    np.save(out / "positions.npy", marks["positions"])
    result = {"steps": marks["steps"], "particles": len(marks["positions"]),
              "time": marks["time"], "wall_time": marks["last"] - marks["first"],
              "wall_time_with_setup": time.perf_counter() - started}
    if args.speeds_from is not None:
        result.update(step_max_speed=marks["max_speed"], step_mean_speed=marks["mean_speed"])
    (out / "result.json").write_text(json.dumps(result, indent=2))
    sys.stdout.flush()
    os._exit(0)  # skip pysplishsplash's teardown, which crashes after run()


if __name__ == "__main__":
    main()
