"""Superquadrics (shapes/superquadric.py) through the shape registry: support map, mass properties against
Monte Carlo, contact depth, normal and R* against the 50-digit reference (bench/superquadric_reference.py),
walls against a dense surface sampling, the ellipsoid limit against the ellipsoid resolver, and runs."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from dembench.bench.superquadric_reference import touching_pose
from dembench.particles import ELLIPSOID, Particles
from dembench.shapes import contact
from dembench.shapes.driver import ContactModel
from dembench.shapes.contacts import Contacts
from dembench.shapes.resolvers import RESOLVERS
from dembench.shapes.convex import RADIUS_LIMIT
from dembench.shapes.superquadric import CODE, bounding_radius, support, surface, unit_inertia, volume
from dembench.simulation import Simulation

AX = (1e-3, 0.8e-3, 0.6e-3)
QUARTZ = {"density": 2650.0, "youngs_modulus": 4.5e10, "poisson_ratio": 0.25}
FORMS = ((2.0, 2.0), (3.0, 3.0), (4.0, 4.0), (8.0, 2.0), (2.5, 6.0), (8.0, 8.0))


def _F(x, ax, form):
    n1, n2 = form
    return (np.abs(x[..., 0] / ax[0]) ** n2 + np.abs(x[..., 1] / ax[1]) ** n2) ** (n1 / n2) + np.abs(x[..., 2] / ax[2]) ** n1


def _pair_rbound(form1, form2):
    """r1 r2 / (r1 + r2) / 0.5 of the two bodies' bounding radii (so that 0.5 x it is their R* cap scale)."""
    r1, r2 = bounding_radius(*AX, *form1), bounding_radius(*AX, *form2)
    return 2 * r1 * r2 / (r1 + r2)


def _pair(x2, q1, q2, form1, form2, ax1=AX, ax2=AX, resolver="support"):
    p = Particles.build(np.arange(2), np.array([np.repeat(ax1, 2), np.repeat(ax2, 2)]), np.array([np.zeros(3), x2]),
                        1.0, q=np.array([q1, q2]), kind=[CODE, CODE], form=np.array([form1, form2]))
    model = ContactModel([CODE], RESOLVERS[resolver], capacity=1)
    con = model.resolve(p, np.array([[0, 1]]))
    return con, model


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(FORMS), st.lists(st.floats(-1, 1), min_size=3, max_size=3).filter(
    lambda v: np.linalg.norm(v) > 0.1))
def test_the_support_point_is_on_the_surface_and_supports_the_direction(form, v):
    v = np.array(v) / np.linalg.norm(v)
    h, *rest = support(np.repeat(AX, 2), np.array(form), 1.0, *v)
    s = np.array(rest[:3])
    assert abs(_F(s, AX, form) - 1.0) < 1e-12
    assert abs(v @ s - h) < 1e-15
    # no point of a dense sampling of the surface lies further along v than s
    dirs = np.random.default_rng(0).normal(size=(1, 20000, 3))
    p = Particles.build([0], [np.repeat(AX, 2)], [[0.0, 0.0, 0.0]], 1.0, kind=[CODE], form=[form])
    pts = surface(p, [0], dirs, np.eye(3)[None], np.zeros((1, 3)))[0]
    assert (pts.reshape(-1, 3) @ v).max() <= h * (1 + 1e-12)


@pytest.mark.parametrize("form", FORMS)
def test_the_hessian_of_the_support_function_is_its_derivative(form):
    rng = np.random.default_rng(3)
    ax6, f = np.repeat(AX, 2) * 1e3, np.array(form)
    for _ in range(40):
        v = rng.normal(size=3)
        v /= np.linalg.norm(v)
        out = support(ax6, f, 1.0, *v)
        H = np.array([[out[4], out[5], out[6]], [out[5], out[7], out[8]], [out[6], out[8], out[9]]])
        eps = 1e-6
        fd = np.array([(np.array(support(ax6, f, 1.0, *(v + eps * e))[1:4])
                        - np.array(support(ax6, f, 1.0, *(v - eps * e))[1:4])) / (2 * eps) for e in np.eye(3)])
        assert np.abs(fd - H).max() <= 1e-5 * max(1.0, np.abs(H).max())


@pytest.mark.parametrize("form", FORMS)
def test_volume_and_inertia_against_monte_carlo(form):
    rng = np.random.default_rng(11)
    m = 400_000
    x = rng.uniform(-1, 1, (m, 3)) * np.array(AX)
    inside = _F(x, AX, form) <= 1.0
    box = 8 * np.prod(AX)
    V = box * inside.mean()
    se = box * math.sqrt(inside.mean() * (1 - inside.mean()) / m)
    assert abs(volume(*AX, *form) - V) < 4 * se
    x2 = np.where(inside[:, None], x * x, 0.0)
    f = np.stack([x2[:, 1] + x2[:, 2], x2[:, 0] + x2[:, 2], x2[:, 0] + x2[:, 1]], axis=1)   # per sample, I_xx ..
    I_mc, I_se = box * f.mean(axis=0), box * f.std(axis=0) / math.sqrt(m)
    assert np.all(np.abs(unit_inertia(*AX, *form) - I_mc) < 4 * I_se), (unit_inertia(*AX, *form), I_mc, I_se)
    y = x[inside]
    second = box / m * (y[:, :, None] * y[:, None, :]).sum(axis=0)      # integral x_i x_j dV
    assert np.abs(second - np.diag(np.diag(second))).max() < 0.01 * second.max()   # principal axes: the axes


def test_blockiness_two_is_the_ellipsoid():
    assert volume(*AX, 2.0, 2.0) == pytest.approx(4 / 3 * math.pi * np.prod(AX), rel=1e-14)
    a, b, c = AX
    assert unit_inertia(*AX, 2.0, 2.0) == pytest.approx(
        volume(*AX, 2.0, 2.0) / 5 * np.array([b * b + c * c, a * a + c * c, a * a + b * b]), rel=1e-13)


@pytest.mark.parametrize("form1,form2", [((2.0, 2.0), (2.0, 2.0)), ((4.0, 4.0), (4.0, 4.0)), ((3.0, 3.0), (8.0, 2.0)),
                                         ((2.5, 6.0), (4.0, 4.0)), ((8.0, 8.0), (8.0, 8.0))])
@pytest.mark.parametrize("delta", [1e-6, 1e-9, 1e-12])
def test_depth_normal_and_radius_against_the_50_digit_reference(form1, form2, delta):
    """delta in m, bodies of ~1 mm: relative pushes of 1e-3 to 1e-9 of the size."""
    for seed in range(3):
        q1, q2, _, x2, depth, u, point, rstar = touching_pose(seed, AX, form1, AX, form2, delta)
        con, model = _pair(x2, q1, q2, form1, form2)
        assert model.dropped == 0 and con.count == 1, f"seed {seed}: no contact"
        assert abs(con.depth[0] - depth) <= 1e-7 * depth + 1e-17, f"seed {seed}: {con.depth[0]} vs {depth}"
        assert np.abs(con.normal[0] - u).max() < 1e-6
        assert np.abs(con.point[0] - point).max() < 1e-9
        cap = RADIUS_LIMIT * 0.5 * _pair_rbound(form1, form2)
        assert con.radius[0] == pytest.approx(min(rstar, cap), rel=1e-5)


@pytest.mark.parametrize("form", FORMS)
def test_apart_by_a_hair_is_no_contact(form):
    for seed in range(3):
        q1, q2, _, x2, _, u, _, _ = touching_pose(seed, AX, form, AX, form, -1e-9)
        con, model = _pair(x2, q1, q2, form, form)
        assert con.count == 0 and model.dropped == 0


def test_blockiness_two_resolves_as_the_ellipsoid_resolver_does():
    rng = np.random.default_rng(5)
    for trial in range(60):
        qa, qb = (v / np.linalg.norm(v) for v in rng.normal(size=(2, 4)))
        xb = rng.normal(size=3)
        xb *= rng.uniform(1.0e-3, 1.9e-3) / np.linalg.norm(xb)
        ref = contact(ELLIPSOID, AX, qa, [0, 0, 0], ELLIPSOID, AX, qb, xb, method="support")
        con, _ = _pair(xb, qa, qb, (2.0, 2.0), (2.0, 2.0))
        assert con.count == (ref is not None), trial
        if ref is not None:
            assert abs(con.depth[0] - ref.depth) <= 1e-8 * ref.depth + 1e-18
            assert np.abs(con.normal[0] - ref.normal).max() < 1e-7
            assert con.radius[0] == pytest.approx(ref.radius, rel=1e-7)


@pytest.mark.parametrize("form", FORMS)
def test_a_wall_contact_is_the_deepest_surface_point(form):
    rng = np.random.default_rng(2)
    for _ in range(5):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        p = Particles.build([0], [np.repeat(AX, 2)], [[0.0, 0.0, 0.5e-3]], 1.0, q=[q], kind=[CODE], form=[form])
        model = ContactModel([CODE], RESOLVERS["support"], capacity=1)
        model.resolve(p, np.zeros((0, 2), dtype=np.int64))
        out = model.resolve_walls(p, np.array([0]), 1, np.array([[0.0, 0.0, 1.0]]), np.array([0.0]), Contacts(1))
        grid = np.stack(np.meshgrid(*[np.linspace(-1, 1, 201)] * 2, indexing="ij"), -1)
        dirs = np.concatenate([np.concatenate([grid, s * np.ones(grid.shape[:2] + (1,))], -1)[..., [0, 1, 2]][..., perm]
                               for s in (1, -1) for perm in ([0, 1, 2], [2, 0, 1], [1, 2, 0])])
        dirs /= np.linalg.norm(dirs, axis=-1, keepdims=True)
        pts = surface(p, [0], dirs.reshape(1, -1, 3), model.frames.M, model.frames.o)[0]
        lowest = pts[..., 2].min()
        assert out.count == 1
        assert out.depth[0] == pytest.approx(-lowest, rel=1e-3)
        assert out.depth[0] >= -lowest - 1e-12                  # the sampled surface never reaches deeper
        assert np.allclose(out.normal[0], [0, 0, -1])


def _scene(**generate):
    gen = {"shape": "superquadric", "count": 27, "axes": list(AX), "blockiness": [4.0, 4.0], "speed": 1.0,
           "spacing": 1.1, **generate}
    return {"dt": 1e-7, "box": {"lo": [0, 0, 0], "hi": [0.008] * 3, "walls": True}, "generate": gen,
            "gravity": [0, 0, 0], "material": QUARTZ}


def test_an_elastic_frictionless_superquadric_gas_conserves_energy():
    sim = Simulation.from_dict({**_scene(), "steps": 20000, "material": dict(QUARTZ, restitution=1.0, friction=0.0)})
    sim.run(0)
    e0 = sim.energy()["total"]
    sim.run()
    assert sim.particles.kind.tolist() == [CODE] * 27
    assert sim.counters["contacts"] > 100 and sim.counters["wall_contacts"] > 100
    drift = (sim.energy()["total"] - e0) / e0
    assert abs(drift) < 1e-4, f"relative energy drift {drift:.2e}"


def test_the_scene_keys_are_the_shapes():
    from dembench.config import SceneError, scene_from_dict

    with pytest.raises(SceneError, match=r"^generate.blockiness = \[1.5, 4.0\]: every value must be in \[2.0, 10.0\]$"):
        scene_from_dict({**_scene(blockiness=[1.5, 4.0]), "steps": 1})
    with pytest.raises(SceneError, match=r"^generate.blockiness: only for shape superquadric \(this one is 'ellipsoid'\)$"):
        scene_from_dict({**_scene(shape="ellipsoid"), "steps": 1})
    sim = Simulation.from_dict({**_scene(), "steps": 0})
    assert np.all(sim.particles.form == 4.0)


def test_advice_keeps_a_superquadric_and_its_resolver():
    from dembench.advise import choose_representation, choose_resolver, grain, Tolerance

    sim = Simulation.from_dict({**_scene(), "steps": 0})
    g = grain(sim.particles)
    rep = choose_representation(g, {}, Tolerance())
    assert rep.value == "as given" and "superquadric" in rep.why
    assert choose_resolver(rep.value, g, {}, Tolerance(), 1e-3).value == "support"


def test_a_superquadric_bed_is_not_shipped_in_a_format_without_its_form(tmp_path):
    from dembench.bench import shipped_beds

    sim = Simulation.from_dict({**_scene(), "steps": 0})
    with pytest.raises(ValueError, match="semi-axes only: a superquadric bed"):
        shipped_beds.write(tmp_path / "b.h5", {}, sim.particles, {})
