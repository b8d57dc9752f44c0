"""Implicit variable viscosity (the paper's eq. 7-8, Weiler et al. 2018's solver), matrix-free.

Backward Euler for the viscous acceleration gives the linear system A v = b for the new
velocities, b the velocities after gravity and the pressure warm start:

    (A v)_i = v_i - dt [ sum_j c_ij (v_i - v_j) + B_i v_i ]
    c_ij    = 2 m mu_ij / (rho_i rho_j) (x_ij . grad W_ij) / |x_ij|^2
            = 2 m mu_ij / (rho_i rho_j) W'(|x_ij|) / |x_ij|,   mu_ij = (mu_i + mu_j) / 2
                                                                         (Morris et al. 1997)
    B_i     = 2 mu_ib / (rho_i r^2) F_i                                   (solid friction)

c_ij is symmetric (equal masses) and negative and B_i negative semi-definite, so A is symmetric
positive definite and conjugate gradients apply, preconditioned by the inverse of A's 3x3
diagonal blocks.

* The pair term is the Laplacian of Brookshaw (1985) and Morris et al. (1997, J. Comput. Phys.
  136), applied to each velocity component, not Weiler et al.'s projected form
  10 (v_ij . x_ij) grad W_ij / |x_ij|^2, whose shear coupling between sliding layers of
  particles swings from 1 to 0.36 with their registry (a sheared film ran 29 % faster than
  Nusselt's solution); this one changes by at most 4 %.
* The pair term has no 0.01 r^2 in its denominator (the paper's eq. 8 has): W'(|x|)/|x| is
  bounded, and the regularization took 3.7 % off the response to a shear in the continuum
  (2.8 % on a bcc lattice), which put a film 12 particles deep 2.5 % ahead of Nusselt's speed.
  The solid's friction integral keeps it (halfspace.py): without it there too, films 3 and 6
  particles deep ran 3.2 and 2.7 % slow instead of 0.7 and 1.4 % (docs/validation/slopes.md).
* The solid enters with viscosity ``boundary_viscosity`` mu_b, through the harmonic mean
  mu_ib = 2 mu_i mu_b / (mu_i + mu_b), the interface coefficient that keeps shear stress
  continuous across a viscosity jump (Cleary & Monaghan 1999, J. Comput. Phys. 148): it tends
  to 2 mu_i as mu_b grows, so the no-slip friction converges instead of freezing every particle
  within r of the wall. F_i (boundary.py) is the pair term's integral over the solid at rest
  (with the 0.01 r^2 the pair term itself no longer has),
  (2 G_t + G_n) I, plus (4 G_n - 2 G_t) n n^T, which brings the friction normal to a solid up
  to the 5 G_n of the projected form (the trace alone let a stiff pool at rest be kicked to
  1.2 mm/s instead of 0.9).
* Stiff lava (a dome: mu dt / (rho d^2) up to 1e7): b holds g dt, ~500 m/s at dt = 50 s, while
  the answer is a creeping flow of mm/s. So the first guess is the velocity at the start of the
  step (within a few per cent of the answer in a creeping flow at any dt) plus dt times the
  previous solve's velocity change per second (so it follows an accelerating flow; dt grows by
  at most simulation.DT_GROWTH a step), and the solve stops on the velocity error, in m/s,
  below ``viscosity_tolerance`` times the RMS speed of the solution (floor: 1e-4 d / dt, or
  g dt where that is smaller). The residual says nothing there (A's diagonal is ~1e7, so |r| is
  ~1e7 |e|); the solve stops on either of two measures of the error: the bound |e| <= |r|
  (A >= I: tight for a runny flow at a small dt) and an estimate, how much the last CHECK_EVERY
  iterations changed the velocities (for stiff lava; 0.1-1.7 times the true error on the
  Colima dome, tests/test_stiff.py checks a manufactured answer).

CG runs ``CHUNK`` iterations per kernel launch (Chronopoulos & Gear 1989: one neighbour pass and
one reduction phase per iteration) and its scalars stay on the device.

What else was tried, and what each measured: docs/design/viscosity.md.
"""


from dataclasses import dataclass

import numpy as np
import taichi as ti

from ..discretization import ITERATIONS_PER_LAUNCH, particle_mass, support_radius
from ..parameters import FromParams
from .threads import serial_for

CHUNK = ITERATIONS_PER_LAUNCH
# the solution's speed below which velocities are not resolved: 1e-4 d per step (or g dt)
SPEED_FLOOR = 1e-4
# the error estimate: the change of the solution over this many iterations
CHECK_EVERY = 8
# the CG iteration's scalars, each a 0-D field on the device: Taichi keeps a sum into a 0-D field
# in per-thread partial sums, while a sum into an element of an indexed field is an atomic on one
# shared cache line (the scalars were one such field, and that doubled the cost of a pass)
SCALARS = ("gamma", "gamma_new", "delta", "alpha", "beta", "xx", "count", "change", "rr")


@dataclass(frozen=True)
class ViscosityConfig(FromParams):
    """What the viscosity solve needs of a run's parameters, fixed for the run."""

    particle_diameter: float
    density: float
    gravity: float
    boundary_viscosity: float
    viscosity_tolerance: float
    max_viscosity_iterations: int


@ti.data_oriented
class ImplicitViscosity:
    def __init__(self, state, grid, boundary, config: ViscosityConfig):
        self.state = state
        self.grid = grid
        self.boundary = boundary
        self.config = config
        particle_diameter = config.particle_diameter
        self.r = support_radius(particle_diameter)
        self.m = particle_mass(config.density, particle_diameter)
        self.boundary_viscosity = config.boundary_viscosity
        capacity = state.capacity
        vec = lambda: ti.Vector.field(3, float, capacity)  # noqa: E731
        self.solution, self.residual, self.z, self.w, self.p, self.q = (vec() for _ in range(6))
        self.start = vec()
        self.acceleration = vec()  # the last solve's (solution - start) / dt: the next guess
        state.register("viscous_acceleration", self.acceleration, backup=True, optional=True)
        self.moved = vec()  # the solution's change since the last check
        self.d = particle_diameter
        self.inverse_diagonal = ti.Matrix.field(3, 3, float, capacity)
        # c_ij of every listed pair (indexed as the lists), fixed during a solve
        self.coupling = ti.field(ti.f32, capacity * grid.max_neighbours)
        for name in SCALARS:
            setattr(self, name, ti.field(ti.f64, ()))
        self.active = ti.field(ti.i32, ())
        self.iterations = ti.field(ti.i32, ())
        self.converged = ti.field(ti.i32, ())

    @ti.func
    def interface_viscosity(self, mu_i):
        mu_b = self.boundary_viscosity
        result = 0.0
        if mu_i + mu_b > 0.0:
            result = 2.0 * mu_i * mu_b / (mu_i + mu_b)
        return result

    @ti.func
    def wall_friction(self, i):
        """B_i (1/s, <= 0)."""
        rho_i = self.state.rho[i]
        coefficient = 2.0 * self.interface_viscosity(self.state.mu[i]) / (rho_i * self.r * self.r)
        return coefficient * self.boundary.friction[i]

    @ti.func
    def pair_coupling(self, i, j, slope):
        """c_ij (1/s, <= 0) of a pair with kernel slope W'(|x_ij|)/|x_ij|."""
        mu_ij = 0.5 * (self.state.mu[i] + self.state.mu[j])
        return 2.0 * self.m * mu_ij * slope / (self.state.rho[i] * self.state.rho[j])

    @ti.func
    def apply(self, i, u: ti.template(), dt):
        """(A u)_i."""
        ui = u[i]
        acceleration = self.wall_friction(i) @ ui
        for k in range(self.grid.first[i], self.grid.first[i + 1]):
            acceleration += self.coupling[k] * (ui - u[self.grid.neighbours[k]])
        return ui - dt * acceleration

    def remember_start(self, n: int) -> None:
        """Keep the velocity at the start of the step (before gravity): the first guess."""
        self._remember_start(n, serial_for(n))

    @ti.kernel
    def _remember_start(self, n: ti.i32, serial: ti.template()):
        ti.loop_config(serialize=serial)
        for i in range(n):
            self.start[i] = self.state.v[i]

    @ti.kernel
    def _setup(self, n: ti.i32, dt: float, serial: ti.template()):
        """Couplings, preconditioner and r = b - A x for the first guess x = the start velocity
        plus dt times the previous solve's acceleration (a particle with prescribed velocity
        keeps it: its row leaves the system)."""
        b = ti.static(self.state.v)
        ti.loop_config(serialize=serial)
        for i in range(n):
            guess = self.start[i] + dt * self.acceleration[i]
            self.solution[i] = b[i] if self.state.is_held(i) else guess
            self.moved[i] = ti.Vector.zero(float, 3)
        for scalar in ti.static([getattr(self, name) for name in SCALARS]):
            scalar[None] = 0.0
        ti.loop_config(serialize=serial)
        for i in range(n):
            ui = self.solution[i]
            wall = self.wall_friction(i)
            pairs = 0.0
            viscous = wall @ ui
            for k in range(self.grid.first[i], self.grid.first[i + 1]):
                j = self.grid.neighbours[k]
                c = self.pair_coupling(i, j, self.grid.slope[k])
                self.coupling[k] = ti.cast(c, ti.f32)
                pairs += c
                viscous += c * (ui - self.solution[j])
            inverse = ((1.0 - dt * pairs) * ti.Matrix.identity(float, 3) - dt * wall).inverse()
            self.inverse_diagonal[i] = inverse
            r = b[i] - (ui - dt * viscous)
            if self.state.is_held(i):
                r = ti.Vector.zero(float, 3)
            self.residual[i] = r
            self.z[i] = inverse @ r
            self.p[i] = ti.Vector.zero(float, 3)
            self.q[i] = ti.Vector.zero(float, 3)
        self._measure(n, dt, False, serial)
        if self.delta[None] > 0.0:
            self.alpha[None] = self.gamma_new[None] / self.delta[None]

    @ti.func
    def _measure(self, n, dt, check, serial: ti.template()):
        """w = A z and the reductions of one iteration over the rows in the system; on a
        ``check`` iteration also the squared change of the solution over the last CHECK_EVERY
        iterations (and that change is reset). Loops stay outermost (parallel) and test the
        device flag inside."""
        if self.active[None]:
            for scalar in ti.static((self.gamma_new, self.delta, self.xx, self.count,
                                     self.change, self.rr)):
                scalar[None] = 0.0
        ti.loop_config(serialize=serial)
        for i in range(n):
            if self.active[None]:
                w = ti.Vector.zero(float, 3)  # a held row stays out of the system: r = z = w = 0
                if not self.state.is_held(i):
                    w = self.apply(i, self.z, dt)
                    self.gamma_new[None] += self.residual[i].dot(self.z[i])
                    self.rr[None] += self.residual[i].norm_sqr()
                    self.delta[None] += w.dot(self.z[i])
                    self.xx[None] += self.solution[i].norm_sqr()
                    self.count[None] += 1.0
                    if check:
                        self.change[None] += self.moved[i].norm_sqr()
                        self.moved[i] = ti.Vector.zero(float, 3)
                self.w[i] = w
        if self.active[None]:
            floor = ti.min(SPEED_FLOOR * self.d / dt, self.config.gravity * dt)
            self.xx[None] = ti.max(self.xx[None], floor * floor * self.count[None])

    @ti.kernel
    def _chunk(self, n: ti.i32, dt: float, tolerance2: ti.f64, max_iterations: ti.i32,
               serial: ti.template()):
        """Preconditioned CG after Chronopoulos & Gear (1989): one neighbour pass and one
        reduction phase per iteration. z = D^-1 r, w = A z, p the direction, q = A p."""
        for _ in ti.static(range(CHUNK)):
            if self.active[None]:
                it = self.iterations[None]
                bounded = self.rr[None] <= tolerance2 * self.xx[None]
                estimated = it > 0 and it % CHECK_EVERY == 0 and \
                    self.change[None] <= tolerance2 * self.xx[None]
                exact = self.delta[None] <= 0.0  # r = 0: nothing left to solve
                if bounded or estimated or exact or it >= max_iterations:
                    self.active[None] = 0
                    self.converged[None] = 1 if bounded or estimated or exact else 0
                else:
                    self.gamma[None] = self.gamma_new[None]
                    self.iterations[None] = it + 1
            ti.loop_config(serialize=serial)
            for i in range(n):
                if self.active[None]:
                    alpha, beta = self.alpha[None], self.beta[None]
                    p = self.z[i] + beta * self.p[i]
                    q = self.w[i] + beta * self.q[i]
                    self.p[i] = p
                    self.q[i] = q
                    self.solution[i] += alpha * p
                    self.moved[i] += alpha * p
                    r = self.residual[i] - alpha * q
                    self.residual[i] = r
                    self.z[i] = self.inverse_diagonal[i] @ r
            self._measure(n, dt, self.iterations[None] % CHECK_EVERY == 0, serial)
            if self.active[None]:
                gamma, gamma_new = self.gamma[None], self.gamma_new[None]
                beta = gamma_new / gamma
                denominator = self.delta[None] - beta * gamma_new / self.alpha[None]
                self.beta[None] = beta
                self.alpha[None] = gamma_new / denominator if denominator > 0.0 else 0.0

    @ti.kernel
    def _finish(self, n: ti.i32, dt: float, serial: ti.template()):
        ti.loop_config(serialize=serial)
        for i in range(n):
            self.state.v[i] = self.solution[i]
            self.acceleration[i] = (self.solution[i] - self.start[i]) / dt

    def solve(self, n: int, dt: float) -> tuple[int, bool]:
        """Replace the velocities v by the solution of A v_new = v; return the CG iterations
        and whether the error met the tolerance within the iteration cap."""
        tolerance = self.config.viscosity_tolerance
        max_iterations = self.config.max_viscosity_iterations
        self.active[None] = 1
        self.iterations[None] = 0
        self.converged[None] = 0
        serial = serial_for(n)
        self._setup(n, dt, serial)
        for _ in range(max_iterations // CHUNK + 2):
            self._chunk(n, dt, tolerance * tolerance, max_iterations, serial)
            if not self.active[None]:
                break
        self._finish(n, dt, serial)
        return int(self.iterations[None]), bool(self.converged[None])

    @ti.kernel
    def _operator(self, n: ti.i32, dt: float, u: ti.types.ndarray(), out: ti.types.ndarray(),
                  serial: ti.template()):
        ti.loop_config(serialize=serial)
        for i in range(n):
            for a in ti.static(range(3)):
                self.z[i][a] = u[i, a]
        ti.loop_config(serialize=serial)
        for i in range(n):
            result = self.apply(i, self.z, dt)
            for a in ti.static(range(3)):
                out[i, a] = result[a]

    def operator(self, n: int, dt: float, u):
        """(A u) for velocities u (n, 3) in the present configuration (checks, tests)."""
        self.active[None] = 1
        serial = serial_for(n)
        self._setup(n, dt, serial)  # the couplings of this configuration
        out = np.zeros((n, 3))
        self._operator(n, dt, np.ascontiguousarray(u, dtype=np.float64), out, serial)
        return out
