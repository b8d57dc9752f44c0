"""A run's health: what its diagnostics say over the whole run, in numbers and in plain words.

A run that ends is not a run that is right: a blow-up between two snapshots, lava leaking
through a solid or solvers stuck at their caps leave the last snapshot looking fine. The
summary reads every step's record (``StepRecord``) and the fastest speed in each snapshot, and
``warnings`` says in words what is out of line.
"""

from __future__ import annotations

import statistics

from ..setup.similarity import vent_depth_scale

# what counts as out of line
TRANSIENT_RATIO = 10.0        # fastest speed over the run / fastest at any snapshot
PUSHED_OUT_RATE = 1e-3        # centres put back out of a solid, per particle-step
UNCONVERGED_SHARE = 0.01      # steps whose solvers missed their tolerance after the retries
RETRIED_SHARE = 0.05          # steps that had to be retried with a smaller dt
# lava of constant viscosity fed by a vent whose depth scale (3 mu Q / (rho g))^(1/4) spans
# fewer particles than THIN_DEPTH, at a median step with g dt^2 / d above LARGE_FALL, runs ahead
# on a slope (docs/design/time-stepping.md: a current 2.8 particles deep +11.4 % at 0.51 and
# +7.5 % at 0.16, +4.6 % at 0.026; 4.2 deep within 2.6 % at 0.47). Lava that stiffens (the age
# and crystal laws) thickens beyond the depth scale of its first viscosity, so is not judged.
THIN_DEPTH = 4.0
LARGE_FALL = 0.1

SOLVERS = {"divergence": "max_divergence_iterations", "viscosity": "max_viscosity_iterations",
           "density": "max_density_iterations"}


def summarize(records, params, snapshot_speeds) -> dict:
    """The health figures of a run from its step records and its snapshots' fastest speeds."""
    if not records:
        return {"steps": 0}
    fastest = max(records, key=lambda r: r.max_speed)
    particle_steps = sum(r.particles for r in records)
    last = records[-1]
    depth = vent_depth_scale(params) if params.rheology == "constant" else None
    d = params.particle_diameter
    return {
        "depth_scale": depth,
        "depth_scale_in_d": None if depth is None else depth / d,
        "gravity_time": (d / params.gravity) ** 0.5,  # the step that moves a particle by d/2
        "fall_per_step_in_d": params.gravity * statistics.median(r.dt for r in records) ** 2 / d,
        "steps": len(records),
        "fastest_speed": fastest.max_speed,
        "fastest_speed_time": fastest.time,
        "fastest_snapshot_speed": max(snapshot_speeds, default=0.0),
        "removed": last.removed,
        "removed_below_floor": last.removed_below,
        "pushed_out": last.pushed_out,
        "pushed_out_per_particle_step": last.pushed_out / max(particle_steps, 1),
        "steps_at_cap": {name: sum(getattr(r, f"{name}_iterations") >= params[cap]
                                   for r in records) for name, cap in SOLVERS.items()},
        "retried_steps": sum(r.rejected_steps > 0 for r in records),
        "unconverged_steps": sum(r.unconverged for r in records),
    }


def warnings(summary: dict) -> list[str]:
    """What is out of line, in words (empty for a healthy run)."""
    if not summary.get("steps"):
        return []
    steps, found = summary["steps"], []
    snapshot = summary["fastest_snapshot_speed"]
    if summary["fastest_speed"] > TRANSIENT_RATIO * snapshot:
        ratio = (f"{summary['fastest_speed'] / snapshot:.0f} times the fastest speed in any "
                 f"snapshot ({snapshot:.3g} m/s)") if snapshot > 0 else \
            "while every snapshot shows it at rest or holds none"
        found.append(f"between snapshots the lava moved at up to {summary['fastest_speed']:.3g} "
                     f"m/s (t = {summary['fastest_speed_time']:.6g} s), {ratio}: a transient "
                     "the snapshots do not show")
    if summary["removed_below_floor"]:
        found.append(f"{summary['removed_below_floor']} particles left under the floor of the "
                     "domain: lava leaked through a solid")
    if summary["pushed_out_per_particle_step"] > PUSHED_OUT_RATE:
        found.append(f"particle centres were put back out of a solid "
                     f"{summary['pushed_out_per_particle_step']:.2g} times per particle-step: "
                     "the terrain is coarse or steep for this particle size")
    if summary["unconverged_steps"] > UNCONVERGED_SHARE * steps:
        found.append(f"{summary['unconverged_steps']} of {steps} steps kept a solver above its "
                     "tolerance after three retries: raise its iteration cap or lower "
                     "max_time_step")
    depth = summary.get("depth_scale_in_d")
    if depth is not None and depth < THIN_DEPTH and summary["fall_per_step_in_d"] > LARGE_FALL:
        found.append(f"the vent's depth scale (3 mu Q / (rho g))^(1/4) is {depth:.2g} particles "
                     f"and the median step is long enough for g dt^2 to reach "
                     f"{summary['fall_per_step_in_d']:.2g} of a particle: lava of constant "
                     "viscosity this thin runs ahead on a slope at such steps "
                     "(docs/known-limits.md); use "
                     f"particle_diameter <= {summary['depth_scale'] / THIN_DEPTH:.3g} m "
                     f"({THIN_DEPTH:g} particles through it); max_time_step <= "
                     f"{0.2 * summary['gravity_time']:.3g} s takes part of the error away")
    if summary["retried_steps"] > RETRIED_SHARE * steps:
        found.append(f"{summary['retried_steps']} of {steps} steps had to be retried with a "
                     "smaller dt: lower max_time_step to save the retries")
    return found


def describe(summary: dict) -> list[str]:
    """The summary as the lines the command line prints at the end of a run."""
    if not summary.get("steps"):
        return ["no step was taken"]
    caps = ", ".join(f"{name} {count}" for name, count in summary["steps_at_cap"].items())
    removed = summary["removed"]
    lines = [
        f"fastest speed {summary['fastest_speed']:.3g} m/s (t = "
        f"{summary['fastest_speed_time']:.6g} s); fastest in a snapshot "
        f"{summary['fastest_snapshot_speed']:.3g} m/s",
        f"particles removed: {removed} ({removed - summary['removed_below_floor']} left the "
        f"map window, {summary['removed_below_floor']} under its floor); centres put back out "
        f"of a solid: {summary['pushed_out']} ({summary['pushed_out_per_particle_step']:.2g} "
        "per particle-step)",
        f"steps at a solver's iteration cap: {caps}; retried steps: "
        f"{summary['retried_steps']}; unconverged: {summary['unconverged_steps']} of "
        f"{summary['steps']}",
    ]
    return lines + [f"warning: {text}" for text in warnings(summary)]
