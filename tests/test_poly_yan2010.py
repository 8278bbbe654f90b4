"""The paper's poly-ellipsoid method (`yan2010` on poly-ellipsoids: octant pairs pruned by bounding boxes,
shapes/octant_pairs.py) against the 50-digit reference of its own definition on poses across the octant
pairs and overlaps 1e-2 ... 1e-8; its ellipsoid limit; and a settled bed run with it."""
import math
from pathlib import Path

import numpy as np
import pytest

from dembench.bench import beds
from dembench.config import scene_from_dict
from dembench.bench.reference_contact import poly_yan_reference
from dembench.particles import ELLIPSOID, POLY_ELLIPSOID
from dembench.shapes import contact
from dembench.simulation import Simulation

from .test_polyellipsoid_contact import LEVELS, OTHER, POLY, _octant_poses

REFERENCES = Path(__file__).parent / "data" / "poly_yan2010_references.npz"
TRIALS = tuple(range(0, 64, 5))          # 13 poses: octant pairs from (0, 0) to (7, 4), the 4 overlap levels


def _reference(q1, q2, x2):
    ref = poly_yan_reference(POLY, q1, [0, 0, 0], OTHER, q2, x2)
    return float(ref[0]), np.asarray(ref[1]), np.array(ref[3])


def write_references(path=REFERENCES):
    """The 50-digit references of TRIALS (about 30 s): `python -m tests.test_poly_yan2010`."""
    poses = _octant_poses()
    refs = [_reference(poses[t][0], poses[t][1], poses[t][4]) for t in TRIALS]
    np.savez(path, depth=np.array([r[0] for r in refs]), normal=np.array([r[1] for r in refs]),
             octants=np.array([r[2] for r in refs]))


def test_poly_yan2010_matches_the_reference_of_its_definition():
    """Stored references of TRIALS; two of them recomputed each run, so they stay tied to the reference."""
    stored, poses = np.load(REFERENCES), _octant_poses()
    worst = 0.0
    for k, trial in enumerate(TRIALS):
        q1, q2, u, x_touch, x2 = poses[trial]
        depth, normal, octants = stored["depth"][k], stored["normal"][k], tuple(stored["octants"][k])
        if trial in (5, 35):
            fresh = _reference(q1, q2, x2)
            assert abs(fresh[0] - depth) <= 1e-7 * depth and tuple(fresh[2]) == octants, f"trial {trial}: stale"
        got = contact(POLY_ELLIPSOID, POLY, q1, [0, 0, 0], POLY_ELLIPSOID, OTHER, q2, x2, method="yan2010")
        assert got is not None, f"trial {trial}: contact missed (reference {depth})"
        err = abs(got.depth - depth) / depth
        worst = max(worst, err)
        assert err <= 1e-6, f"trial {trial}, overlap {LEVELS[trial % 4]}: depth error {err:.2e}"
        assert got.octants == octants, f"trial {trial}: octants {got.octants} vs {octants}"
        assert math.acos(min(1.0, float(got.normal @ normal))) <= 1e-6
        w = x_touch / np.linalg.norm(x_touch)
        x_apart = x_touch + 1e-8 * POLY.min() / float(np.dot(u, w)) * w
        assert contact(POLY_ELLIPSOID, POLY, q1, [0, 0, 0], POLY_ELLIPSOID, OTHER, q2, x_apart,
                       method="yan2010") is None, f"trial {trial}: spurious contact 1e-8 apart"
    print(f"worst relative depth error {worst:.1e} over {len(TRIALS)} poses")


def test_a_poly_ellipsoid_with_equal_pairs_resolves_like_the_ellipsoid():
    """Semi-axis pairs equal to 1e-12: every octant's full ellipsoid is (to 1e-12) the body, so the first
    accepted octant pair gives yan2010's ellipsoid answer."""
    e3 = np.array([1e-3, 0.8e-3, 0.6e-3])
    e6 = np.repeat(e3, 2) * np.array([1 + 1e-12, 1, 1, 1, 1, 1])
    rng = np.random.default_rng(8)
    found = 0
    for _ in range(16):
        q1, q2, x2 = rng.normal(size=4), rng.normal(size=4), rng.normal(size=3)
        x2 *= 1.3e-3 / np.linalg.norm(x2)
        a = contact(POLY_ELLIPSOID, e6, q1, [0, 0, 0], POLY_ELLIPSOID, e6, q2, x2, method="yan2010")
        b = contact(ELLIPSOID, e3, q1, [0, 0, 0], ELLIPSOID, e3, q2, x2, method="yan2010")
        assert (a is None) == (b is None)
        if a is not None:
            found += 1
            assert a.octants is not None
            assert a.depth == pytest.approx(b.depth, rel=1e-8)
            assert np.allclose(a.normal, b.normal, atol=1e-8)
            assert a.radius == pytest.approx(b.radius, rel=1e-8)
    assert found >= 8


def test_a_settled_poly_bed_runs_with_the_papers_method():
    """The shipped 150-poly-ellipsoid bed under yan2010: its contacts are those support finds, to within a
    few (the two define depth differently: deepest algebraic points against the common normal), every
    one tagged with its octants, none dropped."""
    scene, particles, _ = beds.settled_bed("poly-ellipsoid", 150)
    counts = {}
    for resolver in ("support", "yan2010"):
        sim = Simulation(scene_from_dict(dict(scene, resolver=resolver)), particles.copy())
        sim.run(20)
        con = sim.contacts
        counts[resolver] = con.count
        assert sim.counters["dropped"] == 0
        if resolver == "yan2010":
            assert np.all((con.octant[: con.count] >= 0) & (con.octant[: con.count] < 64))
    assert counts["yan2010"] > 0
    print(f"contacts after 20 steps: {counts}")
    assert abs(counts["yan2010"] - counts["support"]) <= 0.05 * counts["support"], counts


if __name__ == "__main__":
    write_references()
