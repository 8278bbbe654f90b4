"""The shape registry: every shape the engine runs, each one module declaring its `SHAPE` (the contract of
shapes/shape.py). Adding a shape is its module and its name in the import line and MODULES below; everything else (scene
keys, mass properties, resolvers, the contact path, walls, snapshots, beds, pictures, figures) reads it here.

    SHAPES             the Shape of each, in code order
    shape_named(name)  one by name (ValueError naming the allowed ones); shape_of(code) one by kind code
    NAMES              code -> name
    mass_properties    of any bodies (Particles.build)
    support_of         numba: (kind, ax6, form, inv, vx, vy, vz) -> the support map of that kind's shape
"""
from __future__ import annotations

import numpy as np
from numba import njit

from . import clump, ellipsoid, polyellipsoid, sphere, superquadric
from .shape import CONVEX, Shape

MODULES = (sphere, ellipsoid, polyellipsoid, clump, superquadric)
SHAPES: tuple = tuple(sorted((m.SHAPE for m in MODULES), key=lambda s: s.code))
NAMES = {s.code: s.name for s in SHAPES}
_BY_NAME = {s.name: s for s in SHAPES}
assert len(NAMES) == len(SHAPES) == len(_BY_NAME), "two shapes share a code or a name"


def shape_named(name: str) -> Shape:
    """The shape called `name`; ValueError naming the allowed ones."""
    if name not in _BY_NAME:
        raise ValueError(f"shape = {name!r}: allowed: {', '.join(_BY_NAME)}")
    return _BY_NAME[name]


def shape_of(code: int) -> Shape:
    """The shape whose kind code is `code`; ValueError naming the known codes."""
    code = int(code)
    if code not in NAMES:
        raise ValueError(f"kind = {code}: allowed: {', '.join(f'{c} ({n})' for c, n in NAMES.items())}")
    return _BY_NAME[NAMES[code]]


def convex(kinds) -> bool:
    """Whether any of these kind codes is a CONVEX shape (its run resolves every pair by shapes/convex.py)."""
    return any(shape_of(k).path == CONVEX for k in set(int(k) for k in kinds))


def mass_properties(kind, axes, form, members, density):
    """Mass (n,) kg, principal inertia (n,3) kg m^2, bounding radius about the centre of mass (n,) m, shape
    offset (n,3) m and shape rotation (n,4) of bodies of kinds (n,), semi-axes (n,6) m, form exponents (n,2)
    and members (n,) (clumps) at a uniform density (kg/m^3): each shape's own, row by row."""
    kind = np.asarray(kind)
    n = kind.shape[0]
    out = (np.zeros(n), np.zeros((n, 3)), np.zeros(n), np.zeros((n, 3)), np.tile([1.0, 0.0, 0.0, 0.0], (n, 1)))
    for code in np.unique(kind):
        rows = np.nonzero(kind == code)[0]
        for whole, part in zip(out, shape_of(code).mass_properties(axes[rows], form[rows], members[rows], density)):
            whole[rows] = part
    return out


def _none(kind, ax6, form, inv, vx, vy, vz):
    return (np.nan, np.nan, np.nan, np.nan, np.nan, np.nan, np.nan, np.nan, np.nan, np.nan)


def _link(code, fn, rest):
    """One link of the support dispatch: kind `code` to `fn`, any other to `rest` (numba freezes both)."""
    def dispatch(kind, ax6, form, inv, vx, vy, vz):
        if kind == code:
            return fn(ax6, form, inv, vx, vy, vz)
        return rest(kind, ax6, form, inv, vx, vy, vz)
    return njit(cache=True, inline="always")(dispatch)


def _support_dispatch():
    chain = njit(cache=True, inline="always")(_none)
    for s in reversed(SHAPES):
        if s.support is not None:
            chain = _link(s.code, s.support, chain)
    return chain


def _forget_stale_kernels():
    """numba caches a kernel keyed on its own file only; support_of inlines every shape's support map, and
    shapes/convex.py inlines support_of. When a shape module or this file changes (a shape added, a support
    map edited), those two files' cached kernels are deleted, once, so that they compile afresh."""
    import hashlib
    import os
    from pathlib import Path

    here = Path(__file__).resolve().parent
    sources = [Path(__file__).resolve()] + [Path(m.__file__).resolve() for m in MODULES]
    digest = hashlib.sha256(b"".join(p.read_bytes() for p in sources)).hexdigest()
    roots = [here / "__pycache__"] + ([Path(os.environ["NUMBA_CACHE_DIR"])] if os.environ.get("NUMBA_CACHE_DIR") else [])
    stamp = here / "__pycache__" / "registry.sha256"
    try:
        if stamp.read_text() == digest:
            return
    except OSError:
        pass
    for root in roots:
        for stem in ("registry", "convex"):
            for f in root.rglob(f"{stem}.*.nb[ic]"):
                f.unlink(missing_ok=True)
    try:
        stamp.parent.mkdir(exist_ok=True)
        stamp.write_text(digest)
    except OSError:                      # a read-only install: its caches are what it was installed with
        pass


_forget_stale_kernels()
support_of = _support_dispatch()
