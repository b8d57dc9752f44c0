"""Cubic spline kernel and the SPH operators (the paper's eq. 4-5) on particle lattices."""

import numpy as np
import pytest

from lava_taichi.setup import sampling
from lava_taichi.solver.sph_kernel import W_np, dw_np, grad_W_np


def lattice_offsets(d, r, kind="cubic"):
    x = sampling.lattice((-1.5 * r,) * 3, (1.5 * r,) * 3, d, kind)
    centre = x[np.argmin(np.linalg.norm(x, axis=1))]
    return x - centre


@pytest.mark.parametrize("kind", ["cubic", "bcc"])
@pytest.mark.parametrize("ratio", [2, 3, 4])
def test_kernel_integrates_to_one_on_a_lattice(kind, ratio):
    d, r = 0.05, 0.05 * ratio
    offsets = lattice_offsets(d, r, kind)
    total = W_np(np.linalg.norm(offsets, axis=1), r).sum() * d**3
    assert total == pytest.approx(1.0, abs=5e-3)  # lattice quadrature of a smooth kernel


def test_gradient_is_antisymmetric_and_matches_finite_differences(rng):
    r = 0.1
    offsets = lattice_offsets(0.025, r)
    offsets = offsets[np.linalg.norm(offsets, axis=1) < r]
    np.testing.assert_allclose(grad_W_np(offsets, r), -grad_W_np(-offsets, r), atol=1e-12)
    # lattice sum of the gradient vanishes by symmetry; first moment -sum V x grad W^T = I
    assert np.abs(grad_W_np(offsets, r).sum(0)).max() < 1e-9
    moment = -np.einsum("ka,kb->ab", offsets, grad_W_np(offsets, r)) * 0.025**3
    np.testing.assert_allclose(moment, np.eye(3), atol=5e-3)
    x = rng.uniform(-0.9 * r, 0.9 * r, (50, 3))
    h = 1e-6
    numeric = np.stack([(W_np(np.linalg.norm(x + h * e, axis=1), r)
                         - W_np(np.linalg.norm(x - h * e, axis=1), r)) / (2 * h)
                        for e in np.eye(3)], axis=1)
    np.testing.assert_allclose(grad_W_np(x, r), numeric, rtol=1e-5, atol=1e-3)


def shear_response(offsets, d, form):
    """A viscosity pair term applied to u_x = z^2 at the origin, its neighbours at ``offsets``
    (the exact Laplacian is 2): "morris", the Brookshaw-Morris term the solver uses
    (viscosity.py, without regularization), or "projected", Weiler et al.'s
    10 (v_ij . x_ij) grad W_ij / (|x_ij|^2 + 0.01 r^2)."""
    r = 2 * d
    q = np.linalg.norm(offsets, axis=1) / r
    near = (q > 0) & (q < 1)
    y = offsets[near]
    slope = dw_np(q[near]) / (q[near] * r) / r**4
    du = 0.0 - y[:, 2] ** 2  # u_i - u_j at the origin
    r2 = q[near] ** 2 * r**2
    if form == "morris":
        return np.sum(d**3 * du * 2 * slope)
    return np.sum(d**3 * du * 10 * y[:, 0] * y[:, 0] * slope / (r2 + 0.01 * r**2))


def test_the_viscosity_resolves_shear_on_either_lattice():
    d = 0.05
    # measured 0.984 and 1.020 of the exact response (0.957 on the bcc lattice with the paper's
    # 0.01 r^2 in the denominator, which takes 3.7 % off in the continuum)
    assert shear_response(lattice_offsets(d, 2 * d, "bcc"), d, "morris") == pytest.approx(
        2.0, rel=0.025)
    assert shear_response(lattice_offsets(d, 2 * d, "cubic"), d, "morris") == pytest.approx(
        2.0, rel=0.025)
    # the projected form needs the bcc lattice's diagonal neighbours: cubic layers get 70 %
    assert shear_response(lattice_offsets(d, 2 * d, "cubic"), d, "projected") == pytest.approx(
        1.40, rel=0.02)


def test_the_viscosity_does_not_depend_on_how_sliding_layers_are_in_register():
    """Layers of a bcc lattice slid over each other along x by a fraction of the lattice spacing
    (what a sheared flow on a solid does): the shear the layers above and below transmit to a
    particle."""
    d = 0.05
    r, spacing = 2 * d, (2 * d**3) ** (1 / 3)
    x = sampling.lattice((-4 * r, -1.5 * r, -1.5 * r), (4 * r, 1.5 * r, 1.5 * r), d, "bcc")
    offsets = x - x[np.argmin(np.linalg.norm(x, axis=1))]  # wide along x: layers slide in it
    responses = {"morris": [], "projected": []}
    for shift in np.linspace(0.0, 1.0, 9):
        slid = offsets.copy()
        layer = np.rint(slid[:, 2] / (0.5 * spacing))  # layer k slides by k times the shift
        slid[:, 0] += layer * shift * spacing
        for form, values in responses.items():
            values.append(shear_response(slid, d, form))
    morris, projected = (np.array(v) / 2.0 for v in responses.values())
    assert np.all(np.abs(morris - 1) < 0.05)
    assert projected.min() < 0.7  # the projected form loses a third of its shear in register
