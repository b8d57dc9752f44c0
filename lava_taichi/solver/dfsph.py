"""Divergence-free SPH (Bender & Koschier 2017): density, factors, divergence and density solvers.

With m the particle mass, rho0 the rest density and psi, grad psi the solid terms (boundary.py),

    rho_i  = m sum_j W_ij + rho0 psi_i                                   (self included)
    S_i    = |m sum_j grad W_ij + rho0 grad psi_i|^2 + sum_j |m grad W_ij|^2,   beta_i = 1/S_i
    rate_i = m sum_j (v_i - v_j) . grad W_ij + rho0 v_i . grad psi_i     (= D rho_i / Dt)

Both solvers are Jacobi-style iterations on P_i = p_i / rho_i^2 (the paper's eq. 6); a correction P
changes velocities by  dv_i = -dt (m sum_j (P_i + P_j) grad W_ij + rho0 P_i grad psi_i)  (eq. 7).

* divergence-free solver: drives rate_i -> 0 until mean(max(rate, 0)) dt / rho0 is below
  ``divergence_tolerance``. The error is measured in the density pass, so a step whose velocity
  is already divergence-free (the common case after a viscous step) costs no further pass; it
  starts from zero (a warm start measured no fewer iterations);
* constant-density solver: drives ``rho*_i = rho_i + dt rate_i`` to rho0 until
  ``mean(max(rho* - rho0, 0)) / rho0`` is below ``density_tolerance``. It is one-sided (it
  corrects compression only), so whatever a warm start over-expands stays expanded: it starts
  from WARM_START_FACTOR = half the previous step's pressure, where the fluid is compressing
  (the full pressure put the dam-break front 3-4 % ahead; half is as accurate as a cold start,
  in fewer iterations);
* the density iterations after the first add OVER_RELAXATION = 1.5 times the Jacobi increment:
  the DFSPH factor makes plain Jacobi cautious, and 1.5 halves the dam break's iterations; the
  first iteration stays plain, so the one iteration a resting pool needs kicks nobody;
* the solid term is rho0 P_i grad psi_i, as in SPLisHSPlasH's DFSPH (doubled, or with the
  lava's pressure extrapolated into the solid, it made the dam break lag);
* with ``gradient_correction``, every pair's gradient in the divergence, the velocity correction
  and the factor is (L_i + L_j) / 2 grad W_ij, L_i the inverse of particle i's moment
  M_i = sum_j (m / rho0) (x_j - x_i) (x) grad W_ij (Bonet & Lok 1999, Comput. Methods Appl.
  Mech. Eng. 180: the gradient of a linear field made exact), averaged over the pair so that
  pair forces stay equal and opposite. M is the identity in a continuum; in a sheared particle
  arrangement its xz term is a few tenths of a per cent, and a hydrostatic pressure gradient,
  1 / tan(theta) times a film's forcing on a slope theta, pushes through it against the flow
  (the 12-layer film at 2 degrees ran 2.2 % slow: docs/validation/slopes.md). L is the identity
  within a support of a solid and where a particle has fewer than INTERIOR_NEIGHBOURS (a free
  surface): there M lacks the solid's or the air's side and is no arrangement's error.

Iterations run ``CHUNK`` at a time inside one kernel; a device flag ends them on convergence,
so Python reads one flag per chunk instead of an error per iteration.

What else was tried, and what each measured: docs/design/density-solve.md.
"""


import math
from dataclasses import dataclass

import taichi as ti

from ..discretization import ITERATIONS_PER_LAUNCH, particle_mass, support_radius
from ..parameters import FromParams
from .sph_kernel import W
from .threads import serial_for

WARM_START_FACTOR = 0.5  # of the previous pressure (see the module docstring)
OVER_RELAXATION = 1.5  # of the density iterations after the first (see the module docstring)
CHUNK = ITERATIONS_PER_LAUNCH
# A divergence is not corrected where fewer than 20 neighbours (SPLisHSPlasH's 3-D threshold for
# support 2d) are in reach; the solid counts with the neighbours a full support would hold.
DEFICIENT_NEIGHBOURS = 20
FULL_SUPPORT_NEIGHBOURS = 4.0 / 3.0 * math.pi * 2.0**3
# the gradient correction's interior: neighbours within a support (the solid's L is the identity)
INTERIOR_NEIGHBOURS = 0.9 * FULL_SUPPORT_NEIGHBOURS
MIN_MOMENT_DETERMINANT = 0.2  # a moment this far from the identity is not corrected (1 at best)


@dataclass(frozen=True)
class PressureConfig(FromParams):
    """What the pressure solvers need of a run's parameters, fixed for the run."""

    particle_diameter: float
    density: float
    density_tolerance: float
    divergence_tolerance: float
    max_density_iterations: int
    max_divergence_iterations: int
    gradient_correction: bool


@ti.data_oriented
class DFSPH:
    def __init__(self, state, grid, boundary, config: PressureConfig, gravity):
        """``gravity``: the scene's gravity vector (m/s^2), which the step adds before the warm
        start (the warm start reads its effect on the density rate from the density pass)."""
        self.state = state
        self.gravity = tuple(float(g) for g in gravity)
        self.grid = grid
        self.boundary = boundary
        self.config = config
        self.r = support_radius(config.particle_diameter)
        self.rho0 = config.density
        self.m = particle_mass(config.density, config.particle_diameter)
        self.self_density = self.m * 8.0 / (math.pi * self.r**3)
        self.beta_floor = 1e-12 * (self.m / self.r**4) ** 2
        capacity = state.capacity
        self.beta = ti.field(float, capacity)
        self.pressure = ti.field(float, capacity)
        self.increment = ti.field(float, capacity)
        # the density rate at the step's start, and its change per second of free fall
        self.start_rate = ti.field(float, capacity)
        self.fall_rate = ti.field(float, capacity)
        state.register("pressure", self.pressure, backup=True)
        self.error_sum = ti.field(ti.f64, ())
        self.divergence_sum = ti.field(ti.f64, ())  # before any solve; kept for a retried step
        self.excess_sum = ti.field(ti.f64, ())
        self.excess_max = ti.field(ti.f64, ())
        self.active = ti.field(ti.i32, ())
        self.iterations = ti.field(ti.i32, ())
        # a particle's sums over its pairs (``add_pair``), in the precision Taichi now runs at
        self.factor_sums = ti.types.struct(grad_sum=ti.types.vector(3, float), square_sum=float,
                                           fall=ti.types.vector(3, float), rate=float)
        self.corrected = config.gradient_correction
        if self.corrected:  # L_i of the module docstring
            self.correction = ti.Matrix.field(3, 3, float, capacity)

    # --- sums over neighbours ---------------------------------------------------------------
    @ti.func
    def gradient(self, i, j, k, xij):
        """m grad W_ij of listed pair k (x_ij = x_i - x_j), corrected if so configured."""
        g = (self.m * self.grid.slope[k]) * xij
        if ti.static(self.corrected):
            g = (0.5 * (self.correction[i] + self.correction[j])) @ g
        return g

    @ti.func
    def density_rate(self, i):
        x, v = ti.static(self.state.x, self.state.v)
        xi = x[i]
        vi = v[i]
        rate = self.rho0 * vi.dot(self.boundary.grad[i])
        for k in range(self.grid.first[i], self.grid.first[i + 1]):
            j = self.grid.neighbours[k]
            rate += (vi - v[j]).dot(self.gradient(i, j, k, self.grid.offset(xi, x[j])))
        return rate

    @ti.func
    def correct_velocity(self, i, P: ti.template(), scale):
        """v_i -= scale (m sum_j (P_i + P_j) grad W_ij + rho0 P_i grad psi_i); a particle with
        prescribed velocity (a vent's conduit) keeps it, and acts as a moving boundary."""
        x = ti.static(self.state.x)
        xi = x[i]
        Pi = P[i]
        change = (self.rho0 * Pi) * self.boundary.grad[i]
        for k in range(self.grid.first[i], self.grid.first[i + 1]):
            j = self.grid.neighbours[k]
            change += (Pi + P[j]) * self.gradient(i, j, k, self.grid.offset(xi, x[j]))
        if not self.state.is_held(i):
            self.state.v[i] -= scale * change

    # --- density and factor -----------------------------------------------------------------
    @ti.func
    def add_pair(self, j, g, vi, free_i, sums: ti.template()):
        """Add pair (i, j), of gradient g = m grad W_ij, to i's ``factor_sums``: grad_sum and
        square_sum make S_i, rate is rate_i (module docstring), fall is d rate_i / d(g dt) when
        every free particle gains g dt."""
        sums.grad_sum += g
        if not self.state.is_held(j):  # a held neighbour does not give way to P_i
            sums.square_sum += g.dot(g)
        if ti.static(self.state.inflow):
            sums.fall += (free_i - (0.0 if self.state.is_held(j) else 1.0)) * g
        sums.rate += (vi - self.state.v[j]).dot(g)

    @ti.func
    def start_sums(self, i, free_i):
        """i's ``factor_sums`` before its pairs: the solid's terms."""
        grad = self.boundary.grad[i]
        return self.factor_sums(grad_sum=self.rho0 * grad, square_sum=0.0,
                                fall=(free_i * self.rho0) * grad,
                                rate=self.rho0 * self.state.v[i].dot(grad))

    @ti.func
    def store_factor(self, i, sums):
        """beta_i = 1 / S_i, the density rate at the step's start and its change per second of
        free fall, and i's part of the divergence the step starts from."""
        self.start_rate[i] = sums.rate
        self.fall_rate[i] = sums.fall.dot(ti.Vector(self.gravity))
        S = sums.grad_sum.norm_sqr() + sums.square_sum
        self.beta[i] = 1.0 / S if S > self.beta_floor else 0.0
        if not self.deficient(i) and not self.state.is_held(i):
            self.divergence_sum[None] += ti.max(sums.rate, 0.0)

    @ti.func
    def correction_of(self, i, moment):
        """L_i (module docstring): the inverse of the moment in the interior, else the
        identity."""
        L = ti.Matrix.identity(float, 3)
        neighbours = ti.cast(self.grid.count[i], float)
        interior = self.boundary.psi[i] <= 0.0 and neighbours >= INTERIOR_NEIGHBOURS
        if interior and moment.determinant() > MIN_MOMENT_DETERMINANT:
            L = moment.inverse()
        return L

    @ti.kernel
    def _density_and_factor(self, n: ti.i32, r: ti.f64, serial: ti.template()):
        x = ti.static(self.state.x)
        self.excess_sum[None] = 0.0
        self.excess_max[None] = 0.0
        self.divergence_sum[None] = 0.0
        ti.loop_config(serialize=serial)
        for i in range(n):
            xi = x[i]
            vi = self.state.v[i]
            free_i = 0.0 if self.state.is_held(i) else 1.0
            rho = self.self_density + self.rho0 * self.boundary.psi[i]
            sums = self.start_sums(i, free_i)
            moment = ti.Matrix.zero(float, 3, 3)
            for k in range(self.grid.count[i]):  # listing the pairs the search found
                j = self.grid.candidate(i, k)
                xij = self.grid.offset(xi, x[j])
                distance = xij.norm()
                rho += self.m * W(distance, self.r)
                g = (self.m * self.grid.list_pair(i, k, j, distance, r)) * xij
                self.add_pair(j, g, vi, free_i, sums)
                if ti.static(self.corrected):
                    moment -= (g / self.rho0).outer_product(xij)
            self.state.rho[i] = rho
            if ti.static(self.corrected):  # the factor waits for every L (_corrected_factor)
                self.correction[i] = self.correction_of(i, moment)
            else:
                self.store_factor(i, sums)
            excess = ti.max(rho / self.rho0 - 1.0, 0.0)
            self.excess_sum[None] += excess
            ti.atomic_max(self.excess_max[None], excess)

    @ti.kernel
    def _corrected_factor(self, n: ti.i32, serial: ti.template()):
        """The factor and rates of ``_density_and_factor`` with the corrected gradients, once
        every particle's L is known."""
        x = ti.static(self.state.x)
        ti.loop_config(serialize=serial)
        for i in range(n):
            xi = x[i]
            vi = self.state.v[i]
            free_i = 0.0 if self.state.is_held(i) else 1.0
            sums = self.start_sums(i, free_i)
            for k in range(self.grid.first[i], self.grid.first[i + 1]):
                j = self.grid.neighbours[k]
                self.add_pair(j, self.gradient(i, j, k, self.grid.offset(xi, x[j])), vi, free_i,
                              sums)
            self.store_factor(i, sums)

    # --- warm start of the density solve --------------------------------------------------
    @ti.kernel
    def _warm_start(self, n: ti.i32, dt: float, measured: ti.i32, serial: ti.template()):
        """Start from WARM_START_FACTOR times the previous pressure, only where the fluid is
        about to compress, so a warm start never pushes apart a free surface or an expanding
        region (as SPLisHSPlasH). ``measured``: the velocities are the step's start plus g dt,
        so the density rate is the density pass's, start_rate + dt fall_rate (no pass over the
        pairs); else (the divergence solve changed them) it is summed again."""
        ti.loop_config(serialize=serial)
        for i in range(n):  # density_rate reads velocities only: P may be set in this pass
            rate = 0.0
            if measured:
                rate = self.start_rate[i] + dt * self.fall_rate[i]
            else:
                rate = self.density_rate(i)
            compressing = self.state.rho[i] + dt * rate > self.rho0
            keep = compressing and not self.state.is_held(i)
            self.pressure[i] = WARM_START_FACTOR * self.pressure[i] if keep else 0.0
        ti.loop_config(serialize=serial)
        for i in range(n):  # a pass of its own: every neighbour's P is set before it is read
            self.correct_velocity(i, self.pressure, dt)

    @ti.func
    def deficient(self, i):
        """Too few neighbours (solid volume counted) for a meaningful divergence (free surface)."""
        count = self.grid.count[i] + self.boundary.psi[i] * FULL_SUPPORT_NEIGHBOURS
        return count < DEFICIENT_NEIGHBOURS

    # --- divergence-free solver -------------------------------------------------------------
    @ti.kernel
    def _divergence_chunk(self, n: ti.i32, dt: float, tolerance_sum: ti.f64, max_iterations: ti.i32,
                          serial: ti.template()):
        for _ in ti.static(range(CHUNK)):
            self.error_sum[None] = 0.0
            ti.loop_config(serialize=serial)
            for i in range(n):
                if self.active[None]:
                    rate = ti.max(self.density_rate(i), 0.0)
                    if self.deficient(i) or self.state.is_held(i):
                        rate = 0.0
                    self.increment[i] = rate * self.beta[i]
                    self.error_sum[None] += rate
            if self.active[None]:
                if self.error_sum[None] * dt <= tolerance_sum or \
                        self.iterations[None] >= max_iterations:
                    self.active[None] = 0
            ti.loop_config(serialize=serial)
            for i in range(n):
                if self.active[None]:
                    self.correct_velocity(i, self.increment, 1.0)
            if self.active[None]:
                self.iterations[None] += 1

    def solve_divergence(self, n: int, dt: float) -> tuple[int, bool]:
        """After ``compute_density_and_factor``, which measured the divergence of the velocities
        this step starts from (a retry starts from them again); return the iterations and
        whether the mean divergence error met its tolerance."""
        c = self.config
        tolerance_sum = c.divergence_tolerance * self.rho0 * max(n, 1)
        if float(self.divergence_sum[None]) * dt <= tolerance_sum:
            return 0, True
        iterations = self._iterate(self._divergence_chunk, n, dt, c.divergence_tolerance,
                                   c.max_divergence_iterations)
        return iterations, float(self.error_sum[None]) * dt <= tolerance_sum

    # --- constant-density solver ------------------------------------------------------------
    @ti.kernel
    def _density_chunk(self, n: ti.i32, dt: float, tolerance_sum: ti.f64, max_iterations: ti.i32,
                       serial: ti.template()):
        for _ in ti.static(range(CHUNK)):
            self.error_sum[None] = 0.0
            relaxation = 1.0 if self.iterations[None] == 0 else OVER_RELAXATION
            ti.loop_config(serialize=serial)
            for i in range(n):
                if self.active[None]:
                    excess = ti.max(self.state.rho[i] + dt * self.density_rate(i) - self.rho0, 0.0)
                    if self.state.is_held(i):  # a moving boundary: no pressure of its own
                        excess = 0.0
                    self.increment[i] = relaxation * excess * self.beta[i] / (dt * dt)
                    self.error_sum[None] += excess
            if self.active[None]:
                if self.error_sum[None] <= tolerance_sum or self.iterations[None] >= max_iterations:
                    self.active[None] = 0
            ti.loop_config(serialize=serial)
            for i in range(n):
                if self.active[None]:
                    self.correct_velocity(i, self.increment, dt)
                    self.pressure[i] += self.increment[i]
            if self.active[None]:
                self.iterations[None] += 1

    def warm_start_density(self, n: int, dt: float, measured: bool = False) -> None:
        """Apply WARM_START_FACTOR times the previous pressure (where compressing), before the
        iterations; ``measured``: the velocities are the density pass's plus g dt (no
        divergence iteration since), so its rates are reused."""
        self._warm_start(n, dt, int(measured), serial_for(n))

    def compute_density_and_factor(self, n: int) -> None:
        """Densities, DFSPH factors and the divergence and compression the step starts from,
        after ``grid.search``: the same pass lists the pairs the search found (one pass over
        them, one square root a pair, instead of a listing pass and a density pass)."""
        self._density_and_factor(n, self.r, serial_for(n))
        if self.corrected:
            self._corrected_factor(n, serial_for(n))

    def solve_density(self, n: int, dt: float, tolerance: float | None = None) -> tuple[int, bool]:
        """Iterate the constant-density solve (after ``warm_start_density``) until the mean
        density error is below ``tolerance`` (default ``density_tolerance``); return the
        iterations and whether it met it."""
        c = self.config
        tolerance = c.density_tolerance if tolerance is None else tolerance
        iterations = self._iterate(self._density_chunk, n, dt, tolerance, c.max_density_iterations)
        return iterations, self.remaining_error(n) <= tolerance

    def _iterate(self, chunk, n: int, dt: float, tolerance: float, max_iterations: int) -> int:
        self.active[None] = 1
        self.iterations[None] = 0
        tolerance_sum = tolerance * self.rho0 * max(n, 1)
        serial = serial_for(n)
        for _ in range(max_iterations // CHUNK + 2):
            chunk(n, dt, tolerance_sum, max_iterations, serial)
            if not self.active[None]:
                break
        return int(self.iterations[None])

    def remaining_error(self, n: int) -> float:
        """Mean relative error measured in the last iteration of the last solve."""
        return float(self.error_sum[None]) / (self.rho0 * max(n, 1))
