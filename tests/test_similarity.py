"""The channel scene is model 2 made smaller: the same dimensionless groups, resolved."""

import math

import numpy as np
import pytest

from helpers import scene
from lava_taichi.setup.similarity import flow_scales, vent_flow_scales
from lava_taichi.setup.synthetic_volcanoes import slope_with_runout

FLANK_SLOPE = 77.4 / 1000.0  # model 2's flank: 77 m of drop over the first km below its vent


def test_flow_scales_follow_the_lubrication_balance():
    """h0^4 = nu' Q with nu' = 3 mu / (rho g); l = h0 / s; t0 = l^2 h0 / Q; doubling the flux
    thickens the flow by 2^(1/4)."""
    one = flow_scales(1.0, 1e3, 100.0, 2600.0, 9.81, 0.1, 0.5, 100.0)
    assert one.depth**4 == pytest.approx(3e3 / (2600.0 * 9.81))
    assert one.length == pytest.approx(10.0 * one.depth)
    assert one.time == pytest.approx(one.length**2 * one.depth)  # t0 = l^2 h0 / Q, Q = 1 m^3/s
    assert one.stiffening == pytest.approx(10.0 / one.time)
    two = flow_scales(2.0, 1e3, 100.0, 2600.0, 9.81, 0.1, 0.5, 100.0)
    assert two.depth / one.depth == pytest.approx(2.0**0.25)


def test_the_channel_scene_shares_model_2s_groups_at_eight_particles_through_its_depth():
    model2 = scene("model2_age_viscosity")
    small = scene("channel_on_slope")
    paper = vent_flow_scales(model2.params, FLANK_SLOPE)
    ours = vent_flow_scales(small.params, math.tan(math.radians(small.params.slope_angle)))
    assert ours.stiffening == pytest.approx(paper.stiffening, rel=0.03)
    assert ours.vent == pytest.approx(paper.vent, rel=0.03)
    assert ours.reynolds < 1.0 and paper.reynolds < 1.0
    assert ours.depth / small.params.particle_diameter >= 8.0
    assert ours.duration >= 20.0


def test_the_runout_flank_falls_at_its_two_slopes():
    terrain = slope_with_runout(20.0, 6.0, 0.1, 20.0, 8.0, 6.0)
    profile = terrain.z[0]
    x = terrain.x0 + terrain.dx * np.arange(len(profile))
    gradient = -np.gradient(profile, x)
    assert gradient[x < 2.0] == pytest.approx(math.tan(math.radians(20.0)), rel=1e-3)
    assert gradient[x > 11.0] == pytest.approx(math.tan(math.radians(8.0)), rel=1e-3)
    assert terrain.height(0.0, 0.0) == pytest.approx(0.0, abs=1e-9)
    assert np.ptp(terrain.z, axis=0).max() == 0.0  # the same profile at every y


def drop_below_vent(built, distance):
    """The mean slope of a scene's terrain over ``distance`` m downhill (+y) of its vent."""
    vent = built.vents[0]
    return (built.terrain.height(vent.x, vent.y)
            - built.terrain.height(vent.x, vent.y + distance)) / distance


def test_model_2_on_its_own_flank_made_smaller_is_the_same_flow():
    """model2_similar: the paper's flank, lengths scaled by l/l_paper and heights by
    h0/h0_paper, under lava that shares model 2's groups."""
    model2, small = scene("model2_age_viscosity"), scene("model2_similar")
    length = small.params.terrain_size / model2.params.terrain_size
    depth = small.params.terrain_relief / model2.params.terrain_relief
    assert drop_below_vent(model2, 1000.0) == pytest.approx(FLANK_SLOPE, rel=0.01)
    slopes = drop_below_vent(model2, 1000.0), drop_below_vent(small, 1000.0 * length)
    assert slopes[1] == pytest.approx(slopes[0] * depth / length, rel=1e-6)
    paper = vent_flow_scales(model2.params, slopes[0])
    ours = vent_flow_scales(small.params, slopes[1])
    assert ours.length / paper.length == pytest.approx(length, rel=0.02)
    assert ours.depth / paper.depth == pytest.approx(depth, rel=0.02)
    assert ours.stiffening == pytest.approx(paper.stiffening, rel=0.03)
    assert ours.vent == pytest.approx(paper.vent, rel=0.03)
    assert ours.depth / small.params.particle_diameter >= 8.0
    x = np.linspace(3000.0, 5000.0, 9)
    y = np.linspace(500.0, 2500.0, 9)
    assert small.terrain.height(x * length, y * length) - small.terrain.height(
        small.params.vent_x, small.params.vent_y) == pytest.approx(depth * (
            model2.terrain.height(x, y) - model2.terrain.height(model2.params.vent_x,
                                                                model2.params.vent_y)),
            abs=1e-6)


def test_a_ridge_down_the_flank_stands_on_it_from_its_start():
    plain = slope_with_runout(20.0, 6.0, 0.1, 20.0, 8.0, 6.0)
    ridged = slope_with_runout(20.0, 6.0, 0.1, 20.0, 8.0, 6.0, ridge_height=0.8,
                               ridge_start=1.5, ridge_width=1.0)
    rise = lambda x, y: float(ridged.height(x, y) - plain.height(x, y))  # noqa: E731
    assert rise(1.4, 0.0) == 0.0 and rise(3.0, 0.0) == pytest.approx(0.8)
    assert rise(3.0, 0.25) == pytest.approx(0.4) and rise(3.0, -0.6) == 0.0
