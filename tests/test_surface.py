"""The lava's reconstructed surface: closed, the particles' volume, fields within their range, in
renders and in the ParaView export (synthetic snapshots, no Taichi)."""


import imageio.v2 as imageio
import numpy as np
import pytest
import pyvista as pv
import xarray as xr

from lava_taichi import cli
from lava_taichi.errors import RenderError
from lava_taichi.setup import sampling
from lava_taichi.viz.render import frame_for, render_dataset
from lava_taichi.viz.surface import iso_level, lava_surface

from helpers import make_run

D = 0.05


def snapshot(positions, t=1.0, **fields):
    data = {"position": (("particle", "axis"), positions),
            "velocity": (("particle", "axis"), fields.pop("velocity", np.zeros_like(positions)))}
    data.update({k: ("particle", v) for k, v in fields.items()})
    ds = xr.Dataset(data, coords={"axis": ["x", "y", "z"]})
    ds["time"] = xr.DataArray(float(t))
    ds.attrs["particle_diameter"] = D
    return ds


def block(lattice="bcc"):
    """A resting block of lattice particles on the floor z = 0, 20 x 20 x 10 diameters."""
    return sampling.box((-10 * D, -10 * D, 0.0), (10 * D, 10 * D, 10 * D), D, lattice)


@pytest.mark.parametrize("lattice", ["bcc", "cubic"])
def test_surface_of_a_resting_block_is_closed_and_encloses_the_particles_volume(lattice):
    x = block(lattice)
    mesh = lava_surface(snapshot(x), lattice=lattice)
    assert mesh.n_cells > 0 and mesh.n_open_edges == 0 and mesh.is_manifold
    error = mesh.volume / (len(x) * D**3) - 1.0
    # the issue asks 5 %; the derived level gives < 1 %, and 2 % still rejects splashsurf's
    # default level 0.6 on the bcc lattice (+2.4 %)
    assert abs(error) < 0.02, f"enclosed volume off by {error:.2%}"


def test_iso_level_is_the_colour_field_where_a_flat_face_of_particles_ends():
    assert iso_level("bcc") == pytest.approx(0.649, abs=2e-3)
    assert iso_level("cubic") == pytest.approx(0.586, abs=2e-3)
    with pytest.raises(RenderError, match="lattice = 'hcp'"):
        iso_level("hcp")


def test_interpolated_fields_stay_within_their_particles_range_and_follow_them(rng):
    x = block()
    phi = np.where(x[:, 0] > 0, 0.83, 0.6)
    viscosity = 10.0 ** rng.uniform(3, 9, len(x))
    age = rng.uniform(0, 3600, len(x))
    velocity = rng.normal(0, 0.1, x.shape)
    mesh = lava_surface(snapshot(x, crystal_fraction=phi, viscosity=viscosity, age=age,
                                 velocity=velocity))
    speed = np.linalg.norm(velocity, axis=1)
    for name, values in [("crystal_fraction", phi), ("viscosity", viscosity), ("age", age),
                         ("speed", speed)]:
        on_mesh = mesh.point_data[name]
        assert on_mesh.min() >= values.min() * (1 - 1e-9) and \
            on_mesh.max() <= values.max() * (1 + 1e-9), name
    # beyond a kernel support (2 d) from the step, every vertex has the value of its side
    u = mesh.points[:, 0]
    np.testing.assert_allclose(mesh.point_data["crystal_fraction"][u > 2.5 * D], 0.83)
    np.testing.assert_allclose(mesh.point_data["crystal_fraction"][u < -2.5 * D], 0.6)


def test_empty_snapshot_gives_an_empty_mesh_and_a_bad_diameter_a_clear_error():
    empty = lava_surface(snapshot(np.zeros((0, 3)), crystal_fraction=np.zeros(0)))
    assert empty.n_points == 0 and "crystal_fraction" in empty.point_data
    with pytest.raises(RenderError, match="particle_diameter = -0.1.*> 0"):
        lava_surface(snapshot(block()), particle_diameter=-0.1)
    with pytest.raises(RenderError, match="cells_per_diameter = 0.*1 to 16"):
        lava_surface(snapshot(block()), cells_per_diameter=0)


def test_render_with_surface_is_not_blank_and_differs_from_the_ground_alone(tmp_path):
    x = block()
    phi = np.where(x[:, 0] > 0, 0.83, 0.6)
    make_run(tmp_path, D, [snapshot(np.zeros((0, 3)), 0, crystal_fraction=np.zeros(0)),
                        snapshot(x, 1, crystal_fraction=phi)])
    assert cli.main(["render", str(tmp_path), "--surface", "--size", "200x160", "--no-movie",
                     "--workers", "1", "--quiet"]) == 0
    ground, lava = (imageio.imread(tmp_path / "renders" / f"00000{k}_surface.png").astype(float)
                    for k in range(2))
    assert lava[..., :3].std() > 10, "the frame is blank"
    assert np.abs(ground - lava).mean() > 1.0, "the surface is not drawn"


def test_sliced_surface_render_draws_the_cut_and_the_slab(tmp_path):
    x = block()
    ds = snapshot(x, crystal_fraction=np.where(x[:, 2] > 7 * D, 0.83, 0.6))
    from lava_taichi.analysis.slicing import SlicePlane

    plane = SlicePlane((0, 0, 0), (0, 1, 0), 2 * D)
    sliced = frame_for([ds], "crystal_fraction", {}, window_size=(200, 160), slice_plane=plane,
                       surface=True)
    particles_only = frame_for([ds], "crystal_fraction", {}, window_size=(200, 160),
                               slice_plane=plane)
    cut = imageio.imread(render_dataset(ds, sliced, tmp_path / "cut.png")).astype(float)
    slab = imageio.imread(render_dataset(ds, particles_only, tmp_path / "slab.png")).astype(float)
    assert cut[..., :3].std() > 10
    red = (cut[..., 0] > 150) & (cut[..., 1] < 90) & (cut[..., 2] < 90)
    assert red.sum() > 50, "no outline of the surface in the plane"
    assert np.abs(cut - slab).mean() > 1.0


def test_export_surface_writes_a_pvd_of_closed_meshes_with_their_point_data(tmp_path):
    x = block()
    make_run(tmp_path, D, [snapshot(x + [0, 0, 0.01 * k], k, crystal_fraction=np.full(len(x), 0.7),
                                 viscosity=np.full(len(x), 1e4)) for k in range(2)])
    assert cli.main(["export", str(tmp_path), "--surface"]) == 0
    reader = pv.get_reader(str(tmp_path / "vtk" / "surface.pvd"))
    assert reader.number_time_points == 2
    for k, t in enumerate(reader.time_values):
        reader.set_active_time_value(t)
        surface = reader.read()[0]
        assert surface.n_cells > 0 and surface.n_open_edges == 0
        assert {"crystal_fraction", "viscosity", "speed"} <= set(surface.point_data.keys())
        np.testing.assert_allclose(surface.point_data["viscosity"], 1e4, rtol=1e-9)
        assert surface.points[:, 2].min() == pytest.approx(0.01 * k, abs=0.5 * D)
    assert (tmp_path / "vtk" / "run.pvd").is_file(), "the particles are exported beside"
