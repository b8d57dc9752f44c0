"""The constants of the SPH discretization, in one place (plain Python, no Taichi).

Particles are spheres of diameter d standing for a volume d^3 (mass rho0 d^3, the SPLisHSPlasH
convention); the cubic spline kernel reaches r = 2 d (SPLisHSPlasH's four particle radii); the
solid's viscous friction regularizes 1 / |y|^2 with 0.01 r^2 as the paper's eq. 8 does (the
pair term needs no regularization: viscosity.py); fluid fills the body-centred cubic lattice
whose cube of edge (2 d^3)^(1/3) holds two particles.
"""

SUPPORT_RADIUS_PER_DIAMETER = 2.0
REGULARIZATION = 0.01  # of r^2, in the solid friction's 1 / (|y|^2 + 0.01 r^2) (halfspace.py)
ITERATIONS_PER_LAUNCH = 2  # solver iterations unrolled into one kernel (more compile slower)


def support_radius(d: float) -> float:
    return SUPPORT_RADIUS_PER_DIAMETER * d


def particle_mass(density: float, d: float) -> float:
    return density * d**3


def bcc_cube_edge(d: float) -> float:
    """Edge of the body-centred cube that holds two particles of volume d^3."""
    return (2.0 * d**3) ** (1.0 / 3.0)
