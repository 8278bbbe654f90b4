"""Ellipsoid contact resolvers against independent 50-digit references (dembench/bench/reference_contact.py).

Poses are built touching by construction (support points meeting along a chosen normal), then moved
together by a chosen fraction of the smallest semi-axis, or apart by 1e-8 of it."""
import math

import numpy as np
import pytest

from dembench.shapes import contact, sphere_pair

from dembench.bench.reference_contact import support_reference, touching_pose, yan_reference

SHAPES = {
    "sphere": (1e-3, 1e-3, 1e-3),
    "1:0.8:0.6": (1e-3, 0.8e-3, 0.6e-3),
    "disk 1:1:0.1": (1e-3, 1e-3, 0.1e-3),
    "needle 1:0.1:0.1": (1e-3, 0.1e-3, 0.1e-3),
}
PAIRS = [("sphere", "1:0.8:0.6"), ("1:0.8:0.6", "1:0.8:0.6"), ("disk 1:1:0.1", "disk 1:1:0.1"),
         ("needle 1:0.1:0.1", "needle 1:0.1:0.1"), ("needle 1:0.1:0.1", "disk 1:1:0.1")]
OVERLAPS = (1e-2, 1e-4, 1e-6, 1e-8)     # of the smallest semi-axis of the pair
WORST = {}


def _unit(q):
    q = np.asarray(q, float)
    return q / np.linalg.norm(q)


@pytest.mark.slow
@pytest.mark.parametrize("pair", PAIRS, ids=[f"{a}|{b}" for a, b in PAIRS])
@pytest.mark.parametrize("seed", [11, 12])
def test_resolvers_match_high_precision_reference(pair, seed):
    ax1, ax2 = SHAPES[pair[0]], SHAPES[pair[1]]
    smallest = min(min(ax1), min(ax2))
    q1, q2, w, t0, u0 = touching_pose(seed, ax1, ax2)
    for rel in OVERLAPS:
        x2 = (t0 - rel * smallest / float(np.dot(u0, w))) * w
        refs = {"support": support_reference(ax1, q1, [0, 0, 0], ax2, q2, x2, hint=u0),
                "yan2010": yan_reference(ax1, q1, [0, 0, 0], ax2, q2, x2)}
        for method, ref in refs.items():
            got = contact(1, ax1, q1, [0, 0, 0], 1, ax2, q2, x2, method=method)
            assert ref is not None and ref[0] > 0, f"{method}: reference says apart at overlap {rel}"
            assert got is not None, f"{method} missed a contact: {pair} seed {seed} overlap {rel}"
            err = abs(got.depth - float(ref[0])) / float(ref[0])
            ang = math.acos(min(1.0, float(np.dot(got.normal, ref[1]))))
            perr = float(np.linalg.norm(got.point - ref[2])) / smallest
            key = (method, rel)
            WORST[key] = max(WORST.get(key, 0.0), err)
            assert err <= 1e-6, f"{method} {pair} seed {seed} overlap {rel}: depth error {err:.2e}"
            assert ang <= 1e-6, f"{method} {pair} seed {seed} overlap {rel}: normal off by {ang:.2e} rad"
            assert perr <= 1e-9, f"{method} {pair} seed {seed} overlap {rel}: point off by {perr:.2e} sizes"
    x2 = (t0 + 1e-8 * smallest / float(np.dot(u0, w))) * w           # apart by 1e-8 of size
    for method in ("support", "yan2010"):
        assert contact(1, ax1, q1, [0, 0, 0], 1, ax2, q2, x2, method=method) is None, \
            f"{method}: spurious contact 1e-8 apart, {pair} seed {seed}"
    print("worst relative depth errors so far:", {f"{m} {r:g}": f"{e:.1e}" for (m, r), e in sorted(WORST.items())})


@pytest.mark.parametrize("method", ["yan2010", "support"])
def test_three_equal_axes_match_the_sphere_kernel(method):
    # overlaps 1e-3..1e-2 of the size: at smaller ones a normal from two surface points (yan2010) carries
    # ~1e-16 / (overlap / size) of rounding, above 1e-12
    rng = np.random.default_rng(5)
    for _ in range(20):
        r1, r2 = rng.uniform(0.5e-3, 1.5e-3, 2)
        x1 = rng.uniform(-1, 1, 3)
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        x2 = x1 + n * (r1 + r2) * (1 - 10 ** rng.uniform(-3, -2))
        got = contact(1, [r1] * 3, _unit(rng.normal(size=4)), x1, 1, [r2] * 3, _unit(rng.normal(size=4)), x2,
                      method=method)
        depth, nx, ny, nz, rs = sphere_pair(x1, r1, x2, r2)
        assert abs(got.depth - depth) <= 1e-12 * max(r1, r2), (got.depth, depth)
        assert np.allclose(got.normal, [nx, ny, nz], atol=1e-12, rtol=0)
        assert got.radius == pytest.approx(rs, rel=1e-9)


def test_unknown_method_and_kind_are_refused():
    with pytest.raises(ValueError, match="method = 'newton': allowed: analytic, yan2010, support"):
        contact(1, [1, 1, 1], [1, 0, 0, 0], [0, 0, 0], 1, [1, 1, 1], [1, 0, 0, 0], [1, 0, 0], method="newton")
    with pytest.raises(ValueError, match="kind = ellipsoid: resolver 'analytic' handles sphere"):
        contact(1, [1, 0.5, 0.5], [1, 0, 0, 0], [0, 0, 0], 0, [1], [1, 0, 0, 0], [1, 0, 0], method="analytic")


def test_paper_thresholds_quantise_and_drop_tiny_overlaps():
    ax = (1e-3, 0.8e-3, 0.6e-3)
    q = [1, 0, 0, 0]
    for gap, expect in [(3.3e-8, 3e-8), (2.6e-8, 3e-8), (1e-9, None)]:   # 1e-9 m is below min relative 1e-6
        x2 = [2e-3 - gap, 0, 0]
        plain = contact(1, ax, q, [0, 0, 0], 1, ax, q, x2, method="yan2010")
        paper = contact(1, ax, q, [0, 0, 0], 1, ax, q, x2, method="yan2010", paper_thresholds=True)
        assert plain.depth == pytest.approx(gap, rel=1e-6)
        if expect is None:
            assert paper is None
        else:
            assert paper.depth == pytest.approx(expect, rel=1e-9), "overlap not quantised to 1e-8 m"


def test_the_low_precision_root_finder_fails_at_small_overlaps_where_the_robust_one_does_not():
    """The paper's warning (its section 2.3): a conventional low-precision polynomial solver cannot resolve
    the overlaps of sand grains. yan2010-f32 (the sextic rounded to float32, no polish) on disk pairs
    1e-8 of the thickness into contact misses or misjudges them; yan2010 and support stay within 1e-6."""
    ax = SHAPES["disk 1:1:0.1"]
    smallest = min(ax)
    weak_failures = 0
    for seed in range(100, 104):
        q1, q2, w, t0, u0 = touching_pose(seed, ax, ax)
        x2 = (t0 - 1e-8 * smallest / float(np.dot(u0, w))) * w
        refs = {"yan2010": yan_reference(ax, q1, [0, 0, 0], ax, q2, x2),
                "support": support_reference(ax, q1, [0, 0, 0], ax, q2, x2, hint=u0)}
        for method, ref in refs.items():
            got = contact(1, ax, q1, [0, 0, 0], 1, ax, q2, x2, method=method)
            assert got is not None and abs(got.depth / float(ref[0]) - 1) <= 1e-6, method
        weak = contact(1, ax, q1, [0, 0, 0], 1, ax, q2, x2, method="yan2010-f32")
        weak_failures += weak is None or abs(weak.depth / float(refs["yan2010"][0]) - 1) > 0.5
    assert weak_failures >= 3, f"yan2010-f32 failed on only {weak_failures} of 4 disk pairs"


@pytest.mark.parametrize("method", ["yan2010-f32", "yan2010-f32-world", "support-cold", "support-few", "support-plain"])
def test_weaker_variants_resolve_a_plain_contact_and_run_in_a_scene(method):
    from dembench.simulation import Simulation

    ax = SHAPES["1:0.8:0.6"]
    q1, q2, w, t0, u0 = touching_pose(7, ax, ax)
    x2 = (t0 - 1e-3 * min(ax) / float(np.dot(u0, w))) * w
    ref = yan_reference(ax, q1, [0, 0, 0], ax, q2, x2) if method.startswith("yan") else \
        support_reference(ax, q1, [0, 0, 0], ax, q2, x2, hint=u0)      # each against its own definition
    got = contact(1, ax, q1, [0, 0, 0], 1, ax, q2, x2, method=method)
    assert got is not None and got.depth > 0
    if method != "support-few":                     # 3 Newton steps from a cold start: not near it
        limit = 1e-3 if method.startswith("yan2010-f32") else 1e-6
        assert abs(got.depth / float(ref[0]) - 1) < limit, (method, got.depth, float(ref[0]))
    sim = Simulation.from_dict({"dt": 1e-7, "steps": 20, "resolver": method, "seed": 1,
                                "box": {"lo": [0, 0, 0], "hi": [0.01, 0.01, 0.01]},
                                "generate": {"shape": "ellipsoid", "count": 30, "axes": list(ax), "speed": 0.5}})
    sim.run()
    assert sim.counters["steps"] == 20
