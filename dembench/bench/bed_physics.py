"""What every bed is made of and described by, shared by the deposition (beds.py), the shipped set
(shipped_beds.py) and the paper code's imported beds (paper_code_beds.py): the paper's material, the
resolver each shape is deposited with, the paper code's damping as a restitution, and a bed's statistics."""
from __future__ import annotations

import numpy as np

from ..search import STRATEGIES
from ..shapes import body_frames, default_resolver, shape_frames
from ..shapes.registry import SHAPES

PAPER_MATERIAL = {"density": 2650.0, "youngs_modulus": 4.5e10, "poisson_ratio": 0.25, "friction": 0.5,
                  "restitution": 0.5}
# every shape is deposited with its default resolver: analytic for spheres, `support` for the others
DEPOSITION_RESOLVER = {s.name: default_resolver([s.code]) for s in SHAPES if s.bed_axes}
# the paper code's contactDamp (times 2 sqrt(m* k_n), k_n the Hertz tangent stiffness)
PAPER_CODE_DAMPING_RATIO = 0.55


def paper_code_restitution(zeta: float = PAPER_CODE_DAMPING_RATIO) -> float:
    """The restitution of the paper code's normal damping, contactDamp zeta times 2 sqrt(m* k_n) on the Hertz
    tangent stiffness k_n (../shared/research/contact.md section 1.3): in this engine's form eta = gamma
    sqrt(m* S_n), gamma = 2 zeta, and the restitution is that of the damped Hertz impact at that gamma."""
    from ..physics.material import _hertz_restitution

    return float(_hertz_restitution(2.0 * zeta, 1e-3))


def bed_statistics(sim) -> dict:
    """Coordination number (particle-particle contacts per particle x 2), candidate pairs per particle, and
    the packing fraction sampled by 20,000 points in the bed below its rough top (two radii under the
    highest surface) and one radius in from the side walls."""
    p = sim.particles
    n = p.n
    con = sim.contacts.count
    pairs = STRATEGIES["cells"]().pairs(p.x, p.r_bound).shape[0]
    d = float(p.r_bound.max())
    lo = np.asarray(sim.scene.box.lo) + np.array([d, d, 0.0])
    hi = np.array([sim.scene.box.hi[0] - d, sim.scene.box.hi[1] - d, float((p.x[:, 2] + p.r_bound).max()) - 2 * d])
    phi = float("nan")
    if np.all(hi > lo):
        rng = np.random.default_rng(0)
        pts = rng.uniform(lo, hi, (20000, 3))
        x = np.vstack([p.x, pts])
        r = np.concatenate([p.r_bound, np.zeros(len(pts))])
        hit = STRATEGIES["cells"]().pairs(x, r)           # point j within the bounding sphere of body i
        hit = hit[hit[:, 1] >= n]
        R, _, _ = body_frames(p.q, p.axes)
        M, o = shape_frames(p.x, R, p.shape_q, p.shape_offset)
        b = hit[:, 0]
        v = np.einsum("kji,kj->ki", M[b], pts[hit[:, 1] - n] - o[b])      # in each body's shape frame
        ax = np.where(v >= 0, p.axes[b][:, 0::2], p.axes[b][:, 1::2])     # the octant's semi-axes
        inside = ((v / ax) ** 2).sum(axis=1) <= 1.0
        phi = len(np.unique(hit[inside, 1])) / len(pts)
    return {"coordination": 2.0 * con / max(n, 1), "pairs_per_particle": pairs / max(n, 1),
            "wall_contacts": int(sim.wall_contacts.count), "packing_fraction": phi}
