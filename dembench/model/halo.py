"""The halo a block decomposition implies, from the geometry (uniform density).

A rank's block of a box with sides L (3,) m split into dims (3,) blocks has sides L / dims; it keeps halo
copies of the particles within `width` (m) of each face that has a neighbour (faces on the box boundary
have none), and, through the forwarded sweeps of parallel/decomposition.py, of the edge and corner regions
between neighbours: the halo volume is that of the block grown by `width` on each neighboured side minus
the block, averaged over ranks (boundary ranks have fewer neighboured sides); rows = density x volume.
"""
from __future__ import annotations

import numpy as np


def halo_volume(sides, dims, width: float) -> float:
    """Mean halo volume per rank (m^3) of a box with sides (3,) m split into dims (3,) blocks."""
    sides, dims = np.asarray(sides, float), np.asarray(dims, int)
    block = sides / dims
    # neighboured sides per axis averaged over the dims ranks along it: 2 (dims - 1) / dims
    grow = np.where(dims > 1, 2.0 * width * (dims - 1) / dims, 0.0)
    return float(np.prod(block + grow) - np.prod(block))


def halo_rows(n: int, sides, dims, width: float) -> float:
    """Mean halo rows per rank for n particles spread uniformly over the box."""
    return n / float(np.prod(sides)) * halo_volume(sides, dims, width)


def messages_per_step(dims) -> float:
    """Halo messages each rank sends per step (forwarded sweeps: one to each neighbour along each split
    axis; an axis split in two gives each rank one neighbour, in three or more the interior ranks two),
    averaged over ranks."""
    dims = np.asarray(dims, int)
    return float(np.sum(np.where(dims > 1, 2.0 * (dims - 1) / dims, 0.0)))
