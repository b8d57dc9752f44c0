"""Flows on inclines with a few particles through their depth: against exact and reference answers.

    python benchmarks/thin_flows.py [--quick] [--skip-dam-break] [--sections films ...] [--jobs N]

1. The turned scene: a block of lava released on a plane tilted by theta (and on a terrain
   heightfield of that plane) with gravity vertical, against the same block on a horizontal
   floor with gravity turned by theta; the largest difference of a particle's position (in the
   flat frame, in particle diameters) after 1 s.
2. The steady film (Nusselt): a periodic layer of 3, 6 and 12 particle layers on a no-slip
   floor, gravity turned by theta (2, 10, 30 degrees), nu from 1e-3 to 1 m^2/s; its mean speed
   after three viscous times h^2 / nu against g sin(theta) h^2 / (3 nu), and, where the film
   reaches a strain of 12 in at most 10 000 more steps, its mean and range over strains 6-12
   (the sheared reading: its lattice slid out of register); and the films at nu = 0.1 m^2/s,
   10 degrees, sheared so (their film-table runs are not), at g dt^2 / d = 0.03; and the
   stiffest films, nu = 1, 10, 100 m^2/s, for 60 steps at that step and at the table's; and the
   12-layer films at nu = 0.01 and 0.1 m^2/s, whose sheared readings swing most, and the 10 deg
   film at nu = 0.1 from 3 to 48 layers, run on to a strain of 48 and read over strains 24-48;
   and the 12-layer film at 2 degrees, nu = 0.1, against the same forcing g sin(theta) at 10
   degrees with g scaled down (a fifth of the normal load), at two steps and with the density or
   viscosity solve stopped tighter (``load``), and at the first of those steps with both solves
   stopped 100-1000 times tighter than the defaults (``tight``); and the films at nu = 0.1
   m^2/s (12 layers at 2 and 10 degrees, at 10 degrees with a fifth of the load, 6 and 3 layers
   at 10 degrees) from six starts displaced at random, for the spread between trajectories and
   the pressure's share of the shear stress (``ensemble``), and the 12-layer ones again with
   ``gradient_correction`` (``corrected``); and the 10 degree films of 12 layers, plain and
   corrected, 6 and 3 layers, from three starts, read layer by layer: speed against Nusselt's
   by height, and the shares of the shear stress that the pressure, the viscous pairs and the
   floor carry (``near_wall``).
3. The two-dimensional current down a slope: a long, low block (periodic across the slope)
   released at 5 and 20 degrees, d = 0.01 and 0.005 m; its front against the lubrication
   equation's (lava_taichi.analysis.lubrication, from the same initial block) and against
   Huppert's (1982) similarity solution x_N = (9 A^2 g sin(theta) t / (4 nu))^(1/3), which it
   tends to once the current is long against h / tan(theta).
4. The dam break (the paper's section 3) at mu = 1e2 and 1e3 Pa s, d = 0.1, 0.05, 0.025 m; and
   the mu = 1e2 one with mu and g both 10 and 100 times larger: the same viscous current (rho g /
   mu is kept) at a tenth and a hundredth of its Reynolds number, which tells inertia from
   discretisation.

Each run's wall time is recorded beside its error. Writes benchmarks/results/thin_flows.json
and thin_flows.png (error against particles through the depth) and prints the tables of
docs/validation/slopes.md.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

from own_process import RunFailed, run_one  # noqa: E402

RHO = 1000.0
SHEARED_STRAIN = 12.0  # the strain u t / h to which a film is run for its sheared reading
MAX_SHEARED_STEPS = 10_000  # films that need more steps to reach it get no sheared reading
SHEAR_SAMPLES = 24  # mean speeds read over a film's run
SECTIONS = ("turned", "films", "sheared", "viscous", "long", "load", "tight", "ensemble",
            "corrected", "near_wall", "currents", "dam_breaks", "inertia")
VISCOUS_STEPS = 60  # steps of the viscous films at the step of g dt^2 / d = SHEARED_FALL
SHEARED_FALL = 0.03  # g dt^2 / d of the sheared films at nu = 0.1 m^2/s
LONG_STRAIN = 48.0  # the strain to which the "long" section runs its films
ENSEMBLE_SEEDS = 6  # trajectories of each film of the "ensemble" section
NEAR_WALL_SEEDS = 3  # trajectories of each film of the "near_wall" section
JITTER = 1e-4  # of d: the random start displacement that puts a film on another trajectory


def turned(theta: float, surface: str) -> dict:
    """Largest position difference (in d) between the flat and the tilted frame after 1 s."""
    import lava_taichi as lt
    from lava_taichi.setup import sampling
    from lava_taichi.setup.scene import Scene
    from lava_taichi.setup.solids import Plane
    from lava_taichi.setup.terrain import Heightfield

    d, end = 0.05, 1.0
    params = lt.resolve({}, {"particle_diameter": d, "viscosity": 1e3, "end_time": end})
    block = sampling.box((-0.3, -0.2, 0.0), (0.0, 0.2, 0.2), d)
    angle = math.radians(theta)
    c, s = math.cos(angle), math.sin(angle)
    turn = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])  # flat frame -> tilted frame
    flat = Scene("flat", params, block, planes=[Plane((0, 0, 0), (0, 0, 1))],
                 gravity_direction=(s, 0.0, -c))
    if surface == "plane":
        tilted = Scene("tilted", params, block @ turn.T,
                       planes=[Plane((0, 0, 0), tuple(turn @ [0.0, 0.0, 1.0]))])
    else:
        xs, ys = np.arange(-3.0, 3.01, 0.25), np.arange(-2.0, 2.01, 0.25)
        heights = -math.tan(angle) * np.meshgrid(xs, ys)[0]
        tilted = Scene("tilted", params, block @ turn.T,
                       terrain=Heightfield(xs[0], ys[0], 0.25, 0.25, heights),
                       domain=(-3.0, 3.0, -2.0, 2.0, -10.0))
    started = time.perf_counter()
    ends = []
    for scene, back in ((flat, np.eye(3)), (tilted, turn)):
        simulation = lt.Simulation(scene)
        simulation.run(until=end)
        ds = simulation.dataset()
        ends.append((ds["position"].values @ back)[np.argsort(ds["id"].values)])
    difference = float(np.abs(ends[0] - ends[1]).max() / d)
    return {"slope": theta, "surface": surface, "difference_in_d": difference,
            "front_flat": float(ends[0][:, 0].max()), "front_tilted": float(ends[1][:, 0].max()),
            "wall_time": time.perf_counter() - started}


def film_depth(layers: int, d: float) -> float:
    """The depth (m) of a film of ``layers`` bcc lattice layers of particles of diameter d."""
    from lava_taichi.discretization import bcc_cube_edge

    return layers * 0.5 * bcc_cube_edge(d)


def viscous_end(layers: int, nu: float, d: float, viscous_times: float = 3.0) -> float:
    """``viscous_times`` h^2 / nu (s) for that film: how long ``film`` runs it, and sixty times
    its step by default."""
    return viscous_times * film_depth(layers, d)**2 / nu


def film(layers: int, theta: float, nu: float, d: float = 0.01, viscous_times: float = 3.0,
         sheared_strain: float = SHEARED_STRAIN, max_sheared_steps: int = MAX_SHEARED_STEPS,
         max_time_step: float | None = None, min_steps: int = 0,
         settings: dict | None = None, gravity: float = 9.81, seed: int | None = None,
         shares: bool = False, profile: bool = False) -> dict:
    """A periodic film of ``layers`` lattice layers: mean speed against Nusselt's, after
    ``viscous_times`` h^2 / nu (or ``min_steps`` steps of ``max_time_step``, if longer) and,
    where it takes at most ``max_sheared_steps`` more steps, once sheared out of its start
    lattice (see ``sheared_reading``); Delta t is capped at ``max_time_step`` (default a
    sixtieth of the viscous times); ``settings`` overrides run parameters (the solvers'
    tolerances); ``gravity`` is g (m/s^2), in the run and in Nusselt's speed; ``seed``: the
    start lattice displaced at random by JITTER d (another trajectory of the same film);
    ``shares``: each reading also carries the pressure's share of the shear stress
    (``pressure_shares``); ``profile``: and the film's speed and stress layer by layer
    (``layer_profile``)."""
    import lava_taichi as lt
    from lava_taichi.analysis import lubrication
    from lava_taichi.discretization import bcc_cube_edge
    from lava_taichi.setup import sampling
    from lava_taichi.setup.scene import Scene
    from lava_taichi.setup.solids import floor

    length = 5 * bcc_cube_edge(d)  # the lattice's period, and at least three support radii
    depth = film_depth(layers, d)
    end = viscous_end(layers, nu, d, viscous_times)  # its last bit moves a reading: slopes.md
    viscous_time = end / viscous_times
    max_time_step = end / 60 if max_time_step is None else max_time_step
    end = max(end, min_steps * max_time_step)
    params = lt.resolve({}, {"particle_diameter": d, "viscosity": nu * RHO, "density": RHO,
                             "end_time": end, "max_time_step": max_time_step,
                             "gravity": gravity, **(settings or {})})
    angle = math.radians(theta)
    positions = sampling.box((0, 0, 0), (length, length, depth), d)
    if seed is not None:
        positions += np.random.default_rng(seed).normal(scale=JITTER * d, size=positions.shape)
    scene = Scene("film", params, positions, planes=[floor(0.0)],
                  gravity_direction=(math.sin(angle), 0.0, -math.cos(angle)),
                  period=(length, length, 0.0))
    started = time.perf_counter()
    simulation = lt.Simulation(scene)
    thickness = simulation.particle_count * d**3 / length**2
    exact = lubrication.nusselt_mean_speed(thickness, theta, nu, gravity)

    def error() -> float:
        return float(simulation.state.v.to_numpy()[:simulation.state.n, 0].mean() / exact - 1)

    # the strain: the film's mean displacement over the floor in film depths, u t / h
    sheared_end = max(end, sheared_strain * thickness / exact)
    sheared = (sheared_end - end) / max_time_step <= max_sheared_steps
    due = list(np.linspace(0.0, sheared_end if sheared else end, SHEAR_SAMPLES + 1)[1:])
    series = []

    def read(record) -> None:  # read where the steps fall, so the sampling changes no step
        if due and record.time >= due[0] * (1 - 1e-9):
            while due and record.time >= due[0] * (1 - 1e-9):
                due.pop(0)
            series.append({"time": record.time, "strain": exact * record.time / thickness,
                           "error": error(),
                           **({"pressure_shares": pressure_shares(simulation, layers)}
                              if shares else {}),
                           **({"layer_profile": layer_profile(simulation, layers, thickness,
                                                              theta, nu, gravity)}
                              if profile else {})})

    simulation.run(until=end, on_step=read)
    at_end = error()
    if sheared:
        simulation.run(until=sheared_end, on_step=read)
    records = simulation.records
    return {"layers": layers, "slope": theta, "nu": nu, "particle_diameter": d,
            "settings": settings or {}, "gravity": gravity, "seed": seed,
            "thickness_in_d": thickness / d, "nusselt": exact, "error": at_end,
            "max_time_step": max_time_step,
            "strain": exact * end / thickness, "series": series,
            **(sheared_reading(series, viscous_time, shares, profile) if sheared else {}),
            "steps": simulation.steps, "max_speed": max(r.max_speed for r in records),
            "unconverged": sum(r.unconverged for r in records),
            "wall_time": time.perf_counter() - started}


def film_pairs(simulation):
    """Positions, pair offsets x_i - x_j (periodic) and kernel slopes W'(|x_ij|) / |x_ij| (zero
    beyond a support) of a film's particles (NumPy, all pairs: a film has a few hundred
    particles)."""
    from lava_taichi.discretization import support_radius
    from lava_taichi.solver.sph_kernel import dw_np

    x = simulation.state.x.to_numpy()[:simulation.state.n]
    r = support_radius(simulation.params.particle_diameter)
    offset = x[:, None, :] - x[None, :, :]
    for axis, period in enumerate(simulation.scene.period):
        if period > 0:
            offset[..., axis] -= period * np.round(offset[..., axis] / period)
    distance = np.linalg.norm(offset, axis=-1)
    near = (distance > 0) & (distance < r)
    slope = np.zeros_like(distance)
    slope[near] = dw_np(distance[near] / r) / (r**4 * distance[near])
    return x, offset, slope


def layer_planes(layers: int, d: float) -> np.ndarray:
    """Heights (m) of the planes between a film's lattice layers, 1 to layers - 2 layers above
    the floor."""
    from lava_taichi.discretization import bcc_cube_edge

    return 0.5 * bcc_cube_edge(d) * np.arange(1, layers - 1)


def shares_across_planes(x: np.ndarray, pair_force_x: np.ndarray, along_slope: float,
                         layers: int, d: float) -> list[float]:
    """The x force that the particles below each of the ``layer_planes`` exert on those above
    through ``pair_force_x`` (on i from j), against the flow, over the weight of those above
    along the slope (``along_slope`` a particle's)."""
    shares = []
    for plane in layer_planes(layers, d):
        above = x[:, 2] > plane
        crossing = above[:, None] & ~above[None, :]
        shares.append(float(-pair_force_x[crossing].sum() / (along_slope * above.sum())))
    return shares


def pressure_shares(simulation, layers: int) -> list[float]:
    """The pressure's share of the shear stress across planes between a film's lattice layers
    (``shares_across_planes``), its pair force m^2 (P_i + P_j) grad W_ij (dfsph.py, with its
    corrected gradient where the run corrects them). In a continuum a pressure carries no shear
    stress, so the viscous pairs and the floor's friction carry all of it."""
    p = simulation.params
    x, offset, slope = film_pairs(simulation)
    pressure = simulation.pressure_solver.pressure.to_numpy()[:len(x)]
    mass = p.density * p.particle_diameter**3
    gradient = slope[..., None] * offset
    if p.gradient_correction:  # the pairs' gradients as the solves use them (dfsph.py)
        L = simulation.pressure_solver.correction.to_numpy()[:len(x)]
        gradient = np.einsum("ijab,ijb->ija", 0.5 * (L[:, None] + L[None, :]), gradient)
    force_x = -mass**2 * (pressure[:, None] + pressure[None, :]) * gradient[..., 0]
    along_slope = mass * p.gravity * simulation.scene.gravity_direction[0]
    return shares_across_planes(x, force_x, along_slope, layers, p.particle_diameter)


def layer_profile(simulation, layers: int, thickness: float, theta: float, nu: float,
                  gravity: float) -> dict:
    """A film's speed and stress by height: in slabs one particle diameter deep from the floor,
    the slab's mean height (in d), particles and mean of u_i / u(z_i), u Nusselt's profile
    (lubrication.nusselt_profile) at the particle's height; across the planes of
    ``pressure_shares``, the shares of the shear stress that the viscous pairs,
    m c_ij (v_i - v_j) (viscosity.py), and the floor's friction on the particles above carry
    (with the pressure's they sum to 1 in a steady film)."""
    from lava_taichi.analysis import lubrication
    from lava_taichi.discretization import support_radius

    state, p = simulation.state, simulation.params
    d, mass = p.particle_diameter, p.density * p.particle_diameter**3
    x, _, slope = film_pairs(simulation)
    n = len(x)
    v, rho = state.v.to_numpy()[:n], state.rho.to_numpy()[:n]
    coupling = 2 * mass * p.viscosity * slope / (rho[:, None] * rho[None, :])
    viscous_x = mass * coupling * (v[:, None, 0] - v[None, :, 0])
    solver = simulation.viscosity_solver
    mu_b = solver.boundary_viscosity
    wall = 2 * (2 * p.viscosity * mu_b / (p.viscosity + mu_b)) / (rho * support_radius(d)**2)
    floor_x = mass * wall * np.einsum("ij,ij->i", solver.boundary.friction.to_numpy()[:n, 0], v)
    along_slope = mass * p.gravity * simulation.scene.gravity_direction[0]
    ratio = v[:, 0] / lubrication.nusselt_profile(x[:, 2], thickness, theta, nu, gravity)
    slab = np.floor(x[:, 2] / d).astype(int)
    slabs = range(int(math.ceil(thickness / d)))
    return {"height": [float(x[slab == k, 2].mean() / d) if (slab == k).any() else math.nan
                       for k in slabs],
            "count": [int((slab == k).sum()) for k in slabs],
            "speed_ratio": [float(ratio[slab == k].mean()) if (slab == k).any() else math.nan
                            for k in slabs],
            "viscous_shares": shares_across_planes(x, viscous_x, along_slope, layers, d),
            "floor_shares": [float(-floor_x[x[:, 2] > plane].sum()
                                   / (along_slope * (x[:, 2] > plane).sum()))
                             for plane in layer_planes(layers, d)]}


def sheared_reading(series: list[dict], viscous_time: float, shares: bool = False,
                    profile: bool = False) -> dict:
    """The film's error once its lattice has slid out of register: a film first runs at
    Nusselt's speed in the lattice it started in, then, over its first strains, its layers slide
    over one another and re-form, and its speed swings (docs/validation/slopes.md). The reading is
    the mean and range of the error over the second half of a run to SHEARED_STRAIN, and no
    earlier than two viscous times (the slowest viscous mode of the start, exp(-pi^2 t /
    (4 t_nu)), is then below 1 %); with ``shares``, the pressure's share of the shear stress at
    each plane (``pressure_shares``), averaged over the same readings, and with ``profile`` the
    ``layer_profile`` so averaged."""
    start = max(0.5 * series[-1]["time"], 2.0 * viscous_time)
    window = [row for row in series if row["time"] >= start]
    errors = [row["error"] for row in window]
    reading = {"sheared_error": float(np.mean(errors)),
               "sheared_range": [min(errors), max(errors)],
               "sheared_strain": series[-1]["strain"]}
    if shares:
        reading["pressure_shares"] = np.mean([row["pressure_shares"] for row in window],
                                             axis=0).tolist()
    if profile:
        reading["layer_profile"] = {
            key: mean_of_present([row["layer_profile"][key] for row in window]).tolist()
            for key in window[0]["layer_profile"]}
    return reading


def mean_of_present(rows: list) -> np.ndarray:
    """The mean of equal-length rows, column by column, over the rows where a column is not NaN
    (an empty slab of ``layer_profile``); NaN where it is NaN in every row."""
    values = np.array(rows, dtype=float)
    present = ~np.isnan(values)
    return np.where(present.any(axis=0),
                    np.where(present, values, 0.0).sum(axis=0) / np.maximum(present.sum(axis=0), 1),
                    np.nan)


def current(theta: float, d: float, nu: float = 0.1, depth: float = 0.03, length: float = 0.25,
            end: float = 40.0, samples: int = 5) -> dict:
    """A two-dimensional current down a slope: fronts against the lubrication equation's."""
    import lava_taichi as lt
    from lava_taichi.analysis import lubrication
    from lava_taichi.discretization import bcc_cube_edge
    from lava_taichi.setup import sampling
    from lava_taichi.setup.scene import Scene
    from lava_taichi.setup.solids import floor

    width = 5 * bcc_cube_edge(d)
    params = lt.resolve({}, {"particle_diameter": d, "viscosity": nu * RHO, "density": RHO,
                             "end_time": end})
    angle = math.radians(theta)
    positions = sampling.box((0, 0, 0), (length, width, depth), d)
    area = len(positions) * d**3 / width
    scene = Scene("current", params, positions, planes=[floor(0.0)],
                  gravity_direction=(math.sin(angle), 0.0, -math.cos(angle)),
                  period=(0.0, width, 0.0))
    times = np.linspace(end / samples, end, samples)
    cell = d / 5
    x = np.arange(-0.5, 1.5, cell) + 0.5 * cell
    start = np.where((x > 0) & (x < length), area / length, 0.0)[None, :]
    films = lubrication.spread(start, x, np.array([0.0]), times, theta, nu)
    started = time.perf_counter()
    simulation = lt.Simulation(scene)
    rows = []
    for t, reference in zip(times, films):
        simulation.run(until=float(t))
        front = float(simulation.positions()[:, 0].max())
        lubricated = reference.extent(1e-3 * d)[0]
        similarity = lubrication.slope_current_front(float(t), area, theta, nu)
        rows.append({"time": float(t), "front": front, "lubrication": lubricated,
                     "similarity": similarity, "error": front / lubricated - 1,
                     "similarity_error": front / similarity - 1,
                     # the current's thickness at its front, h_N = 3 A / (2 x_N), in d
                     "front_thickness_in_d": 1.5 * area / lubricated / d})
    records = simulation.records
    return {"slope": theta, "particle_diameter": d, "nu": nu, "area": area, "times": rows,
            "steps": simulation.steps, "max_speed": max(r.max_speed for r in records),
            "pushed_out": records[-1].pushed_out,
            "unconverged": sum(r.unconverged for r in records),
            "wall_time": time.perf_counter() - started}


def dam_break_params(mu: float, g: float):
    import lava_taichi as lt
    from dam_break import SCENE

    return lt.resolve(lt.load_script(SCENE).PARAMETERS, {"viscosity": mu, "gravity": g})


def dam_break_reynolds(mu: float, g: float) -> float:
    """The dam break's Reynolds number at its end, U h / nu: the front's speed dr_N/dt = r_N / (8 t)
    (Huppert 1982, r_N ~ t^(1/8)) times the current's height at its centre, both Huppert's."""
    from lava_taichi.analysis import huppert

    params = dam_break_params(mu, g)
    volume = math.pi * (0.5 * params.column_diameter)**2 * params.column_height
    t, rho = params.end_time, params.density
    front = huppert.front_radius(t, volume, rho, mu, g)
    return float(front / (8 * t) * huppert.height(0.0, t, volume, rho, mu, g) * rho / mu)


def shallow_water_error(mu: float, g: float, cells: int = 500) -> float:
    """The dam break's front by the viscous shallow-water equations with inertia
    (lava_taichi.analysis.shallow_water, 5 mm cells), against Huppert's."""
    from lava_taichi.analysis import huppert, shallow_water

    params = dam_break_params(mu, g)
    radius, height = 0.5 * params.column_diameter, params.column_height
    run = shallow_water.collapse(radius, height, params.density, mu, params.end_time, g=g,
                                 extent=5 * radius, cells=cells)
    exact = huppert.front_radius(params.end_time, run.volume(), params.density, mu, g)
    return run.front() / exact - 1


def commit_of_head() -> str:
    return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                          text=True).stdout.strip()


def in_own_process(function: str, **kwargs) -> dict:
    """Each run in a fresh process (own_process.py); a run that stops is recorded with its
    message."""
    try:
        return run_one(__file__, {"function": function, "kwargs": kwargs})
    except RunFailed as failed:
        return {**kwargs, "failed": str(failed), "error": math.nan, "wall_time": math.nan}


def plot(results: dict, path: Path) -> None:
    from lava_taichi.viz.figures import pyplot, save

    plt = pyplot()
    fig, axes = plt.subplots(1, 5, figsize=(26, 4.5))
    for (theta, nu), marker in zip(sorted({(r["slope"], r["nu"]) for r in results["films"]}),
                                   "os^vD<>p*hxX"):
        rows = sorted((r for r in results["films"] if (r["slope"], r["nu"]) == (theta, nu)
                       and "failed" not in r), key=lambda r: r["layers"])
        axes[0].plot([r["thickness_in_d"] for r in rows], [100 * abs(r["error"]) for r in rows],
                     marker=marker, label=f"{theta:g} deg, nu = {nu:g}")
    for (theta, nu), marker in zip(sorted({(r["slope"], r["nu"]) for r in results.get("viscous", [])
                                           if r["scene_step"]}), "os^vD<>p*"):
        rows = sorted((r for r in results["viscous"] if r["scene_step"]
                       and (r["slope"], r["nu"]) == (theta, nu)), key=lambda r: r["layers"])
        axes[0].plot([r["thickness_in_d"] for r in rows], [100 * abs(r["error"]) for r in rows],
                     marker=marker, ls="--", mfc="none", label=f"{theta:g} deg, nu = {nu:g}, "
                     "scene step")
    axes[0].set_title("steady film after 3 viscous times: |mean speed / Nusselt - 1|")
    for r in results["films"] + results.get("sheared", []):
        if "sheared_error" in r:
            series = r["series"]
            axes[3].plot([p["strain"] for p in series], [100 * p["error"] for p in series], ".-",
                         label=f"{r['layers']} layers, {r['slope']:g} deg, nu = {r['nu']:g}")
    axes[3].axhline(0, color="k", lw=0.5)
    axes[3].set_xscale("log")
    axes[3].set_title("films sheared out of their lattice: error against strain")
    axes[3].set_xlabel("strain u t / h")
    for run in results["currents"]:
        label = f"{run['slope']:g} deg, d = {run['particle_diameter']:g} m"
        thick = [r["front_thickness_in_d"] for r in run["times"]]
        axes[1].plot(thick, [100 * r["error"] for r in run["times"]], "o-", label=label)
        axes[1].plot(thick, [100 * r["similarity_error"] for r in run["times"]], "x:",
                     color=axes[1].lines[-1].get_color())
    axes[1].axhline(0, color="k", lw=0.5)
    axes[1].set_title("2-D current down a slope: front error\n(o lubrication, x similarity)")
    for mu, marker in ((1e3, "o"), (1e2, "^")):
        rows = sorted((r for r in results["dam_breaks"] if r["viscosity"] == mu),
                      key=lambda r: r["particle_diameter"])
        if rows:
            axes[2].plot([1 / r["particle_diameter"] for r in rows],
                         [100 * r["front_error"] for r in rows], marker=marker, ls="-",
                         label=f"front, mu = {mu:g}")
            axes[2].plot([1 / r["particle_diameter"] for r in rows],
                         [100 * r["profile_error"] for r in rows], marker=marker, ls=":",
                         label=f"profile, mu = {mu:g}")
    for mu in sorted({r["viscosity"] for r in results.get("inertia", [])} - {1e2}):
        rows = sorted((r for r in results["inertia"] if r["viscosity"] == mu),
                      key=lambda r: r["particle_diameter"])
        axes[2].plot([1 / r["particle_diameter"] for r in rows],
                     [100 * r["front_error"] for r in rows], marker="x", ls="--",
                     label=f"front, the mu = 100 current at Re = {rows[0]['reynolds']:.2g}")
    axes[2].axhline(0, color="k", lw=0.5)
    axes[2].set_xscale("log")
    axes[2].set_title("dam break (Huppert 1982) at t = 2.915 s")
    axes[2].set_xlabel("1 / particle diameter (1/m)")
    for ax in axes[:2]:
        ax.set_xlabel("particles through the depth (thickness / d)")
    axes[3].set_ylim(-30, 30)
    long = results.get("long", [])
    for (theta, nu), marker in zip(sorted({(r["slope"], r["nu"]) for r in long}), "os^vD<>p"):
        rows = sorted((r for r in long if (r["slope"], r["nu"]) == (theta, nu)
                       and not r.get("settings")), key=lambda r: r["layers"])
        axes[4].plot([r["thickness_in_d"] for r in rows], [100 * r["sheared_error"] for r in rows],
                     marker=marker, ls="-" if len(rows) > 1 else "none",
                     label=f"{theta:g} deg, nu = {nu:g}")
    for r in (r for r in long if r.get("settings")):
        axes[4].plot(r["thickness_in_d"], 100 * r["sheared_error"], "kx",
                     label=", ".join(f"{k} {v:g}" for k, v in r["settings"].items()))
    axes[4].axhline(0, color="k", lw=0.5)
    axes[4].set_xscale("log")
    axes[4].set_title(f"films to a strain of {LONG_STRAIN:g}: mean error over strains "
                      f"{LONG_STRAIN / 2:g}-{LONG_STRAIN:g}")
    axes[4].set_xlabel("particles through the depth (thickness / d)")
    for ax in axes:
        ax.set_ylabel("error (%)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=6)
    axes[0].set_yscale("log")
    save(fig, path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true",
                        help="one slope and viscosity for the film, d = 0.01 m for the current")
    parser.add_argument("--skip-dam-break", action="store_true")
    parser.add_argument("--sections", nargs="+", choices=SECTIONS, default=list(SECTIONS),
                        help="run only these; the others are kept from the results file")
    parser.add_argument("--jobs", type=int, default=1,
                        help="runs of the ensemble sections at a time (each on one thread)")
    parser.add_argument("--one", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        job = json.loads(args.one)
        print(json.dumps(globals()[job["function"]](**job["kwargs"])))
        return
    out = ROOT / "benchmarks" / "results"
    earlier = out / "thin_flows.json"
    results = json.loads(earlier.read_text()) if earlier.exists() else {}
    results.update({section: [] for section in args.sections})
    # the commit each section was run at (a file from before sections ran all at "commit")
    results.setdefault("commits", dict.fromkeys(SECTIONS, results.get("commit")))
    results["commits"].update(dict.fromkeys(args.sections, commit_of_head()))
    for theta in (2.0, 10.0, 30.0) if "turned" in args.sections else ():
        for surface in ("plane", "terrain"):
            row = in_own_process("turned", theta=theta, surface=surface)
            results["turned"].append(row)
            print(f"turned {surface} {theta:g} deg: {row['difference_in_d']:.2e} d", flush=True)
    slopes, viscosities = ((10.0,), (0.1,)) if args.quick else ((2.0, 10.0, 30.0),
                                                               (1e-3, 1e-2, 1e-1, 1.0))
    for theta in slopes if "films" in args.sections else ():
        for nu in viscosities:
            for layers in (3, 6, 12):
                row = {"slope": theta, **in_own_process("film", layers=layers, theta=theta, nu=nu)}
                results["films"].append(row)
                print(f"film {layers} layers {theta:g} deg nu {nu:g}: {100 * row['error']:+.2f} % "
                      f"({row['wall_time']:.1f} s) {row.get('failed', '')}", flush=True)
    # the film table's films at nu >= 0.1 are not sheared by three viscous times: these are, at a
    # step of g dt^2 / d = SHEARED_FALL
    d = 0.01
    step = math.sqrt(SHEARED_FALL * d / 9.81)
    for layers in (3, 6, 12) if "sheared" in args.sections and not args.quick else ():
        row = in_own_process("film", layers=layers, theta=10.0, nu=0.1, d=d, max_time_step=step,
                             max_sheared_steps=10**6)
        results["sheared"].append(row)
        print(f"sheared film {layers} layers 10 deg nu 0.1: {100 * row['sheared_error']:+.2f} % "
              f"({row['wall_time']:.1f} s)", flush=True)
    # the stiffest films at the step a scene takes and at the film table's (a sixtieth of three
    # viscous times, which falls as 1 / nu)
    viscous = [(nu, theta, layers, cap) for nu in (1.0, 10.0, 100.0) for theta in (2.0, 10.0, 30.0)
               for layers in (3, 6, 12) for cap in (step, None)]
    for nu, theta, layers, cap in viscous if "viscous" in args.sections and not args.quick else ():
        row = {"scene_step": cap is not None,
               **in_own_process("film", layers=layers, theta=theta, nu=nu, d=d,
                                max_time_step=cap, min_steps=VISCOUS_STEPS)}
        results["viscous"].append(row)
        print(f"viscous film {layers} layers {theta:g} deg nu {nu:g} dt {row['max_time_step']:.2g}"
              f": {100 * row['error']:+.2f} % ({row['wall_time']:.1f} s)", flush=True)
    # the 12-layer films run on to LONG_STRAIN, at nu = 0.1 m^2/s at the sheared films' step, at
    # 0.01 at the film table's (a sixtieth of three viscous times, 29 ms); the 10 deg film at
    # nu = 0.1 from 3 to 48 layers (convergence in the depth); and the 48-layer one with the
    # viscosity or the density solve stopped ten times tighter
    long = [(12, nu, theta, {}) for nu in (0.01, 0.1) for theta in (2.0, 10.0, 30.0)]
    long += [(layers, 0.1, 10.0, {}) for layers in (3, 6, 24, 48)]
    long += [(48, 0.1, 10.0, {name: value})
             for name, value in (("viscosity_tolerance", 1e-3), ("density_tolerance", 1e-5))]
    for layers, nu, theta, settings in long if "long" in args.sections and not args.quick else ():
        row = in_own_process("film", layers=layers, theta=theta, nu=nu, d=d,
                             max_time_step=step if nu >= 0.1 else None, settings=settings,
                             sheared_strain=LONG_STRAIN, max_sheared_steps=10**6)
        results["long"].append(row)
        label = f"long film {layers} layers {theta:g} deg nu {nu:g}" + (f" {settings}" if settings
                                                                       else "")
        print(f"{label}: {100 * row['sheared_error']:+.2f} % ({row['wall_time']:.1f} s)",
              flush=True)
    # the 12-layer film at 2 deg, nu = 0.1, against its normal load: the same film; its forcing
    # g sin(theta) at 10 deg, with a fifth of the normal load g cos(theta); each at the sheared
    # films' step and at the nu = 0.01 films' (5.2 times longer), and with the density or the
    # viscosity solve stopped ten times tighter, or both ("load"); and at the sheared step with
    # both solves far tighter still ("tight": what is left is not the solves' stopping)
    light = 9.81 * math.sin(math.radians(2.0)) / math.sin(math.radians(10.0))
    steps = {"sheared": step, "film table": viscous_end(12, 0.01, d) / 60}
    loaded = [("load", theta, g, name, settings) for name in steps
              for theta, g, settings in ((2.0, 9.81, {}), (10.0, light, {}),
                                         (2.0, 9.81, {"density_tolerance": 1e-5}),
                                         (2.0, 9.81, {"viscosity_tolerance": 1e-3}),
                                         (2.0, 9.81, {"density_tolerance": 1e-5,
                                                      "viscosity_tolerance": 1e-3}))]
    loaded.append(("tight", 2.0, 9.81, "sheared",
                   {"density_tolerance": 1e-6, "viscosity_tolerance": 1e-5}))
    for section, theta, g, name, settings in loaded if not args.quick else ():
        if section not in args.sections:
            continue
        row = in_own_process("film", layers=12, theta=theta, nu=0.1, d=d, gravity=g,
                             max_time_step=steps[name], settings=settings,
                             sheared_strain=LONG_STRAIN, max_sheared_steps=10**6)
        results[section].append({**row, "step_name": name})
        print(f"{section}: 12 layers {theta:g} deg g {g:.3g} at the {name} step "
              f"{settings or ''}: {100 * row.get('sheared_error', math.nan):+.2f} % "
              f"({row['wall_time']:.1f} s) {row.get('failed', '')}", flush=True)
    # films at nu = 0.1 at the sheared films' step, run to LONG_STRAIN from ENSEMBLE_SEEDS
    # starts displaced at random: the spread of a sheared reading between trajectories, and the
    # pressure's share of the shear stress ("ensemble"); the 12-layer ones at 2 and 10 deg again
    # with the pressure's gradients corrected ("corrected"); and the 10 deg films from
    # NEAR_WALL_SEEDS starts, read layer by layer ("near_wall")
    plain, corrected = {}, {"gradient_correction": True}
    ensembles = {
        "ensemble": ([(12, 2.0, 9.81, plain), (12, 10.0, light, plain), (12, 10.0, 9.81, plain),
                      (6, 10.0, 9.81, plain), (3, 10.0, 9.81, plain)], ENSEMBLE_SEEDS),
        "corrected": ([(12, 2.0, 9.81, corrected), (12, 10.0, 9.81, corrected)], ENSEMBLE_SEEDS),
        "near_wall": ([(12, 10.0, 9.81, plain), (12, 10.0, 9.81, corrected),
                       (6, 10.0, 9.81, plain), (3, 10.0, 9.81, plain)], NEAR_WALL_SEEDS)}
    for section, (films, seeds) in ensembles.items():
        if section not in args.sections or args.quick:
            continue
        runs = [(case, seed) for case in films for seed in range(seeds)]
        with ThreadPoolExecutor(args.jobs) as pool:  # each run is a process of its own
            rows = pool.map(lambda run: in_own_process(
                "film", layers=run[0][0], theta=run[0][1], nu=0.1, d=d, gravity=run[0][2],
                max_time_step=step, sheared_strain=LONG_STRAIN, max_sheared_steps=10**6,
                settings=run[0][3], seed=run[1], shares=True,
                profile=section == "near_wall"), runs)
            for ((layers, theta, g, _), seed), row in zip(runs, rows):
                results[section].append({"slope": theta, "gravity": g, "seed": seed, **row})
                print(f"{section}: {layers} layers {theta:g} deg g {g:.3g} seed {seed} "
                      f"{row.get('settings', '')}: "
                      f"{100 * row.get('sheared_error', math.nan):+.2f} % "
                      f"({row['wall_time']:.1f} s) {row.get('failed', '')}", flush=True)
    for theta in (5.0, 20.0) if "currents" in args.sections else ():
        for d in ((0.01,) if args.quick else (0.01, 0.005)):
            row = in_own_process("current", theta=theta, d=d)
            results["currents"].append(row)
            print(f"current {theta:g} deg d {d:g}: " + ", ".join(
                f"{100 * r['error']:+.1f} % at {r['front_thickness_in_d']:.1f} d"
                for r in row["times"]) + f" ({row['wall_time']:.0f} s)", flush=True)
    if "dam_breaks" in args.sections and not args.skip_dam_break:
        from dam_break import run_lava_taichi

        for mu in (1e3, 1e2):
            for d in (0.1, 0.05, 0.025):
                row = {**run_lava_taichi(d, {"viscosity": mu}), "viscosity": mu}
                results["dam_breaks"].append(row)
                print(f"dam break mu {mu:g} d {d:g}: front {100 * row['front_error']:+.2f} % "
                      f"profile {100 * row['profile_error']:.2f} % ({row['wall_time']:.1f} s)",
                      flush=True)
    if "inertia" in args.sections and not args.skip_dam_break:
        from dam_break import run_lava_taichi

        # the mu = 1e2 current at a tenth and a hundredth of its Reynolds number: mu and g both
        # scaled keep rho g / mu, and so Huppert's viscous current, the same
        scales = (1.0, 10.0, 100.0)
        shallow = {scale: shallow_water_error(1e2 * scale, 9.81 * scale) for scale in scales}
        for d in (0.1, 0.05, 0.025):
            for scale in scales:
                mu, g = 1e2 * scale, 9.81 * scale
                row = {**run_lava_taichi(d, {"viscosity": mu, "gravity": g}), "viscosity": mu,
                       "gravity": g, "reynolds": dam_break_reynolds(mu, g),
                       "shallow_water_error": shallow[scale]}
                results["inertia"].append(row)
                print(f"dam break mu {mu:g} g {g:g} (Re {row['reynolds']:.2g}) d {d:g}: front "
                      f"{100 * row['front_error']:+.2f} % profile {100 * row['profile_error']:.2f}"
                      f" % ({row['wall_time']:.1f} s)", flush=True)
    out.mkdir(parents=True, exist_ok=True)
    results.pop("commit", None)
    earlier.write_text(json.dumps(results, indent=2))
    plot(results, out / "thin_flows.png")
    print_tables(results)


def print_near_wall(rows: list[dict]) -> None:
    """The ``near_wall`` films layer by layer: each slab's speed against Nusselt's at its
    particles' heights, and the shares of the shear stress across the planes between lattice
    layers, means over the runs of each film."""
    def case(row):
        return row["layers"], bool(row["settings"].get("gradient_correction"))

    cases = sorted({case(r) for r in rows if "failed" not in r}, key=lambda c: (-c[0], c[1]))
    runs = {c: [r for r in rows if "failed" not in r and case(r) == c] for c in cases}

    def mean(c, key):
        return mean_of_present([r["layer_profile"][key] for r in runs[c]])

    names = [f"{layers} layers{', corrected' if on else ''}" for layers, on in cases]
    print("\nThe 10 deg films at nu = 0.1 m^2/s by height (means over "
          f"{NEAR_WALL_SEEDS} runs): mean error, then each slab one d deep: its particles' mean "
          "height (d) and their mean speed over Nusselt's at their heights")
    print("\n| slab | " + " | ".join(names) + " |")
    print("|---|" + "---|" * len(cases))
    print("| mean error | " + " | ".join(
        f"{100 * np.mean([r['sheared_error'] for r in runs[c]]):+.2f} %" for c in cases) + " |")
    for slab in range(max(len(mean(c, "height")) for c in cases)):
        cells = []
        for c in cases:
            height, ratio = mean(c, "height"), mean(c, "speed_ratio")
            present = slab < len(height) and not np.isnan(height[slab])
            cells.append(f"{height[slab]:.2f} d: {ratio[slab]:.3f}" if present else "")
        if any(cells):
            print(f"| {slab} | " + " | ".join(cells) + " |")

    def bulk_shear(c):  # the speed gained from slab 1 to the top slab, over Nusselt's gain
        height, ratio = mean(c, "height"), mean(c, "speed_ratio")
        top = np.flatnonzero(~np.isnan(height))[-1]
        h = runs[c][0]["thickness_in_d"]
        nusselt = h * height - 0.5 * height**2  # in units of g sin(theta) d^2 / nu
        return ((ratio * nusselt)[top] - (ratio * nusselt)[1]) / (nusselt[top] - nusselt[1])

    print("| shear from slab 1 to the top, against Nusselt's | " + " | ".join(
        f"{bulk_shear(c):.3f}" if c[0] > 3 else "" for c in cases) + " |")
    print("\nShares of the shear stress across the planes between lattice layers, from one "
          "layer above the floor up (pressure / viscous pairs / the floor's friction on the "
          "particles above; in a steady film they sum to 1)")
    for c, name in zip(cases, names):
        pressure = np.mean([r["pressure_shares"] for r in runs[c]], axis=0)
        viscous, floor = mean(c, "viscous_shares"), mean(c, "floor_shares")
        print(f"\n{name}: " + ", ".join(
            f"{100 * p:.1f}/{100 * v:.1f}/{100 * f:.1f} (sum {100 * (p + v + f):.1f})"
            for p, v, f in zip(pressure, viscous, floor)))


def film_cell(row: dict) -> str:
    """A film's error after three viscous times (the strain then) and, in brackets, its sheared
    reading: the mean and range over strains 6-12."""
    if "failed" in row:
        return "stopped"
    cell = f"{100 * row['error']:+.2f} % (S {row['strain']:.2g})"
    if "sheared_error" in row:
        low, high = row["sheared_range"]
        cell += f" [{100 * row['sheared_error']:+.1f} %, {100 * low:+.1f}..{100 * high:+.1f}]"
    return cell


def print_tables(results: dict) -> None:
    print("\n| slope | surface | largest position difference |")
    print("|---|---|---|")
    for r in results["turned"]:
        print(f"| {r['slope']:g} deg | {r['surface']} | {r['difference_in_d']:.1e} d |")
    print("\nFilms: the error after three viscous times (S: the strain u t / h then) [sheared: "
          "the mean, and the range, over strains 6-12]")
    print("\n| slope | nu (m^2/s) | 3 layers | 6 layers | 12 layers | wall (s) |")
    print("|---|---|---|---|---|---|")
    for theta in sorted({r["slope"] for r in results["films"]}):
        for nu in sorted({r["nu"] for r in results["films"]}):
            rows = sorted((r for r in results["films"] if (r["slope"], r["nu"]) == (theta, nu)),
                          key=lambda r: r["layers"])
            if rows:
                print(f"| {theta:g} deg | {nu:g} | " + " | ".join(map(film_cell, rows))
                      + f" | {np.nansum([r['wall_time'] for r in rows]):.0f} |")
    if results.get("sheared"):
        print("\nFilms at nu = 0.1 m^2/s, 10 deg, sheared to a strain of 12 (g dt^2 / d = "
              f"{SHEARED_FALL:g}): the mean error, and its range, over strains 6-12")
        print("\n| layers | sheared error | range | steps | wall (s) |")
        print("|---|---|---|---|---|")
        for r in results["sheared"]:
            low, high = r["sheared_range"]
            print(f"| {r['layers']} | {100 * r['sheared_error']:+.1f} % | {100 * low:+.1f}.."
                  f"{100 * high:+.1f} % | {r['steps']} | {r['wall_time']:.0f} |")
    if results.get("long"):
        print(f"\nFilms run to a strain of {LONG_STRAIN:g}: the mean error, and its range, over "
              f"strains {LONG_STRAIN / 2:g}-{LONG_STRAIN:g}, and at every fourth unit")
        print("\n| layers | thickness (d) | nu (m^2/s) | slope | step (s) | settings | sheared "
              "error | range | every 4 strains from 4 | steps | wall (s) |")
        print("|---|---|---|---|---|---|---|---|---|---|---|")
        for r in results["long"]:
            low, high = r["sheared_range"]
            trace = " ".join(f"{100 * p['error']:+.1f}" for p in r["series"][1::2])
            settings = ", ".join(f"{k} {v:g}" for k, v in r.get("settings", {}).items()) or "–"
            print(f"| {r['layers']} | {r['thickness_in_d']:.1f} | {r['nu']:g} | {r['slope']:g} "
                  f"deg | {r['max_time_step']:.2g} | {settings} | "
                  f"{100 * r['sheared_error']:+.2f} % | {100 * low:+.1f}..{100 * high:+.1f} % | "
                  f"{trace} | {r['steps']} | {r['wall_time']:.0f} |")
    if results.get("load"):
        print("\nThe 12-layer film at 2 deg, nu = 0.1 m^2/s, against its normal load (g cos "
              "theta, as a fraction of the 2 deg film's): mean error over strains "
              f"{LONG_STRAIN / 2:g}-{LONG_STRAIN:g}")
        print("\n| step | slope | g (m/s²) | normal load | settings | error, strains 24–48 | "
              "range | steps | wall (s) |")
        print("|---|---|---|---|---|---|---|---|---|")
        for r in results["load"] + results.get("tight", []):
            load = (r["gravity"] * math.cos(math.radians(r["slope"]))
                    / (9.81 * math.cos(math.radians(2.0))))
            settings = ", ".join(f"{k} {v:g}" for k, v in r["settings"].items()) or "–"
            low, high = r["sheared_range"]
            print(f"| {r['max_time_step']:.4f} s ({r['step_name']}) | {r['slope']:g}° | "
                  f"{r['gravity']:.3g} | {load:.2f} | {settings} | "
                  f"{100 * r['sheared_error']:+.2f} % | {100 * low:+.1f}..{100 * high:+.1f} % | "
                  f"{r['steps']} | {r['wall_time']:.0f} |")
    ensembles = results.get("ensemble", []) + results.get("corrected", [])
    if ensembles:
        print(f"\nFilms at nu = 0.1 m^2/s run to a strain of {LONG_STRAIN:g} from "
              f"{ENSEMBLE_SEEDS} starts displaced at random by {JITTER:g} d: the mean of their "
              f"errors over strains {LONG_STRAIN / 2:g}-{LONG_STRAIN:g}, its standard error, "
              "the spread between them, and the pressure's share of the shear stress across "
              "the planes between lattice layers (the mean over planes and runs, and its "
              "largest plane)")
        print("\n| layers | slope | g (m/s²) | normal load / forcing | gradients | mean error | "
              "standard error | runs' errors | pressure's share | at most | wall (s) |")
        print("|---|---|---|---|---|---|---|---|---|---|---|")

        def case(row):
            return (row["layers"], row["slope"], row["gravity"],
                    bool(row["settings"].get("gradient_correction")))

        for layers, theta, g, corrected in sorted({case(r) for r in ensembles},
                                                  key=lambda c: (-c[0], c[1], -c[2], c[3])):
            rows = [r for r in ensembles
                    if case(r) == (layers, theta, g, corrected) and "failed" not in r]
            errors = np.array([r["sheared_error"] for r in rows])
            shares = np.mean([r["pressure_shares"] for r in rows], axis=0)
            standard_error = errors.std(ddof=1) / math.sqrt(len(errors))
            print(f"| {layers} | {theta:g}° | {g:.3g} | {1 / math.tan(math.radians(theta)):.1f} "
                  f"| {'corrected' if corrected else 'plain'} "
                  f"| {100 * errors.mean():+.2f} % | {100 * standard_error:.2f} % "
                  f"| {' '.join(f'{100 * e:+.1f}' for e in errors)} | {100 * shares.mean():.1f} % "
                  f"| {100 * shares.max():.1f} % | {sum(r['wall_time'] for r in rows):.0f} |")
    if results.get("near_wall"):
        print_near_wall(results["near_wall"])
    if results.get("viscous"):
        print(f"\nThe stiffest films after at least {VISCOUS_STEPS} steps, at the step of "
              f"g dt^2 / d = {SHEARED_FALL:g} (a scene's) and at the film table's")
        print("\n| nu (m^2/s) | slope | step | 3 layers | 6 layers | 12 layers | wall (s) |")
        print("|---|---|---|---|---|---|---|")
        for nu, theta, scene_step in sorted({(r["nu"], r["slope"], r["scene_step"])
                                             for r in results["viscous"]},
                                            key=lambda key: (key[0], key[1], not key[2])):
            rows = sorted((r for r in results["viscous"]
                           if (r["nu"], r["slope"], r["scene_step"]) == (nu, theta, scene_step)),
                          key=lambda r: r["layers"])
            steps = "/".join(f"{r['max_time_step']:.1e}" for r in rows)
            print(f"| {nu:g} | {theta:g} deg | {'scene ' if scene_step else ''}{steps} s | "
                  + " | ".join(f"{100 * r['error']:+.2f} %" for r in rows)
                  + f" | {sum(r['wall_time'] for r in rows):.0f} |")
    print("\n| slope | d (m) | front against lubrication (similarity), thickness at the front "
          "| wall (s) |")
    print("|---|---|---|---|")
    for run in results["currents"]:
        print(f"| {run['slope']:g} deg | {run['particle_diameter']:g} | " + "; ".join(
            f"{100 * r['error']:+.1f} % ({100 * r['similarity_error']:+.1f} %) at "
            f"{r['front_thickness_in_d']:.1f} d" for r in run["times"])
            + f" | {run['wall_time']:.0f} |")
    if results.get("inertia"):
        print("\nThe mu = 1e2 Pa s dam break with mu and g scaled together (the same viscous "
              "current, Re divided by the scale): front / profile error")
        print("\n| mu (Pa s) | g (m/s^2) | Re | d = 0.1 m | d = 0.05 m | d = 0.025 m | shallow "
              "water, front |")
        print("|---|---|---|---|---|---|---|")
        for mu in sorted({r["viscosity"] for r in results["inertia"]}):
            rows = sorted((r for r in results["inertia"] if r["viscosity"] == mu),
                          key=lambda r: -r["particle_diameter"])
            print(f"| {mu:g} | {rows[0]['gravity']:g} | {rows[0]['reynolds']:.2g} | " + " | ".join(
                f"{100 * r['front_error']:+.1f} / {100 * r['profile_error']:.1f} %" for r in rows)
                + f" | {100 * rows[0]['shallow_water_error']:+.1f} % |")
    if results["dam_breaks"]:
        print("\n| mu (Pa s) | d (m) | front | profile | wall (s) |")
        print("|---|---|---|---|---|")
        for r in results["dam_breaks"]:
            print(f"| {r['viscosity']:g} | {r['particle_diameter']:g} | "
                  f"{100 * r['front_error']:+.2f} % | {100 * r['profile_error']:.2f} % | "
                  f"{r['wall_time']:.1f} |")


if __name__ == "__main__":
    main()
