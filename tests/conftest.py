"""Fixtures shared by the tests (scene helpers are in helpers.py)."""

import os
from pathlib import Path

import numpy as np
import pytest


def pytest_configure(config):
    """Give each pytest-xdist worker its own Taichi offline cache: two processes writing one
    cache at exit race for its lock, and the loser's kernels are not kept."""
    worker = os.environ.get("PYTEST_XDIST_WORKER")
    if worker:
        cache = Path.home() / ".cache" / "taichi" / f"ticache-{worker}"
        os.environ.setdefault("TI_OFFLINE_CACHE_FILE_PATH", str(cache))


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
