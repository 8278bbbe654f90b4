"""Tangential contact history: the Mindlin spring of every contact, carried from step to step.

A pair's spring is stored with the body of lower global id, in per-particle slots keyed by the partner's
global id, so it follows the particle wherever its row goes (reordering, MPI migration) and never
depends on which order a search returned the pair in. Wall springs are per (particle, wall), valid
only if that contact existed on the previous step.

    count    (n,)       int64    slots in use
    partner  (n, K)     int64    partner global id per slot
    spring   (n, K, 3)  float64  tangential displacement xi (m), world frame, of the higher-id body
                                 relative to the lower-id one
    wall_spring (n, W, 3) float64, wall_step (n, W) int64: the step a wall contact was last active
"""
from __future__ import annotations

import numpy as np


class ContactHistory:
    def __init__(self, n: int, n_walls: int, slots: int = 8):
        self.count = np.zeros(n, dtype=np.int64)
        self.partner = np.full((n, slots), -1, dtype=np.int64)
        self.spring = np.zeros((n, slots, 3))
        self._next = (np.zeros(n, dtype=np.int64), np.full((n, slots), -1, dtype=np.int64),
                      np.zeros((n, slots, 3)))
        self.wall_spring = np.zeros((n, max(n_walls, 1), 3))
        self.wall_step = np.full((n, max(n_walls, 1)), -2, dtype=np.int64)

    @property
    def slots(self) -> int:
        return self.partner.shape[1]

    @property
    def next_buffers(self):
        """(count, partner, spring) the force phase writes this step's springs into."""
        return self._next

    def grow(self, slots: int):
        """Make room for `slots` per particle in the write buffers (the read side keeps its contents)."""
        n = self.count.shape[0]
        self._next = (np.zeros(n, dtype=np.int64), np.full((n, slots), -1, dtype=np.int64),
                      np.zeros((n, slots, 3)))

    def swap(self):
        """The springs written this step become the ones read next step."""
        cur = (self.count, self.partner, self.spring)
        self.count, self.partner, self.spring = self._next
        if cur[1].shape[1] != self.partner.shape[1]:
            n, k = self.partner.shape
            cur = (cur[0], np.full((n, k), -1, dtype=np.int64), np.zeros((n, k, 3)))
        self._next = cur
