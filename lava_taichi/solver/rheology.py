"""Lava rheology (the paper's section 4): its three viscosity laws, age and crystallization.

* ``constant`` (model 1):  mu = mu*
* ``age``      (model 2):  mu = mu* + alpha t, t the particle's age (time since it entered)
* ``crystal``  (model 3):  Costa et al. (2009), paper eq. 11, with theta = phi / phi*,

      mu(phi) = mu* (1 + theta^delta) [1 - (1 - xi) erf( sqrt(pi) / (2 (1 - xi)) theta (1 + theta^gamma) )]^(-B phi*)

  and crystallization kinetics (eq. 12)  D phi / Dt = -(phi - phi_eq) / tau, integrated exactly per
  step:  phi <- phi_eq + (phi - phi_eq) exp(-dt / tau),  stable for any dt.

Every law is capped at ``max_viscosity``; the particles held at the cap are counted. The law is
compiled in with ``ti.static``: a constant scene allocates no age or crystal field and runs no
rheology kernel at all; an age scene allocates ``age``; a crystal scene ``age`` and
``crystal_fraction``. What the laws cost and do to a dome: docs/design/rheology.md.
"""

import math

import numpy as np
import taichi as ti

from .threads import serial_for


def costa_viscosity(phi, viscosity, phi_star=0.384, delta=7.24, gamma=5.76, xi=4.63e-4, b=2.5):
    """Paper eq. 11 in NumPy (math.erf), for analysis, plots and tests."""
    theta = np.asarray(phi, dtype=float) / phi_star
    argument = math.sqrt(math.pi) / (2 * (1 - xi)) * theta * (1 + theta**gamma)
    erf = np.vectorize(math.erf)(argument)
    return viscosity * (1 + theta**delta) * (1 - (1 - xi) * erf) ** (-b * phi_star)


@ti.func
def erfc(x):
    """Complementary error function for x >= 0, fractional error < 1.2e-7 (Chebyshev fit,
    Numerical Recipes 'erfcc'); the relative accuracy of erfc, not erf, is what eq. 11 needs
    where erf -> 1 and the bracket tends to xi."""
    t = 1.0 / (1.0 + 0.5 * x)
    poly = -x * x - 1.26551223 + t * (1.00002368 + t * (0.37409196 + t * (0.09678418 + t * (
        -0.18628806 + t * (0.27886807 + t * (-1.13520398 + t * (1.48851587 + t * (
            -0.82215223 + t * 0.17087277))))))))
    return t * ti.exp(poly)


@ti.func
def one_minus_scaled_erf(x, scale):
    """1 - scale erf(x) for x >= 0: the Taylor series of erf below 0.5 (exact at 0), the
    complementary function above, where 1 - scale erf(x) = (1 - scale) + scale erfc(x)."""
    result = 0.0
    if x < 0.5:
        term = x
        total = x
        for n in ti.static(range(1, 9)):
            term *= -x * x / n
            total += term / (2 * n + 1)
        result = 1.0 - scale * 2.0 / ti.sqrt(math.pi) * total
    else:
        result = (1.0 - scale) + scale * erfc(x)
    return result


@ti.data_oriented
class Rheology:
    """Per-particle age, crystal fraction and viscosity law of one scene."""

    def __init__(self, state, params):
        self.law = params.rheology if "rheology" in params else "constant"
        self.state = state
        self.viscosity = params.viscosity
        self.max_viscosity = params.max_viscosity if "max_viscosity" in params else math.inf
        self.capped = ti.field(ti.i32, ())
        self.fields = {}
        if self.law in ("age", "crystal"):
            self.age = ti.field(float, state.capacity)
            state.register("age", self.age, snapshot="age", attrs=(("units", "s"),))
            self.fields["age"] = self.age
        if self.law == "age":
            self.rate = params.viscosity_rate
        if self.law == "crystal":
            self.phi = ti.field(float, state.capacity)
            state.register("crystal_fraction", self.phi, snapshot="crystal_fraction",
                           attrs=(("units", "1"), ("long_name", "crystal volume fraction")))
            self.fields["crystal_fraction"] = self.phi
            self.phi_initial = params.crystal_fraction_initial
            self.phi_equilibrium = params.crystal_fraction_equilibrium
            self.growth_time = params.crystal_growth_time
            self.phi_star = params.critical_crystal_fraction
            self.delta = params.costa_delta
            self.gamma = params.costa_gamma
            self.xi = params.costa_xi
            self.b = params.einstein_coefficient

    @property
    def evolves(self) -> bool:
        return self.law != "constant"

    @ti.func
    def viscosity_of(self, i):
        mu = self.viscosity
        if ti.static(self.law == "age"):
            mu = self.viscosity + self.rate * self.age[i]
        if ti.static(self.law == "crystal"):
            theta = self.phi[i] / self.phi_star
            argument = ti.sqrt(math.pi) / (2.0 * (1.0 - self.xi)) * theta * (1.0 + theta ** self.gamma)
            bracket = one_minus_scaled_erf(argument, 1.0 - self.xi)
            mu = self.viscosity * (1.0 + theta ** self.delta) * bracket ** (-self.b * self.phi_star)
        return mu

    @ti.kernel
    def _set_viscosity(self, start: ti.i32, n: ti.i32, serial: ti.template()):
        self.capped[None] = 0
        ti.loop_config(serialize=serial)
        for i in range(start, n):
            mu = self.viscosity_of(i)
            if mu >= self.max_viscosity:
                mu = self.max_viscosity
                self.capped[None] += 1
            self.state.mu[i] = mu

    @ti.kernel
    def _initialize(self, start: ti.i32, n: ti.i32, serial: ti.template()):
        ti.loop_config(serialize=serial)
        for i in range(start, n):
            if ti.static(self.law in ("age", "crystal")):
                self.age[i] = 0.0
            if ti.static(self.law == "crystal"):
                self.phi[i] = self.phi_initial

    @ti.kernel
    def _advance(self, n: ti.i32, dt: float, serial: ti.template()):
        ti.loop_config(serialize=serial)
        for i in range(n):
            self.age[i] += dt
            if ti.static(self.law == "crystal"):
                decay = ti.exp(-dt / self.growth_time)
                self.phi[i] = self.phi_equilibrium + (self.phi[i] - self.phi_equilibrium) * decay

    def initialize(self, start: int, n: int) -> None:
        """New particles [start, n): age 0, initial crystal fraction, their viscosity."""
        serial = serial_for(n)  # as the step it is part of goes (threads.py)
        if self.evolves:
            self._initialize(start, n, serial)
        self._set_viscosity(start, n, serial)

    def advance(self, n: int, dt: float) -> int:
        """Age and crystallize every particle by dt and update the viscosity; particles capped."""
        if not self.evolves:
            return 0
        serial = serial_for(n)
        self._advance(n, dt, serial)
        self._set_viscosity(0, n, serial)
        return int(self.capped[None])
