"""Beds larger than any shipped one, held as one settled tile and its copies: kx x ky mirror copies of a
shipped settled bed side by side in x and y, every other copy mirrored (beds.mirror_copies: each seam a
plane of symmetry where a wall was), not settled again. The positions of all bodies are generated (24 bytes a
body: 10^7 bodies are 240 MB); a Particles (every field, mass properties and all) is built only for the
rows asked for, so one rank's rows of a 10^7-body bed cost what that rank holds.

Rows run copy by copy, x-major (copy = a ky + b for the copy at (a, b)), tile row t of copy k being row
k n_tile + t: the order of beds.mirror_copies, whose bodies `particles(all rows)` reproduces bit for bit.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..particles import Particles
from .beds import mirrored, settled_bed


@dataclass
class Mosaic:
    """kx x ky copies of the settled `tile` (its scene dict `scene`, its bed info `info`)."""
    scene: dict
    tile: Particles
    info: dict
    kx: int
    ky: int
    _variants: dict = field(default_factory=dict, init=False, repr=False)

    @classmethod
    def of(cls, shape: str, tile_n: int, kx: int, ky: int, seed: int = 1, protocol: int = 1) -> "Mosaic":
        """The mosaic of the settled bed (shape, tile_n, seed, protocol): shipped or cached, never deposited
        here (ValueError, one line, when it is neither)."""
        from . import shipped_beds
        from .beds import cache_dir

        if kx < 1 or ky < 1:
            raise ValueError(f"tiles = {kx} x {ky}: both must be positive integers")
        name = shipped_beds.bed_file(shape, tile_n, seed, protocol)
        if shipped_beds.find(shape, tile_n, seed, protocol) is None and not (cache_dir() / name).exists():
            shipped = sorted({b["n"] for b in shipped_beds.manifest().values()
                              if b["shape"] == shape and b["seed"] == seed and b["protocol"] == protocol})
            raise ValueError(f"tile = {shape} {tile_n} seed {seed}: no such settled bed shipped or cached (a mosaic "
                             f"deposits nothing); shipped {shape} beds of seed {seed}: "
                             f"{', '.join(map(str, shipped)) or 'none'}")
        scene, tile, info = settled_bed(shape, tile_n, seed, protocol=protocol)
        return cls(scene, tile, info, int(kx), int(ky))

    @property
    def tile_n(self) -> int:
        """Bodies in one tile (the settled bed)."""
        return self.tile.n

    @property
    def n(self) -> int:
        """Bodies in the whole mosaic: kx x ky tiles."""
        return self.kx * self.ky * self.tile.n

    @property
    def box(self) -> tuple[np.ndarray, np.ndarray]:
        """(lo (3,), hi (3,)) m: the tile's box grown to hold every copy."""
        lo, hi = np.asarray(self.scene["box"]["lo"], float), np.asarray(self.scene["box"]["hi"], float)
        return lo, lo + (hi - lo) * np.array([self.kx, self.ky, 1.0])

    def scene_dict(self) -> dict:
        """The mosaic's scene: the tile's, with the box of all copies and their count."""
        lo, hi = self.box
        return dict(self.scene, box={"lo": lo.tolist(), "hi": hi.tolist()},
                    generate=dict(self.scene["generate"], count=self.n))

    def _variant(self, fx: int, fy: int) -> Particles:
        """The tile mirrored in x (fx = 1) and/or y (fy = 1) in place of copy (0, 0), as mirror_copies
        mirrors it."""
        key = (fx, fy)
        if key not in self._variants:
            lo, hi = np.asarray(self.scene["box"]["lo"], float), np.asarray(self.scene["box"]["hi"], float)
            width = hi - lo
            density = self.scene["material"]["density"]
            c = self.tile.copy()
            for axis, flip in ((0, fx), (1, fy)):
                if flip:
                    c.x[:, axis] -= lo[axis] + width[axis]
                    c = mirrored(c, axis, density)
                    c.x[:, axis] += lo[axis]
            self._variants[key] = c
        return self._variants[key]

    def _copy_shift(self, copies: np.ndarray) -> np.ndarray:
        """(k,3) m: where copy k's variant is moved to."""
        lo, hi = np.asarray(self.scene["box"]["lo"], float), np.asarray(self.scene["box"]["hi"], float)
        width = hi - lo
        a, b = copies // self.ky, copies % self.ky
        return np.stack([a * width[0], b * width[1], np.zeros(len(copies))], axis=1)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(lo (3,), hi (3,)) m: the bounding box of every body's centre, without generating them."""
        copies = np.arange(self.kx * self.ky)
        shift = self._copy_shift(copies)
        lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
        for fx in (0, 1):
            for fy in (0, 1):
                mine = copies[((copies // self.ky) % 2 == fx) & ((copies % self.ky) % 2 == fy)]
                if len(mine):
                    x = self._variant(fx, fy).x
                    lo = np.minimum(lo, x.min(axis=0) + shift[mine].min(axis=0))
                    hi = np.maximum(hi, x.max(axis=0) + shift[mine].max(axis=0))
        return lo, hi

    def positions(self) -> np.ndarray:
        """(n,3) m: every body's centre."""
        copies = np.arange(self.kx * self.ky)
        out = np.empty((len(copies), self.tile_n, 3))
        shift = self._copy_shift(copies)
        for fx in (0, 1):
            for fy in (0, 1):
                mine = copies[((copies // self.ky) % 2 == fx) & ((copies % self.ky) % 2 == fy)]
                if len(mine):
                    out[mine] = self._variant(fx, fy).x[None, :, :] + shift[mine][:, None, :]
        return out.reshape(-1, 3)

    def r_bound(self) -> np.ndarray:
        """(n,) m: every body's bounding radius (a mirror image's is its body's, to round-off)."""
        copies = np.arange(self.kx * self.ky)
        out = np.empty((len(copies), self.tile_n))
        for fx in (0, 1):
            for fy in (0, 1):
                mine = copies[((copies // self.ky) % 2 == fx) & ((copies % self.ky) % 2 == fy)]
                if len(mine):
                    out[mine] = self._variant(fx, fy).r_bound[None, :]
        return out.reshape(-1)

    def r_max(self) -> float:
        """m: the largest bounding radius of the bed (r_bound().max(), without building it)."""
        used = {((a // self.ky) % 2, (a % self.ky) % 2) for a in range(min(self.kx * self.ky, 4 * self.ky))}
        return max(float(self._variant(fx, fy).r_bound.max()) for fx, fy in used)

    def particles(self, rows: np.ndarray) -> Particles:
        """The bodies of global `rows`, in that order, their ids the rows."""
        rows = np.asarray(rows, dtype=np.int64)
        if len(rows) and (rows.min() < 0 or rows.max() >= self.n):
            raise ValueError(f"rows: outside the mosaic's 0..{self.n - 1}")
        copies, t = rows // self.tile_n, rows % self.tile_n
        fx, fy = (copies // self.ky) % 2, (copies % self.ky) % 2
        parts, where = [], []
        for vx in (0, 1):
            for vy in (0, 1):
                mine = np.nonzero((fx == vx) & (fy == vy))[0]
                if not len(mine):
                    continue
                p = self._variant(vx, vy).take(t[mine])
                p.x += self._copy_shift(copies[mine])
                p.id = rows[mine]
                parts.append(p)
                where.append(mine)
        if not parts:
            return self.tile.take(np.zeros(0, dtype=np.int64))
        whole = Particles.concat(parts)
        inverse = np.empty(len(rows), dtype=np.int64)
        inverse[np.concatenate(where)] = np.arange(len(rows))
        return whole.take(inverse)
