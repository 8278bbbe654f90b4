"""Every entry of the shape registry and of the resolver table, tested by the same tests (issue 34, item 5): a
new shape or resolver is held to these without a line added here. Each resolver is held to the tolerance
its table entry states (`Resolver.tolerance`; None: a study variant, inexact by design, only run)."""
import math

import numpy as np
import pytest

from dembench.config import scene_from_dict
from dembench.particles import Particles
from dembench.shapes import body_frames, contact, shape_frames
from dembench.shapes.registry import SHAPES, shape_named, support_of
from dembench.shapes.resolvers import RESOLVERS
from dembench.shapes.shape import MEMBERS

CONVEX = [s for s in SHAPES if s.support is not None]
AXES = {1: (1e-3,), 3: (1e-3, 0.8e-3, 0.6e-3), 6: (1e-3, 0.7e-3, 0.9e-3, 0.6e-3, 0.8e-3, 0.5e-3)}


def _form(shape):
    """The form exponents of the shape's study beds (a superquadric's blockiness 4 4, not the ellipsoid limit)."""
    return np.array(shape.form_of(dict(shape.bed_keys)))


def _body(shape, q=(1.0, 0.0, 0.0, 0.0), x=(0.0, 0.0, 0.0)):
    ax = np.asarray(AXES[shape.axes[0]])
    ax6 = np.repeat(ax, 6 // len(ax)) if len(ax) < 6 else ax
    return Particles.build([0], [ax6], [list(x)], 2650.0, q=[list(q)], kind=[shape.code], form=[_form(shape)])


@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: s.name)
def test_every_shape_declares_the_contract(shape):
    assert shape is shape_named(shape.name) and shape.axes and shape.resolvers and shape.about
    assert all(r in RESOLVERS for r in shape.resolvers), "a resolver the table lacks"
    assert set(shape.fields) <= {"axes", "form", "members"}
    p = _body(shape) if shape.path != MEMBERS else Particles.build(
        [0], [np.repeat(AXES[3], 2)], [[0.0, 0.0, 0.0]], 2650.0, members=[4])
    assert p.mass[0] > 0 and np.all(p.inertia[0] > 0) and p.r_bound[0] > 0
    # the drawn surface lies within the bounding sphere and reaches it
    from dembench.report.render import unit_mesh

    R = body_frames(p.q, p.axes)[0]
    M, o = shape_frames(p.x, R, p.shape_q, p.shape_offset)
    pts, owner = shape.surface(p, np.array([0]), unit_mesh(48, 24), M, o)
    dist = np.linalg.norm(pts.reshape(-1, 3) - p.x[0], axis=1)
    assert dist.max() <= p.r_bound[0] * (1 + 1e-9) and dist.max() >= 0.97 * p.r_bound[0]


@pytest.mark.parametrize("shape", CONVEX, ids=lambda s: s.name)
def test_every_support_map_is_a_support_map(shape):
    """h(v) = v . s (1-homogeneous), the Hessian symmetric with Hess h v = 0, s the derivative of h."""
    rng = np.random.default_rng(1)
    p = _body(shape)
    ax6, form = p.axes[0] * 1e3, p.form[0]
    for _ in range(50):
        v = rng.normal(size=3)
        v /= np.linalg.norm(v)
        out = support_of(shape.code, ax6, form, 1.0, *v)
        h, s = out[0], np.array(out[1:4])
        H = np.array([[out[4], out[5], out[6]], [out[5], out[7], out[8]], [out[6], out[8], out[9]]])
        assert abs(v @ s - h) < 1e-12 and np.abs(H @ v).max() < 1e-8 * max(1.0, np.abs(H).max())
        eps = 1e-7
        g = [(support_of(shape.code, ax6, form, 1.0, *(v + eps * e))[0]
              - support_of(shape.code, ax6, form, 1.0, *(v - eps * e))[0]) / (2 * eps) for e in np.eye(3)]
        assert np.abs(np.array(g) - s).max() < 1e-6


def _touching(shape, resolver, seed, delta):
    """Two bodies of `shape` touching along a random normal u (their support points in +u and -u meet), then
    pushed together by delta (m) along it: the common-normal depth is delta."""
    rng = np.random.default_rng(seed)
    q1, q2, u = rng.normal(size=4), rng.normal(size=4), rng.normal(size=3)
    q1, q2, u = q1 / np.linalg.norm(q1), q2 / np.linalg.norm(q2), u / np.linalg.norm(u)
    pts = []
    for q, sign in ((q1, 1.0), (q2, -1.0)):
        p = _body(shape, q)
        M, o = shape_frames(p.x, body_frames(p.q, p.axes)[0], p.shape_q, p.shape_offset)
        M, o = M[0], o[0]
        out = support_of(shape.code, p.axes[0], p.form[0], 1.0, *(M.T @ (sign * u)))
        pts.append(o + M @ np.array(out[1:4]))
    return q1, q2, pts[0] - pts[1] - delta * u, u


CASES = [(name, s) for name, r in RESOLVERS.items() for s in SHAPES if s.code in r.kinds and s.path != MEMBERS]


@pytest.mark.parametrize("name,shape", CASES, ids=[f"{n}-{s.name}" for n, s in CASES])
def test_every_resolver_on_every_shape_it_names(name, shape):
    """Each (resolver, shape) of the table on touching pairs pushed together by 1e-6 .. 1e-3 of the size:
    the depth within the resolver's tolerance (yan2010's deepest points and the common normal agree to that
    order), the normal within its square root; a pair pulled apart is no contact."""
    tol = RESOLVERS[name].tolerance
    size = max(AXES[shape.axes[0]])
    for seed in range(4):
        for rel in (1e-6, 1e-3):
            q1, q2, x2, u = _touching(shape, name, seed, rel * size)
            kw = dict(method=name, form_a=_form(shape), form_b=_form(shape))
            got = contact(shape.code, AXES[shape.axes[0]], q1, [0, 0, 0], shape.code, AXES[shape.axes[0]], q2, x2,
                          **kw)
            if tol is None:
                continue
            assert got is not None, f"seed {seed}, overlap {rel}: missed"
            assert abs(got.depth / (rel * size) - 1) <= tol, f"seed {seed}, overlap {rel}: depth {got.depth}"
            assert math.acos(min(1.0, float(got.normal @ u))) <= max(math.sqrt(tol), 1e-6)
        q1, q2, x2, u = _touching(shape, name, seed, -1e-6 * size)
        apart = contact(shape.code, AXES[shape.axes[0]], q1, [0, 0, 0], shape.code, AXES[shape.axes[0]], q2, x2,
                        method=name, form_a=_form(shape), form_b=_form(shape))
        assert tol is None or apart is None


@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: s.name)
def test_every_shape_is_a_scene_shape_with_its_keys(shape):
    gen = {"shape": shape.name, "count": 2, "axes": list(AXES[shape.axes[0]])}
    gen.update({k.name: list(k.default) if k.size > 1 else k.default[0] for k in shape.keys if k.default})
    if any(k.default is None for k in shape.keys):
        gen.update({k.name: int(k.lo) if k.integer else k.lo for k in shape.keys if k.default is None})
    scene = scene_from_dict({"dt": 1e-7, "steps": 1, "box": {"lo": [0, 0, 0], "hi": [0.02] * 3}, "generate": gen})
    assert scene.generate.shape == shape.name
    others = {k.name for s in SHAPES for k in s.keys} - {k.name for k in shape.keys}
    for key in others:
        with pytest.raises(Exception, match=f"generate.{key}: only for shape"):
            scene_from_dict({"dt": 1e-7, "steps": 1, "box": {"lo": [0, 0, 0], "hi": [0.02] * 3},
                             "generate": {**gen, key: 4}})
