"""The dam-break report: errors against Huppert (1982), a profile plot and a render of the end."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from . import huppert
from .figures import pyplot, save


def measure(simulation) -> huppert.Profile:
    p = simulation.params
    return huppert.measure(simulation.positions(), simulation.time, p.particle_diameter, p.density,
                           p.viscosity, p.gravity, p.annulus_width)


def plot_profile(profile: huppert.Profile, path: Path, label: str = "lava_taichi") -> Path:
    plt = pyplot()

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.step(profile.radius, profile.column_height, where="mid", label=label)
    r = np.linspace(0, profile.front_analytic, 400)
    ax.plot(r, huppert.height(r, profile.time, *profile.solution), "k--",
            label="Huppert (1982)")
    ax.axvline(profile.front, color="C1", lw=0.8,
               label=f"simulated front ({100 * profile.front_error:+.1f} %)")
    ax.set_xlim(0, 1.05 * max(profile.front_analytic, profile.front))
    ax.set_xlabel("radius (m)")
    ax.set_ylabel("column height (m)")
    ax.set_title(f"dam break at t = {profile.time:.3f} s: profile error "
                 f"{100 * profile.profile_error:.1f} %")
    ax.legend()
    save(fig, path)
    return path


def write_report(simulation, out) -> dict:
    out = Path(out)
    profile = measure(simulation)
    summary = {
        "time": profile.time, "particles": simulation.particle_count, "steps": simulation.steps,
        "front": profile.front, "front_analytic": profile.front_analytic,
        "front_error": profile.front_error, "profile_error": profile.profile_error,
    }
    (out / "dam_break.json").write_text(json.dumps(summary, indent=2))
    plot_profile(profile, out / "profile.png")
    from .output import RunDirectory
    from .render import frame_for, render_dataset, run_info

    final = simulation.dataset()
    render_dataset(final, frame_for([final], "height", run_info(RunDirectory(out))),
                   out / "final_state.png")
    print(f"front {profile.front:.3f} m (R_N {profile.front_analytic:.3f} m, "
          f"{100 * profile.front_error:+.2f} %), profile error {100 * profile.profile_error:.2f} %")
    return summary
