"""Poly-ellipsoid bodies: mass, centre of mass, inertia tensor and principal frame, against Monte Carlo."""
import numpy as np
import pytest

from dembench.particles import ELLIPSOID, POLY_ELLIPSOID
from dembench.shapes.polyellipsoid import octant_axes, poly_moments
from dembench.shapes.registry import mass_properties as _mass_properties


def mass_properties(kind, axes, density):
    n = len(kind)
    return _mass_properties(kind, axes, np.full((n, 2), 2.0), np.zeros(n, dtype=np.int64), density)
from dembench.quaternion import matrices

BODIES = [
    (1.0, 0.6, 0.8, 0.5, 0.7, 0.4),      # research/contact.md section 2 example
    (1.2, 0.5, 0.7, 0.9, 0.3, 0.6),
    (0.8, 1.0, 0.4, 0.4, 0.9, 0.2),
]


def _monte_carlo(axes6, samples=10_000_000, seed=7):
    """Volume, centroid and second moments of the poly-ellipsoid by uniform samples in its bounding box."""
    rng = np.random.default_rng(seed)
    lo = -np.array([axes6[1], axes6[3], axes6[5]])
    hi = np.array([axes6[0], axes6[2], axes6[4]])
    box = np.prod(hi - lo)
    count, S, M = 0, np.zeros(3), np.zeros((3, 3))
    for _ in range(samples // 1_000_000):
        x = rng.uniform(lo, hi, (1_000_000, 3))
        ax = np.where(x >= 0, hi, -lo)
        inside = ((x / ax) ** 2).sum(axis=1) <= 1.0
        xi = x[inside]
        count += len(xi)
        S += xi.sum(axis=0)
        M += xi.T @ xi
    scale = box / samples
    return count * scale, S * scale / (count * scale), M * scale


@pytest.mark.slow
@pytest.mark.parametrize("axes6", BODIES)
def test_mass_properties_match_monte_carlo(axes6):
    ax = np.array(axes6)
    V, d, M = poly_moments(ax)
    Vm, dm, Mm = _monte_carlo(ax)
    assert V == pytest.approx(Vm, rel=1e-3)
    assert np.linalg.norm(d - dm) <= 1e-3 * ax.max()
    assert np.linalg.norm(M - Mm) <= 1e-3 * np.linalg.norm(M)
    rho = 2650.0
    mass, inertia, r_bound, offset, shape_q = mass_properties(np.array([POLY_ELLIPSOID]), ax[None, :], rho)
    Icm_mc = rho * (np.trace(Mm) * np.eye(3) - Mm) - rho * Vm * (dm @ dm * np.eye(3) - np.outer(dm, dm))
    # the body frame is principal: P^T I_cm P is diagonal with the reported moments
    P = matrices(shape_q)[0].T                     # shape_q rotates octant -> body, so P = its transpose
    body = P.T @ Icm_mc @ P
    assert np.linalg.norm(body - np.diag(inertia[0])) <= 1e-3 * np.linalg.norm(Icm_mc)
    assert mass[0] == pytest.approx(rho * Vm, rel=1e-3)
    assert np.allclose(offset[0], -P.T @ d, atol=1e-12)


def test_the_paper_examples_reference_values():
    V, d, M = poly_moments(np.array(BODIES[0]))
    assert V == pytest.approx(1.197994, abs=1e-6)
    assert np.allclose(d, [0.15, 0.1125, 0.1125], atol=1e-12)
    I_cm = np.trace(M) * np.eye(3) - M - V * (d @ d * np.eye(3) - np.outer(d, d))
    assert np.allclose(np.diag(I_cm), [0.175731, 0.228630, 0.257382], atol=1e-6)
    assert np.allclose([I_cm[0, 1], I_cm[0, 2], I_cm[1, 2]], [0.001912, 0.001912, 0.001434], atol=1e-6)


def test_symmetric_poly_ellipsoid_is_the_ellipsoid():
    e = np.array([[1.0, 1.0, 0.8, 0.8, 0.6, 0.6]]) * 1e-3
    pm, pi, pr, po, pq = mass_properties(np.array([POLY_ELLIPSOID]), e, 2650.0)
    em, ei, er, eo, eq = mass_properties(np.array([ELLIPSOID]), e, 2650.0)
    assert pm[0] == pytest.approx(em[0], rel=1e-12)
    assert np.allclose(pi, ei, rtol=1e-12, atol=0)
    assert np.allclose(po, 0.0, atol=1e-18)
    assert np.allclose(np.abs(matrices(pq)[0]), np.eye(3), atol=1e-12)
    assert pr[0] == pytest.approx(er[0], rel=2e-3)


@pytest.mark.parametrize("axes6", BODIES)
def test_bounding_radius_contains_the_body(axes6):
    ax = np.array(axes6)
    _, d, _ = poly_moments(ax)
    _, _, r_bound, _, _ = mass_properties(np.array([POLY_ELLIPSOID]), ax[None, :], 1.0)
    rng = np.random.default_rng(3)
    u = rng.normal(size=(200_000, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    surf = u * np.where(u >= 0, [ax[0], ax[2], ax[4]], [ax[1], ax[3], ax[5]])
    far = np.sqrt(((surf - d) ** 2).sum(axis=1)).max()
    assert far <= r_bound[0] <= far * 1.003
    assert octant_axes(ax, (-1, 1, -1)) == (ax[1], ax[2], ax[5])
