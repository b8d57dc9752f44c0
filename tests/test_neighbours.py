"""Neighbour search against brute force, including points on cell edges and far corners."""

import numpy as np
import pytest

from lava_taichi import backend
from lava_taichi.solver.neighbours import NeighbourGrid
from lava_taichi.solver.state import ParticleState
from lava_taichi.solver.threads import SERIAL_BELOW


def brute_force(x, r, rows=500):
    found = []
    for start in range(0, len(x), rows):  # in blocks of rows: n x n offsets need not fit
        d2 = ((x[start:start + rows, None, :] - x[None, :, :]) ** 2).sum(-1)
        close = d2 < r * r
        close[np.arange(len(close)), np.arange(start, start + len(close))] = False
        found += [set(np.flatnonzero(row)) for row in close]
    return found


def grid_lists(x, r, reorder, max_neighbours=128):
    backend.ensure("cpu", "f64")
    state = ParticleState(len(x))
    state.add(x, np.zeros_like(x), 1.0)
    grid = NeighbourGrid(len(x), r, max_neighbours)
    assert grid.sort(state.x, state.alive, state.n) == state.n
    if reorder:
        state.permute(grid.order)
        grid.forget_order(state.n)
    most = grid.build(state.x, state.n)
    assert most == max(len(s) for s in brute_force(state.to_numpy(state.x), r))
    ids = state.to_numpy(state.id)
    lists = grid.neighbours.to_numpy()
    first = grid.first.to_numpy()[: state.n + 1]
    assert (np.diff(first) == grid.count.to_numpy()[: state.n]).all()
    slopes = grid.slope.to_numpy()
    positions = state.to_numpy(state.x)
    by_id = {}
    for k in range(state.n):
        members = lists[first[k]: first[k + 1]]
        assert len(set(members)) == len(members), "a neighbour is listed twice"
        by_id[ids[k]] = {int(ids[j]) for j in members}
        # the stored slope is W'(|x|)/|x| of the cubic spline
        q = np.linalg.norm(positions[k] - positions[members], axis=1) / r
        expected = 48 / (np.pi * r**5) * np.where(q <= 0.5, 3 * q - 2, -(1 - q) ** 2 / q)
        np.testing.assert_allclose(slopes[first[k]: first[k + 1]], expected, rtol=1e-5)
    return [by_id[i] for i in range(len(x))]


@pytest.mark.parametrize("reorder", [True, False])
def test_matches_brute_force_on_random_edge_and_corner_points(rng, reorder):
    r = 0.1
    random = rng.uniform(-0.35, 0.35, size=(1500, 3))
    # points exactly on cell faces, edges and corners (multiples of r), and near far corners
    lattice = np.stack(np.meshgrid(*[np.arange(-3, 4) * r] * 3, indexing="ij"), -1).reshape(-1, 3)
    corner = np.array([1e3, -1e3, 5e2]) + rng.uniform(-0.15, 0.15, size=(200, 3))
    x = np.concatenate([random, lattice, lattice[:50] + 0.5 * r, corner])
    assert grid_lists(x, r, reorder) == brute_force(x, r)


def test_matches_brute_force_above_the_serial_threshold(rng):
    # 8 000 points, about 30 neighbours each: the build, its prefix sum and the compaction run
    # on the thread pool (threads.SERIAL_BELOW)
    x = rng.uniform(0.0, 1.0, size=(8000, 3))
    assert len(x) >= SERIAL_BELOW
    assert grid_lists(x, 0.096, True) == brute_force(x, 0.096)


def test_hash_collisions_between_distant_cells_add_no_neighbours(rng):
    # Two clusters far apart share hash buckets by chance; only true neighbours may appear.
    r = 0.05
    x = np.concatenate([rng.uniform(0, 0.3, (600, 3)), rng.uniform(0, 0.3, (600, 3)) + 97.3])
    assert grid_lists(x, r, True) == brute_force(x, r)


def test_a_full_list_keeps_true_neighbours_only(rng):
    """More neighbours than max_neighbours: each list holds max_neighbours of its true ones (the
    step then stops with an error that names max_neighbours, but the settling uses the lists)."""
    r = 0.1
    x = rng.uniform(0, 0.3, (800, 3))  # about 125 neighbours each, 16 slots
    lists, exact = grid_lists(x, r, True, max_neighbours=16), brute_force(x, r)
    for listed, true in zip(lists, exact):
        assert listed <= true and len(listed) == min(16, len(true))
