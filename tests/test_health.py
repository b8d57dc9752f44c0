"""A run's health warnings: what the step records and the scene's parameters say is out of line."""

import math

import lava_taichi as lt
from lava_taichi.runs import health
from lava_taichi.solver.simulation import StepRecord


def records(dt, steps=10, particles=1000):
    """Healthy steps of one size (s): nothing removed, pushed out, capped or retried."""
    return [StepRecord(time=(k + 1) * dt, dt=dt, particles=particles, max_speed=0.01,
                       kinetic_energy=0.0, density_error_mean=0.0, density_error_max=0.0,
                       divergence_iterations=1, viscosity_iterations=5, density_iterations=2,
                       balance_iterations=1, viscosity_capped=0, removed=0, removed_below=0,
                       pushed_out=0, emitted_volume=0.0, rejected_steps=0, unconverged=0,
                       wall_time=0.01) for k in range(steps)]


def vent_lava(d, rheology="constant"):
    """Glycerol-like lava fed at 1 ml/s (the point source of benchmarks/point_source.py): its
    depth scale (3 mu Q / (rho g))^(1/4) is 4.18 mm."""
    flux, radius = 1e-6, 0.004
    return lt.resolve({"vent_radius": radius, "vent_velocity": flux / (math.pi * radius**2)},
                      {"particle_diameter": d, "viscosity": 1.0, "density": 1000.0,
                       "rheology": rheology})


def warnings_of(params, dt):
    return health.warnings(health.summarize(records(dt), params, [0.01]))


def test_a_thin_runny_flow_at_long_steps_is_warned_of_with_the_size_and_step_that_cure_it():
    found = warnings_of(vent_lava(0.0015), dt=0.0088)  # 2.8 particles deep, g dt^2/d = 0.51
    assert len(found) == 1
    depth = (3 * 1e-3 * 1e-6 / 9.81) ** 0.25
    assert "2.8 particles" in found[0] and f"particle_diameter <= {depth / 4:.3g} m" in found[0]
    assert f"max_time_step <= {0.2 * math.sqrt(0.0015 / 9.81):.3g} s" in found[0]


def test_a_resolved_flow_a_short_step_or_a_stiffening_lava_is_not():
    assert warnings_of(vent_lava(0.001), dt=0.0069) == []           # 4.2 particles deep
    assert warnings_of(vent_lava(0.0015), dt=0.002) == []           # g dt^2/d = 0.026
    assert warnings_of(vent_lava(0.0015, "age"), dt=0.0088) == []   # it thickens as it ages
    dam_break = lt.resolve({}, {"particle_diameter": 0.05})         # no vent
    assert warnings_of(dam_break, dt=0.1) == []
