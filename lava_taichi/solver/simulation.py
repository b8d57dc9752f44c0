"""The simulation: Taichi fields for exactly what a scene uses, advanced one step at a time.

One step (DFSPH, Bender & Koschier 2017, with implicit viscosity, Weiler et al. 2018):

1. sort particles by cell, reorder them, find their neighbours (neighbours.py);
2. solid terms, then density and DFSPH factors in the pass that lists the neighbour pairs
   (boundary.py, dfsph.py);
3. time step from the CFL condition dt <= cfl_number r / max|v|, capped by max_time_step and
   by DT_GROWTH times the previous step;
4. divergence-free solve;
5. gravity, half the previous step's pressure (the warm start of the constant-density solve)
   and constant-density iterations to a mean density error of BALANCE_FRACTION g dt^2 / d: the
   pressure takes most of the lava's weight before any viscosity acts (see below);
6. the implicit viscosity solve (eq. 7-8), started from the velocity at the start of the step
   and stopped on its velocity error in m/s (viscosity.py: what a stiff dome at dt = 50 s needs);
7. the constant-density iterations (eq. 6) again, to the density tolerance, last, so the
   velocity that moves the particles keeps the density at rho0 (viscosity after them dilated
   the lava by ~2 %);
8. the approach to solids limited, advection x += dt v (eq. 9), then age and crystallization
   (rheology.py).

The density is solved on both sides of the viscosity (a block Gauss-Seidel sweep of the coupled
pressure-viscosity system): with gravity balanced only by the warm start, the viscosity solve
saw the lava falling and the no-slip solids held about 58 % of a resting pool's weight by
friction, weight that pressure should hold, and the pool circulated. Solved first to
BALANCE_FRACTION g dt^2 / d (what a fall of 4 % of g dt gives over one diameter), the pressure
takes the solids' share down to 25 %, and the pool at 1e3 Pa s moves 3-4 times slower.

Steps 4-7 are retried with half the dt when a solver ends at its cap, when a particle would
move farther than a support radius, or faster than the scene's physics allows (a blow-up: if
the retries do not cure it, the run stops naming the particle).

What else was tried, and what each measured: docs/design/density-solve.md (the balancing
solve), docs/design/time-stepping.md (the step and its retries).
"""

from __future__ import annotations

import math
import time as wallclock
from dataclasses import dataclass

import numpy as np
import xarray as xr

from .. import backend
from ..capacity import check as check_memory
from ..discretization import support_radius
from ..errors import SimulationError
from ..setup import sampling
from ..setup.scene import Scene
from ..setup.vents import Emission
from .boundary import Boundary
from .dfsph import DFSPH, PressureConfig
from .motion import Motion
from .neighbours import NeighbourGrid
from .profiling import PhaseTimer
from .rheology import Rheology
from .state import ParticleState, StepBackup
from .viscosity import ImplicitViscosity, ViscosityConfig

# Steps between reorderings of the particle state by cell (memory locality: 1.7x at 5e4 particles).
REORDER_INTERVAL = 16
MAX_REJECTIONS = 3  # times a step is retried with a smaller dt (a solver at its cap, a blow-up)
DT_GROWTH = 1.2  # the time step grows by at most this factor from one step to the next
# A step is rejected when a particle would move farther than this many support radii (ten times
# the CFL target), or faster than SPEED_BOUND_FACTOR times a free fall from the highest point the
# lava has reached to its lowest particle now, plus the fastest speed its vents or initial state
# give it: no physics in the scene allows that, so it is a blow-up, not a flow. The bound reads
# only the lava's own heights (a terrain's pit or spike that no lava reaches cannot raise it).
MAX_STEP_DISPLACEMENT = 1.0
SPEED_BOUND_FACTOR = 2.0
# A rejected step whose fastest particle gained speed at no more than this many g is a fall
# or a slide: it is retried at the step its acceleration allows (Simulation._retry_dt).
FALL_ACCELERATION = 2.0
# No centre comes closer to a solid than this many lattice layers (boundary.py): just beyond
# half a layer, where a lattice's lowest layer rests, so that layer can move no further in.
# Sheared, the lowest layer sinks to whatever the limit allows and slips there: with a quarter
# layer (0.16 d) a film three layers deep, sheared out of its lattice, ran 6-16 % ahead of
# Nusselt's speed; at 0.45 layers (0.28 d) the lowest layer of a 12-layer film ran 9 % ahead of
# Nusselt's speed at its height, here 4 %. At half a layer exactly the limit holds a resting
# layer itself, and a viscous pool at rest stirred (docs/design/boundary.md).
CONTACT_LAYERS = 0.55
# Passes of the initial settling (``Simulation._settle``): two to four met the density tolerance
# on the dam-break columns measured (d = 0.05-0.1 m); the resting pool in a box needs more than
# eight with the contact distance at 0.45 layers; the rest is a margin.
SETTLE_PASSES = 16
# The density solve before the viscosity solve only has to take the weight off the viscosity
# solve (the solve after it meets density_tolerance): it stops at a mean density error of
# BALANCE_FRACTION g dt^2 / d, what a fall of this fraction of g dt gives over one diameter
# (0.3 % at d = 0.05 m and dt = 0.02 s), and never below density_tolerance.
BALANCE_FRACTION = 0.04


@dataclass
class StepRecord:
    time: float
    dt: float
    particles: int
    max_speed: float
    kinetic_energy: float
    density_error_mean: float
    density_error_max: float
    divergence_iterations: int
    viscosity_iterations: int
    density_iterations: int
    balance_iterations: int  # density iterations before the viscosity solve (BALANCE_FRACTION)
    viscosity_capped: int
    removed: int         # particles removed so far: left the domain (its window or floor)
    removed_below: int   # of those, the ones that left under the domain's floor
    pushed_out: int      # particle centres returned to a solid's surface so far
    emitted_volume: float
    rejected_steps: int  # retries of this step with half the dt (a solver's cap, a blow-up)
    unconverged: int     # 1 when a solver still missed its tolerance after the retries
    wall_time: float


class Simulation:
    """Advance a Scene in time: ``step()``, ``run(until)``, ``dataset()``."""

    def __init__(self, scene: Scene, capacity: int | None = None,
                 checkpoint: xr.Dataset | None = None):
        """Allocate fields for ``scene``; start from its initial fluid, or from a checkpoint."""
        p = scene.params
        backend.ensure(p.arch, p.precision, p.deterministic, p.cpu_threads)
        self.scene = scene
        self.params = p
        self.support_radius = support_radius(p.particle_diameter)
        self.emissions = [Emission(vent, p.particle_diameter) for vent in scene.vents]
        start_time = 0.0 if checkpoint is None else float(checkpoint.attrs["time"])
        start_count = len(scene.positions) if checkpoint is None else checkpoint.sizes["particle"]
        capacity = capacity or scene.capacity or start_count + sum(
            e.expected_particles(max(p.end_time - start_time, 0.0)) for e in self.emissions)
        check_memory(capacity, p.particle_diameter, f"scene {scene.name!r} to t = "
                     f"{p.end_time:g} s", p.max_neighbours)
        self.state = ParticleState(capacity, inflow=bool(scene.vents))
        self.grid = NeighbourGrid(capacity, self.support_radius, p.max_neighbours, scene.period)
        contact = CONTACT_LAYERS * sampling.layer_spacing(p.particle_diameter, p.particle_lattice)
        self.boundary = Boundary(scene.planes, self.state, self.support_radius, contact,
                                 scene.terrain, scene.vents)
        gravity = p.gravity * np.asarray(scene.gravity_direction)
        self.pressure_solver = DFSPH(self.state, self.grid, self.boundary,
                                     PressureConfig.from_params(p), gravity)
        self.viscosity_solver = None
        if p.viscosity > 0 or p.boundary_viscosity > 0:
            self.viscosity_solver = ImplicitViscosity(self.state, self.grid, self.boundary,
                                                      ViscosityConfig.from_params(p))
        self.motion = Motion(self.state, self.boundary, gravity, self.pressure_solver.m,
                             scene.domain, scene.period)
        self.rheology = Rheology(self.state, p)
        self.backup = StepBackup(self.state)
        self._dt_cap = math.inf
        self.source_speed = scene.source_speed()
        self._highest = -math.inf  # the highest the lava has been (along the vertical), m
        # along a periodic axis with a share of gravity the lava can fall without end (a film)
        self._endless_fall = any(length > 0 and abs(g) > 0 for length, g in
                                 zip(scene.period, scene.gravity_direction))
        self.time = 0.0
        self.steps = 0
        self.removed = 0
        self.removed_below = 0
        self.records: list[StepRecord] = []
        self.timer = PhaseTimer()
        if checkpoint is not None:
            self.restore(checkpoint)
            return
        if len(scene.positions):
            self._add(scene.positions, scene.velocities)
            self._settle()
        self._max_speed = float(np.linalg.norm(scene.velocities, axis=1).max(initial=0.0))
        self._emit()

    # --- checkpoints --------------------------------------------------------------------------
    def checkpoint(self) -> xr.Dataset:
        """The complete state needed to continue: every per-particle field and the counters."""
        data = {}
        for name, values in self.state.save().items():
            dims = ("particle",) + tuple(f"{name}_{k}" for k in range(values.ndim - 1))
            data[name] = (dims, values)
        ds = xr.Dataset(data)
        ds.attrs.update(time=self.time, steps=self.steps, removed=self.removed,
                        removed_below=self.removed_below,
                        next_id=self.state.next_id, max_speed=self._max_speed,
                        dt_cap=self._dt_cap, highest=self._highest,
                        pushed_out=int(self.boundary.pushed_out[None]),
                        entered_layers=[e.entered for e in self.emissions] or [0],
                        scene=self.scene.name)
        return ds

    def restore(self, ds: xr.Dataset) -> None:
        self.state.load({name: ds[name].values for name in self.state.carried if name in ds},
                        int(ds.attrs["next_id"]))
        self.time = float(ds.attrs["time"])
        self.steps = int(ds.attrs["steps"])
        self.removed = int(ds.attrs["removed"])
        self.removed_below = int(ds.attrs.get("removed_below", 0))
        self._max_speed = float(ds.attrs["max_speed"])
        self._dt_cap = float(ds.attrs["dt_cap"])
        self._highest = float(ds.attrs.get("highest", -math.inf))
        self.boundary.pushed_out[None] = int(ds.attrs["pushed_out"])
        for emission, layers in zip(self.emissions, np.atleast_1d(ds.attrs["entered_layers"])):
            emission.entered = int(layers)

    def _grow(self, needed: int) -> None:
        """Reallocate every field with room for ``needed`` particles, keeping the state."""
        state, records, timer = self.checkpoint(), self.records, self.timer
        self.__init__(self.scene, capacity=max(needed, 2 * self.state.capacity), checkpoint=state)
        self.records, self.timer = records, timer

    def _add(self, positions: np.ndarray, velocities: np.ndarray) -> slice:
        if self.state.n + len(positions) > self.state.capacity:
            self._grow(self.state.n + len(positions))
        added = self.state.add(positions, velocities, self.params.viscosity)
        self.rheology.initialize(added.start, added.stop)
        return added

    def _settle(self) -> None:
        """Move the scene's initial fluid to the rest density before the first step.

        A lattice beside a solid starts above rho0 (1.5 % on a wall, 6.7 % in a box edge, 12 % in
        a corner: a lattice's quadrature against the solid's exact integral), which the first
        step's density solve would turn into a velocity of up to 0.35 d / dt. So, before any
        time passes, each pass measures the density (solids included) and, while a particle's
        excess is above ``density_tolerance``, runs the constant-density solve from rest (eq. 6
        at v = 0) until the excesses sum to less than that (so none is left above it), and
        applies the velocity it gives as a displacement, x += dt v (the approach to solids
        limited as in a step); the velocities are then the scene's again and the pressure
        starts from zero. Measurements: docs/design/boundary.md."""
        p, n = self.params, self.state.n
        solver = self.pressure_solver
        self.backup.save(n)  # the scene's velocities (and the zero pressure)
        for _ in range(SETTLE_PASSES):
            self.grid.sort(self.state.x, self.state.alive, n)
            self.grid.search(self.state.x, n)
            self.boundary.compute(n)
            solver.compute_density_and_factor(n)
            if float(solver.excess_max[None]) <= p.density_tolerance:
                break
            self.state.v.fill(0.0)
            solver.pressure.fill(0.0)
            solver.solve_density(n, p.max_time_step, tolerance=p.density_tolerance / n)
            self.motion.displace(n, p.max_time_step)
        self.backup.restore(n)

    def _emit(self) -> None:
        """Add the layers that have entered the vents' conduits by now (setup/vents.py)."""
        for emission in self.emissions:
            velocity = emission.vent.velocity * emission.normal
            for sites, release in emission.due(self.time):
                added = self._add(sites, np.tile(velocity, (len(sites), 1)))
                self.state.hold(added.start, added.stop, release, *velocity)

    @property
    def emitted_volume(self) -> float:
        """Lava volume that has left the vents' conduits."""
        return sum(e.emitted_volume(self.time) for e in self.emissions)

    @property
    def particle_count(self) -> int:
        return self.state.n

    def time_step(self, limit: float | None = None) -> tuple[float, float]:
        """(dt of the next step, the dt it would take without ``limit``): the CFL condition,
        max_time_step, and at most DT_GROWTH times the previous step."""
        p = self.params
        dt = min(p.max_time_step, self._dt_cap)
        if self._max_speed > 0:
            dt = min(dt, p.cfl_number * self.support_radius / self._max_speed)
        if dt < p.min_time_step:
            raise SimulationError(
                f"step {self.steps}, t = {self.time:.6g} s: the CFL condition asks for dt = "
                f"{dt:.3g} s < min_time_step = {p.min_time_step:g} s (max speed "
                f"{self._max_speed:.3g} m/s, particle id {self._fastest_id()}); the flow is unstable")
        natural = dt
        if limit is not None and limit <= dt * (1 + 1e-12):
            dt = limit
        elif limit is not None and limit < 2 * dt:
            dt = 0.5 * limit  # two even steps instead of a full one and a sliver
        return dt, natural

    def speed_bound(self, top: float, bottom: float) -> float:
        """The largest speed the scene's physics allows with its highest and lowest particles
        at heights ``top`` and ``bottom`` now (SPEED_BOUND_FACTOR); none where the lava can fall
        without end along a periodic axis."""
        if self._endless_fall:
            return math.inf
        self._highest = max(self._highest, top)
        height = max(self._highest - bottom, 0.0)
        return SPEED_BOUND_FACTOR * (math.sqrt(2.0 * self.params.gravity * height)
                                     + self.source_speed)

    def step(self, limit: float | None = None) -> StepRecord:
        """Advance one time step (at most ``limit`` seconds)."""
        p = self.params
        started = wallclock.perf_counter()
        n = self.state.n
        dt, natural = self.time_step(limit)
        with self.timer("neighbours"):
            alive = self.grid.sort(self.state.x, self.state.alive, n)
            if alive < n or self.steps % REORDER_INTERVAL == 0:
                self.state.permute(self.grid.order)  # also moves removed particles to the end
                self.grid.forget_order(alive)
                self.state.n = n = alive  # those that left were counted in the step they left
            most = self.grid.search(self.state.x, n)
        if most > p.max_neighbours:
            raise SimulationError(
                f"step {self.steps}: a particle has {most} neighbours, more than max_neighbours = "
                f"{p.max_neighbours}; raise it with --set max_neighbours=...")
        with self.timer("density and factors"):
            self.boundary.compute(n)
            self.pressure_solver.compute_density_and_factor(n)
        excess_mean = float(self.pressure_solver.excess_sum[None]) / max(n, 1)
        excess_max = float(self.pressure_solver.excess_max[None])
        rejected = 0
        self.backup.save(n)
        while True:
            div_it, visc_it, dens_it, balance_it, converged = self._solve(n, dt)
            speed, fastest, top, bottom = self.motion.fastest(n)
            bound = self.speed_bound(top, bottom)
            resolved = speed * dt <= MAX_STEP_DISPLACEMENT * self.support_radius
            cured = converged and resolved and speed <= bound
            if cured or not math.isfinite(speed):
                break  # a non-finite state is reported, with its particle, after advection
            if rejected == MAX_REJECTIONS:
                if speed > bound:
                    raise SimulationError(self._blow_up(speed, fastest, bound, dt, rejected))
                break
            self.backup.restore(n)
            dt = self._retry_dt(dt, speed, bound, converged)
            rejected += 1
        # after retries that helped, the step grows back from the dt that worked; retries that
        # did not help (a solver at its cap at any dt) leave the step where it was, not grown
        if cured:
            self._dt_cap = DT_GROWTH * (dt if rejected else natural)
        else:
            self._dt_cap = natural
        with self.timer("advection"):
            max_speed, energy, bad, left, below = self.motion.advect(n, dt, self.time)
        self.removed += left
        self.removed_below += below
        with self.timer("rheology"):
            capped = self.rheology.advance(n, dt)
        self.time += dt
        self.steps += 1
        self._emit()
        if bad >= 0:
            raise SimulationError(
                f"step {self.steps}, t = {self.time:.6g} s: particle id "
                f"{int(self.state.id[bad])} has a non-finite position or velocity")
        self._max_speed = max_speed
        record = StepRecord(
            time=self.time, dt=dt, particles=self.state.n - left, max_speed=max_speed,
            kinetic_energy=energy, density_error_mean=excess_mean, density_error_max=excess_max,
            divergence_iterations=div_it, viscosity_iterations=visc_it,
            density_iterations=dens_it, balance_iterations=balance_it, viscosity_capped=capped,
            removed=self.removed, removed_below=self.removed_below,
            pushed_out=int(self.boundary.pushed_out[None]),
            emitted_volume=self.emitted_volume, rejected_steps=rejected,
            unconverged=int(not converged), wall_time=wallclock.perf_counter() - started)
        self.records.append(record)
        return record

    def _retry_dt(self, dt: float, speed: float, bound: float, converged: bool) -> float:
        """The dt a rejected step is retried at: half of it, unless the attempt's fastest
        particle is falling. Its acceleration a is the speed it gained over the step (above the
        previous step's fastest) over dt. Up to FALL_ACCELERATION g it is a fall or a slide,
        which halving cannot outrun from a dome's 20 s step (g dt = 200 m/s, and 27 m/s after
        three halvings), so the force criterion (Monaghan 1992, ARA&A 30) sets the retry: the
        dt that moves it half of MAX_STEP_DISPLACEMENT support radii, sqrt(D r / (2 a)), at no
        more than half the speed bound, bound / (2 a). A larger kick is a solver's blow-up,
        retried at half the dt like a solver at its cap."""
        half = 0.5 * dt
        acceleration = (speed - self._max_speed) / dt
        if not converged or not 0.0 < acceleration <= FALL_ACCELERATION * self.params.gravity:
            return half
        reach = MAX_STEP_DISPLACEMENT * self.support_radius
        return min(half, math.sqrt(0.5 * reach / acceleration), 0.5 * bound / acceleration)

    def _blow_up(self, speed: float, index: int, bound: float, dt: float, retries: int) -> str:
        """The message that stops a run whose step stays unphysical at every retry."""
        where = self.state.x[index] if 0 <= index < self.state.n else (math.nan,) * 3
        particle = int(self.state.id[index]) if 0 <= index < self.state.n else -1
        return (f"step {self.steps + 1}, t = {self.time:.6g} s: particle id {particle} at "
                f"({where[0]:.6g}, {where[1]:.6g}, {where[2]:.6g}) m would move at {speed:.3g} m/s, "
                f"above the {bound:.3g} m/s this scene allows ({SPEED_BOUND_FACTOR:g} times a free "
                f"fall from the highest point the lava has reached to its lowest particle, plus "
                f"its fastest vent or initial speed), still at dt = "
                f"{dt:.3g} s after "
                f"{retries} retries with half the step: the run is unstable")

    def balance_tolerance(self, dt: float) -> float:
        """Where the density solve before the viscosity solve stops (BALANCE_FRACTION)."""
        p = self.params
        return max(p.density_tolerance, BALANCE_FRACTION * p.gravity * dt**2 / p.particle_diameter)

    def _solve(self, n: int, dt: float) -> tuple[int, int, int, int, bool]:
        """The solves of one step: the iterations of the divergence, viscosity, density and
        balancing density solves, and whether every solver but the balancing one met its
        tolerance within its cap."""
        with self.timer("divergence solve"):
            div_it, converged = self.pressure_solver.solve_divergence(n, dt)
        if self.viscosity_solver is not None:
            self.viscosity_solver.remember_start(n)
        with self.timer("density solve"):
            self.motion.add_gravity(n, dt)
            self.pressure_solver.warm_start_density(n, dt, measured=div_it == 0)
        with self.timer("balancing density solve"):
            balance_it, _ = self.pressure_solver.solve_density(n, dt, self.balance_tolerance(dt))
        visc_it = 0
        if self.viscosity_solver is not None:
            with self.timer("viscosity solve"):
                visc_it, visc_ok = self.viscosity_solver.solve(n, dt)
                converged &= visc_ok
        with self.timer("density solve"):
            dens_it, dens_ok = self.pressure_solver.solve_density(n, dt)
        return div_it, visc_it, dens_it, balance_it, bool(converged and dens_ok)

    def run(self, until: float, on_step=None, view=None) -> None:
        """Step until ``time == until`` exactly (the last steps are shortened to land on it).

        ``view=N`` draws the lava every N steps of this call (``lava_taichi.viz.live``: in place
        under a Jupyter cell, else into ``lava_view.png``); a ``LiveView`` sets the file, field
        and view, and counts its steps across calls."""
        live = None
        if view is not None:
            from ..viz.live import live_view

            live = live_view(view, self.scene)
        tolerance = 1e-9 * max(1.0, abs(until))
        while until - self.time > tolerance:
            record = self.step(limit=until - self.time)
            if on_step is not None:
                on_step(record)
            if live is not None:
                live.after_step(self.dataset)
        if abs(self.time - until) <= tolerance:
            self.time = until

    def _fastest_id(self) -> int:
        """Id of the fastest particle (read back only on the error path)."""
        state = self.state.read({"v": self.state.v, "id": self.state.id})
        speeds = np.linalg.norm(state["v"], axis=1)
        return int(state["id"][np.argmax(speeds)]) if len(speeds) else -1

    # --- reading the state ------------------------------------------------------------------
    def positions(self) -> np.ndarray:
        """Positions of the particles in the domain (those that just left it are not)."""
        state = self.state.read({"x": self.state.x, "alive": self.state.alive})
        return state["x"][state["alive"].astype(bool)]

    def dataset(self) -> xr.Dataset:
        """The lava particles now (conduit particles left out), as an xarray Dataset (the
        snapshot format)."""
        s = self.state
        exported = {name: r.field for name, r in s.registered.items() if r.snapshot}
        masks = {"alive": s.alive, **({"held": s.held} if s.inflow else {})}
        values = s.read({**exported, **masks})
        keep = values["alive"].astype(bool)
        if s.inflow:
            keep &= ~values["held"].astype(bool)
        data = {}
        for name, entry in s.registered.items():  # the fields registered for snapshots, in order
            if entry.snapshot:
                array = values[name][keep]
                dims = ("particle", "axis") if array.ndim == 2 else ("particle",)
                data[entry.snapshot] = (dims, array, dict(entry.attrs))
        ds = xr.Dataset(data, coords={"axis": ["x", "y", "z"]})
        ds["time"] = xr.DataArray(self.time, attrs={"units": "s"})
        ds.attrs.update(scene=self.scene.name, particle_diameter=self.params.particle_diameter,
                        step=self.steps)
        return ds
