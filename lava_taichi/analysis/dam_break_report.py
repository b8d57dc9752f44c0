"""The dam-break report: errors against Huppert (1982), a profile plot and a render of the end,
read from the run directory."""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import xarray as xr

from ..runs.run_directory import RunDirectory, read_snapshot
from ..viz.figures import pyplot, save
from . import huppert


def measure(ds: xr.Dataset, params: Mapping) -> huppert.Profile:
    """The lava of a snapshot against Huppert's solution at its time."""
    return huppert.measure(ds.position.values, float(ds.time), ds.attrs["particle_diameter"],
                           params["density"], params["viscosity"], params["gravity"],
                           params["annulus_width"])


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


def write_report(out) -> dict:
    """dam_break.json, profile.png and final_state.png for the run in ``out`` (its last
    snapshot)."""
    from ..viz.render import frame_for, render_dataset, run_info

    directory = RunDirectory(out)
    final = read_snapshot(directory.snapshot_paths()[-1])
    params = {name: entry["value"] for name, entry in directory.params().items()}
    profile = measure(final, params)
    summary = {
        "time": profile.time, "particles": len(final.particle), "steps": int(final.attrs["step"]),
        "front": profile.front, "front_analytic": profile.front_analytic,
        "front_error": profile.front_error, "profile_error": profile.profile_error,
    }
    (directory.path / "dam_break.json").write_text(json.dumps(summary, indent=2))
    plot_profile(profile, directory.path / "profile.png")
    render_dataset(final, frame_for([final], "height", run_info(directory)),
                   directory.path / "final_state.png")
    print(f"front {profile.front:.3f} m (R_N {profile.front_analytic:.3f} m, "
          f"{100 * profile.front_error:+.2f} %), profile error {100 * profile.profile_error:.2f} %")
    return summary
