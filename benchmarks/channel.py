"""Channels forming in model 2's flow made smaller (scenes/channel_on_slope.py on a plane,
scenes/model2_similar.py on the paper's own flank), measured across the flow.

    python benchmarks/channel.py [--scene NAME] [--set NAME=VALUE ...] [--output NAME]
                                 [--run DIR] [--sections N] [--quick]
                                 [--field viscosity|age|crystal_fraction]

Runs the scene (its defaults: d = 0.05 m, 8 particles through the depth scale, to 90 s; with
--quick the preview's d = 0.1 m; --set as ``lava-taichi run``) into DIR (default
runs/OUTPUT), resumed if DIR holds its checkpoint, then
cuts every snapshot across its flow (lava_taichi.analysis.across, as ``lava-taichi slice DIR
--across N`` does) and records, per snapshot: the flow's length and width, the most streams a
section holds, the share of sections that are a channel or a tube, the levees (width, height
above the channel floor, viscosity), the flowing core (width, area, speed, viscosity) and the
flow's thickness in particle diameters; stiff lava by viscosity, or by age with
``--field age`` (a control run whose viscosity does not rise with age), or by crystal fraction
with ``--field crystal_fraction`` (model 3). Writes
benchmarks/results/OUTPUT.json and OUTPUT.png (default OUTPUT: the scene's name; the measures
against time, and the middle section at four times) and prints the table of
docs/validation/channels.md.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"


def run_scene(scene: str, out: Path, settings: list[str], quick: bool) -> dict:
    """Run the scene into ``out`` (resumed if a checkpoint is there, left as it is if it
    finished); its run.json, with the wall time and health of the whole run."""
    record = out / "run.json"
    if not (record.exists() and "finished" in json.loads(record.read_text())["timing"]):
        command = [sys.executable, "-m", "lava_taichi.cli", "run"]
        command += ["--resume", str(out)] if (out / "params.json").exists() else \
            [str(ROOT / "scenes" / f"{scene}.py"), "--out", str(out)] \
            + (["--preset", "preview"] if quick else []) \
            + [part for setting in settings for part in ("--set", setting)]
        subprocess.run(command, check=True)
    return json.loads(record.read_text())


def cut(ds, d: float, vent: dict | None, sections: int, field: str):
    """``across_at_most`` of one snapshot; None while the lava is still a pool round the vent
    (no path, or one too short for a section)."""
    from lava_taichi.analysis.across import across_at_most
    from lava_taichi.errors import UsageError

    try:
        return across_at_most(ds, sections, d, field, vent)
    except UsageError:
        return None


def measure(run: Path, sections: int, field: str) -> tuple[list[dict], dict]:
    """Each snapshot's row, and the sections of those that have a path (by snapshot path)."""
    from lava_taichi.runs.run_directory import RunDirectory, read_snapshot
    from lava_taichi.viz.render import run_info

    directory = RunDirectory(run)
    d = directory.params()["particle_diameter"]["value"]
    vent = run_info(directory).get("vent")
    rows, results = [], {}
    for path in directory.snapshot_paths():
        ds = read_snapshot(path)
        particles = int(ds.sizes.get("particle", 0))
        if particles < 100:
            continue
        result = cut(ds, d, vent, sections, field)
        row = {"time": float(ds["time"]), "particles": particles, "path_length": 0.0} \
            if result is None else summarise(result, particles, d)
        rows.append({**row, "snapshot": str(path)})
        if result is not None:
            results[str(path)] = result
    return rows, results


def summarise(result, particles: int, d: float) -> dict:
    """One snapshot's sections in the numbers the table and the figure show: the sweep's
    summary (across_summary) and, over the channels, their levées' and cores' measures."""
    from lava_taichi.analysis.across import across_summary

    channel = result.stream_class.values == "channel"
    sides = channel[..., None].repeat(2, axis=-1)
    pick = lambda name, where: float(np.nanmean(result[name].values[where])) \
        if where.any() else float("nan")  # noqa: E731
    return {
        "time": float(result.attrs["time"]), "particles": particles,
        "path_length": float(result.attrs["path_length"]),
        "mean_width": float(result.attrs["mean_width"]),
        **across_summary(result),
        "thickness_particles": float(np.nanmax(result.stream_thickness.values) / d),
        "levee_width": pick("levee_width", sides),
        "levee_value": pick("levee_value", sides),
        "levee_speed": pick("levee_speed", sides),
        "core_value": pick("core_value", channel),
        "core_width": pick("core_width", channel),
        "core_area": pick("core_area", channel),
        "core_speed": pick("core_speed", channel),
        "core_threshold": float(result.attrs["threshold"]),
    }


LABELS = {"viscosity": "log10 viscosity (Pa s)", "age": "age (s)",
          "crystal_fraction": "crystal fraction"}


def plot(rows: list[dict], results: dict, field: str, title: str, path: Path) -> None:
    """The measures against time (top), and the middle section at four times, one row each at
    one scale, the stiff lava outlined in blue."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import Normalize
    from matplotlib.tri import Triangulation

    measured = [r for r in rows if r.get("path_length", 0) > 0]
    t = np.array([r["time"] for r in measured])
    fig = plt.figure(figsize=(13, 11))
    layout = fig.add_gridspec(5, 2, height_ratios=(2.2, 1, 1, 1, 1))
    ax = fig.add_subplot(layout[0, 0])
    ax.plot(t, [r["channel_fraction"] for r in measured], "C0o-", label="sections a channel")
    ax.plot(t, [r["tube_fraction"] for r in measured], "C3s-", label="sections a tube")
    ax.set_ylim(-0.05, 1.05)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("share of sections")
    ax.legend(fontsize=8)
    ax = fig.add_subplot(layout[0, 1])
    ax.plot(t, [r["levee_height"] for r in measured], "C2^-", label="levee height (m)")
    ax.plot(t, [r["core_speed"] for r in measured], "C4v-", label="core speed (m/s)")
    ax.plot(t, [r["levee_speed"] for r in measured], "C5<-", label="levee speed (m/s)")
    ax.set_xlabel("t (s)")
    ax.set_ylim(bottom=0.0)
    ax.legend(fontsize=8, loc="upper left")
    contrast = ax.twinx()
    contrast.plot(t, [r["levee_value"] - r["core_value"] for r in measured], "C1o-")
    contrast.set_ylabel(f"levee over core (orange), {LABELS[field]}", color="C1")
    contrast.set_ylim(bottom=0.0)
    shown = [measured[int(k)] for k in np.linspace(0, len(measured) - 1, 4).round()]
    cuts = [results[row["snapshot"]] for row in shown]
    d = cuts[0].attrs["particle_diameter"]
    values = np.concatenate([result.section_value.values for result in cuts])
    norm = Normalize(*np.percentile(values, [2, 98]))
    span = max(float(np.abs(result.section_u).max()) for result in cuts) + d
    for j, (row, result) in enumerate(zip(shown, cuts)):
        k = result.sizes["section"] // 2
        mine = result.particle_section.values == k
        u, z = result.section_u.values[mine], result.section_z.values[mine]
        ax = fig.add_subplot(layout[1 + j, :])
        points = ax.scatter(u, z, c=result.section_value.values[mine], s=6, cmap="magma_r",
                            norm=norm, lw=0)
        stiff = result.is_stiff.values[mine].astype(float)
        if 0 < stiff.sum() < len(stiff):
            mesh = Triangulation(u, z)
            corners = np.stack([mesh.x[mesh.triangles], mesh.y[mesh.triangles]], axis=-1)
            sides = np.linalg.norm(corners - np.roll(corners, 1, axis=1), axis=-1)
            mesh.set_mask(sides.max(axis=1) > 2 * d)
            ax.tricontour(mesh, stiff, levels=[0.5], colors="C0", linewidths=1)
        ax.set_xlim(-span, span)
        ax.set_aspect("equal")
        ax.set_ylabel("z (m)")
        ax.set_title(f"t = {row['time']:.0f} s, {float(result.s[k]):.2g} m down the path: "
                     f"{result.stream_class.values[k, 0]}", fontsize=9)
    ax.set_xlabel("u, across the path (m; left looking down it)")
    fig.colorbar(points, ax=fig.axes[3:], fraction=0.02, label=LABELS[field])
    fig.suptitle(f"{title}: sections across the flow (blue: the stiff lava's outline)")
    fig.savefig(path, dpi=72)
    from PIL import Image  # 256 colours: a fifth of the bytes of the thousands of dots

    Image.open(path).convert("RGB").quantize(256).save(path, optimize=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scene", default="channel_on_slope")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE")
    parser.add_argument("--output", help="name of the results and of the run folder")
    parser.add_argument("--run", type=Path, help="run folder (default runs/OUTPUT)")
    parser.add_argument("--field", default="viscosity", choices=tuple(LABELS))
    parser.add_argument("--sections", type=int, default=8)
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    output = args.output or args.scene
    run = args.run or ROOT / "runs" / output
    ran = run_scene(args.scene, run, args.set, args.quick)
    rows, results = measure(run, args.sections, args.field)
    record = {"command": " ".join(sys.argv), "commit": _commit(), "run": str(run),
              "overrides": ran["overrides"], "health": ran["health"],
              "wall_time": ran["timing"]["finished"] - ran["timing"]["started"],
              "sections": args.sections, "field": args.field, "snapshots": rows}
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / f"{output}.json").write_text(json.dumps(record, indent=1))
    if not any(r.get("path_length", 0) > 0 for r in rows):
        print(f"no snapshot of {run} has a path beyond the pool round its vent, so none is cut "
              f"across: the lava stayed a pool or a dome over the vent; slice it along the flow "
              f"with `lava-taichi slice {run}`")
        return
    plot(rows, results, args.field, output, RESULTS / f"{output}.png")
    print(f"| t (s) | particles | length (m) | width (m) | thickness (d) | channel | tube | "
          f"levee h (m) | levee - core (field) | core, levee speed (m/s) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        if r.get("path_length", 0) > 0:
            print(f"| {r['time']:.0f} | {r['particles']} | {r['path_length']:.2f} | "
                  f"{r['mean_width']:.2f} | {r['thickness_particles']:.1f} | "
                  f"{r['channel_fraction']:.2f} | {r['tube_fraction']:.2f} | "
                  f"{r['levee_height']:.2f} | {r['levee_value'] - r['core_value']:.2f} "
                  f"| {r['core_speed']:.3f}, {r['levee_speed']:.3f} |")


def _commit() -> str:
    return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                          text=True).stdout.strip()


if __name__ == "__main__":
    main()
