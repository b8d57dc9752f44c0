"""Static solids as analytic volume maps: per-particle density, density gradient and friction terms.

Each solid is seen through the half-space tables of ``halfspace``: a plane (floor, box wall)
directly, a terrain heightfield through its local tangent plane (height and gradient
interpolated bilinearly from the nodes, so the normal is continuous). Where a particle reaches two or
three mutually perpendicular planes (the edges and corners of a box), inclusion-exclusion with
the wedge and octant tables makes the sum the integral over the union. For particle i this gives

* ``psi[i]``    the kernel volume inside solids (density gets rho0 psi),
* ``grad[i]``   its gradient (the boundary term of every DFSPH sum over rho0 V_b grad W),
* ``friction[i]`` the tensor sum_solids (2 G_t + G_n) I + (4 G_n - 2 G_t) n n^T
  (dimensionless, <= 0): the trace of the half-space friction tensor G_t (I - n n^T) + G_n n n^T,
  the viscosity pair term's integral over the solids at rest (regularized by 0.01 r^2, which
  the pair term itself is not: viscosity.py), with the friction normal to each
  solid raised to 5 G_n, which the implicit viscosity turns into no-slip friction (viscosity.py
  says why).

Contact. The pressure solve keeps lava out of a solid only where the lava is compressed: a
particle with few neighbours (the toe of a thin current, the rim of a vent) has too little
density to feel the solid's volume, sinks, and its centre ends inside. So before particles
move, the velocity towards each solid is limited so that no centre comes closer than
``contact_distance`` (just inside half a lattice layer: simulation.py) or, already closer, moves no
further in: the kinematic no-penetration condition imposed on the predicted position, as the
direct forcing of Ihmsen et al. (2010, "Boundary handling and adaptive time-stepping for
PCISPH"). A centre that still ends inside (a terrain's
curvature between tangent planes, the uphill rim of a vent on a slope) is put back on the
surface and, if deeper than 1e-3 of the contact distance (round-off of a particle resting on
the surface), counted in ``pushed_out``.

No boundary particles exist, so memory and time grow with the lava, not with the solid.
What the contact distance and the friction tensor were measured against: docs/design/boundary.md.
"""


import numpy as np
import taichi as ti

from ..setup.solids import Plane, plane_groups
from .halfspace import CORNER_SIZE, TABLE_SIZE, WEDGE_SIZE, corner_tables, tables, wedge_tables
from .threads import serial_for

PENETRATION_TOLERANCE = 1e-3  # of the contact distance: deeper is a leak, counted in pushed_out


@ti.data_oriented
class Boundary:
    """Per-particle solid terms for a set of planes, recomputed each step."""

    def __init__(self, planes: list[Plane], state, support_radius: float,
                 contact_distance: float, terrain=None, vents=()):
        self.state = state
        self.contact_distance = contact_distance
        # a centre shallower than this inside a solid is the round-off of one resting on it
        self.penetration_tolerance = PENETRATION_TOLERANCE * contact_distance
        # the ground (terrain, else the first plane) has a hole above each vent: its conduit
        self.vents = tuple((float(v.x), float(v.y), float(v.radius)) for v in vents)
        capacity = state.capacity
        self.planes = list(planes)
        self.has_terrain = terrain is not None
        if self.has_terrain:
            fx, fy = terrain.gradients()
            self.terrain_origin = (terrain.x0, terrain.y0)
            self.terrain_spacing = (terrain.dx, terrain.dy)
            self.terrain_shape = terrain.shape
            # height and its gradient at the nodes, interpolated alike: a continuous normal
            self.terrain = ti.Vector.field(3, float, terrain.shape)
            self.terrain.from_numpy(np.ascontiguousarray(np.stack([terrain.z, fx, fy], -1)))
        self.support_radius = support_radius
        pairs, triples = plane_groups(self.planes)
        self.plane_count = len(self.planes)
        self.pair_count = len(pairs)
        self.triple_count = len(triples)
        self.plane_point = ti.Vector.field(3, float, max(1, self.plane_count))
        self.plane_normal = ti.Vector.field(3, float, max(1, self.plane_count))
        self.pairs = ti.Vector.field(2, ti.i32, max(1, self.pair_count))
        self.triples = ti.Vector.field(3, ti.i32, max(1, self.triple_count))
        if self.planes:
            self.plane_point.from_numpy(np.array([p.point for p in self.planes], dtype=np.float64))
            self.plane_normal.from_numpy(np.array([p.normal for p in self.planes], dtype=np.float64))
        if pairs:
            self.pairs.from_numpy(np.array(pairs, dtype=np.int32))
        if triples:
            self.triples.from_numpy(np.array(triples, dtype=np.int32))
        self.table = ti.field(float, (TABLE_SIZE, 4))
        self.table.from_numpy(np.ascontiguousarray(tables()[:, 1:]))
        self.wedge = ti.Vector.field(7, float, (WEDGE_SIZE, WEDGE_SIZE))
        self.corner = ti.Vector.field(4, float, (CORNER_SIZE, CORNER_SIZE, CORNER_SIZE))
        if pairs:
            self.wedge.from_numpy(np.ascontiguousarray(wedge_tables()))
        if triples:
            self.corner.from_numpy(np.ascontiguousarray(corner_tables()))
        self.psi = ti.field(float, capacity)
        self.grad = ti.Vector.field(3, float, capacity)
        self.friction = ti.Matrix.field(3, 3, float, capacity)
        self.pushed_out = ti.field(ti.i32, ())

    @ti.func
    def lookup(self, s):
        """(psi, d psi/ds, G_t, G_n) at signed distance s (linear interpolation)."""
        r = self.support_radius
        u = (ti.math.clamp(s / r, -1.0, 1.0) + 1.0) * 0.5 * (TABLE_SIZE - 1)
        k = ti.min(ti.cast(ti.floor(u), ti.i32), TABLE_SIZE - 2)
        a = u - k
        psi = (1 - a) * self.table[k, 0] + a * self.table[k + 1, 0]
        area = (1 - a) * self.table[k, 1] + a * self.table[k + 1, 1]
        g_t = (1 - a) * self.table[k, 2] + a * self.table[k + 1, 2]
        g_n = (1 - a) * self.table[k, 3] + a * self.table[k + 1, 3]
        return psi, -area / r, g_t, g_n

    @ti.func
    def grid_coordinate(self, s, size):
        """Cell index and weight of s/r on a grid of ``size`` points over [-1, 1]."""
        u = (ti.math.clamp(s / self.support_radius, -1.0, 1.0) + 1.0) * 0.5 * (size - 1)
        k = ti.min(ti.cast(ti.floor(u), ti.i32), size - 2)
        return k, u - k

    @ti.func
    def wedge_lookup(self, s1, s2):
        k1, a1 = self.grid_coordinate(s1, WEDGE_SIZE)
        k2, a2 = self.grid_coordinate(s2, WEDGE_SIZE)
        return ((1 - a1) * ((1 - a2) * self.wedge[k1, k2] + a2 * self.wedge[k1, k2 + 1])
                + a1 * ((1 - a2) * self.wedge[k1 + 1, k2] + a2 * self.wedge[k1 + 1, k2 + 1]))

    @ti.func
    def corner_lookup(self, s1, s2, s3):
        k1, a1 = self.grid_coordinate(s1, CORNER_SIZE)
        k2, a2 = self.grid_coordinate(s2, CORNER_SIZE)
        k3, a3 = self.grid_coordinate(s3, CORNER_SIZE)
        value = ti.Vector.zero(float, 4)
        for c in ti.static(ti.grouped(ti.ndrange(2, 2, 2))):
            weight = ((a1 if c[0] else 1 - a1) * (a2 if c[1] else 1 - a2)
                      * (a3 if c[2] else 1 - a3))
            value += weight * self.corner[k1 + c[0], k2 + c[1], k3 + c[2]]
        return value

    @ti.func
    def distance(self, x, p):
        return (x - self.plane_point[p]).dot(self.plane_normal[p])

    @ti.func
    def in_conduit(self, x):
        """Above a vent's disk, where the ground is open (the conduit of setup/vents.py)."""
        inside = False
        for k in ti.static(range(len(self.vents))):
            vx, vy, radius = ti.static(self.vents[k])
            if (x[0] - vx) ** 2 + (x[1] - vy) ** 2 < radius * radius:
                inside = True
        return inside

    @ti.func
    def ground_weight(self, x):
        """How much of the ground a particle sees near a vent: 0 over the conduit, 1 a support
        radius beyond its rim, 1/2 on the rim (the conduit's lava replaces the ground's volume
        smoothly instead of at once)."""
        weight = 1.0
        for k in ti.static(range(len(self.vents))):
            vx, vy, radius = ti.static(self.vents[k])
            distance = ti.sqrt((x[0] - vx) ** 2 + (x[1] - vy) ** 2)
            weight *= ti.math.clamp((distance - radius) / self.support_radius + 0.5, 0.0, 1.0)
        return weight

    @ti.func
    def is_ground(self, p):
        """Plane p is the ground a vent opens into (when the scene has no terrain)."""
        return not ti.static(self.has_terrain) and p == 0

    @ti.func
    def terrain_plane(self, x):
        """Signed distance to the terrain's local tangent plane, and its upward unit normal."""
        ny, nx = ti.static(self.terrain_shape)
        u = ti.math.clamp((x[0] - self.terrain_origin[0]) / self.terrain_spacing[0], 0.0, nx - 1.000001)
        v = ti.math.clamp((x[1] - self.terrain_origin[1]) / self.terrain_spacing[1], 0.0, ny - 1.000001)
        j = ti.cast(ti.floor(u), ti.i32)
        i = ti.cast(ti.floor(v), ti.i32)
        a = u - j
        b = v - i
        f = ((1 - a) * (1 - b) * self.terrain[i, j] + a * (1 - b) * self.terrain[i, j + 1]
             + (1 - a) * b * self.terrain[i + 1, j] + a * b * self.terrain[i + 1, j + 1])
        lift = ti.sqrt(1.0 + f[1] * f[1] + f[2] * f[2])
        normal = ti.Vector([-f[1], -f[2], 1.0]) / lift
        return (x[2] - f[0]) / lift, normal

    @ti.func
    def half_space(self, s, normal):
        """Volume, its gradient and the friction tensor of a solid half-space at distance s
        beyond the plane with the given unit normal."""
        v, slope, g_t, g_n = self.lookup(s)
        friction = ((2.0 * g_t + g_n) * ti.Matrix.identity(float, 3)
                    + (4.0 * g_n - 2.0 * g_t) * normal.outer_product(normal))
        return v, slope * normal, friction

    def compute(self, n: int) -> None:
        """Every particle's solid terms (psi, grad, friction) at its present position."""
        self._compute(n, serial_for(n))

    @ti.kernel
    def _compute(self, n: ti.i32, serial: ti.template()):
        x = ti.static(self.state.x)
        r = self.support_radius
        ti.loop_config(serialize=serial)
        for i in range(n):
            psi = 0.0
            grad = ti.Vector([0.0, 0.0, 0.0])
            friction = ti.Matrix.zero(float, 3, 3)
            ground = self.ground_weight(x[i])
            for p in range(self.plane_count):
                s = self.distance(x[i], p)
                if s < r:
                    v, g, f = self.half_space(s, self.plane_normal[p])
                    weight = ground if self.is_ground(p) else 1.0
                    psi += weight * v
                    grad += weight * g
                    friction += weight * f
            if ti.static(self.has_terrain):
                s, normal = self.terrain_plane(x[i])
                if s < r:
                    v, g, f = self.half_space(s, normal)
                    psi += ground * v
                    grad += ground * g
                    friction += ground * f
            if ti.static(self.pair_count):  # box edges: compiled only for a scene that has them
                for e in range(self.pair_count):
                    a, b = self.pairs[e][0], self.pairs[e][1]
                    s1, s2 = self.distance(x[i], a), self.distance(x[i], b)
                    if s1 < r and s2 < r:
                        n1, n2 = self.plane_normal[a], self.plane_normal[b]
                        w = self.wedge_lookup(s1, s2)
                        psi -= w[0]
                        grad -= (w[1] * n1 + w[2] * n2) / r
                        # the overlap's trace (n1 . n2 = 0 drops O12)
                        friction -= (w[3] + w[4] + w[6]) * ti.Matrix.identity(float, 3)
            if ti.static(self.triple_count):
                for e in range(self.triple_count):
                    a, b, c = self.triples[e][0], self.triples[e][1], self.triples[e][2]
                    s1, s2, s3 = self.distance(x[i], a), self.distance(x[i], b), self.distance(x[i], c)
                    if s1 < r and s2 < r and s3 < r:
                        v = self.corner_lookup(s1, s2, s3)
                        psi += v[0]
                        grad += (v[1] * self.plane_normal[a] + v[2] * self.plane_normal[b]
                                 + v[3] * self.plane_normal[c]) / r
            self.psi[i] = psi
            self.grad[i] = grad
            self.friction[i] = friction

    @ti.func
    def limit_approach(self, i, dt):
        """Limit the velocity towards each solid so that the centre ends the step at least
        ``contact_distance`` from it (or, closer already, no closer); for terrain the distance
        is measured at the predicted position, so the surface's curvature is followed."""
        x, v = ti.static(self.state.x, self.state.v)
        open_ground = self.in_conduit(x[i])
        for p in range(self.plane_count):
            if not (open_ground and self.is_ground(p)):
                normal = self.plane_normal[p]
                now = (x[i] - self.plane_point[p]).dot(normal)
                self.limit_normal_velocity(i, now, now + dt * v[i].dot(normal), normal, dt)
        if ti.static(self.has_terrain):
            if not open_ground:
                now, _ = self.terrain_plane(x[i])
                predicted, normal = self.terrain_plane(x[i] + dt * v[i])
                self.limit_normal_velocity(i, now, predicted, normal, dt)

    @ti.func
    def limit_normal_velocity(self, i, now, predicted, normal, dt):
        """Change the velocity along ``normal`` so that the predicted distance is at least the
        contact distance, or the present one where that is smaller (but never inside)."""
        target = ti.min(self.contact_distance, ti.max(now, 0.0))
        if predicted < target:
            self.state.v[i] += ((target - predicted) / dt) * normal

    @ti.func
    def push_out(self, i):
        """Return a particle centre that ended inside a solid to its surface (counted)."""
        x = ti.static(self.state.x)
        open_ground = self.in_conduit(x[i])
        for p in range(self.plane_count):
            if not (open_ground and self.is_ground(p)):
                normal = self.plane_normal[p]
                self.return_to_surface(i, (x[i] - self.plane_point[p]).dot(normal), normal)
        if ti.static(self.has_terrain):
            if not open_ground:
                s, normal = self.terrain_plane(x[i])
                self.return_to_surface(i, s, normal)

    @ti.func
    def return_to_surface(self, i, s, normal):
        x, v = ti.static(self.state.x, self.state.v)
        if s < 0.0:
            x[i] -= s * normal
            vn = v[i].dot(normal)
            if vn < 0.0:
                v[i] -= vn * normal
            if s < -self.penetration_tolerance:
                self.pushed_out[None] += 1
