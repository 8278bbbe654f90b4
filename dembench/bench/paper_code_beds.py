"""The paper code's own settled ellipsoid beds (ParaEllip3d's `*.particle` and `*.boundary` files), read into
dembench as beds of protocol PAPER_CODE_BEDS (3): like-for-like rows beside the paper code's own step times.

The files (../shared/peers/paraellip3d/README.md): a `.particle` file's line 1 is the count, line 2 the column
names, then one row per body: id, type (0 = ellipsoid), radius_a, radius_b, radius_c (semi-axes, m),
position_x/y/z (m), axle_a_x ... axle_c_z (the angles, rad, between each body axis and the world x, y, z axes:
their cosines are the columns of the rotation body -> world), velocity_x/y/z (m/s), omga_x/y/z (rad/s), then
force and moment. A `.boundary` file's first line is the container (x_lo y_lo z_lo x_hi y_hi z_hi, m); its
five planes are the container's sides and floor (no lid).

The scene is the paper input's (bench/beds.py PAPER_MATERIAL: E = 45 GPa, nu = 0.25, mu = 0.5, specific
gravity 2.65), its contactDamp 0.55 as a restitution (beds.paper_code_restitution), gravity 9.8 m/s^2 (the
files' resume at 1 g) and this engine's time step rule (0.2 of the critical step) rather than the files'
1e-6 s. The container becomes the box; its lid, a bed height above the top body, is never touched.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..particles import Particles
from ..quaternion import from_matrix

FILES = "ell_n{n}_settled"            # the four beds' stem: ell_n150_settled.particle, ... .boundary
SIZES = (150, 500, 2000, 5000)
GRAVITY = 9.8


class PaperCodeBedError(ValueError):
    """A ParaEllip3d bed file that is not what it should be (message: one line, naming the file)."""


def read_particles_file(path) -> dict:
    """{column name: (n,) float64} of a `.particle` file."""
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
        count, names = int(lines[0].split()[0]), lines[1].split()
        data = np.loadtxt(lines[2:2 + count], ndmin=2)
    except (OSError, ValueError, IndexError) as exc:
        raise PaperCodeBedError(f"{path}: not a ParaEllip3d particle file ({exc})") from None
    need = ["id", "type", "radius_a", "radius_b", "radius_c", "position_x", "position_y", "position_z",
            "velocity_x", "velocity_y", "velocity_z", "omga_x", "omga_y", "omga_z"] + [
        f"axle_{a}_{x}" for a in "abc" for x in "xyz"]
    missing = [c for c in need if c not in names]
    if missing or data.shape != (count, len(names)):
        raise PaperCodeBedError(f"{path}: {count} rows of {len(names)} columns expected (missing: "
                                f"{', '.join(missing) or 'none'}; read {data.shape})")
    if np.any(data[:, names.index("type")] != 0):
        raise PaperCodeBedError(f"{path}: type = 0 (ellipsoid) expected on every row")
    return {name: data[:, k] for k, name in enumerate(names)}


def read_container(path) -> tuple[list[float], list[float]]:
    """(lo, hi) of a `.boundary` file's container, m."""
    path = Path(path)
    try:
        v = [float(x) for x in path.read_text().split("\n", 1)[0].split()]
    except (OSError, ValueError) as exc:
        raise PaperCodeBedError(f"{path}: not a ParaEllip3d boundary file ({exc})") from None
    if len(v) != 6 or not all(a < b for a, b in zip(v[:3], v[3:])):
        raise PaperCodeBedError(f"{path}: line 1 must be x_lo y_lo z_lo x_hi y_hi z_hi (got {v})")
    return v[:3], v[3:]


def rotations(cols: dict) -> np.ndarray:
    """(n, 3, 3) rotations body -> world from the axle angles, re-orthonormalised (the files print 7 digits)."""
    R = np.stack([np.stack([np.cos(cols[f"axle_{a}_{x}"]) for x in "xyz"], axis=-1) for a in "abc"], axis=-1)
    u, _, vt = np.linalg.svd(R)
    R = u @ vt                                       # the nearest rotation
    flip = np.linalg.det(R) < 0
    if np.any(flip):
        raise PaperCodeBedError(f"{int(flip.sum())} bodies' axes are left-handed")
    return R


def read_bed(folder, n: int, density: float = 2650.0) -> tuple[dict, Particles]:
    """(box {lo, hi}, Particles) of the paper code's settled bed of n ellipsoids in `folder`."""
    stem = Path(folder) / FILES.format(n=n)
    cols = read_particles_file(stem.with_suffix(".particle"))
    lo, hi = read_container(stem.with_suffix(".boundary"))
    if len(cols["id"]) != n:
        raise PaperCodeBedError(f"{stem}.particle: {len(cols['id'])} bodies, not {n}")
    R = rotations(cols)
    q = np.array([from_matrix(r) for r in R])
    axes = np.repeat(np.stack([cols["radius_a"], cols["radius_b"], cols["radius_c"]], axis=1), 2, axis=1)
    x = np.stack([cols[f"position_{c}"] for c in "xyz"], axis=1)
    v = np.stack([cols[f"velocity_{c}"] for c in "xyz"], axis=1)
    w = np.stack([cols[f"omga_{c}"] for c in "xyz"], axis=1)
    particles = Particles.build(cols["id"].astype(np.int64) - 1, axes, x, density, v=v, w=w, q=q)
    shift = np.asarray(lo)                          # the box from the origin, as every dembench bed
    particles.x -= shift
    return {"lo": [0.0, 0.0, 0.0], "hi": [b - a for a, b in zip(lo, hi)]}, particles


def scene(box: dict, n: int) -> dict:
    """The bed's scene dict (module docstring); dt 0.2 of the critical step, set by the caller."""
    from .bed_physics import DEPOSITION_RESOLVER, PAPER_MATERIAL, paper_code_restitution

    return {"dt": 0.0, "steps": 0, "gravity": [0.0, 0.0, -GRAVITY], "search": "cells", "seed": 1,
            "resolver": DEPOSITION_RESOLVER["ellipsoid"],
            "material": dict(PAPER_MATERIAL, restitution=paper_code_restitution()), "allow_unstable": False,
            "local_damping": 0.0, "hertz_radius": "first-touch", "box": box,
            "generate": {"shape": "ellipsoid", "count": n, "axes": [1.4e-3, 1.12e-3, 0.84e-3]}}
