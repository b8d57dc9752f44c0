"""The dam break against its time step: does the front converge as Δt falls?

    python benchmarks/dam_break_dt.py [--diameters 0.05 0.025] [--cfl 0.025 0.05 0.1 0.2 0.3]
                                      [--output dam_break_dt]

For each particle diameter d and each ``cfl_number`` (Δt ≤ cfl_number · r / max|v|, r = 2d; the
cap of 0.02 s kept) it runs the dam break to t = 2.915 s in a fresh process
(``dam_break.run_lava_taichi``) and records the steps, the mean Δt, the front error as the paper
defines it (the outermost particle against Huppert's R_N), the profile error, and the radius of
the 10th and 100th outermost particles and of the 99th percentile against R_N: what separates
the bulk of the current from its leading rim. Writes benchmarks/results/STEM.json and STEM.png.
"""

from __future__ import annotations

import argparse
import json

from dam_break import RESULTS, run_lava_taichi

from lava_taichi.viz.figures import pyplot, save

MEASURES = {"front_error": "outermost particle", "rank_10_error": "10th outermost",
            "rank_100_error": "100th outermost", "percentile_99_error": "99th percentile"}


def plot(rows: list[dict], path) -> None:
    plt = pyplot()
    diameters = sorted({r["particle_diameter"] for r in rows}, reverse=True)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for d, colour in zip(diameters, plt.cm.tab10.colors):
        mine = sorted((r for r in rows if r["particle_diameter"] == d), key=lambda r: r["mean_dt"])
        dt = [r["mean_dt"] for r in mine]
        for (key, label), style in zip(MEASURES.items(), ("-o", "--s", ":^", "-.v")):
            axes[0].plot(dt, [100 * r[key] for r in mine], style, color=colour,
                         label=f"d = {d:g} m, {label}")
        axes[1].plot(dt, [100 * r["profile_error"] for r in mine], "-o", color=colour,
                     label=f"d = {d:g} m")
    axes[0].axhline(0.0, color="k", lw=0.6)
    for ax, title in zip(axes, ("radius against Huppert's R_N (%)", "profile error (%)")):
        ax.set_xscale("log")
        ax.set_xlabel("mean time step of the run (s)")
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("Dam break at t = 2.915 s against the time step (cfl_number varied)")
    save(fig, path)


def table(rows: list[dict]) -> str:
    lines = ["| d (m) | cfl_number | steps | mean dt (s) | wall time (s) | outermost particle | "
             "10th | 100th | 99th percentile | profile error |", "|---" * 10 + "|"]
    for r in rows:
        lines.append(f"| {r['particle_diameter']:g} | {r['cfl_number']:g} | {r['steps']} | "
                     f"{r['mean_dt']:.4f} | {r['wall_time']:.1f} | "
                     + " | ".join(f"{100 * r[key]:+.2f} %" for key in MEASURES)
                     + f" | {100 * r['profile_error']:.2f} % |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--diameters", type=float, nargs="+", default=[0.05, 0.025])
    parser.add_argument("--cfl", type=float, nargs="+", default=[0.025, 0.05, 0.1, 0.2, 0.3])
    parser.add_argument("--output", default="dam_break_dt", help="result file stem")
    args = parser.parse_args()
    rows = []
    for d in args.diameters:
        for cfl in args.cfl:
            run = run_lava_taichi(d, {"cfl_number": cfl})
            run["cfl_number"] = cfl
            run["mean_dt"] = run["time"] / run["steps"]
            rows.append(run)
            print(table([run]).splitlines()[-1], flush=True)
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / f"{args.output}.json").write_text(json.dumps(rows, indent=2))
    plot(rows, RESULTS / f"{args.output}.png")
    print(table(rows))


if __name__ == "__main__":
    main()
