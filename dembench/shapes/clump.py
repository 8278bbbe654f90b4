"""Multi-sphere clumps: rigid bodies made of k overlapping spheres fitted inside an ellipsoid.

Fit (`clump_template`): in the ellipsoid of semi-axes (1, b/a, c/a), k spheres are chosen greedily, each
centred at the grid point that covers the most of the ellipsoid's volume not covered yet, with the
largest radius that stays inside the ellipsoid (the distance from its centre to the surface). The first
is the inscribed sphere (radius c/a at the centre); more members fill the ends and the b direction.
The union's volume, centre of mass and inertia tensor come from a 96-cell-per-axis grid (the union is
not a closed form); the members are then expressed in the union's principal frame about its centre of
mass, so a clump is a rigid body like any other (x, q: centre of mass and principal axes).

All clumps of a scene share one template, scaled by each body's major semi-axis a (m): member m of body
i sits at x_i + a_i R_i pos[m] with radius a_i r[m]. Contacts are member-member (and member-wall), each
a Hertz sphere contact with its own spring and R* (history keys carry the member pair, history.py).

    pos (k,3) float64  member centres, principal frame, in units of a
    r   (k,)  float64  member radii, in units of a
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..kinds import CLUMP, MAX_MEMBERS
from ..quaternion import principal_frame
from .shape import MEMBERS, Key, Shape

FIT_CELLS = 48        # coverage samples per major axis in the greedy fit (at least 5 across c)
CANDIDATE_CELLS = 16  # candidate centres per semi-major axis (at least 4 per c), the centre among them
MASS_CELLS = 96       # grid cells along a for the union's mass properties (at least 12 across c)


@dataclass(frozen=True)
class ClumpTemplate:
    """k spheres in the principal frame of their union, for a major semi-axis a = 1 (module docstring)."""

    ratios: tuple          # (b/a, c/a) of the ellipsoid the members were fitted in
    pos: np.ndarray        # (k,3)
    r: np.ndarray          # (k,)
    volume: float          # of the union, a^3
    inertia: np.ndarray    # (3,) principal moments of the union per unit density, a^5
    r_bound: float         # bounding radius about the centre of mass, a
    fill: float            # union volume / ellipsoid volume
    centre: np.ndarray     # (3,) the centre of mass in the ellipsoid's frame, a
    rotation: np.ndarray   # (3,3) principal frame -> ellipsoid frame: y_ellipsoid = centre + rotation @ y

    @property
    def k(self) -> int:
        """Member spheres per clump."""
        return int(self.r.shape[0])


def _surface_distance(p: np.ndarray, ax: np.ndarray) -> np.ndarray:
    """Distance (m,) from points p (m,3) inside the ellipsoid of semi-axes ax (3,) to its surface: the
    closest surface point is y_i = ax_i^2 p_i / (ax_i^2 - c^2 + s) with s in (0, c^2] (c the smallest
    semi-axis; y = p at s = c^2, outside as s nears 0), found by bisection on s (no cancellation in
    ax_i^2 - c^2 + s however close the root is to 0)."""
    a2 = ax ** 2
    gap = a2 - a2.min()
    # on a principal plane the closest point can leave it (y_i != 0 where p_i = 0), where the formula
    # degenerates: a 1e-9 offset (the distance moves by no more) keeps every component non-zero
    p = np.where(np.abs(p) < 1e-9, 1e-9, p)
    lo = np.zeros(len(p))
    hi = np.full(len(p), a2.min())
    for _ in range(160):
        s = 0.5 * (lo + hi)
        f = ((a2 * p / (gap + s[:, None])) ** 2 / a2).sum(axis=1) - 1.0
        inside = f < 0.0            # y(s) still inside: the surface is at smaller s
        hi = np.where(inside, s, hi)
        lo = np.where(inside, lo, s)
    y = a2 * p / (gap + 0.5 * (lo + hi)[:, None])
    return np.sqrt(((y - p) ** 2).sum(axis=1))


def _grid(ax: np.ndarray, h: float, nodes: bool = False) -> np.ndarray:
    """Points (m,3) of a cubic grid of spacing h inside the ellipsoid of semi-axes ax, symmetric about
    its centre: cell centres, or with `nodes` the nodes (the centre one of them)."""
    shift = 0.0 if nodes else 0.5
    axes = [h * (np.arange(-math.ceil(a / h), math.ceil(a / h) + 1) + shift) for a in ax]
    g = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    return g[((g / ax) ** 2).sum(axis=1) < 1.0]


@njit(cache=True)
def _greedy(cand, cand_r, samples, k):
    """Indices (k,) of k candidate spheres picked one by one, each covering the most samples not covered
    yet (first on ties). Gains are counted once and then reduced by the samples each pick covers, so
    the whole fit costs about two passes over candidates x samples."""
    nc, ns = cand.shape[0], samples.shape[0]
    gain = np.zeros(nc, dtype=np.int64)
    for c in range(nc):
        r2 = cand_r[c] * cand_r[c]
        for s in range(ns):
            dx, dy, dz = samples[s, 0] - cand[c, 0], samples[s, 1] - cand[c, 1], samples[s, 2] - cand[c, 2]
            if dx * dx + dy * dy + dz * dz < r2:
                gain[c] += 1
    covered = np.zeros(ns, dtype=np.bool_)
    fresh = np.empty(ns, dtype=np.int64)
    picks = np.empty(k, dtype=np.int64)
    for step in range(k):
        b = int(np.argmax(gain))
        picks[step] = b
        m = 0
        r2 = cand_r[b] * cand_r[b]
        for s in range(ns):
            if not covered[s]:
                dx, dy, dz = samples[s, 0] - cand[b, 0], samples[s, 1] - cand[b, 1], samples[s, 2] - cand[b, 2]
                if dx * dx + dy * dy + dz * dz < r2:
                    covered[s] = True
                    fresh[m] = s
                    m += 1
        for c in range(nc):
            rc2 = cand_r[c] * cand_r[c]
            for q in range(m):
                s = fresh[q]
                dx, dy, dz = samples[s, 0] - cand[c, 0], samples[s, 1] - cand[c, 1], samples[s, 2] - cand[c, 2]
                if dx * dx + dy * dy + dz * dz < rc2:
                    gain[c] -= 1
    return picks


@njit(cache=True)
def _union_moments(points, pos, r, cell_volume):
    """Volume, first moments (3,) and second moments (3,3) of the union of spheres (pos (k,3), r (k,)),
    integrated over the grid cells `points` (m,3) of volume cell_volume."""
    V = 0.0
    S = np.zeros(3)
    M = np.zeros((3, 3))
    for s in range(points.shape[0]):
        inside = False
        for m in range(pos.shape[0]):
            dx = points[s, 0] - pos[m, 0]
            dy = points[s, 1] - pos[m, 1]
            dz = points[s, 2] - pos[m, 2]
            if dx * dx + dy * dy + dz * dz < r[m] * r[m]:
                inside = True
                break
        if inside:
            V += cell_volume
            for i in range(3):
                S[i] += cell_volume * points[s, i]
                for j in range(3):
                    M[i, j] += cell_volume * points[s, i] * points[s, j]
    return V, S, M


@functools.lru_cache(maxsize=32)
def clump_template(ratios: tuple, k: int) -> ClumpTemplate:
    """The k-sphere clump fitted inside the ellipsoid (1, ratios[0], ratios[1]) (module docstring)."""
    if not 1 <= k <= MAX_MEMBERS:
        raise ValueError(f"members = {k}: allowed: 1 to {MAX_MEMBERS}")
    ax = np.array([1.0, float(ratios[0]), float(ratios[1])])
    thin = float(ax.min())
    samples = _grid(ax, min(2.0 / FIT_CELLS, thin / 5.0))
    cand = _grid(ax, min(1.0 / CANDIDATE_CELLS, thin / 4.0), nodes=True)
    cand_r = _surface_distance(cand, ax)
    picks = _greedy(cand, cand_r, samples, k)
    pos, r = cand[picks], cand_r[picks]
    h = min(2.0 / MASS_CELLS, thin / 12.0)
    V, S, M = _union_moments(_grid(ax, h), pos, r, h ** 3)
    d = S / V
    inertia_tensor = (np.trace(M) * np.eye(3) - M) - V * (d @ d * np.eye(3) - np.outer(d, d))
    moments, P = principal_frame(inertia_tensor)
    body = (pos - d) @ P                       # centres in the principal frame about the centre of mass
    r_bound = float((np.linalg.norm(body, axis=1) + r).max())
    return ClumpTemplate(ratios=(float(ratios[0]), float(ratios[1])), pos=np.ascontiguousarray(body), r=r,
                         volume=float(V), inertia=moments, r_bound=r_bound,
                         fill=float(V / (4.0 / 3.0 * math.pi * ax.prod())), centre=d, rotation=P)


@njit(cache=True, inline="always")
def _member(x, R, scale, pos, r, kind, i, m):
    """World centre (cx, cy, cz) and radius of member m of body i (a sphere is its own only member)."""
    if kind[i] != CLUMP:
        return x[i, 0], x[i, 1], x[i, 2], scale[i]
    s = scale[i]
    px, py, pz = pos[m, 0] * s, pos[m, 1] * s, pos[m, 2] * s
    return (x[i, 0] + R[i, 0, 0] * px + R[i, 0, 1] * py + R[i, 0, 2] * pz,
            x[i, 1] + R[i, 1, 0] * px + R[i, 1, 1] * py + R[i, 1, 2] * pz,
            x[i, 2] + R[i, 2, 0] * px + R[i, 2, 1] * py + R[i, 2, 2] * pz, r[m] * s)


@njit(cache=True)
def _resolve_clump_pairs(x, kind, scale, R, pos, r, pairs, ci, cj, sub, depth, normal, point, radius):
    """Member-member contacts of the candidate pairs (p,2) of a scene of clumps (kind 3) and spheres
    (kind 0). scale (n,): a clump's major semi-axis, a sphere's radius (m); R (n,3,3) orientations;
    pos, r: the scene's template. Row c: bodies ci < cj, sub = m_i * MAX_MEMBERS + m_j, depth (m), normal from i
    to j, point (midway in the overlap), R* = r_i r_j / (r_i + r_j). Returns the number of contacts; rows
    past the arrays' capacity are counted, not written (the caller grows the arrays and calls again)."""
    cap = ci.shape[0]
    c = 0
    k = pos.shape[0]
    for p in range(pairs.shape[0]):
        i, j = pairs[p, 0], pairs[p, 1]
        if i > j:
            i, j = j, i
        ki = k if kind[i] == CLUMP else 1
        kj = k if kind[j] == CLUMP else 1
        for a in range(ki):
            ax, ay, az, ra = _member(x, R, scale, pos, r, kind, i, a)
            for b in range(kj):
                bx, by, bz, rb = _member(x, R, scale, pos, r, kind, j, b)
                dx, dy, dz = bx - ax, by - ay, bz - az
                dist2 = dx * dx + dy * dy + dz * dz
                reach = ra + rb
                if dist2 >= reach * reach:
                    continue
                dist = math.sqrt(dist2)
                if dist == 0.0:
                    continue
                if c < cap:
                    dep = reach - dist
                    nx, ny, nz = dx / dist, dy / dist, dz / dist
                    s = ra - 0.5 * dep
                    ci[c], cj[c], sub[c] = i, j, a * MAX_MEMBERS + b
                    depth[c] = dep
                    normal[c, 0], normal[c, 1], normal[c, 2] = nx, ny, nz
                    point[c, 0], point[c, 1], point[c, 2] = ax + s * nx, ay + s * ny, az + s * nz
                    radius[c] = ra * rb / reach
                c += 1
    return c


@njit(cache=True)
def _resolve_clump_walls(x, kind, scale, R, pos, r, rows, n_rows, wn, wd, ci, cj, sub, depth, normal, point,
                        radius):
    """Member-wall contacts of bodies rows[:n_rows] (walls: inward normals wn (w,3), offsets wd (w,));
    sub = the member. Returns the count; rows past capacity are counted, not written."""
    cap = ci.shape[0]
    c = 0
    k = pos.shape[0]
    for q in range(n_rows):
        i = rows[q]
        ki = k if kind[i] == CLUMP else 1
        for m in range(ki):
            mx, my, mz, rm = _member(x, R, scale, pos, r, kind, i, m)
            for w in range(wn.shape[0]):
                nx, ny, nz = wn[w, 0], wn[w, 1], wn[w, 2]
                dep = rm - (nx * mx + ny * my + nz * mz - wd[w])
                if dep <= 0.0:
                    continue
                if c < cap:
                    s = rm - 0.5 * dep
                    ci[c], cj[c], sub[c] = i, w, m
                    depth[c] = dep
                    normal[c, 0], normal[c, 1], normal[c, 2] = -nx, -ny, -nz
                    point[c, 0], point[c, 1], point[c, 2] = mx - s * nx, my - s * ny, mz - s * nz
                    radius[c] = rm
                c += 1
    return c


def clump_ratios(axes6: np.ndarray) -> tuple:
    """(b/a, c/a) of the ellipsoid a clump was fitted in, rounded so bodies alike up to scale share one
    template."""
    return (round(float(axes6[2] / axes6[0]), 12), round(float(axes6[4] / axes6[0]), 12))


def mass_properties(axes, form, members, density):
    """The Shape contract's mass properties of clumps, from their template (scaled by the major semi-axis a:
    V ~ a^3, I ~ a^5, r ~ a); the principal frame is the template's."""
    m = axes.shape[0]
    mass, inertia, r_bound = np.empty(m), np.empty((m, 3)), np.empty(m)
    for i in range(m):
        t = clump_template(clump_ratios(axes[i]), int(members[i]))
        a = float(axes[i, 0])
        mass[i] = density * t.volume * a ** 3
        inertia[i] = density * t.inertia * a ** 5
        r_bound[i] = t.r_bound * a
    return mass, inertia, r_bound, np.zeros((m, 3)), np.tile([1.0, 0.0, 0.0, 0.0], (m, 1))


def member_surface(p, rows, u, M, o):
    """World points (k, V, U, 3) m of the member spheres of clumps `rows` from unit-sphere directions u
    (V, U, 3), and the clump each belongs to (k,)."""
    from ..quaternion import matrices

    points, owner = [], []
    for i in rows:
        t = clump_template(clump_ratios(p.axes[i]), int(p.members[i]))
        a = p.axes[i, 0]
        centres = p.x[i] + a * t.pos @ matrices(p.q[i:i + 1])[0].T
        points.append(centres[:, None, None, :] + a * t.r[:, None, None, None] * u[None])
        owner.append(np.full(t.k, i))
    if not points:
        return np.zeros((0,) + u.shape), np.zeros(0, dtype=np.int64)
    return np.concatenate(points), np.concatenate(owner)


SHAPE = Shape(name="clump", code=CLUMP, about="a rigid clump of `members` spheres fitted in the ellipsoid `axes`",
              axes=(3,), path=MEMBERS, resolvers=("analytic",), mass_properties=mass_properties,
              surface=member_surface, bed_axes=(), color="#8c564b",
              keys=(Key("members", 1, 1, MAX_MEMBERS, None, "spheres per clump, fitted in the ellipsoid `axes`",
                        integer=True),))
