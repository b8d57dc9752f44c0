"""Flows on inclines: a scene turned with its gravity, a steady film against Nusselt's profile, a
current down a slope against the lubrication equation (benchmarks/thin_flows.py runs them all)."""

import math

import numpy as np
import pytest

import lava_taichi as lt
from lava_taichi.analysis import lubrication
from lava_taichi.discretization import bcc_cube_edge
from lava_taichi.setup import sampling
from lava_taichi.setup.scene import Scene
from lava_taichi.setup.solids import Plane, floor
from lava_taichi.setup.terrain import Heightfield

RHO = 1000.0


def turn(theta):
    """The rotation about y that takes the flat frame to a plane falling along +x by theta."""
    c, s = math.cos(math.radians(theta)), math.sin(math.radians(theta))
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def final_positions(scene, until, back=np.eye(3)):
    simulation = lt.Simulation(scene)
    simulation.run(until=until)
    ds = simulation.dataset()
    return (ds["position"].values @ back)[np.argsort(ds["id"].values)], simulation


def flat_and_turned(params, block, theta, surface="plane"):
    """The block's final positions on a horizontal floor with gravity turned by theta, and on
    a plane (or a terrain heightfield of it) tilted by theta with gravity vertical, brought
    back to the flat frame; and the tilted run's simulation."""
    rotation = turn(theta)
    s, c = math.sin(math.radians(theta)), math.cos(math.radians(theta))
    flat = Scene("flat", params, block, planes=[floor(0.0)], gravity_direction=(s, 0.0, -c))
    if surface == "plane":
        tilted = Scene("tilted", params, block @ rotation.T,
                       planes=[Plane((0.0, 0.0, 0.0), tuple(rotation @ [0.0, 0.0, 1.0]))])
    else:
        xs, ys = np.arange(-4.0, 4.01, 0.5), np.arange(-2.0, 2.01, 0.5)
        heights = -math.tan(math.radians(theta)) * np.meshgrid(xs, ys)[0]
        tilted = Scene("tilted", params, block @ rotation.T,
                       terrain=Heightfield(xs[0], ys[0], 0.5, 0.5, heights),
                       domain=(-4.0, 4.0, -2.0, 2.0, -20.0))
    expected, _ = final_positions(flat, params.end_time)
    found, simulation = final_positions(tilted, params.end_time, back=rotation)
    return expected, found, simulation


@pytest.mark.parametrize(("surface", "theta"), [("plane", 30.0), ("terrain", 2.0)])
def test_a_scene_turned_with_its_gravity_flows_as_the_flat_one(theta, surface):
    d = 0.1
    params = lt.resolve({}, {"particle_diameter": d, "viscosity": 1e3, "end_time": 0.6})
    block = sampling.box((-0.4, -0.3, 0.0), (0.0, 0.3, 0.3), d)
    expected, found, simulation = flat_and_turned(params, block, theta, surface)
    assert np.linalg.norm(expected - block, axis=1).max() > 0.2 * d  # it flowed (ids in order)
    assert simulation.records[-1].pushed_out == 0
    # the same flow to round-off: nothing in the solver reads z as up or x, y as the ground
    assert np.abs(found - expected).max() < 1e-6 * d


def test_a_scene_with_corrected_gradients_turned_with_its_gravity_flows_as_the_flat_one():
    """The same with ``gradient_correction``, in a block tall enough to have an interior,
    where the pressure's gradients are corrected: the moments turn with the scene."""
    d = 0.1
    params = lt.resolve({}, {"particle_diameter": d, "viscosity": 1e3, "end_time": 0.4,
                             "gradient_correction": True})
    block = sampling.box((-0.5, -0.5, 0.0), (0.0, 0.5, 1.0), d)
    expected, found, simulation = flat_and_turned(params, block, 30.0)
    n = simulation.state.n
    corrected = np.abs(simulation.pressure_solver.correction.to_numpy()[:n] - np.eye(3))
    assert (corrected.max(axis=(1, 2)) > 1e-3).sum() >= 10  # an interior the correction reached
    assert np.linalg.norm(expected - block, axis=1).max() > 0.2 * d
    assert np.abs(found - expected).max() < 1e-6 * d


def film_speed(layers, theta, nu, viscous_times, samples, d=0.01, max_time_step=None,
               settings=None):
    """Mean speeds of a periodic film over time, and Nusselt's (Delta t capped at a twentieth of
    a viscous time unless ``max_time_step`` is given; ``settings`` overrides run parameters)."""
    edge = bcc_cube_edge(d)
    length, depth = 5 * edge, layers * 0.5 * edge
    end = viscous_times * depth**2 / nu
    step = end / (20 * viscous_times) if max_time_step is None else max_time_step
    params = lt.resolve({}, {"particle_diameter": d, "viscosity": nu * RHO, "density": RHO,
                             "end_time": end, "max_time_step": step, **(settings or {})})
    s, c = math.sin(math.radians(theta)), math.cos(math.radians(theta))
    scene = Scene("film", params, sampling.box((0, 0, 0), (length, length, depth), d),
                  planes=[floor(0.0)], gravity_direction=(s, 0.0, -c), period=(length, length, 0))
    simulation = lt.Simulation(scene)
    speeds = []
    for k in range(1, samples + 1):
        simulation.run(until=end * k / samples)
        speeds.append(float(simulation.dataset()["velocity"].values[:, 0].mean()))
    thickness = simulation.particle_count * d**3 / length**2
    return np.array(speeds), lubrication.nusselt_mean_speed(thickness, theta, nu)


def test_a_steady_film_moves_at_nusselts_mean_speed():
    # six particle layers through the depth, 10 degrees, after three viscous times h^2 / nu
    speeds, exact = film_speed(layers=6, theta=10.0, nu=0.1, viscous_times=3.0, samples=1)
    assert speeds[-1] == pytest.approx(exact, rel=0.03)


def test_a_film_twelve_particles_deep_in_its_start_lattice_moves_at_nusselts_speed():
    # Three viscous times carry the film 0.07 of its depth: its layers are still in register.
    # Measured -1.51 % (-0.90 % with the contact distance at 0.45 layers, +0.07 % at a quarter
    # layer: a lowest layer let sink slips and makes up what the lattice in register lacks);
    # +2.47 % with the paper's 0.01 r^2 in the pair term's denominator, which took 3.7 % off
    # the viscous response in the film's body. Sheared out of its lattice, the steady state,
    # it is within 1 % (below)
    speeds, exact = film_speed(layers=12, theta=10.0, nu=0.1, viscous_times=3.0, samples=1)
    assert speeds[-1] == pytest.approx(exact, rel=0.02)


def test_a_sheared_film_keeps_its_viscosity_as_its_layers_slide():
    # the top layer slides five lattice spacings over the bottom one: the shear the viscosity
    # transmits must not depend on how the layers are in register. Measured: -1.3 to +4.3 % over
    # the last three samples (+1.0 to +7.2 % with 0.01 r^2 in the pair term); the projected
    # (Weiler) form 15-33 % fast
    speeds, exact = film_speed(layers=12, theta=30.0, nu=0.1, viscous_times=8.0, samples=4)
    assert np.all(np.abs(speeds[1:] / exact - 1) < 0.10)


def sheared_film_speed(layers, strain, settings=None, theta=10.0, nu=0.1, d=0.01):
    """``film_speed`` at eight times up to a mean strain u t / h of ``strain`` (Nusselt's u),
    at the sheared films' step g dt^2 / d = 0.03."""
    depth = layers * 0.5 * bcc_cube_edge(d)
    strain_per_viscous_time = 9.81 * math.sin(math.radians(theta)) * depth**3 / (3 * nu**2)
    return film_speed(layers, theta, nu, viscous_times=strain / strain_per_viscous_time,
                      samples=8, d=d, max_time_step=math.sqrt(0.03 * d / 9.81),
                      settings=settings)


def test_a_film_sheared_out_of_its_lattice_keeps_nusselts_speed():
    # Six layers at nu = 0.1 m^2/s and 10 degrees, run on to a mean strain u t / h of 12 (three
    # viscous times carry it 0.009: the film above is still in its start lattice), at
    # g dt^2 / d = 0.03. Over strains 6-12 measured +0.5 % here (+0.1 %, range -0.8..+0.8 %, in
    # benchmarks/thin_flows.py); with the contact distance at a quarter layer the lowest layer
    # sank to 0.16 d and slipped there: the film ran 3-11 % fast, +3.5 % here
    speeds, exact = sheared_film_speed(layers=6, strain=12)
    assert speeds[4:].mean() == pytest.approx(exact, rel=0.02)


def test_a_corrected_film_twelve_layers_deep_sheared_out_of_its_lattice_keeps_nusselts_speed():
    # Twelve layers at nu = 0.1 m^2/s and 10 degrees, the pressure's gradients corrected, run on
    # to a mean strain of 24 at g dt^2 / d = 0.03 and read over strains 12-24. With the contact
    # distance at 0.45 layers the lowest layer sank to 0.28 d and slipped there, 9 % ahead of
    # Nusselt's speed at its height, and the film ran about 1.8 % fast (three runs to strain 48,
    # benchmarks/thin_flows.py's near_wall section); held at 0.32 d, +0.4 %
    speeds, exact = sheared_film_speed(layers=12, strain=24,
                                       settings={"gradient_correction": True})
    assert speeds[4:].mean() == pytest.approx(exact, rel=0.01)


def current_fronts(d, nu, theta, end, length, depth, **overrides):
    """A block ``length`` x ``depth`` released down a slope (periodic across it): its front at
    ``end``, the lubrication equation's from the same block, and the run's step records."""
    width = 5 * bcc_cube_edge(d)
    params = lt.resolve({}, {"particle_diameter": d, "viscosity": nu * RHO, "density": RHO,
                             "end_time": end, **overrides})
    positions = sampling.box((0, 0, 0), (length, width, depth), d)
    area = len(positions) * d**3 / width
    s, c = math.sin(math.radians(theta)), math.cos(math.radians(theta))
    scene = Scene("current", params, positions, planes=[floor(0.0)],
                  gravity_direction=(s, 0.0, -c), period=(0.0, width, 0.0))
    positions, simulation = final_positions(scene, end)
    records = simulation.records
    cell = d / 5
    x = np.arange(-2 * length, 5 * length, cell) + 0.5 * cell
    start = np.where((x > 0) & (x < length), area / length, 0.0)[None, :]
    reference = lubrication.spread(start, x, np.array([0.0]), [end], theta, nu)[0]
    return positions[:, 0].max(), reference.extent(1e-3 * d)[0], records


def test_a_current_down_a_slope_follows_the_lubrication_equation():
    front, lubricated, records = current_fronts(0.01, 0.1, 20.0, 20.0, length=0.25, depth=0.03)
    assert front == pytest.approx(lubricated, rel=0.03)
    assert max(r.max_speed for r in records) < 0.1 and records[-1].pushed_out == 0


def test_a_runny_current_five_particles_thick_follows_the_lubrication_equation():
    # glycerol-like (nu = 1e-3 m^2/s) down 4 degrees, 5.1 particles thick at its front, at
    # g dt^2 / d = 0.47: the resolution and step docs/design/time-stepping.md asks of a runny
    # flow (two particles thick, at d = 1.5 mm, the same current's front moves with the step:
    # -2.2 % at 12 s at dt <= 0.02 s, -5.0 % at 2 ms)
    front, lubricated, records = current_fronts(0.00075, 1e-3, 4.0, 12.0, length=0.03,
                                                depth=0.0045, max_time_step=0.006)
    assert front == pytest.approx(lubricated, rel=0.03)
    assert max(r.max_speed for r in records) < 0.1 and records[-1].pushed_out == 0


def test_the_lubrication_equation_spreads_a_flat_current_as_huppert_and_keeps_its_volume():
    # Huppert (1982, J. Fluid Mech. 121): against a wall, x_N = 1.411 (g A^3 t / (3 nu))^(1/5)
    nu, area, t = 0.1, 0.005, 400.0
    dx = 0.002
    x = np.arange(0.0, 1.2, dx) + 0.5 * dx
    start = np.where(x < 0.05, area / 0.05, 0.0)[None, :]
    film = lubrication.spread(start, x, np.array([0.0]), [t], 0.0, nu)[0]
    assert film.volume() == pytest.approx(area, rel=1e-3)
    assert film.extent(1e-5)[0] == pytest.approx(1.411 * (9.81 * area**3 * t / (3 * nu)) ** 0.2,
                                                 rel=0.02)


def test_the_lubrication_equation_fed_by_a_source_spreads_as_huppert_from_its_first_output():
    # Huppert (1982, J. Fluid Mech. 121): fed at constant flux Q on a horizontal plane, the
    # current's radius is r_N = 0.715 (g Q^3 / (3 nu))^(1/8) t^(1/2), approached as the current
    # outgrows the cells and the source (on this 2 cm grid the wet area's radius runs 8 % ahead
    # at 25 s, 4 % at 100 s). A first step as long as the output interval, as before the source
    # limited it, left all of the first output's volume in the source's cells (radius 0.03 m).
    nu, flux, cell = 1.0, 1e-3, 0.02
    x = np.arange(-0.8, 0.8, cell) + 0.5 * cell
    xx, yy = np.meshgrid(x, x)
    source = np.where(xx**2 + yy**2 < 0.03**2, 1.0, 0.0)
    source *= flux / (source.sum() * cell * cell)
    times = [25.0, 100.0]
    films = lubrication.spread(np.zeros_like(xx), x, x, times, 0.0, nu, source=source)
    errors = []
    for film, t in zip(films, times):
        assert film.volume() == pytest.approx(flux * t, rel=1e-3)
        radius = math.sqrt((film.h > 2 * film.precursor).sum() * cell * cell / math.pi)
        errors.append(radius / (0.715 * (9.81 * flux**3 / (3 * nu)) ** 0.125 * t**0.5) - 1)
    assert abs(errors[0]) < 0.1 and abs(errors[1]) < abs(errors[0])
