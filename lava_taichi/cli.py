"""``lava-taichi``: the command line, a thin layer over the Python API.

Each subcommand's handler parses and checks its options, then calls the API; a user's mistake
is a ``LavaTaichiError`` and prints as one line (``main``). The help users read is plain text
(``DESCRIPTION``, ``epilog``, each subcommand's summary and examples), not this docstring.
"""

from __future__ import annotations

import argparse
import atexit
import os
import sys
import textwrap
from pathlib import Path

from . import parameters
from .analysis.slice_plane import SLAB_DIAMETERS
from .errors import LavaTaichiError, RunDirectoryError, RunInterrupted, UsageError
from .runs import health
from .runs.report_worker import ReportWorker
from .setup.scene import load_script
from .setup.scene_script import build_scene, preset, presets


def _run(args) -> int:
    _check_view_options(args)
    if args.resume:
        return _resume(args)
    if not args.scene:
        raise UsageError("give a scene script, or --resume DIR")
    script = load_script(args.scene)
    overrides = parameters.parse_assignments(args.set)
    if args.preset:
        overrides = {**preset(script, args.preset), **overrides}
    params = parameters.resolve(script.PARAMETERS, overrides)
    scene = build_scene(script, params)
    if args.view:
        return _watch(scene, args.field)
    out = Path(args.out) if args.out else Path("runs") / Path(args.scene).stem
    from .runs.runner import run  # imports Taichi: only after the parameters are valid

    worker = ReportWorker() if hasattr(script, "report") else None  # imports while the run steps
    try:
        simulation = run(scene, out, progress=not args.quiet, script=args.scene,
                         overrides=overrides)
    except BaseException:
        if worker is not None:
            worker.close(wait=False)
        raise
    if worker is not None:
        worker.draw(args.scene, out)
    print(f"{simulation.steps} steps to t = {simulation.time:g} s; output in {out}")
    print("\n".join(health.describe(simulation.health)))
    return 0


def _resume(args) -> int:
    """``run --resume DIR [--set end_time=T]``: the run in DIR, continued as it was started."""
    if args.out or args.preset:
        raise UsageError("--resume continues the run in its own folder with its own parameters: "
                         "it does not go with --out or --preset")
    from .runs.runner import resume

    simulation = resume(args.resume, progress=not args.quiet,
                        assignments=parameters.parse_assignments(args.set), script=args.scene)
    print(f"resumed: {simulation.steps} steps to t = {simulation.time:g} s; output in "
          f"{args.resume}")
    print("\n".join(health.describe(simulation.health)))
    return 0


def _parameters(args) -> int:
    if not args.scene:
        print(parameters.markdown_table())
        return 0
    script = load_script(args.scene)
    known = presets(script)
    listed = "The scene has no presets."
    if known:  # each preset checked before anything is printed
        listed = (f"Presets (lava-taichi run {args.scene} --preset NAME) and the values they "
                  f"set:\n\n{parameters.presets_table(script.PARAMETERS, known)}")
    print(parameters.markdown_table(parameters.resolve(script.PARAMETERS)) + "\n\n" + listed)
    return 0


def _numbers(text: str, option: str, separator: str, count: int, kind=float) -> tuple:
    try:
        values = tuple(kind(v) for v in text.split(separator))
    except ValueError:
        values = ()
    if len(values) != count:
        raise UsageError(f"{option} takes {count} numbers separated by {separator!r}, got {text!r}")
    return values


def _slice_plane(args, first_snapshot):
    """The slice plane of the command line, or the default one through vent or lava centre."""
    from .analysis.slice_plane import SlicePlane, default_plane, slab_thickness
    from .runs.run_directory import RunDirectory
    from .viz.render import run_info

    info = run_info(RunDirectory(args.run))
    thickness = args.slab or slab_thickness(info.get("particle_diameter", 0.05))
    if args.plane_point or args.plane_normal:
        if not (args.plane_point and args.plane_normal):
            raise UsageError("--plane-point and --plane-normal go together")
        return SlicePlane(_numbers(args.plane_point, "--plane-point", ",", 3),
                          _numbers(args.plane_normal, "--plane-normal", ",", 3), thickness)
    return default_plane(first_snapshot, thickness, info.get("vent"))


def _render(args) -> int:
    from .runs.run_directory import RunDirectory, read_snapshot
    from .viz.render import render_run

    width, height = _numbers(args.size.lower(), "--size", "x", 2, int)
    plane = None
    if args.slice:
        plane = _slice_plane(args, read_snapshot(RunDirectory(args.run).snapshot_paths()[0]))
    result = render_run(args.run, args.out, args.field, args.view, (width, height), plane,
                        movie=not args.no_movie, workers=args.workers, progress=not args.quiet,
                        surface=args.surface, clim=args.clim)
    low, high = result["clim"]
    print(f"{len(result['frames'])} frames coloured by {result['field']} from {low:.3g} to "
          f"{high:.3g}" + ("" if args.clim else " (its 2nd to 98th percentile; --clim sets it)")
          + (f"; movie {result['movie']}" if "movie" in result else ""))
    for name, error in result["failures"].items():
        print(f"lava-taichi: {name} not rendered: {error}", file=sys.stderr)
    return 1 if result["failures"] else 0


def _slice(args) -> int:
    from .analysis.slicing import analyse, default_field, describe, plot_analysis
    from .runs.run_directory import RunDirectory, read_snapshot

    directory = RunDirectory(args.run)
    paths = directory.snapshot_paths()
    if not paths:
        raise RunDirectoryError(f"{directory.path} holds no snapshots")
    if args.snapshot is not None and not 0 <= args.snapshot < len(paths):
        raise UsageError(f"{directory.path} has snapshots 0 to {len(paths) - 1}, not "
                         f"{args.snapshot}")
    path = paths[-1] if args.snapshot is None else paths[args.snapshot]
    ds = read_snapshot(path)
    if not ds.sizes.get("particle"):
        with_lava = [p.stem for p in paths if read_snapshot(p).sizes.get("particle")]
        later = f"slice one that has, e.g. --snapshot {int(with_lava[-1])}" if with_lava else \
            "none of its snapshots has any yet: run it longer"
        raise UsageError(f"snapshot {path.stem} (t = {float(ds['time']):g} s) holds no lava yet "
                         f"(a vent's first snapshots are empty); {later}")
    if args.min_contrast is not None and args.threshold is not None:
        raise UsageError("--min-contrast is the noise floor of the contrast rule; a fixed "
                         "--threshold has none")
    out = Path(args.out) if args.out else directory.path / "slices"
    if args.across is not None:
        return _slice_across(args, directory, path.stem, ds, out)
    plane = _slice_plane(args, ds)
    result = analyse(ds, plane, args.field or default_field(ds), args.threshold,
                     directory.params()["particle_diameter"]["value"],
                     min_contrast=args.min_contrast)
    return _write_slice(result, out / f"slice_{path.stem}", plot_analysis, describe)


def _slice_across(args, directory, stem: str, ds, out: Path) -> int:
    """``slice DIR --across N``: N sections across the flow down its path."""
    from .analysis.across import across, describe_across, plot_across
    from .viz.render import run_info

    if args.plane_point or args.plane_normal:
        raise UsageError("--across takes its sections normal to the flow's path: it does not go "
                         "with --plane-point or --plane-normal")
    result = across(ds, args.across, directory.params()["particle_diameter"]["value"],
                    args.field, args.threshold, args.min_contrast,
                    run_info(directory).get("vent"), args.slab)
    return _write_slice(result, out / f"across_{stem}", plot_across, describe_across)


def _write_slice(result, stem: Path, plot, describe) -> int:
    """Write a slice's result as STEM.nc and its figure as STEM.png, and print its summary."""
    from .runs.run_directory import write_dataset

    stem.parent.mkdir(parents=True, exist_ok=True)
    write_dataset(result, stem.with_suffix(".nc"))
    plot(result, stem.with_suffix(".png"))
    print("\n".join(describe(result)))
    print(f"results in {stem.parent}")
    return 0


def _check_view_options(args) -> None:
    if args.field and not args.view:
        raise UsageError("--field colours the --view window; give --view too")
    if args.view and (args.resume or args.out):
        raise UsageError("--view steps the scene in a window and writes nothing: it does not go "
                         "with --resume or --out")


def _watch(scene, field: str | None) -> int:
    """``run SCENE --view``: the scene stepped in a Taichi GGUI window; nothing is written."""
    from .runs.live_window import watch, window_problem

    problem = window_problem()
    if problem:
        raise LavaTaichiError(f"--view opens a Taichi GGUI window, which cannot open here "
                              f"({problem}); run without --view, then look at the run with "
                              "lava-taichi view DIR --html FILE or lava-taichi render DIR")
    from .solver.simulation import Simulation

    simulation = Simulation(scene)
    watch(simulation, scene.params.end_time, field)
    print(f"preview: {simulation.steps} steps to t = {simulation.time:g} s; nothing written "
          "(run without --view for a run directory)")
    return 0


def _view(args) -> int:
    from .runs.run_directory import RunDirectory, read_snapshot
    from .viz.viewer import export_html, open_viewer

    width, height = _numbers(args.size.lower(), "--size", "x", 2, int)
    options = {"field": args.field, "view": args.view, "window_size": (width, height),
               "clim": args.clim,
               "surface": args.surface}
    if args.slice:
        paths = RunDirectory(args.run).snapshot_paths()
        if not paths:
            raise RunDirectoryError(f"{args.run} holds no snapshots")
        options["slice_plane"] = _slice_plane(args, read_snapshot(paths[-1]))
    if args.html:
        out = export_html(args.run, args.html, args.snapshot, args.time, **options)
        print(f"interactive page {out}: one snapshot to turn and zoom in a browser (the time "
              "slider and the slice plane are the window's)")
        return 0
    if args.snapshot is not None or args.time is not None:
        raise UsageError("--snapshot and --time choose the snapshot of --html; the window has a "
                         "time slider")
    open_viewer(args.run, **options)
    return 0


def _export(args) -> int:
    from .runs.export import export_surface_vtk, export_vtk

    print(f"ParaView collection: {export_vtk(args.run, args.out)}")
    if args.surface:
        print(f"ParaView collection of the surface: {export_surface_vtk(args.run, args.out)}")
    return 0


def _sweep(args) -> int:
    from .study import spec as sweep_spec
    from .study.sweep import sweep

    if args.spec.endswith(".toml"):
        if args.grid or args.zip or args.preset:
            raise UsageError("a sweep file holds its own grid, zip and preset; give --set only")
        spec = sweep_spec.from_file(args.spec, args.set)
    else:
        spec = sweep_spec.from_command_line(args.spec, args.grid, args.zip, args.set, args.preset)
    study = sweep(spec, args.out, args.scheduler, args.cores_per_run, args.retry_failed,
                  progress=not args.quiet)
    states = [study.state(run) for run in study.runs]
    print(f"{states.count('done')} of {len(states)} runs done, {states.count('failed')} failed; "
          f"summary in {study.path / 'summary.nc'}")
    for run, state in zip(study.runs, states):
        if state == "failed":
            print(f"  {run.name}: {study.status()[run.name].get('error', '')}")
    unfinished = [state for state in states if state != "done"]
    if unfinished and "failed" not in unfinished:
        print(f"{len(unfinished)} runs unfinished (interrupted): run the same sweep again to "
              "resume them")
    return 0 if not unfinished else 1


def _montage(args) -> int:
    from .viz.montage import montage

    width, height = _numbers(args.size.lower(), "--size", "x", 2, int)
    result = montage(args.sweep, args.time, args.field, args.out, (width, height),
                     movie=not args.no_movie, progress=not args.quiet, view=args.view)
    print(f"montage {result['image']}" + (f"; movie {result['movie']}" if "movie" in result else ""))
    return 0


def _add_slice_options(parser) -> None:
    parser.add_argument("--plane-point", metavar="X,Y,Z", help="a point of the slice plane (m)")
    parser.add_argument("--plane-normal", metavar="NX,NY,NZ", help="normal of the slice plane")
    parser.add_argument("--slab", type=float, help="slab thickness (m; default "
                        f"{SLAB_DIAMETERS:g} particle diameters)")


def _add_picture_options(parser, picture: str) -> None:
    """The options ``render`` and ``view`` share (``picture``: "image" or "window")."""
    parser.add_argument("run", help="run directory")
    parser.add_argument("--field", help="colouring field: crystal_fraction (default where "
                        "present, else speed), viscosity, age, speed, height")
    parser.add_argument("--clim", nargs=2, type=float, metavar=("LOW", "HIGH"),
                        help="colour range (default: the field's 2nd to 98th percentile over "
                        "the run, so that one spike does not set it)")
    parser.add_argument("--view", default="oblique", help="camera: oblique, top or side")
    parser.add_argument("--size", default="1200x800",
                        help=f"{picture} size WIDTHxHEIGHT (pixels)")
    parser.add_argument("--slice", action="store_true", help="only the slab of particles at the "
                        "slice plane (default: through the vent or the lava's centre, along the "
                        "flow)")
    parser.add_argument("--surface", action="store_true",
                        help="the lava's free surface (reconstructed with splashsurf) instead of "
                        "its particles; with --slice the plane cuts the surface and its outline "
                        "is drawn in red around the slab's particles")
    _add_slice_options(parser)


DESCRIPTION = ("SPH lava flows and domes in 3-D: run a scene script, then render, view, slice "
               "or export its run folder, or sweep a scene's parameters.")
EXAMPLES = (
    ("lava-taichi run scenes/dam_break.py", "the dam-break demo, into runs/dam_break"),
    ("lava-taichi run scenes/model3_crystal_dome.py --preset preview --out runs/dome",
     "a scene's coarse preview"),
    ("lava-taichi render runs/dam_break --field speed", "frames and a movie, in DIR/renders"),
    ("lava-taichi slice runs/dome", "carapace, core and tubes in a vertical slice"),
    ("lava-taichi sweep scenes/vent_on_plane.py --grid viscosity=1e2,1e3,1e4 --out runs/sweep",
     "one run per value"),
)

QUIET = "no progress bar (nor, in a log, its lines)"


def scenes_folder() -> Path | None:
    """The ``scenes/`` folder of the repository the package runs from, or None (installed
    elsewhere)."""
    folder = Path(__file__).resolve().parents[1] / "scenes"
    return folder if folder.is_dir() else None


def epilog() -> str:
    """The top-level help's end: examples, and where the scene scripts are."""
    folder = scenes_folder()
    where = f"{folder}: {', '.join(sorted(p.stem for p in folder.glob('*.py')))}" if folder \
        else "list them with ls scenes/"
    scenes = ("A scene is a Python script declaring PARAMETERS and build(params). The project's "
              f"are in the scenes/ folder of its repository ({where}). lava-taichi parameters "
              "SCENE lists a scene's parameters and presets; copy a scene to make your own.")
    return "\n".join(["examples:", *(f"  {command}\n      {what}" for command, what in EXAMPLES),
                      "", "scenes:", textwrap.fill(scenes, 80, initial_indent="  ",
                                                    subsequent_indent="  ",
                                                    break_long_words=False,
                                                    break_on_hyphens=False),
                      "", "Each command has its own help and examples: lava-taichi COMMAND --help."])


def _command(commands, name: str, summary: str, examples: tuple[str, ...]):
    """A subcommand whose --help opens with its summary and ends with its examples."""
    return commands.add_parser(
        name, help=summary, description=textwrap.fill(summary[0].upper() + summary[1:] + ".", 80),
        epilog="examples:\n" + "\n".join(f"  {example}" for example in examples),
        formatter_class=argparse.RawDescriptionHelpFormatter)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="lava-taichi", description=textwrap.fill(DESCRIPTION, 80),
                                     epilog=epilog(),
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True, title="commands",
                                     metavar="COMMAND")
    run = _command(commands, "run", "run a scene script into a run folder (snapshots, "
                   "diagnostics, checkpoints), or continue one", (
                       "lava-taichi run scenes/dam_break.py",
                       "lava-taichi run scenes/model3_crystal_dome.py --preset preview "
                       "--out runs/dome",
                       "lava-taichi run scenes/vent_on_plane.py --set viscosity=1e4 "
                       "--set end_time=5",
                       "lava-taichi run --resume runs/dome --set end_time=86400",
                       "lava-taichi run scenes/dam_break.py --view"))
    run.add_argument("scene", nargs="?", help="path to a scene script, e.g. scenes/dam_break.py")
    run.add_argument("--out", help="output folder (default runs/SCENE)")
    run.add_argument("--preset", help="a named set of parameters of the scene, e.g. preview")
    run.add_argument("--resume", metavar="DIR", help="continue the run in DIR from its checkpoint")
    run.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                     help="override a parameter (repeatable)")
    run.add_argument("--quiet", action="store_true", help=QUIET)
    run.add_argument("--view", action="store_true", help="step the scene in a Taichi GGUI window "
                     "(Vulkan; space pause, s step, q quit); writes nothing")
    run.add_argument("--field", help="with --view: the colouring field, as for render")
    run.set_defaults(handler=_run)
    table = _command(commands, "parameters", "print every parameter with its unit, default, "
                     "range and meaning; with a scene, its own and its presets", (
                         "lava-taichi parameters",
                         "lava-taichi parameters scenes/model3_crystal_dome.py"))
    table.add_argument("scene", nargs="?", help="a scene script: its parameters, with its defaults")
    table.set_defaults(handler=_parameters)

    render = _command(commands, "render", "render a run's snapshots offscreen: PNG frames "
                      "and a movie", (
                          "lava-taichi render runs/dam_break --field speed --view side",
                          "lava-taichi render runs/dome --slice --clim 0.6 0.83",
                          "lava-taichi render runs/dome --surface --out renders/dome"))
    _add_picture_options(render, "image")
    render.add_argument("--out", help="output folder (default DIR/renders)")
    render.add_argument("--no-movie", action="store_true", help="frames only")
    render.add_argument("--workers", type=int, help="rendering processes (default: cores)")
    render.add_argument("--quiet", action="store_true", help=QUIET)
    render.set_defaults(handler=_render)

    view = _command(commands, "view", "look at a run in an interactive window (time slider, "
                    "slice plane), or write it as an HTML page", (
                        "lava-taichi view runs/dam_break",
                        "lava-taichi view runs/dome --html dome.html --time 3600"))
    _add_picture_options(view, "window")
    view.add_argument("--html", metavar="FILE", help="write one snapshot as a self-contained "
                      "interactive HTML page instead (works offscreen)")
    view.add_argument("--snapshot", type=int,
                      help="with --html: snapshot number (default: the last)")
    view.add_argument("--time", type=float, help="with --html: the snapshot nearest this time (s)")
    view.set_defaults(handler=_view)

    slice_ = _command(commands, "slice", "measure the carapace, core and tubes of a dome or "
                      "flow in a vertical slice", (
                          "lava-taichi slice runs/dome",
                          "lava-taichi slice runs/dome --snapshot 10 --field viscosity",
                          "lava-taichi slice runs/model2 --across 8"))
    slice_.add_argument("run", help="run directory")
    slice_.add_argument("--snapshot", type=int, help="snapshot index (default: the last)")
    slice_.add_argument("--field", help="crystal_fraction (default where present), viscosity "
                        "(read as log10 Pa s) or age")
    slice_.add_argument("--threshold", type=float, help="a fixed carapace threshold (crystal "
                        "fraction, log10 Pa s or s; 0.715 is midway between phi0 and phi_eq); "
                        "default: half way from the core's value to the surface's")
    slice_.add_argument("--min-contrast", type=float, help="least surface-core contrast that is "
                        "a carapace (field units; default 0.002 in crystal fraction, 0.01 in "
                        "log10 Pa s, 1%% of the oldest age)")
    slice_.add_argument("--across", type=int, metavar="N", help="N sections across the flow "
                        "instead, evenly spaced down its path (from the vent, through its "
                        "footprint): a table of each section's streams (width, thickness, "
                        "levees, flowing core, channel or tube, roof) and a strip of plots")
    slice_.add_argument("--out", help="output folder (default DIR/slices)")
    _add_slice_options(slice_)
    slice_.set_defaults(handler=_slice)

    export = _command(commands, "export", "export a run for other tools (a ParaView time "
                      "series)", ("lava-taichi export runs/dam_break --surface",))
    export.add_argument("run", help="run directory")
    export.add_argument("--format", choices=("vtk",), default="vtk")
    export.add_argument("--out", help="output folder (default DIR/vtk)")
    export.add_argument("--surface", action="store_true",
                        help="also the lava's free surface: surface_NNNNNN.vtp, closed triangle "
                        "meshes with crystal_fraction, viscosity, age and speed at the vertices, "
                        "in their own collection surface.pvd beside run.pvd (the particles)")
    export.set_defaults(handler=_export)

    sweep = _command(commands, "sweep", "run a parameter study of one scene on Dask (pip install "
                     "'lava_taichi[sweep]'), one run folder per point, with a summary", (
                         "lava-taichi sweep scenes/vent_on_plane.py --grid viscosity=1e2,1e3,1e4 "
                         "--out runs/sweep",
                         "lava-taichi sweep study.toml --out runs/study"))
    sweep.add_argument("spec", help="a scene script, or a sweep file (.toml)")
    sweep.add_argument("--grid", action="append", default=[], metavar="NAME=V1,V2,...",
                       help="values of one swept parameter; several --grid make a grid")
    sweep.add_argument("--zip", action="append", default=[], metavar="NAME=V1,V2,...",
                       help="lists of one length, run side by side (instead of --grid)")
    sweep.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                       help="a parameter of every run (repeatable)")
    sweep.add_argument("--preset", help="a named set of parameters of the scene")
    sweep.add_argument("--out", required=True, help="the sweep folder")
    sweep.add_argument("--scheduler", metavar="ADDRESS",
                       help="a running Dask scheduler, e.g. tcp://host:8786 (default: a "
                       "LocalCluster on this machine)")
    sweep.add_argument("--cores-per-run", type=int,
                       help="cores of each run on the LocalCluster (default: all, one run at a time)")
    sweep.add_argument("--retry-failed", action="store_true", help="run failed runs again")
    sweep.add_argument("--quiet", action="store_true", help=QUIET)
    sweep.set_defaults(handler=_sweep)

    montage = _command(commands, "montage", "draw one labelled render per run of a sweep, in "
                       "a grid", ("lava-taichi montage runs/sweep --field speed",))
    montage.add_argument("sweep", help="sweep folder")
    montage.add_argument("--time", type=float, help="simulated time (s; default: the latest)")
    montage.add_argument("--field", help="colouring field, as for render")
    montage.add_argument("--out", help="output folder (default DIR/montage)")
    montage.add_argument("--size", default="600x400", help="size of one tile WIDTHxHEIGHT")
    montage.add_argument("--view", default="oblique", help="oblique, top or side")
    montage.add_argument("--no-movie", action="store_true", help="the image at --time only")
    montage.add_argument("--quiet", action="store_true", help=QUIET)
    montage.set_defaults(handler=_montage)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.handler(args)
    except RunInterrupted as error:
        print(f"lava-taichi: {error}", file=sys.stderr)
        return 130
    except KeyboardInterrupt:  # before a run's own handler was set (Taichi's start, settling)
        again = "; a run stopped before its first checkpoint starts again with lava-taichi " \
            "run --resume DIR" if args.command == "run" else ""
        print(f"lava-taichi: interrupted{again}", file=sys.stderr)
        return 130
    except LavaTaichiError as error:  # a user's mistake or an unstable run: one line
        print(f"lava-taichi: error: {error}", file=sys.stderr)
        return 2


def entry() -> None:
    """The ``lava-taichi`` command: ``main``, then a quick exit."""
    quick_exit(main())


def run_script(path: str) -> None:
    """``python scenes/NAME.py [--out DIR] [--set ...]``: run that scene script."""
    quick_exit(main(["run", path, *sys.argv[1:]]))


def quick_exit(code: int) -> None:
    """End the process with ``code`` once Taichi is stopped (which writes its offline cache) and
    the atexit handlers have run, without the interpreter's teardown: freeing the modules of
    Taichi, VTK and matplotlib took 0.8 s after every run."""
    backend = sys.modules.get("lava_taichi.backend")
    if backend is not None:
        backend.shutdown()
    atexit._run_exitfuncs()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


if __name__ == "__main__":
    entry()
