"""Implicit variable viscosity (Weiler et al. 2018; SPEC section 3, eq. 8), solved matrix-free.

Backward Euler for the viscous acceleration gives the linear system A v = b for the new
velocities, b the velocities after gravity:

    (A v)_i = v_i - dt [ sum_j M_ij (v_i - v_j) + B_i v_i ]
    M_ij    = 10 m mu_ij / (rho_i rho_j) grad W_ij x_ij^T / (|x_ij|^2 + 0.01 r^2),
              mu_ij = (mu_i + mu_j) / 2
    B_i     = 10 mu_ib / (rho_i r^2) [G_t (I - n n^T) + G_n n n^T]          (solid friction)

M_ij is symmetric (equal masses) and negative semi-definite, so A is symmetric positive definite
and conjugate gradients apply, preconditioned by the inverse of A's 3x3 diagonal blocks.

The solid enters with viscosity ``boundary_viscosity`` mu_b. Across the fluid-solid interface
the pair viscosity is the harmonic mean mu_ib = 2 mu_i mu_b / (mu_i + mu_b), the interface
coefficient that keeps shear stress continuous across a viscosity jump (Cleary & Monaghan 1999,
J. Comput. Phys. 148). For mu_b >> mu_i it tends to 2 mu_i: the solid is a no-slip wall whose
friction converges as mu_b grows instead of freezing every particle within r of the wall.

CG solves for the velocity change y = v_new - b (A y = b - A b), warm-started from the previous
step's change, and stops when |r| <= viscosity_tolerance |b| (A >= I, so the velocity error is
below that too); it runs ``CHUNK`` iterations per kernel launch and its scalars stay on the device.
"""


import taichi as ti

CHUNK = 2  # iterations per kernel launch (more unrolling compiles much slower)
REGULARIZATION = 0.01
# device scalars of the CG iteration
GAMMA, GAMMA_NEW, DELTA, ALPHA, BETA, RR, BB = range(7)
SCALARS = 7


@ti.data_oriented
class ImplicitViscosity:
    def __init__(self, state, grid, boundary, particle_diameter: float, density: float,
                 boundary_viscosity: float):
        self.state = state
        self.grid = grid
        self.boundary = boundary
        self.r = 2.0 * particle_diameter
        self.m = density * particle_diameter**3
        self.boundary_viscosity = boundary_viscosity
        capacity = state.capacity
        vec = lambda: ti.Vector.field(3, float, capacity)  # noqa: E731
        self.solution, self.residual, self.z, self.w, self.p, self.q = (vec() for _ in range(6))
        self.previous_change = vec()
        state.register("previous_change", self.previous_change)
        self.inverse_diagonal = ti.Matrix.field(3, 3, float, capacity)
        self.coupling = ti.field(ti.f32)  # c_ij slope_ij of every listed pair, fixed during a solve
        ti.root.dense(ti.i, capacity).dense(ti.j, grid.max_neighbours).place(self.coupling)
        self.scalars = ti.field(ti.f64, SCALARS)
        self.active = ti.field(ti.i32, ())
        self.iterations = ti.field(ti.i32, ())

    @ti.func
    def interface_viscosity(self, mu_i):
        mu_b = self.boundary_viscosity
        result = 0.0
        if mu_i + mu_b > 0.0:
            result = 2.0 * mu_i * mu_b / (mu_i + mu_b)
        return result

    @ti.func
    def wall_tensor(self, i):
        rho_i = self.state.rho[i]
        coefficient = 10.0 * self.interface_viscosity(self.state.mu[i]) / (rho_i * self.r * self.r)
        return coefficient * self.boundary.friction[i]

    @ti.func
    def pair_tensor_scale(self, i, j, xij):
        """Scalar c with M_ij = c grad W_ij x_ij^T (= c slope_ij x_ij x_ij^T)."""
        mu_ij = 0.5 * (self.state.mu[i] + self.state.mu[j])
        return 10.0 * self.m * mu_ij / (
            self.state.rho[i] * self.state.rho[j] * (xij.norm_sqr() + REGULARIZATION * self.r**2))

    @ti.func
    def apply(self, i, u: ti.template(), dt):
        """(A u)_i."""
        x = ti.static(self.state.x)
        xi = x[i]
        ui = u[i]
        acceleration = self.wall_tensor(i) @ ui
        for k in range(self.grid.count[i]):
            j = self.grid.neighbours[i, k]
            xij = xi - x[j]
            acceleration += (self.coupling[i, k] * (ui - u[j]).dot(xij)) * xij
        return ui - dt * acceleration

    @ti.kernel
    def _setup(self, n: ti.i32, dt: float):
        """Set up A y = c for the velocity change y = v_new - v, c = v - A v (= dt a_visc(v)).

        The change is what the warm start carries over from the previous step; the tolerance is
        relative to the velocity |v|, so it bounds the velocity error |A^-1 r| <= |r| at any mu.
        """
        x, v = ti.static(self.state.x, self.state.v)
        for i in range(n):
            self.solution[i] = self.previous_change[i] * (0.0 if self.state.is_held(i) else 1.0)
        for k in ti.static(range(SCALARS)):
            self.scalars[k] = 0.0
        for i in range(n):
            xi = x[i]
            vi = v[i]
            yi = self.solution[i]
            wall = self.wall_tensor(i)
            diagonal = wall
            viscous_v = wall @ vi
            viscous_y = wall @ yi
            for k in range(self.grid.count[i]):
                j = self.grid.neighbours[i, k]
                xij = xi - x[j]
                c = self.pair_tensor_scale(i, j, xij) * self.grid.slope[i, k]
                self.coupling[i, k] = ti.cast(c, ti.f32)
                diagonal += c * xij.outer_product(xij)
                viscous_v += (c * (vi - v[j]).dot(xij)) * xij
                viscous_y += (c * (yi - self.solution[j]).dot(xij)) * xij
            inverse = (ti.Matrix.identity(float, 3) - dt * diagonal).inverse()
            self.inverse_diagonal[i] = inverse
            r = dt * viscous_v - (yi - dt * viscous_y)
            if self.state.is_held(i):  # prescribed velocity: the row leaves the system
                r = ti.Vector.zero(float, 3)
            self.residual[i] = r
            self.z[i] = inverse @ r
            self.p[i] = ti.Vector.zero(float, 3)
            self.q[i] = ti.Vector.zero(float, 3)
            self.scalars[BB] += vi.norm_sqr()
        for i in range(n):
            w = self.apply(i, self.z, dt) * (0.0 if self.state.is_held(i) else 1.0)
            self.w[i] = w
            self.scalars[GAMMA] += self.residual[i].dot(self.z[i])
            self.scalars[DELTA] += w.dot(self.z[i])
            self.scalars[RR] += self.residual[i].norm_sqr()
        # a floor of (1e-12 m/s)^2 per particle, so that a fluid at rest converges at once
        self.scalars[BB] = ti.max(self.scalars[BB], 1e-24 * n)
        if self.scalars[DELTA] > 0.0:
            self.scalars[ALPHA] = self.scalars[GAMMA] / self.scalars[DELTA]

    @ti.kernel
    def _chunk(self, n: ti.i32, dt: float, tolerance2: ti.f64, max_iterations: ti.i32):
        """Preconditioned CG after Chronopoulos & Gear (1989): one neighbour pass and one
        reduction phase per iteration. u = M r (z here), w = A u, p the direction, q = A p."""
        for _ in ti.static(range(CHUNK)):
            if self.active[None]:
                if self.scalars[RR] <= tolerance2 * self.scalars[BB] or \
                        self.iterations[None] >= max_iterations or self.scalars[DELTA] <= 0.0:
                    self.active[None] = 0
            for i in range(n):
                if self.active[None]:
                    alpha, beta = self.scalars[ALPHA], self.scalars[BETA]
                    p = self.z[i] + beta * self.p[i]
                    q = self.w[i] + beta * self.q[i]
                    self.p[i] = p
                    self.q[i] = q
                    self.solution[i] += alpha * p
                    r = self.residual[i] - alpha * q
                    self.residual[i] = r
                    self.z[i] = self.inverse_diagonal[i] @ r
            if self.active[None]:
                self.scalars[GAMMA_NEW] = 0.0
                self.scalars[DELTA] = 0.0
                self.scalars[RR] = 0.0
            for i in range(n):
                if self.active[None]:
                    w = self.apply(i, self.z, dt) * (0.0 if self.state.is_held(i) else 1.0)
                    self.w[i] = w
                    self.scalars[GAMMA_NEW] += self.residual[i].dot(self.z[i])
                    self.scalars[DELTA] += w.dot(self.z[i])
                    self.scalars[RR] += self.residual[i].norm_sqr()
            if self.active[None]:
                self.iterations[None] += 1
                gamma_new = self.scalars[GAMMA_NEW]
                beta = gamma_new / self.scalars[GAMMA]
                denominator = self.scalars[DELTA] - beta * gamma_new / self.scalars[ALPHA]
                self.scalars[BETA] = beta
                self.scalars[ALPHA] = gamma_new / denominator if denominator > 0.0 else 0.0
                self.scalars[GAMMA] = gamma_new

    @ti.kernel
    def _finish(self, n: ti.i32):
        for i in range(n):
            self.state.v[i] += self.solution[i]
            self.previous_change[i] = self.solution[i]

    def solve(self, n: int, dt: float, tolerance: float, max_iterations: int) -> int:
        """Replace the velocities v by the solution of A v_new = v; return the CG iterations."""
        self._setup(n, dt)
        self.active[None] = 1
        self.iterations[None] = 0
        for _ in range(max_iterations // CHUNK + 2):
            self._chunk(n, dt, tolerance * tolerance, max_iterations)
            if not self.active[None]:
                break
        self._finish(n)
        return int(self.iterations[None])

    def relative_residual(self) -> float:
        return (float(self.scalars[RR]) / float(self.scalars[BB])) ** 0.5
