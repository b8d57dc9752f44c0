"""The Taichi start-up: a cache lock left by a killed process does not disable the cache."""

import os
import time

from lava_taichi import backend


def test_a_lock_left_by_a_killed_process_is_removed_and_a_live_one_kept(tmp_path):
    lock = tmp_path / "ticache.lock"
    lock.touch()
    assert not backend.clear_stale_cache_lock(tmp_path) and lock.exists()
    old = time.time() - 2 * backend.STALE_LOCK_AGE
    os.utime(lock, (old, old))
    assert backend.clear_stale_cache_lock(tmp_path) and not lock.exists()
    assert not backend.clear_stale_cache_lock(tmp_path)
