"""Axisymmetric viscous gravity currents of Huppert (1982) and the dam-break error measures.

Huppert, H. E. (1982), The propagation of two-dimensional and axisymmetric viscous gravity
currents over a rigid horizontal surface, J. Fluid Mech. 121, 43-58. A volume q t^alpha on a
horizontal no-slip floor spreads as R_N = xi_N (rho g q^3 / (3 mu))^(1/8) t^((3 alpha + 1)/8).

A fixed volume Q (alpha = 0, the dam break of the paper's section 3):

    R_N(t)   = xi_N (rho g Q^3 t / (3 mu))^(1/8),       xi_N = (1024 / (81 pi^3))^(1/8)
    H(R, t)  = xi_N^(2/3) (3 Q mu / (rho g t))^(1/4) Psi(xi / xi_N),
               xi = R (rho g Q^3 t / (3 mu))^(-1/8),     Psi(z) = (3/16 (1 - z^2))^(1/3)

A constant flux q (alpha = 1, a dome fed by a vent): R_N(t) = 0.715 (rho g q^3 / (3 mu))^(1/8)
t^(1/2), with xi_N = 0.715 from the similarity equation (Huppert's table 1; integrating it from
the front inwards gives 0.7150).

Errors of the dam break: front = largest radial distance of a particle; profile error = RMS
over annuli of width ``annulus_width`` inside R_N of (column height - H) / H(0), with column
height = (particles in the annulus x d^3) / annulus area.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError

XI_N = (1024.0 / (81.0 * math.pi**3)) ** 0.125
XI_CONSTANT_FLUX = 0.715


def _similarity_scale(t: float, volume: float, density: float, viscosity: float, g: float) -> float:
    return (density * g * volume**3 * t / (3.0 * viscosity)) ** 0.125


def front_radius(t: float, volume: float, density: float, viscosity: float, g: float = 9.81) -> float:
    """R_N(t) in m."""
    return XI_N * _similarity_scale(t, volume, density, viscosity, g)


def front_radius_constant_flux(t: float, flux: float, density: float, viscosity: float,
                               g: float = 9.81) -> float:
    """R_N(t) in m of the current fed at a constant flux (m^3/s) from t = 0."""
    return XI_CONSTANT_FLUX * (density * g * flux**3 / (3.0 * viscosity)) ** 0.125 * t**0.5


def height(radius, t: float, volume: float, density: float, viscosity: float, g: float = 9.81):
    """H(R, t) in m; zero beyond the front."""
    radius = np.asarray(radius, dtype=float)
    z = radius / _similarity_scale(t, volume, density, viscosity, g) / XI_N
    shape = np.cbrt(np.clip(3.0 / 16.0 * (1.0 - z * z), 0.0, None))
    scale = XI_N ** (2.0 / 3.0) * (3.0 * volume * viscosity / (density * g * t)) ** 0.25
    return scale * shape


@dataclass(frozen=True)
class Profile:
    """Simulated and analytic radial profiles at one time, and the errors between them."""

    time: float
    front: float
    front_analytic: float
    radius: np.ndarray
    column_height: np.ndarray
    analytic_height: np.ndarray
    centre_height: float
    solution: tuple[float, float, float, float]  # volume, density, viscosity, g of H(R, t)

    @property
    def front_error(self) -> float:
        """(simulated front - R_N) / R_N."""
        return self.front / self.front_analytic - 1.0

    @property
    def profile_error(self) -> float:
        """RMS of (column height - H) / H(0) over the annuli inside R_N."""
        return float(np.sqrt(np.mean(((self.column_height - self.analytic_height)
                                      / self.centre_height) ** 2)))


def measure(positions: np.ndarray, t: float, particle_diameter: float, density: float,
            viscosity: float, g: float = 9.81, annulus_width: float = 0.1,
            centre=(0.0, 0.0)) -> Profile:
    """Compare particle positions at time t with Huppert's solution (volume = N d^3)."""
    positions = np.asarray(positions)
    radial = np.hypot(positions[:, 0] - centre[0], positions[:, 1] - centre[1])
    volume = len(positions) * particle_diameter**3
    r_n = front_radius(t, volume, density, viscosity, g)
    edges = np.arange(0.0, r_n + 1e-12, annulus_width)
    if len(edges) < 2:
        raise ParameterError(f"annulus_width = {annulus_width} m is wider than the front radius "
                         f"{r_n:.3g} m")
    counts, _ = np.histogram(radial, bins=edges)
    areas = math.pi * (edges[1:] ** 2 - edges[:-1] ** 2)
    mids = 0.5 * (edges[1:] + edges[:-1])
    return Profile(
        time=t, front=float(radial.max()), front_analytic=r_n, radius=mids,
        column_height=counts * particle_diameter**3 / areas,
        analytic_height=height(mids, t, volume, density, viscosity, g),
        centre_height=float(height(0.0, t, volume, density, viscosity, g)),
        solution=(volume, density, viscosity, g),
    )
