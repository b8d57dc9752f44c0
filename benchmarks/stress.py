"""Numerical stability stress runs too long for the test suite.

    python benchmarks/stress.py [--steps 10000]

* a resting pool for 10^4 steps (mu = 1e6 Pa s): kinetic energy and free-surface height over
  time (no drift, no energy gain);
* the dam break column at every viscosity 1e2 ... 1e12 Pa s for 300 steps: no NaN, bounded
  speed, solver iterations and retries (the viscosity jump of 1e8 is in tests/test_stress.py);
* the same resting pool at mu = 1e3 and 1e6 Pa s for 3 s: the fastest particle of every step
  (the first step's, and the median and peak over the second half), and the mean vertical
  velocity over the second half of the layer on the side walls and of the lava a support radius
  away from them (a circulation, when they differ in sign); at 1e3 Pa s also with the step
  capped at 0.005 s;
* a slow laboratory-scale current from a vent on a 5 degree plane (mu = 1 Pa s, d = 1 mm, the
  step free to grow to 0.5 s): whether the CFL step follows the flow or a few fast particles. Over
  60 steps after 8 s: the fastest particle of each step against the 99th percentile and the
  median speed of the released lava, where the five fastest are (over the vent's conduit or
  not), and the step taken against the one the 99th percentile would allow.
Writes benchmarks/results/stress.json and stress.png and prints a summary; ``--rest-only`` runs
only the resting pools, prints them and writes them to resting_noise.json; ``--current-only``
the current, to current_noise.json. ``--reference`` adds the same
pool in SPLisHSPlasH 2.19 (benchmarks/splishsplash_reference.py --walls, its settings as in
benchmarks/dam_break.py): the same lattice, the walls half a particle diameter beyond its outer
centres (SPLisHSPlasH's own spacing; at our 0.315 d its particles average 11.8 m/s over the
first 0.5 s), the same caps on the step.
"""

import argparse
import json
from pathlib import Path

import numpy as np
from dam_break import run_splishsplash

import lava_taichi as lt
from lava_taichi.viz.figures import pyplot, save

ROOT = Path(__file__).resolve().parents[1]



def quiescent(steps: int) -> dict:
    script = lt.load_script(ROOT / "scenes" / "resting_pool.py")
    simulation = lt.Simulation(script.build(lt.resolve(script.PARAMETERS, {"viscosity": 1e6})))
    simulation.run(0.5)
    top0 = float(np.sort(simulation.positions()[:, 2])[-50:].mean())
    energy0 = simulation.records[-1].kinetic_energy
    energies, tops = [], []
    for k in range(steps):
        record = simulation.step()
        energies.append(record.kinetic_energy)
        if k % 100 == 0:
            tops.append(float(np.sort(simulation.positions()[:, 2])[-50:].mean()) - top0)
    return {"steps": steps, "initial_energy": energy0, "max_energy": max(energies),
            "final_energy": energies[-1], "max_surface_drift": float(np.abs(tops).max()),
            "max_speed": float(simulation.records[-1].max_speed),
            "energy_every_100_steps": energies[::100], "surface_drift_every_100_steps": tops}


REST_CASES = ((1e3, 0.02), (1e3, 0.005), (1e6, 0.02))  # (viscosity, max_time_step)


def resting_noise(viscosity: float, max_time_step: float, end_time: float = 3.0) -> dict:
    """The fastest particle of every step of the resting pool, and its mean circulation."""
    script = lt.load_script(ROOT / "scenes" / "resting_pool.py")
    params = lt.resolve(script.PARAMETERS, {"viscosity": viscosity,
                                            "max_time_step": max_time_step})
    scene = script.build(params)
    simulation = lt.Simulation(scene)

    def by_id():
        ds = simulation.dataset()
        return ds.isel(particle=np.argsort(ds.id.values))

    simulation.run(0.5 * end_time)
    start = by_id().position.values
    simulation.run(end_time)
    end = by_id()
    mean_velocity = (end.position.values - start) / (0.5 * end_time)
    records = simulation.records
    late = np.array([r.max_speed for r in records if r.time > 0.5 * end_time])
    d = params.particle_diameter
    half = max(abs(plane.point[0]) for plane in scene.planes)  # the box's inner half-width
    to_side = half - np.abs(start[:, :2]).max(axis=1)
    below_top = start[:, 2] < start[:, 2].max() - 2 * d
    wall, inside = (to_side < 0.6 * d) & below_top, (to_side > 2 * d) & below_top
    return {"code": "lava_taichi", "viscosity": viscosity, "max_time_step": max_time_step,
            "particles": simulation.particle_count, "steps": len(records),
            "final_mean_speed": float(np.linalg.norm(end.velocity.values, axis=1).mean()),
            "first_step_max_speed": records[0].max_speed,
            "median_step_max_speed": float(np.median(late)), "peak_step_max_speed": float(late.max()),
            "wall_layer_mean_vz": float(mean_velocity[wall, 2].mean()),
            "interior_mean_vz": float(mean_velocity[inside, 2].mean()),
            "rms_mean_speed": float(np.sqrt((mean_velocity**2).sum(axis=1).mean()))}


def reference_noise(viscosity: float, max_time_step: float, end_time: float = 3.0) -> dict:
    """The same pool in SPLisHSPlasH: the fastest particle of every step of the second half."""
    script = lt.load_script(ROOT / "scenes" / "resting_pool.py")
    params = lt.resolve(script.PARAMETERS, {"viscosity": viscosity, "end_time": end_time,
                                            "max_time_step": max_time_step})
    result, _ = run_splishsplash(script.build(params).positions, params,
                                 "--walls", str(0.5 * params.particle_diameter),
                                 "--speeds-from", str(0.5 * end_time))
    late = np.array(result["step_max_speed"])
    return {"code": "SPLisHSPlasH 2.19", "viscosity": viscosity, "max_time_step": max_time_step,
            "particles": result["particles"], "steps": result["steps"],
            "final_mean_speed": result["step_mean_speed"][-1],
            "median_step_max_speed": float(np.median(late)),
            "peak_step_max_speed": float(late.max())}


# A current a few particles thick, fed at 2 mm/s through a vent of 1 cm radius.
CURRENT = {"particle_diameter": 0.001, "viscosity": 1.0, "vent_radius": 0.01,
           "vent_velocity": 0.002, "slope_angle": 5.0, "domain_half_width": 0.15,
           "max_time_step": 0.5, "end_time": 100.0}


def current_noise(spin_up: float = 8.0, probe_steps: int = 60) -> dict:
    """Fastest particle against the bulk of a slow vent-fed current, step by step."""
    script = lt.load_script(ROOT / "scenes" / "vent_on_plane.py")
    params = lt.resolve(script.PARAMETERS, CURRENT)
    simulation = lt.Simulation(script.build(params))
    simulation.run(spin_up)
    state = simulation.state
    fastest, p99, median, near_vent = [], [], [], []
    for _ in range(probe_steps):
        simulation.step()
        values = state.read({"x": state.x, "v": state.v, "held": state.held,
                             "alive": state.alive})
        lava = (values["alive"] > 0) & (values["held"] == 0)
        x, speed = values["x"][lava], np.linalg.norm(values["v"][lava], axis=1)
        axis_distance = np.hypot(x[:, 0] - params.vent_x, x[:, 1] - params.vent_y)
        fastest.append(speed.max())
        p99.append(np.percentile(speed, 99))
        median.append(np.median(speed))
        near_vent.extend(axis_distance[np.argsort(speed)[-5:]] < 1.2 * params.vent_radius)
    records = simulation.records[-probe_steps:]
    dt = float(np.mean([r.dt for r in records]))
    flow_dt = params.cfl_number * simulation.support_radius / float(np.median(p99))
    return {"parameters": CURRENT, "time": simulation.time, "particles": simulation.particle_count,
            "steps": simulation.steps, "median_step_max_speed": float(np.median(fastest)),
            "median_p99_speed": float(np.median(p99)), "median_speed": float(np.median(median)),
            "fastest_five_over_conduit": float(np.mean(near_vent)),
            "mean_dt": dt, "dt_the_p99_speed_allows": min(flow_dt, params.max_time_step)}


def plot(result: dict, path: Path) -> None:
    plt = pyplot()
    pool, rows = result["quiescent_pool"], result["viscosity_range"]
    fig, (energy_axis, drift_axis, speed_axis) = plt.subplots(1, 3, figsize=(15, 4))
    steps = 100 * np.arange(len(pool["energy_every_100_steps"]))
    energy_axis.semilogy(steps, pool["energy_every_100_steps"])
    energy_axis.axhline(pool["initial_energy"], color="k", ls=":", label="at the start")
    energy_axis.set_xlabel("step")
    energy_axis.set_ylabel("kinetic energy (J)")
    energy_axis.set_title("resting pool, mu = 1e6 Pa s")
    energy_axis.legend()
    drift_axis.plot(steps, 1e3 * np.array(pool["surface_drift_every_100_steps"]))
    drift_axis.set_xlabel("step")
    drift_axis.set_ylabel("free-surface height change (mm)")
    speed_axis.loglog([r["viscosity"] for r in rows], [r["max_speed"] for r in rows], "o-")
    speed_axis.set_xlabel("viscosity (Pa s)")
    speed_axis.set_ylabel("max speed over 300 steps (m/s)")
    speed_axis.set_title("dam break column, d = 0.1 m")
    for axis in (energy_axis, drift_axis, speed_axis):
        axis.grid(True, which="both", alpha=0.3)
    save(fig, path)


def viscosity_range(steps: int = 300) -> list[dict]:
    script = lt.load_script(ROOT / "scenes" / "dam_break.py")
    rows = []
    for mu in (1e2, 1e4, 1e6, 1e8, 1e10, 1e12):
        simulation = lt.Simulation(script.build(lt.resolve(script.PARAMETERS, {
            "particle_diameter": 0.1, "viscosity": mu})))
        for _ in range(steps):
            simulation.step()
        records = simulation.records
        rows.append({"viscosity": mu, "finite": bool(np.isfinite(simulation.positions()).all()),
                     "max_speed": max(r.max_speed for r in records),
                     "mean_viscosity_iterations": float(np.mean([r.viscosity_iterations
                                                                 for r in records])),
                     "rejected_steps": sum(r.rejected_steps for r in records),
                     "unconverged_steps": sum(r.unconverged for r in records),
                     "simulated_time": simulation.time})
        print(rows[-1], flush=True)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=10000)
    parser.add_argument("--rest-only", action="store_true",
                        help="only the resting pool's fastest speeds at 1e3 and 1e6 Pa s, printed")
    parser.add_argument("--current-only", action="store_true",
                        help="only the slow vent-fed current, printed")
    parser.add_argument("--reference", action="store_true",
                        help="the resting pool in SPLisHSPlasH 2.19 as well")
    args = parser.parse_args()
    out = ROOT / "benchmarks" / "results"
    out.mkdir(parents=True, exist_ok=True)
    if args.current_only:
        current = current_noise()
        (out / "current_noise.json").write_text(json.dumps(current, indent=2))
        print(json.dumps(current, indent=2))
        return
    rest = [resting_noise(mu, cap) for mu, cap in REST_CASES]
    if args.reference:
        rest += [reference_noise(mu, cap) for mu, cap in REST_CASES]
    if args.rest_only:
        (out / "resting_noise.json").write_text(json.dumps(rest, indent=2))
        print(json.dumps(rest, indent=2))
        return
    result = {"quiescent_pool": quiescent(args.steps), "viscosity_range": viscosity_range(),
              "resting_noise": rest, "current_noise": current_noise()}
    (out / "stress.json").write_text(json.dumps(result, indent=2))
    plot(result, out / "stress.png")
    print(json.dumps({"quiescent_pool": {k: v for k, v in result["quiescent_pool"].items()
                                         if "every" not in k}, "resting_noise": rest,
                      "current_noise": result["current_noise"]}, indent=2))


if __name__ == "__main__":
    main()
