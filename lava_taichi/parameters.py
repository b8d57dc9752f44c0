"""Every parameter of lava_taichi, declared once: name (as in the paper), SI unit, default, range, meaning.

The same declaration drives ``--set NAME=VALUE`` parsing, the validation error, ``params.json`` and
the parameter catalogue of the docs (docs/reference/parameters.md; ``lava-taichi parameters``
prints it). A scene chooses which parameters it uses and may change their defaults; the solver
parameters belong to every scene.
What only one scene has (a dam break's column, a pool's box, a DEM's path) that scene declares
itself with ``declare`` (``lava-taichi parameters SCENE`` prints a scene's whole table).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from types import MappingProxyType
from typing import Any, Iterable, Mapping

from .errors import ParameterError


@dataclass(frozen=True)
class Parameter:
    name: str
    unit: str
    default: Any
    doc: str
    group: str
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple[str, ...] | None = None
    kind: type = float

    def allowed(self) -> str:
        """The allowed values, as the error message and the docs show them."""
        if self.choices is not None:
            return "one of " + ", ".join(self.choices)
        if self.kind is bool:
            return "true or false"
        if self.kind is str:
            return "text"
        low = "-inf" if self.low is None else _number(self.low)
        high = "inf" if self.high is None else _number(self.high)
        left = "(" if self.low_open or self.low is None else "["
        right = ")" if self.high_open or self.high is None else "]"
        text = f"{left}{low}, {high}{right}"
        return f"{text} {self.unit}" if self.unit else text

    def parse(self, text: str) -> Any:
        """Convert command-line text to a value of this parameter's kind (then validate it)."""
        try:
            if self.kind is bool:
                lowered = text.strip().lower()
                if lowered not in ("true", "false", "1", "0", "yes", "no"):
                    raise ValueError(text)
                value: Any = lowered in ("true", "1", "yes")
            elif self.kind is int:
                number = float(text)
                if number != int(number):
                    raise ValueError(text)
                value = int(number)
            elif self.kind is float:
                value = float(text)
            else:
                value = text
        except ValueError:
            raise self._not_read(text) from None
        return self.validate(value)

    def validate(self, value: Any) -> Any:
        if self.choices is not None:
            if value not in self.choices:
                raise self._error(value)
            return value
        if self.kind is bool:
            if not isinstance(value, bool):
                raise self._error(value)
            return value
        if self.kind is str:
            if not isinstance(value, str):
                raise self._error(value)
            return value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self._error(value)
        if self.kind is int and value != int(value):
            raise self._error(value)
        value = self.kind(value)
        if not math.isfinite(value):
            raise self._error(value)
        if self.low is not None and (value < self.low or (self.low_open and value == self.low)):
            raise self._error(value)
        if self.high is not None and (value > self.high or (self.high_open and value == self.high)):
            raise self._error(value)
        return value

    def _not_read(self, text: str) -> ParameterError:
        """The error for text that is not a value of this kind at all (not out of range)."""
        kind = {bool: "true or false", int: "a whole number"}.get(self.kind, "a number")
        return ParameterError(f"{self.name} = {text!r} is not {kind}: {self.name} must be "
                              f"{self.allowed()} ({self.doc})")

    def _error(self, value: Any) -> ParameterError:
        unit = f" {self.unit}" if self.unit and self.choices is None else ""
        return ParameterError(
            f"{self.name} = {value!r}{unit} is not allowed: {self.name} must be {self.allowed()} "
            f"({self.doc})"
        )


def _number(x: float) -> str:
    return f"{x:g}"


def _p(name, unit, default, doc, group, **kw) -> Parameter:
    return Parameter(name, unit, default, doc, group, **kw)


def declare(name: str, unit: str, default: Any, doc: str, **limits) -> Parameter:
    """A parameter that only one scene has (its geometry), declared in that scene's
    ``PARAMETERS`` in place of a default: ``"box_size": declare("box_size", "m", 0.5, ...)``.
    ``limits``: low, high, low_open, high_open, choices, kind (as ``Parameter``)."""
    return Parameter(name, unit, default, doc, "scene", **limits)


_DECLARATIONS = [
    # --- material ---------------------------------------------------------------------------
    _p("density", "kg m^-3", 2600.0, "rest density of the lava", "material", low=0, low_open=True),
    _p("viscosity", "Pa s", 1e3, "dynamic viscosity of the lava (mu*, the reference value in the "
       "age and crystal laws)", "material", low=0.0, high=1e13),
    _p("boundary_viscosity", "Pa s", 1e12, "dynamic viscosity with which solids enter the "
       "implicit viscosity system (no-slip by viscous friction; 0 = free slip)", "material",
       low=0.0, high=1e15),
    _p("gravity", "m s^-2", 9.81, "magnitude of gravity, acting along -z", "material", low=0.0),
    _p("max_viscosity", "Pa s", 1e12, "cap on the viscosity of any particle (the boundary value); "
       "particles at the cap are counted in the diagnostics", "material", low=0.0, low_open=True,
       high=1e15),
    # --- rheology (the paper's section 4, eq. 11-12) ---------------------------------------------
    _p("rheology", "", "constant", "viscosity law: constant (model 1), age: mu* + alpha t "
       "(model 2), crystal: Costa et al. 2009 with crystallization (model 3)", "rheology",
       choices=("constant", "age", "crystal"), kind=str),
    _p("viscosity_rate", "Pa", 100.0, "alpha of the age law mu = mu* + alpha t", "rheology",
       low=0.0),
    _p("crystal_fraction_initial", "", 0.6, "crystal volume fraction phi0 of lava leaving the vent",
       "rheology", low=0.0, high=1.0, high_open=True),
    _p("crystal_fraction_equilibrium", "", 0.83, "equilibrium crystal fraction phi_eq (eq. 12)",
       "rheology", low=0.0, high=1.0, high_open=True),
    _p("crystal_growth_time", "s", 3 * 86400.0, "crystal growth time tau (eq. 12; 3 days)",
       "rheology", low=0.0, low_open=True),
    _p("critical_crystal_fraction", "", 0.384, "phi* of the Costa et al. (2009) law (eq. 11)",
       "rheology", low=0.0, high=1.0, low_open=True),
    _p("costa_delta", "", 7.24, "delta of eq. 11", "rheology", low=0.0),
    _p("costa_gamma", "", 5.76, "gamma of eq. 11", "rheology", low=0.0),
    _p("costa_xi", "", 4.63e-4, "xi of eq. 11", "rheology", low=0.0, high=1.0, low_open=True,
       high_open=True),
    _p("einstein_coefficient", "", 2.5, "B of eq. 11 (Einstein coefficient)", "rheology",
       low=0.0),
    # --- discretization and solver ------------------------------------------------------------
    _p("particle_diameter", "m", 0.05, "particle diameter d: rest volume d^3, kernel support 2d",
       "solver", low=0.0, low_open=True),
    _p("particle_lattice", "", "bcc", "lattice on which fluid is sampled: bcc (body-centred "
       "cubic, isotropic shear response) or cubic", "solver", choices=("bcc", "cubic"), kind=str),
    _p("max_time_step", "s", 0.02, "upper bound on the time step", "solver", low=0.0,
       low_open=True),
    _p("min_time_step", "s", 1e-7, "smallest time step allowed; needing less stops the run as "
       "unstable", "solver", low=0.0, low_open=True),
    _p("cfl_number", "", 0.1, "CFL number: dt <= cfl_number * support radius / max speed",
       "solver", low=0.0, high=1.0, low_open=True),
    _p("density_tolerance", "", 1e-4, "constant-density solver: mean relative density error "
       "to reach (1e-4 = 0.01 %)", "solver", low=0.0, high=0.1, low_open=True),
    _p("divergence_tolerance", "", 1e-3, "divergence-free solver: mean relative density change "
       "per step to reach (1e-3 = 0.1 %)", "solver", low=0.0, high=0.1, low_open=True),
    _p("max_density_iterations", "", 100, "iteration cap of the constant-density solver",
       "solver", low=1, high=10000, kind=int),
    _p("max_divergence_iterations", "", 100, "iteration cap of the divergence-free solver",
       "solver", low=1, high=10000, kind=int),
    _p("viscosity_tolerance", "", 1e-2, "implicit viscosity: RMS velocity error to reach, as a "
       "fraction of the lava's RMS speed (bounded by the residual, or estimated by the change over "
       "the last 8 iterations)",
       "solver", low=0.0, high=1.0, low_open=True),
    _p("max_viscosity_iterations", "", 100, "iteration cap of the viscosity solve", "solver",
       low=1, high=10000, kind=int),
    _p("gradient_correction", "", False, "pressure solves: correct each pair's kernel gradient "
       "by the particles' moment matrices, so that a hydrostatic load pushes a sheared particle "
       "arrangement straight up, not against its flow (for lava on slopes under about 5 "
       "degrees; a step about 1.5 times dearer)", "solver", kind=bool),
    _p("max_neighbours", "", 64, "capacity of each particle's neighbour list", "solver", low=27,
       high=1024, kind=int),
    _p("arch", "", "cpu", "Taichi backend", "solver", choices=("cpu", "cuda", "vulkan", "gpu"),
       kind=str),
    _p("precision", "", "f64", "floating-point precision of the particle state and solvers",
       "solver", choices=("f32", "f64"), kind=str),
    _p("deterministic", "", False, "run CPU kernels on one thread so that runs and resumed runs "
       "repeat bit for bit (slower)", "solver", kind=bool),
    _p("cpu_threads", "", 0, "CPU threads of the Taichi runtime (0: every core; a sweep gives "
       "each of its parallel runs its share)", "solver", low=0, high=4096, kind=int),
    # --- run control --------------------------------------------------------------------------
    _p("end_time", "s", 1.0, "simulated time at which the run stops (a snapshot is taken "
       "exactly then)", "run", low=0.0, low_open=True),
    _p("snapshot_interval", "s", 0.5, "simulated time between snapshots", "run", low=0.0,
       low_open=True),
    _p("checkpoint_interval", "s", 600.0, "wall-clock time between checkpoints (0: only at the "
       "end and on interruption)", "run", low=0.0),
    _p("render_every", "", 0, "render every n-th snapshot to DIR/renders/ when the run ends "
       "(0: none)", "run", low=0, kind=int),
    # --- vents and terrain (the paper's sections 2 and 4) ---------------------------------------
    _p("vent_x", "m", 0.0, "x of the vent centre (in the terrain's own coordinates)", "vent"),
    _p("vent_y", "m", 0.0, "y of the vent centre (in the terrain's own coordinates)", "vent"),
    _p("vent_radius", "m", 15.0, "radius of the circular vent", "vent", low=0.0, low_open=True),
    _p("vent_velocity", "m s^-1", 0.1, "u_c, velocity of lava through the vent (flux = u_c "
       "pi vent_radius^2)", "vent", low=0.0, low_open=True),
    _p("slope_angle", "degree", 10.0, "tilt of the plane the vent sits in (0 = horizontal)",
       "vent", low=0.0, high=60.0),
    _p("domain_half_width", "m", 1000.0, "half width of the terrain window kept around the "
       "vent; lava leaving it is removed and counted", "vent", low=0.0, low_open=True),
    _p("terrain_size", "m", 8000.0, "edge length of the synthetic terrain map", "terrain",
       low=0.0, low_open=True),
    _p("terrain_cell", "m", 20.0, "grid spacing of the synthetic terrain", "terrain", low=0.0,
       low_open=True),
    _p("terrain_relief", "m", 800.0, "height scale of the synthetic volcano", "terrain", low=0.0,
       low_open=True),
    _p("terrain_roughness", "", 0.08, "small-scale roughness relative to the relief", "terrain",
       low=0.0, high=1.0),
    _p("terrain_seed", "", 1, "random seed of the synthetic terrain", "terrain", low=0, kind=int),
]

CATALOGUE: Mapping[str, Parameter] = MappingProxyType({p.name: p for p in _DECLARATIONS})

SOLVER_PARAMETERS: tuple[str, ...] = tuple(
    p.name for p in _DECLARATIONS if p.group in ("material", "rheology", "solver", "run")
)


class Params(Mapping):
    """Resolved, validated parameter values of one run (read-only, attribute access)."""

    def __init__(self, values: Mapping[str, Any], declarations: Mapping[str, Parameter]):
        self._values = dict(values)
        self.declarations = MappingProxyType(dict(declarations))

    def __getitem__(self, name: str) -> Any:
        return self._values[name]

    def __getattr__(self, name: str) -> Any:
        try:
            return self._values[name]
        except KeyError:
            raise AttributeError(name) from None

    def __iter__(self):
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def as_json(self) -> dict:
        """Every value with its unit and meaning, for params.json."""
        return {
            name: {"value": value, "unit": self.declarations[name].unit,
                   "doc": self.declarations[name].doc}
            for name, value in self._values.items()
        }


class FromParams:
    """Base of a frozen dataclass holding the parameters one part of the solver needs, read once
    from a run's Params by field name: ``Config.from_params(params)``."""

    @classmethod
    def from_params(cls, params: "Params"):
        return cls(**{f.name: params[f.name] for f in fields(cls)})


def resolve(scene_defaults: Mapping[str, Any], overrides: Mapping[str, Any] | None = None) -> Params:
    """Combine the solver parameters, a scene's defaults and user overrides into validated Params.

    ``scene_defaults`` names the scene's parameters: a catalogue name with its default for this
    scene (``None`` keeps the catalogue's), or a scene's own parameter as a ``declare(...)``. It
    may change solver defaults. ``overrides`` values may be text (from ``--set``) or Python
    values. An unknown name or a value out of range raises ParameterError.
    """
    declarations = {name: CATALOGUE[name] for name in SOLVER_PARAMETERS}
    defaults: dict[str, Any] = {}
    for name, value in scene_defaults.items():
        if isinstance(value, Parameter):
            if value.name != name:
                raise ParameterError(f"scene declares {name!r} as {value.name!r}")
            if name in CATALOGUE:
                raise ParameterError(f"scene redeclares {name!r}, a parameter of the catalogue")
            declarations[name], value = value, None
        elif name not in CATALOGUE:
            raise ParameterError(f"scene declares unknown parameter {name!r}")
        else:
            declarations[name] = CATALOGUE[name]
        defaults[name] = value
    values: dict[str, Any] = {}
    for name, declared in declarations.items():
        default = defaults.get(name)
        values[name] = declared.validate(declared.default if default is None else default)
    for name, value in (overrides or {}).items():
        if name not in values:
            known = ", ".join(sorted(values))
            raise ParameterError(f"unknown parameter {name!r}; this scene takes: {known}")
        declared = declarations[name]
        values[name] = declared.parse(value) if isinstance(value, str) else declared.validate(value)
    return Params(values, declarations)


def parse_assignments(items: Iterable[str]) -> dict[str, str]:
    """Split ``NAME=VALUE`` strings from the command line."""
    result = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise ParameterError(f"--set expects NAME=VALUE, got {item!r}")
        result[name.strip()] = value.strip()
    return result


def markdown_table(params: Params | None = None) -> str:
    """The parameter table: the catalogue's (the docs' and ``lava-taichi parameters``), or every
    parameter of one scene with that scene's defaults."""
    declared = list(_DECLARATIONS) if params is None else list(params.declarations.values())
    lines = ["| parameter | unit | default | allowed | meaning |", "|---|---|---|---|---|"]
    for p in declared:
        value = p.default if params is None else params[p.name]
        lines.append(f"| `{p.name}` | {p.unit or '–'} | {_shown(value)} | {p.allowed()} | {p.doc} |")
    return "\n".join(lines)


def presets_table(scene_defaults: Mapping[str, Any], presets: Mapping[str, Mapping]) -> str:
    """What each of a scene's presets changes: every parameter it sets, the scene's default and
    the preset's value (each preset resolved, so a value out of range is told here as it would
    be by ``--preset``)."""
    defaults = resolve(scene_defaults)
    lines = ["| preset | parameter | unit | scene default | preset |", "|---|---|---|---|---|"]
    for name, values in presets.items():
        chosen = resolve(scene_defaults, values)
        lines += [f"| {name} | `{p}` | {defaults.declarations[p].unit or '–'} | "
                  f"{_shown(defaults[p])} | {_shown(chosen[p])} |" for p in values]
    return "\n".join(lines)


def _shown(value: Any) -> Any:
    return _number(value) if isinstance(value, float) else value
