"""Ellipsoids in the engine: torque-free rotation, resting on a wall, energy in an elastic gas, mixed scenes."""
import math

import numpy as np
import pytest

from dembench.config import Material
from dembench.physics.material import ContactLaw
from dembench.quaternion import matrices
from dembench.simulation import Simulation

from .reference import hertz_elliptic_overlap

QUARTZ = {"density": 2650.0, "youngs_modulus": 4.5e10, "poisson_ratio": 0.25}
AXES = (1e-3, 0.8e-3, 0.6e-3)


def _body_state(sim):
    p = sim.particles
    R = matrices(p.q)[0]
    wb = R.T @ p.w[0]
    return R @ (p.inertia[0] * wb), 0.5 * float(np.dot(p.inertia[0], wb ** 2)), wb


@pytest.mark.slow
def test_torque_free_rotation_conserves_and_flips():
    w0 = np.array([150.0, 3000.0, 150.0])      # near the intermediate (b) axis: unstable
    sim = Simulation.from_dict({"dt": 1e-7, "gravity": [0, 0, 0],
                                "particle": [{"axes": list(AXES), "position": [0, 0, 0],
                                              "angular_velocity": w0.tolist()}]})
    L0, E0, _ = _body_state(sim)
    wb_y = []
    for _ in range(100):
        sim.run(1000)
        L, E, wb = _body_state(sim)
        wb_y.append(wb[1])
    assert np.linalg.norm(L - L0) / np.linalg.norm(L0) < 1e-6
    assert abs(E - E0) / E0 < 1e-6
    assert min(wb_y) < -0.5 * w0[1], "no tennis-racket flip in 1e5 steps"


@pytest.mark.parametrize("axis", ["a", "b", "c"])
def test_ellipsoid_resting_on_wall_has_elliptic_hertz_overlap(axis):
    a, b, c = AXES
    mat = dict(QUARTZ, restitution=0.3, friction=0.5)
    law = ContactLaw.from_material(Material(**mat))
    m = QUARTZ["density"] * 4 / 3 * math.pi * a * b * c
    s = math.sqrt(0.5)
    q, h, r1, r2 = {"c": ([1, 0, 0, 0], c, a * a / c, b * b / c), "b": ([s, s, 0, 0], b, a * a / b, c * c / b),
                    "a": ([s, 0, s, 0], a, b * b / a, c * c / a)}[axis]
    ref = hertz_elliptic_overlap(m * 9.81, r1, r2, law.e_star)     # a wall of the particles' material
    sim = Simulation.from_dict({"dt": 1e-7, "gravity": [0, 0, -9.81], "material": mat,
                                "box": {"lo": [-0.01, -0.01, 0.0], "hi": [0.01, 0.01, 0.02], "walls": ["z-"]},
                                "particle": [{"axes": list(AXES), "position": [0, 0, h - ref], "orientation": q}]})
    sim.run(20000)
    wc = sim.wall_contacts
    assert wc.count == 1
    assert wc.depth[0] == pytest.approx(ref, rel=0.01), f"overlap {wc.depth[0]} vs elliptic Hertz {ref}"
    assert wc.fn[0] == pytest.approx(m * 9.81, rel=1e-3)


@pytest.mark.slow
def test_elastic_frictionless_ellipsoid_gas_conserves_energy():
    sim = Simulation.from_dict({
        "dt": 1e-7, "steps": 20000, "gravity": [0, 0, 0], "seed": 3, "resolver": "support",
        "material": dict(QUARTZ, restitution=1.0, friction=0.0),
        "box": {"lo": [0, 0, 0], "hi": [0.016, 0.016, 0.016]},
        "generate": {"shape": "ellipsoid", "count": 200, "axes": list(AXES), "size_spread": 0.1, "speed": 1.0,
                     "spacing": 1.2}})
    sim.run(0)
    e0 = sim.energy()["total"]
    sim.run()
    assert sim.counters["contacts"] > 3000 and sim.counters["wall_contacts"] > 3000
    drift = (sim.energy()["total"] - e0) / e0
    assert abs(drift) < 1e-4, f"relative energy drift {drift:.2e}"


@pytest.mark.parametrize("resolver", ["support", "yan2010"])
def test_sphere_against_ellipsoid_in_a_scene(resolver):
    a, b, c = AXES
    r = 0.5e-3
    gap = 2e-6
    sim = Simulation.from_dict({"dt": 5e-8, "gravity": [0, 0, 0], "material": dict(QUARTZ, friction=0.0),
                                "resolver": resolver,
                                "particle": [{"axes": list(AXES), "position": [0, 0, 0]},
                                             {"axes": [r], "position": [a + r - gap, 0, 0]}]})
    sim.run(0)                      # contacts at the initial state
    con = sim.contacts
    assert con.count == 1
    assert con.depth[0] == pytest.approx(gap, rel=1e-9)
    assert np.allclose(con.normal[0], [1, 0, 0], atol=1e-9)
    # Hertz radius: ellipsoid tip radii b^2/a, c^2/a against the sphere's r
    k1, k2 = a / b ** 2 + 1 / r, a / c ** 2 + 1 / r
    assert con.radius[0] == pytest.approx(1 / math.sqrt(k1 * k2), rel=0.02)


def test_generated_ellipsoids_have_random_orientations_and_ratio_form():
    sim = Simulation.from_dict({"dt": 1e-7, "box": {"lo": [0, 0, 0], "hi": [0.02, 0.02, 0.02]},
                                "generate": {"shape": "ellipsoid", "count": 50, "axes": [1e-3],
                                             "ratios": [0.8, 0.6], "size_spread": 0.1}})
    p = sim.particles
    assert np.all(p.kind == 1)
    assert np.allclose(p.axes[:, 2] / p.axes[:, 0], 0.8) and np.allclose(p.axes[:, 4] / p.axes[:, 0], 0.6)
    assert np.allclose(np.linalg.norm(p.q, axis=1), 1) and np.std(p.q[:, 1]) > 0.2
    assert np.allclose(p.inertia[:, 0], p.mass / 5 * (p.axes[:, 2] ** 2 + p.axes[:, 4] ** 2))
