"""Scene builders: particles from a Scene (explicit and lattice-generated), walls from its box."""
from __future__ import annotations

import math

import numpy as np

from .config import Scene, SceneError
from .particles import CLUMP, Particles, expand_axes, kind_of_axes
from .shapes.registry import shape_named
from .quaternion import random_unit
from .shapes import Walls


def walls_of(scene: Scene) -> Walls:
    """The rigid walls on the faces of the scene's box that carry one (Walls.box); none without a box or walls."""
    if scene.box is None or not scene.box.walls:
        return Walls(np.zeros((0, 3)), np.zeros(0), ())
    return Walls.box(scene.box.lo, scene.box.hi, scene.box.walls)


def lattice_capacity(lo, hi, spacing: float) -> tuple[int, int, int]:
    """Simple-cubic sites along x, y, z that fit in the region lo..hi (m) at `spacing` (m): Python ints,
    nothing allocated (a region of 10^12 sites is counted, not built)."""
    return tuple(max(int(math.floor((h - l) / spacing + 1e-9)), 0) for l, h in zip(lo, hi))


def lattice_sites(lo, hi, spacing: float, count: int) -> np.ndarray:
    """The first `count` simple-cubic sites (count, 3) of the region lo..hi (m) at `spacing` (m), x fastest,
    then y, then z; only those sites are built (count must not exceed the lattice_capacity)."""
    nx, ny, _ = lattice_capacity(lo, hi, spacing)
    k = np.arange(count, dtype=np.int64)
    index = np.stack([k % nx, (k // nx) % ny, k // (nx * ny)], axis=1) if count else np.zeros((0, 3), np.int64)
    return np.asarray(lo, float) + spacing * (0.5 + index)


def sieve_sizes(gradation, u: np.ndarray, sieving: str = "linear") -> np.ndarray:
    """Sizes (m) at quantiles u (k,) in [0, 1) of a sieve curve ((size, fraction passing), ...). linear:
    interpolated between sieves, the fraction passing the smallest sieve at its size; discrete: the size of
    the smallest sieve whose fraction passing is at least u (the paper code's Particle(Gradation): only the
    sieves' own sizes occur, each with its step of the curve)."""
    sizes = np.array([a for a, _ in gradation])
    passing = np.array([f for _, f in gradation])
    if sieving == "discrete":
        return sizes[np.minimum(np.searchsorted(passing, u, side="left"), len(sizes) - 1)]
    return np.interp(u, passing, sizes)             # below the smallest sieve's fraction: its size


def build_particles(scene: Scene) -> Particles:
    """Explicit [[particle]] entries (ids 0..k-1, in order) followed by the [generate] lattice."""
    rng = np.random.default_rng(scene.seed)
    axes, x, v, w, q, members, kind, form = [], [], [], [], [], [], [], []
    for p in scene.particles:
        members.append(p.members)
        kind.append(shape_named(p.shape).code if p.shape else CLUMP if p.members else kind_of_axes(expand_axes(p.axes)))
        form.append(p.form)
        axes.append(expand_axes(p.axes))
        x.append(p.position)
        v.append(p.velocity)
        w.append(p.angular_velocity)
        q.append(p.orientation)
    g = scene.generate
    if g is not None and g.count > 0:
        base = expand_axes(g.axes)
        scale = (sieve_sizes(g.gradation, rng.uniform(0.0, 1.0, g.count), g.sieving) / base[0] if g.gradation
                 else rng.uniform(1.0 - g.size_spread, 1.0 + g.size_spread, g.count))
        gen_axes = base[None, :] * scale[:, None]
        shape = shape_named(g.shape)
        reach = shape.reach_of(base, g.form) * scale             # (count,) m: how far each body reaches
        spacing = g.spacing * 2.0 * float(reach.max())
        lo = g.lo if g.lo is not None else scene.box.lo
        hi = g.hi if g.hi is not None else scene.box.hi
        fit = math.prod(lattice_capacity(lo, hi, spacing))
        if fit == 0:
            raise SceneError(f"generate.axes = {list(g.axes)}: one lattice site (spacing {spacing:.4g} m) does not "
                             f"fit in the region {list(lo)} .. {list(hi)} (allowed: smaller bodies or a larger region)")
        if fit < g.count:
            raise SceneError(f"generate.count = {g.count}: only {fit} lattice sites fit in "
                             f"{list(lo)} .. {list(hi)} at spacing {spacing:.4g} m (allowed: <= {fit})")
        pos = lattice_sites(lo, hi, spacing, g.count)
        gap = spacing - 2.0 * reach
        pos = pos + rng.uniform(-g.jitter, g.jitter, pos.shape) * gap[:, None]
        axes.extend(gen_axes)
        members.extend([g.members] * g.count)
        kind.extend([shape.code] * g.count)
        form.extend([g.form] * g.count)
        x.extend(pos)
        v.extend(rng.uniform(-g.speed, g.speed, (g.count, 3)))
        w.extend(np.zeros((g.count, 3)))
        if g.orientation is None and g.shape != "sphere":
            q.extend(random_unit(rng, g.count))
        else:
            q.extend(np.tile(g.orientation or (1.0, 0.0, 0.0, 0.0), (g.count, 1)))
    n = len(axes)
    return Particles.build(np.arange(n), np.array(axes).reshape(n, 6), np.array(x, float).reshape(n, 3),
                           scene.material.density, v=np.array(v, float).reshape(n, 3),
                           w=np.array(w, float).reshape(n, 3), q=np.array(q, float).reshape(n, 4),
                           members=np.array(members, dtype=np.int64), kind=np.array(kind, dtype=np.int64),
                           form=np.array(form, float).reshape(n, 2))
