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


def shear_response(kind, d=0.05):
    """Weiler operator (the paper's eq. 8) applied to u_x = z^2 on a lattice; the exact Laplacian
    is 2."""
    r = 2 * d
    offsets = lattice_offsets(d, r, kind)
    q = np.linalg.norm(offsets, axis=1) / r
    near = (q > 0) & (q < 1)
    y = offsets[near]
    slope = dw_np(q[near]) / (q[near] * r) / r**4
    du = 0.0 - y[:, 2] ** 2  # u_i - u_j at the origin
    return 10 * np.sum(d**3 * du * y[:, 0] * y[:, 0] * slope / (q[near] ** 2 * r**2 + 0.01 * r**2))


def test_bcc_lattice_resolves_shear_between_layers_cubic_does_not():
    """Why fluids are sampled on bcc: the cubic lattice under-resolves layer shear by ~30 %."""
    assert shear_response("bcc") == pytest.approx(2.0, rel=0.04)
    assert shear_response("cubic") == pytest.approx(1.40, rel=0.02)
