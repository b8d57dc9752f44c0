"""Cubic spline kernel (the paper's eq. 4) with compact support radius r.

    W(x) = 8/(pi r^3) * { 6(q^3 - q^2) + 1   for q <= 1/2
                          2 (1 - q)^3        for 1/2 < q <= 1,     q = |x| / r
                          0                  otherwise }

Taichi functions for the solver and NumPy twins for tables, analysis and tests.
"""


import math

import numpy as np
import taichi as ti


@ti.func
def W(distance, r):
    q = distance / r
    k = 8.0 / (math.pi * r * r * r)
    value = 0.0
    if q <= 0.5:
        value = k * (6.0 * q * q * (q - 1.0) + 1.0)
    elif q < 1.0:
        value = k * 2.0 * (1.0 - q) ** 3
    return value


@ti.func
def slope(q, r):
    """W'(|x|) / |x| at q = |x| / r in (0, 1), so that grad W(x) = slope x: the neighbour lists
    store it, and no pass takes a square root."""
    value = 3.0 * q - 2.0 if q <= 0.5 else -(1.0 - q) ** 2 / q
    return 48.0 / (math.pi * r**5) * value


def w_np(q: np.ndarray) -> np.ndarray:
    """Dimensionless kernel w(q) = r^3 W, for support radius 1."""
    q = np.abs(np.asarray(q, dtype=float))
    out = np.zeros_like(q)
    inner = q <= 0.5
    outer = (q > 0.5) & (q < 1.0)
    out[inner] = 6.0 * q[inner] ** 2 * (q[inner] - 1.0) + 1.0
    out[outer] = 2.0 * (1.0 - q[outer]) ** 3
    return out * 8.0 / math.pi


def dw_np(q: np.ndarray) -> np.ndarray:
    """dw/dq of the dimensionless kernel (support radius 1)."""
    q = np.abs(np.asarray(q, dtype=float))
    out = np.zeros_like(q)
    inner = q <= 0.5
    outer = (q > 0.5) & (q < 1.0)
    out[inner] = 6.0 * q[inner] * (3.0 * q[inner] - 2.0)
    out[outer] = -6.0 * (1.0 - q[outer]) ** 2
    return out * 8.0 / math.pi


def W_np(distance: np.ndarray, r: float) -> np.ndarray:
    return w_np(np.asarray(distance) / r) / r**3


def grad_W_np(x: np.ndarray, r: float) -> np.ndarray:
    """Gradient of W for an array of vectors x (..., 3)."""
    x = np.asarray(x, dtype=float)
    distance = np.linalg.norm(x, axis=-1, keepdims=True)
    safe = np.where(distance > 0, distance, 1.0)
    return np.where(distance > 0, dw_np(distance / r) / r**4 * x / safe, 0.0)
