"""Whether a step's loops run on the calling thread instead of Taichi's CPU thread pool.

Taichi's CPU backend hands every parallel loop of a kernel to its thread pool and waits for it
(the workers sleep on a condition variable and are woken for each loop). That hand-over costs
tens of microseconds a loop whatever its length, and a step runs 40-80 loops, so below some
thousands of particles a step spends more on hand-overs than the second core gives it. A step's
loops go one way or the other together: with only the light loops serial, the pair loops'
hand-overs wake a worker that has gone back to sleep, and the step was slower.

Every kernel of the step takes ``serial: ti.template()`` and sets
``ti.loop_config(serialize=serial)`` before each of its top-level loops; its caller passes
``serial_for(n)``, serial below ``SERIAL_BELOW`` particles. Each kernel is compiled at most
twice, once per variant. On a GPU every loop stays parallel.

The measurements behind SERIAL_BELOW: docs/benchmarks/run-time.md (the thread pool's hand-over).
"""

import taichi as ti

SERIAL_BELOW = 5000  # particles: below it serial steps were faster in every measurement


def serial_for(n: int) -> bool:
    """Whether a kernel over n particles runs its loops on the calling thread."""
    if ti.lang.impl.current_cfg().arch not in (ti.x64, ti.arm64):
        return False
    return n < SERIAL_BELOW
