"""``lava-taichi``: the command line, a thin layer over the Python API."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import parameters
from .parameters import ParameterError
from .scene import load_script


def _run(args) -> int:
    script = load_script(args.scene)
    params = parameters.resolve(script.PARAMETERS, parameters.parse_assignments(args.set))
    scene = script.build(params)
    out = Path(args.out) if args.out else Path("runs") / Path(args.scene).stem
    from .runner import run  # imports Taichi: only after the parameters are valid

    simulation = run(scene, out, progress=not args.quiet)
    if hasattr(script, "report"):
        script.report(simulation, out)
    print(f"{simulation.steps} steps to t = {simulation.time:g} s; output in {out}")
    return 0


def _parameters(args) -> int:
    print(parameters.markdown_table())
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="lava-taichi", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser("run", help="run a scene script")
    run.add_argument("scene", help="path to a scene script, e.g. scenes/dam_break.py")
    run.add_argument("--out", help="output folder (default runs/SCENE)")
    run.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                     help="override a parameter (repeatable)")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.set_defaults(handler=_run)
    table = commands.add_parser("parameters", help="print every parameter with unit and range")
    table.set_defaults(handler=_parameters)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.handler(args)
    except (ParameterError, FileNotFoundError, ValueError, RuntimeError) as error:
        print(f"lava-taichi: error: {error}", file=sys.stderr)
        return 2


def run_script(path: str) -> None:
    """``python scenes/NAME.py [--out DIR] [--set ...]``: run that scene script."""
    sys.exit(main(["run", path, *sys.argv[1:]]))


if __name__ == "__main__":
    sys.exit(main())
