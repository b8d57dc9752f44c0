"""Whether a step's loops run on the calling thread instead of Taichi's CPU thread pool.

Taichi's CPU backend hands every parallel loop of a kernel to its thread pool and waits for it
(the workers sleep on a condition variable and are woken for each loop), and on this machine
that hand-over costs about 75 us a loop, whatever its length: a kernel of one loop over 731
particles took 96 us, 21 us with the loop serialized, and of four such loops 311 us. A step
runs 40-80 parallel loops, so a small scene spent most of its step handing loops over: the
d = 0.1 m dam break (731 particles) stepped in 5.3 ms, and in 2.0 ms with every loop serial.
Serializing only the loops that do little per particle made the d = 0.05 m dam break slower,
not faster (its pair loops' hand-overs then wake a thread that has gone back to sleep), so a
step's loops go one way or the other together. Serial against parallel, a step at 2 200 particles
(the d = 0.07 m dam break) took 7.5 against 13.1 ms, at 2 900 (a lava cylinder) 8-12 against
16-17 ms, and at 6 200 (the d = 0.05 m dam break) 17-28 against 16-21 ms.

So every kernel of the step takes ``serial: ti.template()`` and calls ``ti.loop_config(serialize=serial)`` before
each of its top-level loops, and its caller passes ``serial_for(n)``: serial below
``SERIAL_BELOW`` particles, between the last size at which serial won and the first at which
it lost. Each kernel is compiled at most twice, once per variant. On a GPU
every loop stays parallel.
"""

import taichi as ti

SERIAL_BELOW = 4000  # particles


def serial_for(n: int) -> bool:
    """Whether a kernel over n particles runs its loops on the calling thread."""
    if ti.lang.impl.current_cfg().arch not in (ti.x64, ti.arm64):
        return False
    return n < SERIAL_BELOW

