"""Explicit parts of the step: gravity, the inflow of vents, advection (eq. 9), keeping
particles out of solids (boundary.py: the approach limit, then push-out), marking those that
left the domain, and the per-step reductions (max speed, kinetic energy, the first non-finite
particle, and before particles move the fastest one and the lava's extent along the vertical,
for the blow-up guard); and the displacement that settles the initial state."""

import math

import taichi as ti

from .threads import serial_for


@ti.data_oriented
class Motion:
    def __init__(self, state, boundary, gravity, mass: float, domain=None,
                 period=(0.0, 0.0, 0.0)):
        """``gravity``: the acceleration vector (m/s^2), -g z in every scene script;
        ``period``: the length of each periodic axis (0: open), positions kept in [0, L)."""
        self.state = state
        self.period = tuple(float(length) for length in period)
        self.boundary = boundary
        self.gravity = tuple(float(g) for g in gravity)
        norm = math.sqrt(sum(g * g for g in self.gravity))
        self.up = tuple(-g / norm for g in self.gravity) if norm > 0 else (0.0, 0.0, 1.0)
        self.mass = mass
        # (x_min, x_max, y_min, y_max, z_min): particles outside are removed; None: no bounds
        self.domain = tuple(domain) if domain is not None else (-math.inf, math.inf, -math.inf,
                                                                 math.inf, -math.inf)
        self.max_speed = ti.field(ti.f64, ())
        self.kinetic_energy = ti.field(ti.f64, ())
        self.bad = ti.field(ti.i32, ())
        self.left = ti.field(ti.i32, ())
        self.below = ti.field(ti.i32, ())  # of those that left, the ones under the floor
        self.fastest_speed = ti.field(ti.f64, ())
        self.fastest_index = ti.field(ti.i32, ())
        self.top = ti.field(ti.f64, ())
        self.bottom = ti.field(ti.f64, ())

    @ti.kernel
    def _advect_and_measure(self, n: ti.i32, dt: float, t: float, serial: ti.template()):
        x_min, x_max, y_min, y_max, z_min = ti.static(self.domain)
        self.left[None] = 0
        self.below[None] = 0
        ti.loop_config(serialize=serial)
        for i in range(n):
            if not self.state.is_held(i):
                self.boundary.limit_approach(i, dt)
            if ti.static(self.state.inflow):
                if self.state.held[i]:
                    self.state.v[i] = self.state.hold_velocity[i]
            self.state.x[i] += dt * self.state.v[i]
            self.wrap(i)
            if ti.static(self.state.inflow):
                self.state.held[i] = 1 if t + dt < self.state.hold_until[i] else 0
            self.boundary.push_out(i)
            p = self.state.x[i]
            inside = (p[0] >= x_min and p[0] <= x_max and p[1] >= y_min and p[1] <= y_max
                      and p[2] >= z_min)
            self.state.alive[i] = 1 if inside else 0
            if not inside:
                self.left[None] += 1
                if p[2] < z_min:
                    self.below[None] += 1
        self.max_speed[None] = 0.0
        self.kinetic_energy[None] = 0.0
        self.bad[None] = n
        ti.loop_config(serialize=serial)
        for i in range(n):
            v2 = ti.cast(self.state.v[i].norm_sqr(), ti.f64)
            ti.atomic_max(self.max_speed[None], v2)
            self.kinetic_energy[None] += 0.5 * self.mass * v2
            finite = v2 == v2 and v2 < 1e300
            for a in ti.static(range(3)):
                finite = finite and self.state.x[i][a] == self.state.x[i][a]
            if not finite:
                ti.atomic_min(self.bad[None], i)
        self.max_speed[None] = ti.sqrt(self.max_speed[None])

    @ti.func
    def wrap(self, i):
        """Bring a position back into [0, L) along each periodic axis."""
        for a in ti.static(range(3)):
            if ti.static(self.period[a] > 0):
                length = self.period[a]
                self.state.x[i][a] -= length * ti.floor(self.state.x[i][a] / length)

    def advect(self, n: int, dt: float, t: float) -> tuple[float, float, int, int, int]:
        """Move the particles from time t by dt; return (max speed, kinetic energy, index of the
        first particle with a non-finite position or velocity or -1, particles that left the
        domain, of those the ones that left under its floor). Particles that left are marked
        with alive = 0 and dropped by the next sort."""
        self._advect_and_measure(n, dt, t, serial_for(n))
        bad = int(self.bad[None])
        return (float(self.max_speed[None]), float(self.kinetic_energy[None]),
                -1 if bad >= n else bad, int(self.left[None]), int(self.below[None]))

    @ti.kernel
    def _fastest(self, n: ti.i32, serial: ti.template()):
        up = ti.Vector(self.up)
        self.fastest_speed[None] = 0.0
        self.top[None] = -math.inf
        self.bottom[None] = math.inf
        ti.loop_config(serialize=serial)
        for i in range(n):
            ti.atomic_max(self.fastest_speed[None], ti.cast(self.state.v[i].norm(), ti.f64))
            height = ti.cast(self.state.x[i].dot(up), ti.f64)
            ti.atomic_max(self.top[None], height)
            ti.atomic_min(self.bottom[None], height)
        self.fastest_index[None] = n
        ti.loop_config(serialize=serial)
        for i in range(n):
            if ti.cast(self.state.v[i].norm(), ti.f64) >= self.fastest_speed[None]:
                ti.atomic_min(self.fastest_index[None], i)

    def fastest(self, n: int) -> tuple[float, int, float, float]:
        """(largest speed, index of a particle that has it, height of the highest and of the
        lowest particle along the vertical) before the particles move: what a step is about
        to do."""
        self._fastest(n, serial_for(n))
        return (float(self.fastest_speed[None]), int(self.fastest_index[None]),
                float(self.top[None]), float(self.bottom[None]))

    def displace(self, n: int, dt: float) -> None:
        """x += dt v with the approach to solids limited, and nothing else: no time passes, no
        particle is released or removed (the settling of the initial state, simulation.py)."""
        self._displace(n, dt, serial_for(n))

    def add_gravity(self, n: int, dt: float) -> None:
        """v += g dt, but for particles whose velocity is prescribed."""
        self._add_gravity(n, dt, serial_for(n))

    @ti.kernel
    def _displace(self, n: ti.i32, dt: float, serial: ti.template()):
        ti.loop_config(serialize=serial)
        for i in range(n):
            if not self.state.is_held(i):
                self.boundary.limit_approach(i, dt)
                self.state.x[i] += dt * self.state.v[i]
                self.wrap(i)
                self.boundary.push_out(i)

    @ti.kernel
    def _add_gravity(self, n: ti.i32, dt: float, serial: ti.template()):
        g = ti.Vector(self.gravity)
        ti.loop_config(serialize=serial)
        for i in range(n):
            if not self.state.is_held(i):
                self.state.v[i] += dt * g
