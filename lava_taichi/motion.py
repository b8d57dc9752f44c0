"""Explicit parts of the step: gravity, advection (eq. 9), keeping particles out of solids and
the per-step reductions (max speed, kinetic energy, the first non-finite particle)."""


import taichi as ti


@ti.data_oriented
class Motion:
    def __init__(self, state, boundary, gravity: float, mass: float):
        self.state = state
        self.boundary = boundary
        self.gravity = gravity
        self.mass = mass
        self.max_speed = ti.field(ti.f64, ())
        self.fastest = ti.field(ti.i32, ())
        self.kinetic_energy = ti.field(ti.f64, ())
        self.bad = ti.field(ti.i32, ())

    @ti.kernel
    def _advect_and_measure(self, n: ti.i32, dt: float):
        for i in range(n):
            self.state.x[i] += dt * self.state.v[i]
            self.boundary.push_out(i)
        self.max_speed[None] = 0.0
        self.kinetic_energy[None] = 0.0
        self.bad[None] = n
        for i in range(n):
            v2 = ti.cast(self.state.v[i].norm_sqr(), ti.f64)
            ti.atomic_max(self.max_speed[None], v2)
            self.kinetic_energy[None] += 0.5 * self.mass * v2
            finite = v2 == v2 and v2 < 1e300
            for a in ti.static(range(3)):
                finite = finite and self.state.x[i][a] == self.state.x[i][a]
            if not finite:
                ti.atomic_min(self.bad[None], i)
        self.fastest[None] = -1
        for i in range(n):
            if ti.cast(self.state.v[i].norm_sqr(), ti.f64) == self.max_speed[None]:
                self.fastest[None] = i
        self.max_speed[None] = ti.sqrt(self.max_speed[None])

    def advect(self, n: int, dt: float) -> tuple[float, float, int, int]:
        """Move the particles by dt; return (max speed, kinetic energy, index of the fastest
        particle, index of the first with a non-finite position or velocity, or -1)."""
        self._advect_and_measure(n, dt)
        bad = int(self.bad[None])
        return (float(self.max_speed[None]), float(self.kinetic_energy[None]),
                int(self.fastest[None]), -1 if bad >= n else bad)

    @ti.kernel
    def add_gravity(self, n: ti.i32, dt: float):
        for i in range(n):
            self.state.v[i][2] -= dt * self.gravity
