"""Poly-ellipsoid contact against a 50-digit reference, every octant pair; the ellipsoid limit; resting on
each half-axis against an elastic half-space solution; R* across octant planes; energy."""
import math
from pathlib import Path

import numpy as np
import pytest

from dembench.particles import POLY_ELLIPSOID
from dembench.shapes.polyellipsoid import poly_moments
from dembench.quaternion import matrices
from dembench.shapes import contact
from dembench.simulation import Simulation

from .reference import hertz_elliptic_overlap, quadrant_profile_approach
from dembench.bench.reference_contact import poly_support_reference, poly_touching

POLY = np.array([1.2, 0.7, 0.9, 0.6, 0.8, 0.5]) * 1e-3
OTHER = np.array([1.0, 0.8, 0.7, 0.5, 0.6, 0.45]) * 1e-3
QUARTZ = {"density": 2650.0, "youngs_modulus": 4.5e10, "poisson_ratio": 0.25}
E_STAR = 4.5e10 / (2 * (1 - 0.25 ** 2))       # a body on a wall of its own material
H = math.sqrt(0.5)
# octant-frame orientation putting half-axis (axis k, sign) downwards, onto a z- wall
POLES = {(0, 1): (H, 0, H, 0), (0, -1): (H, 0, -H, 0), (1, 1): (H, -H, 0, 0), (1, -1): (H, H, 0, 0),
         (2, 1): (0, 1, 0, 0), (2, -1): (1, 0, 0, 0)}


def _R(q):
    return matrices(np.asarray(q, float)[None, :] / np.linalg.norm(q))[0]


def _touching(q1, q2, u):
    """Centre of body 2 such that POLY (q1) and OTHER (q2) touch with common normal u."""
    return poly_touching(q1, POLY, q2, OTHER, u)


def _octant(R, u):
    v = R.T @ u
    return int((v[0] < 0) + 2 * (v[1] < 0) + 4 * (v[2] < 0)), float(np.abs(v).min())


def _facing(rng, o1, o2):
    """Random orientations q1, q2 and a unit normal u with body 1 presenting octant o1 along u and body 2
    octant o2 along -u, u at least 0.15 from every octant plane (so small overlaps keep the octants)."""
    while True:
        q1, q2, u = rng.normal(size=4), rng.normal(size=4), rng.normal(size=3)
        u /= np.linalg.norm(u)
        (a, ma), (b, mb) = _octant(_R(q1), u), _octant(_R(q2), -u)
        if (a, b) == (o1, o2) and min(ma, mb) > 0.15:
            return q1, q2, u


REFERENCES = Path(__file__).parent / "data" / "poly_octant_references.npz"
LEVELS = (1e-2, 1e-4, 1e-6, 1e-8)          # overlap / smallest semi-axis, by trial % 4


def _octant_poses():
    """The 64 poses, one per (octant 1, octant 2): (q1, q2, u, x_touch, x2 overlapping by LEVELS)."""
    rng = np.random.default_rng(21)
    out = []
    for trial in range(64):
        q1, q2, u = _facing(rng, *divmod(trial, 8))
        x_touch = _touching(q1, q2, u)
        w = x_touch / np.linalg.norm(x_touch)
        x2 = x_touch - LEVELS[trial % 4] * POLY.min() / float(np.dot(u, w)) * w
        out.append((q1, q2, u, x_touch, x2))
    return out


def _reference(q1, q2, u, x2):
    ref = poly_support_reference(POLY, q1, [0, 0, 0], OTHER, q2, x2, hint=u)
    return float(ref[0]), np.array([float(c) for c in ref[1]]), np.array(ref[3])


def write_references(path=REFERENCES):
    """The 50-digit references of the 64 poses (about 4 minutes): `python -m tests.test_polyellipsoid_contact`."""
    refs = [_reference(q1, q2, u, x2) for q1, q2, u, _, x2 in _octant_poses()]
    path.parent.mkdir(exist_ok=True)
    np.savez(path, depth=np.array([r[0] for r in refs]), normal=np.array([r[1] for r in refs]),
             octants=np.array([r[2] for r in refs]))


def test_poly_support_matches_reference_on_every_octant_pair():
    """Against the stored 50-digit references of every octant pair; one pose per overlap level is
    recomputed from scratch each run, so the stored ones stay tied to the reference code."""
    stored = np.load(REFERENCES)
    seen = set()
    worst = 0.0
    for trial, (q1, q2, u, x_touch, x2) in enumerate(_octant_poses()):
        depth, normal, octants = stored["depth"][trial], stored["normal"][trial], tuple(stored["octants"][trial])
        if trial in (5, 22, 43, 60):
            fresh = _reference(q1, q2, u, x2)
            # the reference lands within ~1e-19 m of itself from run to run (its Newton iterates): a tenth
            # of the 1e-6 of the depth the method is held to, at the smallest overlap
            assert abs(fresh[0] - depth) <= 1e-7 * depth and tuple(fresh[2]) == octants, f"trial {trial}: stale"
        got = contact(POLY_ELLIPSOID, POLY, q1, [0, 0, 0], POLY_ELLIPSOID, OTHER, q2, x2, method="support")
        assert got is not None and depth > 0, f"trial {trial}: contact missed (reference {depth})"
        err = abs(got.depth - depth) / depth
        worst = max(worst, err)
        assert err <= 1e-6, f"trial {trial}, overlap {LEVELS[trial % 4]}: depth error {err:.2e}"
        assert got.octants == octants, f"trial {trial}: octants {got.octants} vs {octants}"
        assert math.acos(min(1.0, float(got.normal @ normal))) <= 1e-6
        seen.add(got.octants)
        w = x_touch / np.linalg.norm(x_touch)
        x_apart = x_touch + 1e-8 * POLY.min() / float(np.dot(u, w)) * w
        assert contact(POLY_ELLIPSOID, POLY, q1, [0, 0, 0], POLY_ELLIPSOID, OTHER, q2, x_apart,
                       method="support") is None, f"trial {trial}: spurious contact 1e-8 apart"
    assert len(seen) == 64, f"only {len(seen)} octant pairs exercised"
    print(f"worst relative depth error {worst:.1e} over {len(seen)} octant pairs")


def test_symmetric_poly_ellipsoid_resolves_like_the_ellipsoid():
    e6 = [1e-3, 1e-3, 0.8e-3, 0.8e-3, 0.6e-3, 0.6e-3]
    e3 = [1e-3, 0.8e-3, 0.6e-3]
    rng = np.random.default_rng(4)
    for _ in range(20):
        q1, q2 = rng.normal(size=4), rng.normal(size=4)
        x2 = rng.normal(size=3)
        x2 *= 1.5e-3 / np.linalg.norm(x2)
        a = contact(POLY_ELLIPSOID, e6, q1, [0, 0, 0], POLY_ELLIPSOID, e6, q2, x2, method="support")
        b = contact(1, e3, q1, [0, 0, 0], 1, e3, q2, x2, method="support")
        assert (a is None) == (b is None)
        if a is not None:
            assert a.depth == pytest.approx(b.depth, rel=1e-12, abs=1e-18)
            assert np.allclose(a.normal, b.normal, atol=1e-12)
            assert a.radius == pytest.approx(b.radius, rel=1e-9)


@pytest.mark.slow
def test_elastic_frictionless_poly_ellipsoid_gas_conserves_energy():
    sim = Simulation.from_dict({
        "dt": 1e-7, "steps": 20000, "gravity": [0, 0, 0], "seed": 5,
        "material": dict(QUARTZ, restitution=1.0, friction=0.0),
        "box": {"lo": [0, 0, 0], "hi": [0.016, 0.016, 0.016]},
        "generate": {"shape": "poly-ellipsoid", "count": 120, "axes": POLY.tolist(), "size_spread": 0.1,
                     "speed": 1.0, "spacing": 1.2}})
    sim.run(0)
    e0 = sim.energy()["total"]
    sim.run()
    drift = (sim.energy()["total"] - e0) / e0
    print(f"poly-ellipsoid gas: drift {drift:.2e}, {sim.counters['contacts']} pair and "
          f"{sim.counters['wall_contacts']} wall contact-steps")
    assert sim.counters["contacts"] > 1000 and sim.counters["wall_contacts"] > 2000
    assert abs(drift) < 1e-4, f"relative energy drift {drift:.2e}"


def test_half_space_reference_reproduces_hertz():
    load = 5e-5
    for kx, ky in ((1000.0, 1000.0), (1000.0, 2500.0)):
        got = quadrant_profile_approach((kx, kx), (ky, ky), load, E_STAR)
        ref = hertz_elliptic_overlap(load, 1 / kx, 1 / ky, E_STAR)
        assert got == pytest.approx(ref, rel=2e-3)


def _pole_curvatures(ax6, k, sign):
    """(k+, k-) along each of the two tangential octant axes at the pole of half-axis (k, sign) (1/m)."""
    s = ax6[2 * k + (0 if sign > 0 else 1)]
    return [(s / ax6[2 * i] ** 2, s / ax6[2 * i + 1] ** 2) for i in range(3) if i != k]


@pytest.mark.slow
@pytest.mark.parametrize("pole", sorted(POLES))
def test_poly_ellipsoid_resting_on_each_half_axis_matches_elastic_half_space(pole):
    """On a pole four octants meet and the curvature differs on either side of it: the static overlap is
    checked against a boundary-element solution of that piecewise profile (not against one octant's Hertz).
    Off the poles the centre of mass is not above the contact, so the orientation is held (rotational
    inertia scaled up): this tests the contact, not the equilibrium."""
    k, sign = pole
    mat = dict(QUARTZ, restitution=0.3, friction=0.5)
    volume, centroid, _ = poly_moments(POLY)
    m = QUARTZ["density"] * volume
    kx, ky = _pole_curvatures(POLY, k, sign)
    ref = quadrant_profile_approach(kx, ky, m * 9.81, E_STAR)
    q = POLES[pole]
    origin = np.array([0.0, 0.0, POLY[2 * k + (0 if sign > 0 else 1)] - ref])
    com = origin + _R(q) @ centroid
    sim = Simulation.from_dict({"dt": 1e-7, "gravity": [0, 0, -9.81], "material": mat,
                                "box": {"lo": [-0.01, -0.01, 0.0], "hi": [0.01, 0.01, 0.02], "walls": ["z-"]},
                                "particle": [{"axes": POLY.tolist(), "position": com.tolist(), "orientation": list(q)}]})
    sim.particles.inertia *= 1e12
    sim.run(20000)
    wc = sim.wall_contacts
    assert wc.count == 1
    assert wc.depth[0] == pytest.approx(ref, rel=0.01), f"overlap {wc.depth[0]} vs half-space {ref}"
    assert wc.fn[0] == pytest.approx(m * 9.81, rel=1e-3)


def test_hertz_radius_is_continuous_across_an_octant_plane():
    """A wall contact rolled across the b+/b- plane: R* moves smoothly from one octant's value to the other's
    (a one-octant rule would jump by the ratio of the two sides' curvatures). The body is turned 0.3 rad
    about y first, so the support point lies well inside a+ rather than on the a+/a- plane, where which
    side it is on is decided by the frames' last bits (and R* by ~4%)."""
    from dembench.quaternion import from_matrix
    from dembench.shapes import wall_contact

    depth = 1e-6
    radii = []
    turn = _R((math.cos(0.15), 0, math.sin(0.15), 0))
    for theta in np.linspace(-2e-2, 2e-2, 201):
        # tilt about x: the support point moves in y
        q = from_matrix(_R((math.cos(0.5 * theta), math.sin(0.5 * theta), 0, 0)) @ turn)
        R = _R(q)
        v = R.T @ np.array([0.0, 0.0, -1.0])
        a = np.where(v >= 0, POLY[0::2], POLY[1::2])
        lowest = (R @ (a ** 2 * v))[2] / np.sqrt(((a * v) ** 2).sum())     # from the octant origin, at 0
        com = R @ poly_moments(POLY)[1]
        got = wall_contact(POLY_ELLIPSOID, POLY, q, com, [0, 0, 1], lowest + depth)
        assert got.depth == pytest.approx(depth, rel=1e-9)
        radii.append(got.radius)
    radii = np.array(radii)
    jumps = np.abs(np.diff(radii)) / radii[:-1]
    assert jumps.max() < 0.01, f"R* jumps by {jumps.max():.3f} between neighbouring tilts"
    assert abs(radii[0] / radii[-1] - 1) > 0.1        # the two sides do differ


def test_the_weaker_support_variants_take_effect_on_poly_ellipsoids():
    """support-few (3 Newton steps) is off somewhere from cold starts; support-plain differs from support
    only below 1e-5 overlap (its compensated recomputation), so matches it at 1e-4."""
    from dembench.bench.reference_contact import poly_touching_pose

    few_off = 0
    for seed in range(100, 104):
        q1, q2, w, t0, u = poly_touching_pose(seed, POLY, OTHER)
        x2 = (t0 - 1e-4 * OTHER.min() / float(np.dot(u, w))) * w
        ref = contact(POLY_ELLIPSOID, POLY, q1, [0, 0, 0], POLY_ELLIPSOID, OTHER, q2, x2, method="support")
        plain = contact(POLY_ELLIPSOID, POLY, q1, [0, 0, 0], POLY_ELLIPSOID, OTHER, q2, x2, method="support-plain")
        few = contact(POLY_ELLIPSOID, POLY, q1, [0, 0, 0], POLY_ELLIPSOID, OTHER, q2, x2, method="support-few")
        assert plain.depth == pytest.approx(ref.depth, rel=1e-6)
        few_off += few is None or abs(few.depth / ref.depth - 1) > 1e-6
    assert few_off >= 1


if __name__ == "__main__":
    write_references()
