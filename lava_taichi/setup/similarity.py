"""The scales of a viscous lava flow fed at a constant flux down a slope, and the dimensionless
groups that say when a small scene is the paper's flow made smaller.

Lubrication theory for a flow of thickness h on a slope s = tan(theta) (small slope, Reynolds
number below about 1) reads h_t + div(h^3 / nu' (s e_x - grad h)) = 0 with nu' = 3 mu / (rho g).
Fed at flux Q, it has one depth, length and time scale (Lister 1992, J. Fluid Mech. 242):

    h0 = (nu' Q)^(1/4),    l = h0 / s,    t0 = l^2 h0 / Q,

and the slope scales out of it. So a flow whose age law mu = mu* + alpha t stiffens it in
tau = mu* / alpha is the same flow, at any size and slope, when tau / t0 (stiffening against
spreading), r / l (the vent's radius) and T / t0 (the duration) are the same, and its Reynolds
number rho (Q / (l h0)) h0 / mu* stays below 1. What the small scene does not keep is the
flow's aspect ratio h0 / l = s: a steeper slope is a thicker flow for its length, which is why
it costs fewer particles (the lava erupted by T/t0 is s^-2 (T/t0) h0^3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class FlowScales:
    depth: float         # h0, m
    length: float        # l, m
    time: float          # t0, s
    speed: float         # Q / (l h0), m/s
    reynolds: float      # rho U h0 / mu*
    stiffening: float    # tau / t0, with tau = mu* / alpha
    vent: float          # r / l
    duration: float      # T / t0


def flow_scales(flux: float, viscosity: float, viscosity_rate: float, density: float,
                gravity: float, slope: float, vent_radius: float, duration: float) -> FlowScales:
    """The scales above for flux Q (m^3/s), mu* (Pa s), alpha (Pa), rho, g, slope s = tan(theta),
    the vent's radius (m) and the run's duration T (s)."""
    depth = (3.0 * viscosity / (density * gravity) * flux) ** 0.25
    length = depth / slope
    time = length**2 * depth / flux
    speed = flux / (length * depth)
    tau = viscosity / viscosity_rate if viscosity_rate > 0 else math.inf
    return FlowScales(depth, length, time, speed, density * speed * depth / viscosity,
                      tau / time, vent_radius / length, duration / time)


def vent_flow_scales(params, slope: float) -> FlowScales:
    """The scales of a scene fed by one vent of ``vent_radius`` at ``vent_velocity``."""
    flux = math.pi * params.vent_radius**2 * params.vent_velocity
    return flow_scales(flux, params.viscosity, params.viscosity_rate, params.density,
                       params.gravity, slope, params.vent_radius, params.end_time)


def vent_depth_scale(params) -> float | None:
    """h0 (m) of a scene's vent, None without one: the depth of its flow on a slope as on a
    plane (Huppert 1982's dome height scale is the same), so any slope gives it."""
    if not params.get("vent_radius") or not params.get("vent_velocity"):
        return None
    return vent_flow_scales(params, slope=1.0).depth
