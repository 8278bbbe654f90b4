"""The peer scenes of experiments/peers/liggghts (n^3 spheres or ellipsoids, LIGGGHTS' parameters) as dembench scenes.

Reads the identical initial state written by that folder's gen_scene.py (scenes/scene_n{n}.txt: x y z vx
vy vz). Restitution: LIGGGHTS' damping for its input e = 0.5 is gamma = 2 sqrt(5/6) beta(0.5); dembench
calibrates gamma to the restitution it is given, so the scene asks for the restitution that gives the same
gamma (0.5503 with a non-attractive normal force), and the two codes damp contacts identically.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from dembench.physics.material import _hertz_restitution

R, RHO, E, NU, MU, EN, DT, SPACING = 1.0e-3, 2500.0, 5.0e7, 0.3, 0.5, 0.5, 1.0e-5, 2.05e-3


def liggghts_equivalent_restitution(en: float = EN) -> float:
    beta = -math.log(en) / math.sqrt(math.log(en) ** 2 + math.pi ** 2)
    return float(_hertz_restitution(2.0 * math.sqrt(5.0 / 6.0) * beta, 1e-4))


ELLIPSOID_AXES = [1.0e-3, 0.8e-3, 0.6e-3]


def peer_orientations(n: int, count: int) -> np.ndarray:
    """The ellipsoid peer scene's orientations (ellipsoid/gen_sq_include.py): normalised Gaussian
    4-vectors from default_rng(777 + n), w >= 0, in particle order. (count, 4)."""
    rng = np.random.default_rng(777 + n)
    q = rng.normal(size=(count, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    q[q[:, 0] < 0] *= -1.0
    return q


def peer_scene(txt: Path, n: int, search: str = "cells", shape: str = "sphere", dt: float = DT,
               resolver: str | None = None, blockiness: float = 2.0, axes=None) -> dict:
    """The peer scene of n^3 bodies: spheres of radius 1 mm, or ellipsoids 1.0/0.8/0.6 mm with the
    peer's orientations (shape "superquadric": those grains with `blockiness` n1 = n2, the peer's
    `blockiness N N`, semi-axes `axes` if given); same lattice, velocities, material, walls and gravity."""
    data = np.loadtxt(txt)
    L = n * SPACING
    if shape == "sphere":
        bodies = [{"axes": [R], "position": row[:3].tolist(), "velocity": row[3:6].tolist()} for row in data]
    else:
        q = peer_orientations(n, len(data))
        bodies = [{"axes": list(axes or ELLIPSOID_AXES), "position": row[:3].tolist(), "velocity": row[3:6].tolist(),
                   "orientation": qq.tolist()} for row, qq in zip(data, q)]
        if shape == "superquadric":
            for b in bodies:
                b.update(shape="superquadric", blockiness=[blockiness, blockiness])
    scene = {"dt": dt, "steps": 1000, "gravity": [0.0, 0.0, -9.81], "search": search, "seed": 12345 + n,
             "material": {"density": RHO, "youngs_modulus": E, "poisson_ratio": NU, "friction": MU,
                          "restitution": liggghts_equivalent_restitution()},
             "box": {"lo": [0.0, 0.0, 0.0], "hi": [L, L, L]}, "particle": bodies}
    if resolver:
        scene["resolver"] = resolver
    return scene
