"""The paper's resolution, projected: what model 2 at d = 0.5 m to 8 000 s would cost, on this
machine's CPU and on one GPU, from the measured scaling table. Arithmetic only, no simulation.

    python benchmarks/projection.py

1. particles: the scene's own vent emitter (``Emission``, no Taichi) at the scene's parameters:
   a layer of the lattice leaves the conduit each time Q t fills it (Q = vent_velocity pi
   vent_radius^2), and the conduit holds the layers of the next rise_time seconds, so
   N(t) ~ Q (t + rise_time) / d^3. Lava that leaves the map window would be removed; that is
   ignored (an upper bound on N);
2. steps: dt = min(max_time_step, cfl_number support_radius / max speed); the cap binds while the
   fastest particle is under cfl_number support_radius / max_time_step, so the steps are
   end_time / max_time_step, and the particle-steps the sum of N over them;
3. this machine: the particle-steps times the wall time per particle-step of the scaling table's
   rows at 1e5-1e6 particles (``performance.json``; 2 cores);
4. the paper: its model 1 (10 h for 2 000 s on 18 cores, ``gpu.py``'s PAPER_SECONDS_PER_STEP)
   over the same emitter's particle-steps, applied to model 2;
5. one GPU: NOT MEASURED (no GPU was lent to this project). A model: a neighbour pass streams
   the stored pair data of every particle (PASS_BYTES_PER_PAIR per pair, the pairs per
   particle of the d = 0.025 m profile) and its state; at an assumed useful memory bandwidth
   (GPU_BANDWIDTH) and a fixed cost per step (GPU_STEP_OVERHEAD, launches and host reads),
   with the passes per step of the scaling table's largest row.
Writes benchmarks/results/paper_resolution_projection.json.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
sys.path.insert(0, str(Path(__file__).resolve().parent))

from gpu import PAPER_SECONDS_PER_STEP  # noqa: E402

import lava_taichi as lt  # noqa: E402  (parameters and scene set-up only: no Taichi)
from lava_taichi import capacity  # noqa: E402
from lava_taichi.discretization import support_radius  # noqa: E402
from lava_taichi.parameters import ParameterError  # noqa: E402
from lava_taichi.setup.vents import Emission, Vent  # noqa: E402

HOST_CORES = 2          # the machine performance.json was recorded on
PAPER_CORES = 18        # the paper's section 4.1: 18 Xeon cores
ROW_RANGE = (9e4, 1.1e6)  # the scaling rows used: 1e5 to 1e6 particles
# What a neighbour pass reads of a pair: its neighbour index and kernel slope (4 bytes each, side
# by side), and in the viscosity's products the pair's coupling (4 bytes)
PASS_BYTES_PER_PAIR = 12
# One GPU, assumed (not measured): useful bytes a second that a neighbour pass reaches, low and
# high (an H100's HBM peaks at 2.0 TB/s on PCIe, 3.35 TB/s on SXM; the lists keep each
# particle's pairs together, so a warp of particles reads one pair a list's length, about 230
# bytes, apart, not coalesced), and a fixed cost per step (kernel launches, the solvers'
# convergence reads to the host, Python).
GPU_BANDWIDTH = (0.2e12, 1.0e12)
GPU_STEP_OVERHEAD = (10e-3, 1e-3)  # s, with the low and high bandwidth
GPU_MEMORY = 80e9       # an 80 GB H100
SNAPSHOT_BYTES = 76     # position, velocity (3 x f64 each), density, viscosity, age (f64), id (i32)
SCENES = {"model1": ("scenes/model1_constant_viscosity.py", {"end_time": 2000.0}),
          "model2": ("scenes/model2_age_viscosity.py", {})}


def git(*args: str) -> str | None:
    result = subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True)
    return result.stdout.strip() or None if result.returncode == 0 else None


def particles_over_time(params, times: np.ndarray) -> tuple[np.ndarray, Emission]:
    """Particles in the simulation (lava and conduit) at ``times``, by the scene's emitter."""
    emission = Emission(Vent(params.vent_x, params.vent_y, 0.0, params.vent_radius,
                             params.vent_velocity), params.particle_diameter)
    sizes = [len(emission.layers[0]), len(emission.layers[1])]
    layers = int(np.ceil(params.vent_velocity * np.pi * params.vent_radius**2
                         * (times.max() + emission.rise_time)
                         / (min(sizes) * params.particle_diameter**3))) + 4
    entry = np.array([emission.release_time(k) - emission.rise_time for k in range(layers)])
    counts = np.cumsum([sizes[k % 2] for k in range(layers)])
    entered = np.searchsorted(entry, times + 1e-12, side="right")
    return np.where(entered > 0, counts[np.maximum(entered - 1, 0)], 0), emission


def project_scene(script_path: str, overrides: dict) -> dict:
    script = lt.load_script(ROOT / script_path)
    params = lt.resolve(script.PARAMETERS, overrides)
    d, end = params.particle_diameter, params.end_time
    steps = int(round(end / params.max_time_step))
    times = params.max_time_step * np.arange(steps)  # the time at the start of each step
    counts, emission = particles_over_time(params, times)
    final = int(particles_over_time(params, np.array([end]))[0][0])
    lava_final = int(round(emission.emitted_volume(end) / d**3))
    snapshots = np.arange(params.snapshot_interval, end + 1e-9, params.snapshot_interval)
    snapshot_lava = [emission.emitted_volume(t) / d**3 for t in snapshots]
    expected = emission.expected_particles(end)  # what Scene's memory check counts
    try:
        capacity.check(expected, d, "the projection", params.max_neighbours)
        refused_here = None
    except ParameterError as error:
        refused_here = str(error)
    needed = expected * capacity.slot_bytes(params.max_neighbours)
    return {
        "scene": script_path, "overrides": overrides, "particle_diameter": d, "end_time": end,
        "vent_radius": params.vent_radius, "vent_velocity": params.vent_velocity,
        "flux": emission.vent.flux, "particle_volume": d**3,
        "layer_sites": [len(emission.layers[0]), len(emission.layers[1])],
        "conduit_rise_time": emission.rise_time,
        "particles_final": final, "lava_particles_final": lava_final,
        "particles_mean": float(counts.mean()),
        "max_time_step": params.max_time_step, "cfl_number": params.cfl_number,
        "support_radius": support_radius(d),
        "cap_binds_below_speed": params.cfl_number * support_radius(d) / params.max_time_step,
        "steps": steps, "particle_steps": float(counts.sum()),
        "domain_half_width": params.domain_half_width,
        "memory": {"expected_particles": expected,
                   "bytes_per_slot": capacity.slot_bytes(params.max_neighbours),
                   "needed_bytes": needed, "available_here_bytes": capacity.available_memory(),
                   "refused_here": refused_here, "gpu_memory_bytes": GPU_MEMORY,
                   "fits_gpu": needed <= GPU_MEMORY},
        "snapshots": {"count": len(snapshots), "bytes": SNAPSHOT_BYTES * float(sum(snapshot_lava))},
    }


def project() -> dict:
    performance_file = RESULTS / "performance.json"
    performance = json.loads(performance_file.read_text())
    rows = [r for r in performance["scaling"] if ROW_RANGE[0] <= r["particles"] <= ROW_RANGE[1]]
    per_particle_step = {r["particles"]: r["time_per_step"] / r["particles"] for r in rows}
    largest = max(rows, key=lambda r: r["particles"])
    central = per_particle_step[largest["particles"]]
    low, high = min(per_particle_step.values()), max(per_particle_step.values())
    profile = performance["phases"]["0.025"]
    pairs = profile["neighbour_pairs"] / profile["particles"]
    pass_bytes = PASS_BYTES_PER_PAIR * pairs + profile["bytes_per_particle"]["state"]
    step_bytes = pass_bytes * largest["passes_per_step"]  # per particle-step
    host_bandwidth = step_bytes * largest["particles"] / largest["time_per_step"]
    scenes = {name: project_scene(path, overrides) for name, (path, overrides) in SCENES.items()}
    model1 = scenes["model1"]  # the paper's rate: its model 1 over our emitter's particle-steps
    paper_wall = PAPER_SECONDS_PER_STEP * model1["steps"] / model1["particle_steps"]
    for scene in scenes.values():
        ps, steps = scene["particle_steps"], scene["steps"]
        scene["this_machine_s"] = {"central": ps * central, "low": ps * low, "high": ps * high}
        scene["paper_rate_s"] = ps * paper_wall
        scene["gpu_modelled_s"] = {
            "low": ps * step_bytes / GPU_BANDWIDTH[1] + steps * GPU_STEP_OVERHEAD[1],
            "high": ps * step_bytes / GPU_BANDWIDTH[0] + steps * GPU_STEP_OVERHEAD[0]}
    return {
        "commit": git("rev-parse", "--short", "HEAD"),
        "sources": {"performance.json": git("log", "-1", "--format=%h", "--",
                                            str(performance_file)),
                    "paper_seconds_per_step": PAPER_SECONDS_PER_STEP},
        "this_machine": {"cores": HOST_CORES,
                         "rows": [{"particles": r["particles"],
                                   "time_per_step": r["time_per_step"],
                                   "passes_per_step": r["passes_per_step"],
                                   "us_per_particle_step": 1e6 * per_particle_step[r["particles"]]}
                                  for r in rows],
                         "us_per_particle_step": {"central": 1e6 * central, "low": 1e6 * low,
                                                  "high": 1e6 * high},
                         "central_row": largest["particles"]},
        "paper": {"cores": PAPER_CORES, "us_per_particle_step": 1e6 * paper_wall,
                  "core_us_per_particle_step": 1e6 * paper_wall * PAPER_CORES},
        "gpu_model": {"measured": False, "pairs_per_particle": pairs,
                      "bytes_per_particle_pass": pass_bytes,
                      "passes_per_step": largest["passes_per_step"],
                      "bytes_per_particle_step": step_bytes,
                      "host_bytes_per_second": host_bandwidth,
                      "assumed_bandwidth": list(GPU_BANDWIDTH),
                      "assumed_step_overhead_s": list(GPU_STEP_OVERHEAD),
                      "us_per_particle_step": [1e6 * step_bytes / b for b in GPU_BANDWIDTH[::-1]]},
        "scenes": scenes,
    }


def hours(seconds: float) -> str:
    h = seconds / 3600
    return f"{h:,.1f} h" if h < 48 else f"{h:,.0f} h ({h / 24:.1f} days)"


def main() -> None:
    result = project()
    machine, gpu = result["this_machine"], result["gpu_model"]
    print(f"this machine ({machine['cores']} cores), µs per particle-step from performance.json "
          f"({result['sources']['performance.json']}):")
    for row in machine["rows"]:
        print(f"  N = {row['particles']}: {row['us_per_particle_step']:.2f} µs "
              f"({row['passes_per_step']:.0f} passes a step)")
    print(f"the paper: {result['paper']['us_per_particle_step']:.3f} µs per particle-step on "
          f"{result['paper']['cores']} cores ({result['paper']['core_us_per_particle_step']:.2f} "
          "core-µs)")
    print(f"one GPU, NOT MEASURED: {gpu['bytes_per_particle_step'] / 1e3:.1f} kB per "
          f"particle-step at {gpu['assumed_bandwidth'][0] / 1e12:g}-"
          f"{gpu['assumed_bandwidth'][1] / 1e12:g} TB/s: {gpu['us_per_particle_step'][0]:.3f}-"
          f"{gpu['us_per_particle_step'][1]:.3f} µs (this machine moves "
          f"{gpu['host_bytes_per_second'] / 1e9:.1f} GB/s by the same count)")
    for name, s in result["scenes"].items():
        m, here, g = s["memory"], s["this_machine_s"], s["gpu_modelled_s"]
        print(f"\n{name} at d = {s['particle_diameter']:g} m to {s['end_time']:g} s: "
              f"{s['particles_final']:,} particles at the end ({s['flux']:.2f} m³/s over "
              f"{s['particle_volume']:g} m³), {s['particles_mean']:,.0f} on average; "
              f"{s['steps']:,} steps (the {s['max_time_step']:g} s cap binds below "
              f"{s['cap_binds_below_speed']:g} m/s); {s['particle_steps']:.3g} particle-steps")
        print(f"  this machine: {hours(here['central'])} (range {hours(here['low'])} to "
              f"{hours(here['high'])})")
        print(f"  the paper's rate: {hours(s['paper_rate_s'])} on {result['paper']['cores']} cores")
        print(f"  one GPU, modelled: {hours(g['low'])} to {hours(g['high'])}")
        print(f"  memory: {m['needed_bytes'] / 2**30:.1f} GiB for {m['expected_particles']:,} "
              f"slots; refused here: {'yes' if m['refused_here'] else 'no'} "
              f"({m['available_here_bytes'] / 2**30:.1f} GiB available now); snapshots "
              f"{s['snapshots']['count']} x, {s['snapshots']['bytes'] / 1e9:.1f} GB")
    RESULTS.mkdir(parents=True, exist_ok=True)
    out = RESULTS / "paper_resolution_projection.json"
    out.write_text(json.dumps(result, indent=2))
    print(f"\n{out}")


if __name__ == "__main__":
    main()
