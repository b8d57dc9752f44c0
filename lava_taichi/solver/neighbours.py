"""Neighbour search: a hashed uniform grid of cell size r, a parallel counting sort, neighbour lists.

Each step the particles are sorted by the hash bucket of their cell (counting sort: count,
prefix sum, scatter), the particle state is reordered in that order so neighbours lie close in
memory (the hash keeps blocks of 8 x 8 x 8 cells contiguous), and every particle's neighbours
(all j != i with |x_i - x_j| < r) are listed once and reused by every pass of the step (lists
measured 4-6x faster than searching cells in each pass), with the kernel slope
W'(|x_ij|)/|x_ij| of every pair, so that a pass gets grad W_ij = slope_ij x_ij without a square
root. The search writes each particle's row of ``max_neighbours`` slots; the rows are then
compacted into one array, particle i's pairs at first[i] to first[i + 1], by the step's first
pass over the pairs (the density and the DFSPH factors, dfsph.py, which needs each pair's
distance anyway): a pass streams only the pairs, and at 1e5-1e6 particles a step took 0.7-0.8
of its time over the rows (docs/design/neighbours.md). The grid is hashed (Teschner et al.
2003), so it needs no domain bounds and costs memory in proportion to the particle count, not
to the terrain's extent. Within a bucket the particles keep their previous relative order, so
the sort, and with it every sum over neighbours, is deterministic. The state itself is
reordered only every few steps (``sort`` then returns the permutation to apply); in between,
lists reach particles through ``order``.

Periodic axes. Along an axis of period L (a scene's ``period``: a film or a two-dimensional
current with no ends) the cells are L / floor(L / r) wide, at least r, and their index wraps, so
a particle near one face finds those near the other; every pair's offset x_ij is then the
nearest image (``offset``), and positions are kept in [0, L) (motion.py).

What the layout and the lists were measured against: docs/design/neighbours.md.
"""


import taichi as ti

from .sph_kernel import slope
from .threads import serial_for

_BLOCK = 1024  # block length of the two-level prefix sum


def _next_power_of_two(n: int) -> int:
    return 1 << max(0, (int(n) - 1).bit_length())



@ti.func
def hash_of(cell):
    """Cells in blocks of 8 x 8 x 8 take 512 consecutive values, z fastest, so the cells around
    a particle, and their particles after the sort, lie close in memory, and the three cells of
    a column along z inside a block are three consecutive buckets (one run of the sorted
    particles, which the search scans in one loop); the blocks are
    spread by the hash of Teschner et al. (2003), mixed so that its low bits (the bucket) depend
    on every bit of the block coordinates. With at least 512 buckets the 27 cells around a
    particle fall in distinct buckets, and cells sharing a bucket lie a multiple of 8 cells apart
    (beyond the support radius), so the distance test alone keeps a cell's particles."""
    c = cell.cast(ti.u32)  # two's complement: & 7 and >> 3 are floor-mod and floor-div by 8
    local = ((c[0] & 7) << 6) | ((c[1] & 7) << 3) | (c[2] & 7)
    block = c >> 3
    h = ((block[0] * ti.u32(73856093)) ^ (block[1] * ti.u32(19349663))
         ^ (block[2] * ti.u32(83492791)))
    h = (h ^ (h >> 16)) * ti.u32(0x85EBCA6B)  # the finalizer of MurmurHash3
    h = (h ^ (h >> 13)) * ti.u32(0xC2B2AE35)
    return ((h ^ (h >> 16)) << 9) | local


@ti.func
def bucket_of(h, mask):
    return ti.cast(h & ti.u32(mask), ti.i32)


@ti.data_oriented
class NeighbourGrid:
    """Hashed grid and neighbour lists for up to ``capacity`` particles."""

    def __init__(self, capacity: int, support_radius: float, max_neighbours: int,
                 period=(0.0, 0.0, 0.0)):
        """``period``: the length of each periodic axis (m), 0 for an open one."""
        self.capacity = capacity
        self.support_radius = support_radius
        self.max_neighbours = max_neighbours
        self.period = tuple(float(length) for length in period)
        # cells along a periodic axis: as many as fit at least r wide (3 or more, so that the
        # 27 cells around a particle are distinct); 0 along an open axis
        self.cells = tuple(int(length // support_radius) for length in self.period)
        self.inverse_cell = tuple(cells / length if length > 0 else 1.0 / support_radius
                                  for cells, length in zip(self.cells, self.period))
        self.table_capacity = _next_power_of_two(max(2 * capacity, _BLOCK))
        self.bucket_count = ti.field(ti.i32, self.table_capacity + 1)  # + one for removed
        self.bucket_start = ti.field(ti.i32, self.table_capacity + 2)
        self.block_sum = ti.field(ti.i32, self.table_capacity // _BLOCK + 1)
        self.bucket = ti.field(ti.i32, capacity)
        self.rank = ti.field(ti.i32, capacity)
        self.order = ti.field(ti.i32, capacity)
        # the build's rows, max_neighbours slots a particle, compacted into the lists
        self.candidates = ti.field(ti.i32)
        ti.root.dense(ti.i, capacity).dense(ti.j, max_neighbours).place(self.candidates)
        self.count = ti.field(ti.i32, capacity)
        self.first = ti.field(ti.i32, capacity + 1)  # particle i's pairs: first[i] to first[i+1]
        self.neighbours = ti.field(ti.i32)
        self.slope = ti.field(ti.f32)
        ti.root.dense(ti.i, capacity * max_neighbours).place(self.neighbours, self.slope)
        self.most_found = ti.field(ti.i32, ())

    def table_size(self, n: int) -> int:
        return min(self.table_capacity, _next_power_of_two(max(2 * n, _BLOCK)))

    @ti.func
    def wrap_cell(self, cell):
        """The cell index along periodic axes taken modulo their cell count."""
        for a in ti.static(range(3)):
            if ti.static(self.cells[a] > 0):
                cell[a] = cell[a] % self.cells[a]
        return cell

    @ti.func
    def cell_of(self, x):
        return self.wrap_cell(ti.floor(x * ti.Vector(self.inverse_cell)).cast(ti.i32))

    @ti.func
    def offset(self, xi, xj):
        """x_i - x_j, the nearest image along periodic axes."""
        xij = xi - xj
        for a in ti.static(range(3)):
            if ti.static(self.period[a] > 0):
                xij[a] -= self.period[a] * ti.round(xij[a] / self.period[a])
        return xij

    def sort(self, x, alive, n: int) -> int:
        """Fill ``order`` (new index -> old index) so that particles are grouped by bucket, the
        particles with ``alive[i] == 0`` last; return how many are alive."""
        size = self.table_size(n)
        serial = serial_for(n)
        self._count_and_sum(x, alive, n, size - 1, size, serial)
        self._scatter(n, size, serial)
        return int(self.bucket_start[size])

    def forget_order(self, n: int) -> None:
        """The state was permuted by ``order``: sorted slots are now particle indices."""
        _identity(self.order, n, serial_for(n))

    def search(self, x, n: int) -> int:
        """Find the neighbours of the (already reordered) particles and count them, without
        listing them yet (``list_pair``, which the density pass calls: dfsph.py); return the
        largest count."""
        size = self.table_size(n)
        self._search(x, n, size - 1, self.support_radius, serial_for(n))
        return int(self.most_found[None])

    def build(self, x, n: int) -> int:
        """``search``, then list every pair; return the largest count."""
        most = self.search(x, n)
        self._list(x, n, self.support_radius, serial_for(n))
        return most

    @ti.kernel
    def _count_and_sum(self, x: ti.template(), alive: ti.template(), n: ti.i32, mask: ti.i32,
                       size: ti.i32, serial: ti.template()):
        """Count particles per bucket (removed ones in an extra last bucket), then their
        exclusive prefix sum."""
        ti.loop_config(serialize=serial)
        for k in range(size + 1):
            self.bucket_count[k] = 0
        ti.loop_config(serialize=serial)
        for i in range(n):
            cell = self.cell_of(x[i])
            b = bucket_of(hash_of(cell), mask) if alive[i] else size
            self.bucket[i] = b
            self.rank[i] = ti.atomic_add(self.bucket_count[b], 1)
        self._exclusive_sum(self.bucket_count, self.bucket_start, size + 1, serial)

    @ti.func
    def _exclusive_sum(self, counts: ti.template(), starts: ti.template(), entries,
                       serial: ti.template()):
        """starts[k] = counts[0] + ... + counts[k-1] for k <= entries: a two-level prefix sum
        (blocks of _BLOCK summed in parallel, then the block totals in one thread)."""
        blocks = (entries + _BLOCK - 1) // _BLOCK
        ti.loop_config(serialize=serial)
        for b in range(blocks):
            total = 0
            for k in range(b * _BLOCK, ti.min((b + 1) * _BLOCK, entries)):
                c = counts[k]
                starts[k] = total
                total += c
            self.block_sum[b] = total
        ti.loop_config(serialize=serial)
        for _ in range(1):
            running = 0
            for b in range(blocks):
                s = self.block_sum[b]
                self.block_sum[b] = running
                running += s
            starts[entries] = running
        ti.loop_config(serialize=serial)
        for k in range(entries):
            starts[k] += self.block_sum[k // _BLOCK]

    @ti.kernel
    def _scatter(self, n: ti.i32, size: ti.i32, serial: ti.template()):
        ti.loop_config(serialize=serial)
        for i in range(n):
            slot = self.bucket_start[self.bucket[i]] + self.rank[i]
            self.order[slot] = i
        # Atomic ranks depend on thread timing; restore the previous order inside each bucket.
        ti.loop_config(serialize=serial)
        for b in range(size):
            lo = self.bucket_start[b]
            hi = self.bucket_start[b + 1]
            for k in range(lo + 1, hi):
                value = self.order[k]
                m = k - 1
                while m >= lo and self.order[m] > value:
                    self.order[m + 1] = self.order[m]
                    m -= 1
                self.order[m + 1] = value

    @ti.kernel
    def _search(self, x: ti.template(), n: ti.i32, mask: ti.i32, r: ti.f64, serial: ti.template()):
        self.most_found[None] = 0
        r2 = r * r
        ti.loop_config(serialize=serial)
        for i in range(n):
            xi = x[i]
            home = self.cell_of(xi)
            found = 0
            for c in range(9):  # loops, not unrolled: 27 unrolled cells cost 0.1 s of compile
                column = home + ti.Vector([c % 3 - 1, c // 3 - 1, 0])
                b0 = bucket_of(hash_of(self.wrap_cell(column - ti.Vector([0, 0, 1]))), mask)
                b1 = bucket_of(hash_of(self.wrap_cell(column)), mask)
                b2 = bucket_of(hash_of(self.wrap_cell(column + ti.Vector([0, 0, 1]))), mask)
                # three cells in a column are three consecutive buckets inside a block: their
                # particles are then one run of the sorted order, scanned in one loop
                contiguous = b1 == b0 + 1 and b2 == b1 + 1
                for m in range(1 if contiguous else 3):
                    b = ti.select(m == 0, b0, ti.select(m == 1, b1, b2))
                    end = ti.select(contiguous, b2, b) + 1
                    for k in range(self.bucket_start[b], self.bucket_start[end]):
                        # every candidate is written to the next free slot and kept only if it
                        # is within reach: no branch to mispredict on the 85 % that are not
                        # (the one on a full list is taken alike for every candidate)
                        j = self.order[k]
                        d2 = self.offset(xi, x[j]).norm_sqr()
                        if found < self.max_neighbours:
                            self.candidates[i, found] = j
                        found += ti.select(d2 < r2 and j != i, 1, 0)
            self.count[i] = ti.min(found, self.max_neighbours)
            ti.atomic_max(self.most_found[None], found)
        self._exclusive_sum(self.count, self.first, n, serial)

    @ti.func
    def candidate(self, i, k):
        """The k-th neighbour ``search`` found for particle i (k < count[i])."""
        return self.candidates[i, k]

    @ti.func
    def list_pair(self, i, k, j, distance, r):
        """List j, at ``distance``, as particle i's k-th neighbour, with its slope for support
        radius ``r``; return the slope as listed (f32). ``r`` is the caller's kernel argument,
        not the grid's constant: with the constant compiled in, the same positions gave slopes
        that differed in the last bit (so a run did not repeat the lists it had before)."""
        value = ti.cast(slope(distance * (1.0 / r), r), ti.f32)
        self.neighbours[self.first[i] + k] = j
        self.slope[self.first[i] + k] = value
        return value

    @ti.kernel
    def _list(self, x: ti.template(), n: ti.i32, r: ti.f64, serial: ti.template()):
        ti.loop_config(serialize=serial)
        for i in range(n):
            xi = x[i]
            for k in range(self.count[i]):
                j = self.candidate(i, k)
                self.list_pair(i, k, j, self.offset(xi, x[j]).norm(), r)


@ti.kernel
def _identity(order: ti.template(), n: ti.i32, serial: ti.template()):
    ti.loop_config(serialize=serial)
    for k in range(n):
        order[k] = k
