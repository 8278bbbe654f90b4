"""Tangential contact history: the Mindlin spring of every contact, carried from step to step.

A pair's spring is stored with the body of lower global id (under MPI: the other body when that one is
a halo copy), in per-particle slots keyed by the partner's global id times SUB_STRIDE plus the member
pair (clumps touch at several members: m_low * MAX_MEMBERS + m_high; 0 for other bodies), so it follows the particle
wherever its row goes (reordering, MPI migration, where `share_own_pairs` first gives the other body a
copy) and never depends on which order a search returned the pair in. Wall springs are per (particle, wall), valid
only if that contact existed on the previous step.

    count    (n,)       int64    slots in use
    partner  (n, K)     int64    partner key per slot: global id * SUB_STRIDE + member pair
    spring   (n, K, 3)  float64  tangential displacement xi (m), world frame, of the higher-id body
                                 relative to the lower-id one
    radius   (n, K)     float64  the contact's Hertz radius R* (m): fixed when the contact began, or the
                                 last step's (forces.py, the scene's hertz_radius)
    offset   (n, K)     float64  elastic depth minus geometric depth (m) of a TRACKED law contact
    wall_spring (n, W, 3), wall_radius, wall_offset (n, W) float64, wall_step (n, W) int64: the same for walls, and the
                                 step a wall contact was last active; W = walls x members (slot
                                 wall * members + member)

Slots start at 4 per particle (a particle holds only its contacts with higher-id partners: 2-3 in a dense
bed) and double when a step needs more; with 8 the arrays fall out of cache and the force phase costs 14%
more on the peer scene.

Holding R* for the life of a contact keeps the Hertz force the gradient of one potential
8/15 E* sqrt(R*) delta^2.5, so elastic contacts conserve energy; with R* re-evaluated every step from
the curvature at a moving contact point an elastic ellipsoid gas drifts ~1e-4 in 20,000 steps. The
tracked law (forces.py) follows the curvature and keeps the energy through `offset`.
"""
from __future__ import annotations

import numpy as np

from ..particles import MAX_MEMBERS

SUB_STRIDE = MAX_MEMBERS * MAX_MEMBERS      # partner keys: id * SUB_STRIDE + member pair


class ContactHistory:
    """Per-body tangential springs (m, (n,slots,3)), Hertz radii and elastic depth offsets (m, (n,slots)) of
    its contacts, keyed by partner (partner id * SUB_STRIDE + member pair, (n,slots) int64; count (n,) in
    use), written to the next buffers by the force phase and swapped in after it; per body and wall slot
    the wall spring (n,walls,3), radius and offset (n,walls) and the step it was last touched (n,walls)."""
    def __init__(self, n: int, n_walls: int, slots: int = 4):
        self.count, self.partner, self.spring, self.radius, self.offset = self._buffers(n, slots)
        self._next = self._buffers(n, slots)
        self.wall_spring = np.zeros((n, max(n_walls, 1), 3))
        self.wall_radius = np.zeros((n, max(n_walls, 1)))
        self.wall_offset = np.zeros((n, max(n_walls, 1)))
        self.wall_step = np.full((n, max(n_walls, 1)), -2, dtype=np.int64)

    @staticmethod
    def _buffers(n, slots):
        return (np.zeros(n, dtype=np.int64), np.full((n, slots), -1, dtype=np.int64), np.zeros((n, slots, 3)),
                np.zeros((n, slots)), np.zeros((n, slots)))

    @property
    def slots(self) -> int:
        """Partner slots per body (grown when a body has more contacts)."""
        return self.partner.shape[1]

    @property
    def next_buffers(self):
        """(count, partner, spring, radius, offset) the force phase writes this step's history into."""
        return self._next

    def grow(self, slots: int):
        """Make room for `slots` per particle in the write buffers (the read side keeps its contents)."""
        self._next = self._buffers(self.count.shape[0], slots)

    def swap(self):
        """The history written this step becomes the one read next step."""
        cur = (self.count, self.partner, self.spring, self.radius, self.offset)
        self.count, self.partner, self.spring, self.radius, self.offset = self._next
        if cur[1].shape[1] != self.partner.shape[1]:
            cur = self._buffers(*self.partner.shape)
        self._next = cur

    # ---- MPI: history travels with its particle -------------------------------------------------
    def share_own_pairs(self, ids: np.ndarray, n_owned: int):
        """Before a migration: every spring of a contact between two own rows copied to the other body too
        (same partner key, the spring as stored: its sign follows the ids, not the row), so whichever of
        the two leaves, each rank still finds the spring where the storage rule looks for it (the lower-id
        body if it is own there, else the other). The next force phase keeps one copy again."""
        k = n_owned
        rows, slots = np.nonzero(np.arange(self.slots)[None, :] < self.count[:k, None])
        if not len(rows):
            return
        own = ids[:k]
        order = np.argsort(own, kind="stable")
        key = self.partner[rows, slots]
        partner = key // SUB_STRIDE
        at = np.minimum(np.searchsorted(own[order], partner), k - 1)
        found = own[order][at] == partner
        rows, slots, to, members = rows[found], slots[found], order[at][found], (key % SUB_STRIDE)[found]
        if not len(rows):
            return
        extra = np.bincount(to, minlength=k)
        need = int((self.count[:k] + extra).max())
        if need > self.slots:
            self._widen(need)
        by = np.argsort(to, kind="stable")
        rows, slots, to, members = rows[by], slots[by], to[by], members[by]
        first = np.searchsorted(to, to)                     # rank of each copy among those to the same row
        dest = self.count[to] + np.arange(len(to)) - first
        self.partner[to, dest] = ids[rows] * SUB_STRIDE + members
        self.spring[to, dest] = self.spring[rows, slots]
        self.radius[to, dest] = self.radius[rows, slots]
        self.offset[to, dest] = self.offset[rows, slots]
        self.count[:k] += extra

    def _widen(self, slots: int):
        """Room for `slots` per particle on the read side, contents kept."""
        count, partner, spring, radius, offset = self._buffers(self.count.shape[0], slots)
        s = self.slots
        count[:] = self.count
        partner[:, :s], spring[:, :s], radius[:, :s], offset[:, :s] = self.partner, self.spring, self.radius, self.offset
        self.count, self.partner, self.spring, self.radius, self.offset = count, partner, spring, radius, offset
        self._next = self._buffers(self.count.shape[0], slots)

    def take(self, rows) -> dict:
        """The stored history of rows (int array): per-row arrays to send with migrating particles."""
        return {"count": self.count[rows], "partner": self.partner[rows], "spring": self.spring[rows],
                "radius": self.radius[rows], "offset": self.offset[rows], "wall_spring": self.wall_spring[rows],
                "wall_radius": self.wall_radius[rows], "wall_offset": self.wall_offset[rows],
                "wall_step": self.wall_step[rows]}

    def rebuild(self, parts: list[dict], n: int):
        """The history becomes the rows of `parts` (dicts from take) in order, then empty rows up to n
        (halo copies keep none); slot counts may differ between parts (grown on another rank)."""
        slots = max([self.slots] + [p["partner"].shape[1] for p in parts if len(p["count"])])
        walls = self.wall_spring.shape[1]
        self.count, self.partner, self.spring, self.radius, self.offset = self._buffers(n, slots)
        self._next = self._buffers(n, slots)
        self.wall_spring = np.zeros((n, walls, 3))
        self.wall_radius = np.zeros((n, walls))
        self.wall_offset = np.zeros((n, walls))
        self.wall_step = np.full((n, walls), -2, dtype=np.int64)
        k = 0
        for p in parts:
            m = len(p["count"])
            s = p["partner"].shape[1]
            self.count[k:k + m] = p["count"]
            self.partner[k:k + m, :s] = p["partner"]
            self.spring[k:k + m, :s] = p["spring"]
            self.radius[k:k + m, :s] = p["radius"]
            self.offset[k:k + m, :s] = p["offset"]
            self.wall_spring[k:k + m] = p["wall_spring"]
            self.wall_radius[k:k + m] = p["wall_radius"]
            self.wall_offset[k:k + m] = p["wall_offset"]
            self.wall_step[k:k + m] = p["wall_step"]
            k += m
