"""The rules the package's folders stand for: setup never loads Taichi; analysis and viz read
datasets, never solver objects; the command line tells a user's mistake from a bug."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

from lava_taichi import cli
from lava_taichi.errors import LavaTaichiError

PACKAGE = Path(__file__).resolve().parents[1] / "lava_taichi"


def imported_modules(path: Path) -> set[str]:
    """Every module a source file imports, relative imports resolved to ``lava_taichi.X``."""
    package = ".".join(path.relative_to(PACKAGE.parent).with_suffix("").parts[:-1])
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = package.split(".")
            if node.level:
                base = base[:len(base) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module
            found.add(module)
            found.update(f"{module}.{alias.name}" for alias in node.names)
    return found


def test_setup_never_loads_taichi():
    code = ("import sys, lava_taichi.setup.scene, lava_taichi.setup.dem, "
            "lava_taichi.setup.synthetic_volcanoes, lava_taichi.setup.sampling, "
            "lava_taichi.setup.vents, lava_taichi.setup.solids, lava_taichi.parameters; "
            "print('taichi' in sys.modules)")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True)
    assert result.stdout.strip() == "False"


@pytest.mark.parametrize("folder", ["setup", "analysis", "viz"])
def test_setup_analysis_and_viz_never_import_the_solver(folder):
    for path in (PACKAGE / folder).glob("*.py"):
        solver = {m for m in imported_modules(path) if m.startswith("lava_taichi.solver")
                  or m == "taichi"}
        assert not solver, f"{path.name} imports {sorted(solver)}"


@pytest.mark.parametrize("error, status", [(LavaTaichiError("this went wrong"), 2),
                                           (KeyError("a bug"), None)])
def test_the_command_line_prints_a_users_mistake_in_one_line_and_lets_bugs_through(
        error, status, capsys, monkeypatch):
    def handler(args):
        raise error

    monkeypatch.setattr(cli, "_parameters", handler)  # the handler of `lava-taichi parameters`
    if status is None:
        with pytest.raises(KeyError):
            cli.main(["parameters"])
    else:
        assert cli.main(["parameters"]) == status
        assert capsys.readouterr().err == "lava-taichi: error: this went wrong\n"


def test_only_the_sweep_needs_dask():
    """Dask is the ``sweep`` extra: where it is installed, xarray imports dask.array and
    dask.distributed at a run's first Dataset and first to_netcdf (0.42 s of a dam break that
    takes 5.8 s without it), so the plain install must not bring it and no folder but the
    study's imports it."""
    import tomllib

    from packaging.requirements import Requirement

    project = tomllib.loads((PACKAGE.parent / "pyproject.toml").read_text())["project"]
    names = {Requirement(d).name for d in project["dependencies"]}
    assert not {"dask", "distributed"} & names
    assert any(d.startswith("distributed") for d in project["optional-dependencies"]["sweep"])
    for path in PACKAGE.rglob("*.py"):
        if path.parent.name != "study":
            dask = {m for m in imported_modules(path) if m.split(".")[0] in ("dask", "distributed")}
            assert not dask, f"{path.relative_to(PACKAGE)} imports {sorted(dask)}"
