"""Rendering speed: frames per second against particle count (offscreen, software OpenGL).

    python benchmarks/render.py [--counts 1e3 1e4 1e5 3e5] [--size 1200x800]

Renders synthetic snapshots (a dome of lava coloured by crystal fraction over a floor) with the
same code path as ``lava-taichi render``; medians of a few frames per count. Writes
benchmarks/results/render.json and render.png and prints the README table.
"""

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import xarray as xr

from lava_taichi.viz.figures import pyplot, save
from lava_taichi.viz.render import frame_for, render_dataset

ROOT = Path(__file__).resolve().parents[1]



def dome(count: int, rng) -> xr.Dataset:
    d = (2 * np.pi / 3 / count) ** (1 / 3)  # a half-ball of radius 1 m holding `count` particles
    x = rng.uniform(-1, 1, (4 * count, 3))
    x[:, 2] = np.abs(x[:, 2])
    x = x[np.linalg.norm(x, axis=1) <= 1][:count]
    phi = 0.6 + 0.23 * (np.linalg.norm(x, axis=1) > 1 - 3 * d)
    ds = xr.Dataset({"position": (("particle", "axis"), x),
                     "velocity": (("particle", "axis"), np.zeros_like(x)),
                     "crystal_fraction": ("particle", phi)}, coords={"axis": ["x", "y", "z"]})
    ds["time"] = xr.DataArray(3600.0)
    ds.attrs["particle_diameter"] = d
    return ds


def plot(rows: list[dict], path: Path) -> None:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.loglog([r["particles"] for r in rows], [r["seconds_per_frame"] for r in rows], "o-")
    ax.set_xlabel("particles")
    ax.set_ylabel("seconds per frame")
    width, height = rows[0]["size"]
    ax.set_title(f"Offscreen pyvista render ({width}x{height}), software OpenGL, 2 cores")
    ax.grid(True, which="both", alpha=0.3)
    save(fig, path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--counts", type=float, nargs="+", default=[1e3, 1e4, 1e5, 3e5])
    parser.add_argument("--size", default="1200x800")
    parser.add_argument("--frames", type=int, default=3)
    args = parser.parse_args()
    size = tuple(int(v) for v in args.size.split("x"))
    rng = np.random.default_rng(0)
    rows = []
    with tempfile.TemporaryDirectory() as work:
        for count in map(int, args.counts):
            ds = dome(count, rng)
            frame = frame_for([ds], "crystal_fraction",
                              {"planes": [{"point": [0, 0, 0], "normal": [0, 0, 1]}]},
                              window_size=size)
            times = []
            for k in range(args.frames + 1):
                started = time.perf_counter()
                render_dataset(ds, frame, Path(work) / f"{count}_{k}.png")
                times.append(time.perf_counter() - started)
            seconds = statistics.median(times[1:])  # the first frame loads the renderer
            rows.append({"particles": count, "seconds_per_frame": seconds,
                         "frames_per_second": 1 / seconds, "size": list(size)})
            print(f"{count} particles: {seconds:.2f} s per frame", flush=True)
    out = ROOT / "benchmarks" / "results"
    out.mkdir(parents=True, exist_ok=True)
    (out / "render.json").write_text(json.dumps(rows, indent=2))
    plot(rows, out / "render.png")
    print(f"\n| particles | s per frame ({size[0]}x{size[1]}) | frames per second |")
    print("|---|---|---|")
    for r in rows:
        print(f"| {r['particles']} | {r['seconds_per_frame']:.2f} | {r['frames_per_second']:.2f} |")


if __name__ == "__main__":
    main()
