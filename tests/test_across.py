"""Sections across a flow, on synthetic snapshots in the format of ``Simulation.dataset()`` (no
Taichi): a channel between levées of known width and height, a tube roofed over on the ground,
a flow split in two, a channel round a bend; each measured against its construction."""

import json

import numpy as np
import pytest
import xarray as xr
from helpers import make_run

from lava_taichi import cli
from lava_taichi.analysis.across import across, across_summary, measure_across
from lava_taichi.errors import UsageError
from lava_taichi.setup import sampling
from lava_taichi.study.summary import run_measures

D = 0.05
PHI0, PHI_STIFF = 0.6, 0.69  # the core's and the stiff lava's crystal fraction
SPEED = 0.2  # m/s, the core's, down the flow
TOLERANCE = D + 1e-9  # the section's cells are one particle diameter wide
CORE = (0.6, 0.25)  # a channel's core: width, depth (m)
LEFT, RIGHT = (0.2, 0.35), (0.3, 0.45)  # its levées, looking down the flow: width, height (m)
VENT = {"x": 0.2, "y": 0.0}
CORE_AND_STIFF = {"crystal_fraction": (PHI0, PHI_STIFF),  # in each field's units
                  "viscosity": (4.0, 4.0 + 20 * (PHI_STIFF - PHI0))}  # log10 Pa s


def snapshot(positions, stiff, velocity):
    """Stiff particles at PHI_STIFF, the others at PHI0, and a viscosity that rises with phi."""
    phi = np.where(stiff, PHI_STIFF, PHI0)
    ds = xr.Dataset({"position": (("particle", "axis"), positions),
                     "velocity": (("particle", "axis"), velocity),
                     "crystal_fraction": ("particle", phi),
                     "viscosity": ("particle", 1e4 * 10 ** (20 * (phi - PHI0))),
                     "id": ("particle", np.arange(len(positions)))},
                    coords={"axis": ["x", "y", "z"]})
    ds["time"] = xr.DataArray(100.0, attrs={"units": "s"})
    ds.attrs["particle_diameter"] = D
    return ds


def channel(across_flow, z):
    """Which particles at ``across_flow`` (m, left of the centreline looking down the flow)
    and height z are lava, and which of those are its core."""
    half = 0.5 * CORE[0]
    core = (np.abs(across_flow) < half) & (z < CORE[1])
    left = (across_flow >= half) & (across_flow < half + LEFT[0]) & (z < LEFT[1])
    right = (across_flow <= -half) & (across_flow > -half - RIGHT[0]) & (z < RIGHT[1])
    return core | left | right, core


def tube(across_flow, z, width=1.2, height=0.45, core=(0.7, 0.3)):
    """A box of stiff lava on the ground roofed over a core (width, height) m resting on it."""
    lava = (np.abs(across_flow) < 0.5 * width) & (z < height)
    return lava, lava & (np.abs(across_flow) < 0.5 * core[0]) & (z < core[1])


def straight(profile, length=3.0, crust_speed=0.0, **kwargs):
    """A flow along x with the cross-section ``profile`` (across = y), its core at SPEED."""
    x = sampling.box((0, -0.8, 0), (length, 0.8, 0.5), D)
    lava, core = profile(x[:, 1], x[:, 2], **kwargs)
    x, core = x[lava], core[lava]
    velocity = np.zeros_like(x)
    velocity[:, 0] = np.where(core, SPEED, crust_speed)
    return snapshot(x, ~core, velocity)


def bend(radius=2.5):
    """The channel round a quarter circle of ``radius`` m about the origin, flowing
    anticlockwise from the x axis: its left is the inside of the bend."""
    x = sampling.box((0, 0, 0), (radius + 0.8, radius + 0.8, 0.5), D)
    r, angle = np.hypot(x[:, 0], x[:, 1]), np.arctan2(x[:, 1], x[:, 0])
    lava, core = channel(radius - r, x[:, 2])
    x, core, angle = x[lava], core[lava], angle[lava]
    velocity = np.zeros_like(x)
    velocity[core, 0], velocity[core, 1] = -SPEED * np.sin(angle[core]), SPEED * np.cos(
        angle[core])
    return snapshot(x, ~core, velocity)


def streams(result, k):
    """The streams of section k: the index of each stream that is one."""
    return np.flatnonzero(result.stream_class.values[k] != "")


def near(measured, built):
    return np.all(np.abs(np.asarray(measured) - built) <= TOLERANCE)


def assert_channel_as_built(result, field="crystal_fraction", levee_speed=0.0):
    for k in range(result.sizes["section"]):
        at = result.isel(section=k, stream=0)
        assert list(streams(result, k)) == [0] and str(at.stream_class.values) == "channel"
        assert near(at.stream_width, CORE[0] + LEFT[0] + RIGHT[0])
        assert near(at.stream_thickness, RIGHT[1])
        assert near(at.levee_width.values, [LEFT[0], RIGHT[0]])
        assert near(at.levee_height.values, [LEFT[1], RIGHT[1]])  # the floor is the ground
        assert near(at.core_width, CORE[0])
        perimeter = CORE[0] + 2 * CORE[1]
        assert abs(float(at.core_area) - CORE[0] * CORE[1]) <= 0.5 * perimeter * D
        assert float(at.core_speed) == pytest.approx(SPEED, rel=0.03)
        core_value, stiff_value = CORE_AND_STIFF[field]
        assert float(at.core_value) == pytest.approx(core_value, abs=0.01)
        assert at.levee_value.values == pytest.approx([stiff_value] * 2, abs=0.01)
        assert at.levee_speed.values == pytest.approx([levee_speed] * 2, rel=0.03, abs=1e-9)
        assert np.isnan(at.roof_thickness) and int(at.core_on_ground) == 1


@pytest.mark.parametrize("field", ["crystal_fraction", "viscosity"])
def test_a_channel_between_levees_is_measured_as_built(field):
    result = across(straight(channel), 4, D, field=field, vent=VENT)
    assert_channel_as_built(result, field)
    assert result.attrs["field"] == field and result.attrs["carapace_rule"] == "contrast"
    assert np.allclose(result.normal_x, 1.0, atol=0.01)  # normal to the flow along x
    spacing = np.diff(result.s.values)
    assert spacing == pytest.approx([result.attrs["spacing"]] * 3)


def test_levees_that_creep_are_measured_at_their_speed():
    result = across(straight(channel, crust_speed=0.1 * SPEED), 4, D, vent=VENT)
    assert_channel_as_built(result, levee_speed=0.1 * SPEED)


@pytest.mark.parametrize("crust_speed, kind", [(0.0, "tube"), (SPEED, "enclosed")])
def test_a_roofed_core_on_the_ground_is_a_tube_when_it_flows_under_its_roof(crust_speed, kind):
    result = across(straight(tube, crust_speed=crust_speed), 3, D, vent=VENT)
    for k in range(3):
        at = result.isel(section=k, stream=0)
        assert list(streams(result, k)) == [0] and str(at.stream_class.values) == kind
        assert near(at.roof_thickness, 0.45 - 0.3) and int(at.core_on_ground) == 1
        assert near(at.stream_width, 1.2) and near(at.core_width, 0.7)
        assert near(at.levee_width.values, [0.25, 0.25])
        assert near(at.levee_height.values, [0.45, 0.45])
        assert float(at.core_speed) == pytest.approx(SPEED, rel=0.03)
    summary = across_summary(result)
    assert summary["tube_fraction"] == (1.0 if kind == "tube" else 0.0)
    assert summary["channel_fraction"] == 0.0
    if kind == "tube":
        assert abs(summary["tube_roof_thickness"] - 0.15) <= TOLERANCE


@pytest.mark.parametrize("trunk", [True, False], ids=["split", "separate"])
def test_a_flow_in_two_lobes_has_two_streams_in_its_sections(trunk):
    """Two lobes 0.5 m wide either side of y = 0, from a trunk 1.7 m wide (x < 2 m) or each on
    its own (the path follows the lobe of the vent, at y = 0.6 m, and still cuts the other)."""
    x = sampling.box((0, -0.85, 0), (5, 0.85, 0.3), D)
    lobes = np.abs(np.abs(x[:, 1]) - 0.6) < 0.25
    x = x[lobes | ((x[:, 0] < 2) & trunk)]
    vent = VENT if trunk else {"x": 0.2, "y": 0.6}
    result = across(snapshot(x, np.zeros(len(x), bool), np.zeros_like(x)), 6, D, vent=vent)
    for k in range(6):
        found = streams(result, k)
        assert (result.stream_class.values[k, found] == "open").all()
        if trunk and result.section_x[k] < 2 - D:
            assert len(found) == 1 and near(result.stream_width[k, 0], 1.7)
        elif not trunk or result.section_x[k] > 2 + D:
            assert len(found) == 2 and near(result.stream_width[k, found], [0.5, 0.5])
            assert near(np.diff(result.stream_u[k, found]), 1.2)
    assert across_summary(result)["stream_count"] == 2
    assert (result.section_x > 2 + D).sum() >= 3


def test_a_stiff_lobe_beside_a_channel_is_a_stream_of_its_own():
    flow = straight(channel)
    x = sampling.box((0, 1.0, 0), (3.0, 1.3, 0.2), D)
    lobe = snapshot(x, np.ones(len(x), bool), np.zeros_like(x))
    both = xr.concat([flow, lobe], dim="particle", data_vars="minimal")
    result = across(both, 3, D, vent=VENT)
    for k in range(3):
        assert list(result.stream_class.values[k]) == ["channel", "stiff"]
        assert near(result.stream_width[k, 1], 0.3) and near(result.stream_thickness[k, 1], 0.2)
        assert float(result.core_area[k, 1]) == 0.0 and np.isnan(result.core_speed[k, 1])


def test_sections_round_a_bend_are_normal_to_it_and_measure_its_channel():
    radius = 2.5
    result = across(bend(radius), 6, D, vent={"x": radius, "y": 0.1})
    angle = np.arctan2(result.section_y.values, result.section_x.values)
    tangent = np.stack([-np.sin(angle), np.cos(angle)], axis=1)
    normal = np.stack([result.normal_x.values, result.normal_y.values], axis=1)
    assert np.degrees(np.arccos(np.sum(tangent * normal, axis=1))).max() < 8.0
    centre = radius + 0.5 * (RIGHT[0] - LEFT[0])  # of the footprint: the right bank is wider
    assert near(np.hypot(result.section_x, result.section_y), centre)
    assert np.ptp(angle) > np.radians(45)  # the sections go round most of the bend
    assert_channel_as_built(result)  # its left levée, on the inside, is the narrower one


def test_the_sweep_summary_has_the_streams_channels_and_levees(tmp_path):
    make_run(tmp_path, D, [straight(channel)])
    measures = run_measures(tmp_path)[100.0]
    assert measures["stream_count"] == 1 and measures["channel_fraction"] == 1.0
    assert measures["tube_fraction"] == 0.0 and np.isnan(measures["tube_roof_thickness"])
    assert abs(measures["levee_height"] - 0.5 * (LEFT[1] + RIGHT[1])) <= TOLERANCE
    alone = measure_across(straight(channel), D)
    assert {name: measures[name] for name in alone} == pytest.approx(alone, nan_ok=True)


def test_a_dome_has_no_path_and_bad_sections_are_usage_errors():
    x = sampling.box((-0.5, -0.5, 0), (0.5, 0.5, 0.3), D)
    dome = snapshot(x, np.zeros(len(x), bool), np.zeros_like(x))
    with pytest.raises(UsageError, match="no path to cut across"):
        across(dome, 3, D, vent={"x": 0.0, "y": 0.0})
    flow = straight(channel)
    with pytest.raises(UsageError, match="sections = 0: use a whole number >= 1"):
        across(flow, 0, D, vent=VENT)
    with pytest.raises(UsageError, match=r"sections = 100: use 1 to \d+ \(sections no closer"):
        across(flow, 100, D, vent=VENT)
    with pytest.raises(UsageError, match="particle_diameter = -1 m: use a length > 0"):
        across(flow, 3, -1, vent=VENT)


def test_slice_across_prints_the_table_and_writes_figure_and_data(tmp_path, capsys):
    make_run(tmp_path, D, [straight(tube)])
    solids = json.loads((tmp_path / "solids.json").read_text())
    (tmp_path / "solids.json").write_text(json.dumps({**solids, "vent": VENT}))
    assert cli.main(["slice", str(tmp_path), "--across", "3"]) == 0
    printed = capsys.readouterr().out
    assert "3 sections" in printed and printed.count(" tube ") == 3
    saved = xr.open_dataset(tmp_path / "slices" / "across_000000.nc")
    assert list(saved.stream_class.values[:, 0]) == ["tube"] * 3
    assert (tmp_path / "slices" / "across_000000.png").stat().st_size > 20_000
    assert cli.main(["slice", str(tmp_path), "--across", "3", "--plane-point", "0,0,0",
                     "--plane-normal", "1,0,0"]) == 2
    assert "does not go with --plane-point" in capsys.readouterr().err
