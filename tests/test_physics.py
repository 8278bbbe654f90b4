"""Physics validated against analytic references (Hertz, rigid-body rolling) and invariants (energy)."""
import math

import numpy as np
import pytest

from dembench.physics.material import ContactLaw, damping_for_restitution, hertz_contact_time
from dembench.config import Material
from dembench.simulation import Simulation

from .reference import damped_hertz_impact

QUARTZ = {"density": 2650.0, "youngs_modulus": 4.5e10, "poisson_ratio": 0.25}


def _two_spheres(e, v0=0.5, r=1e-3, dt=5e-8):
    return {"dt": dt, "steps": 0, "gravity": [0, 0, 0],
            "material": dict(QUARTZ, restitution=e, friction=0.0),
            "particle": [{"axes": [r], "position": [0, 0, 0], "velocity": [v0, 0, 0]},
                         {"axes": [r], "position": [2 * r + 1e-7, 0, 0], "velocity": [-v0, 0, 0]}]}


@pytest.mark.parametrize("e", [1.0, 0.7, 0.3])
def test_head_on_hertz_impact(e):
    v0, r = 0.5, 1e-3
    sim = Simulation.from_dict(_two_spheres(e, v0, r))
    t_in = t_out = None
    for _ in range(3000):
        sim.run(1)
        touching = sim.contacts.count > 0
        if touching and t_in is None:
            t_in = sim.time - 0.5 * sim.scene.dt
        if t_in is not None and not touching:
            t_out = sim.time - 0.5 * sim.scene.dt
            break
    assert t_out is not None, "the spheres never separated"
    law = ContactLaw.from_material(sim.scene.material)
    m_star, r_star = sim.particles.mass[0] / 2, r / 2
    t_ref, e_ref = damped_hertz_impact(m_star, r_star, law.e_star, law.gamma, 2 * v0)
    restitution = (sim.particles.v[1, 0] - sim.particles.v[0, 0]) / (2 * v0)
    assert restitution == pytest.approx(e, rel=0.02), f"restitution {restitution} for e = {e}"
    assert e_ref == pytest.approx(e, rel=1e-3), "the damping calibration disagrees with the reference ODE"
    assert (t_out - t_in) == pytest.approx(t_ref, rel=0.02), f"contact time {t_out - t_in} vs {t_ref}"
    if e == 1.0:
        t_hertz = hertz_contact_time(m_star, r_star, law.e_star, 2 * v0)
        assert (t_out - t_in) == pytest.approx(t_hertz, rel=0.02)


def test_damping_factor_is_speed_independent_and_monotone():
    gammas = [damping_for_restitution(e) for e in (0.9, 0.7, 0.5, 0.3)]
    assert gammas == sorted(gammas) and gammas[0] > 0
    assert damping_for_restitution(1.0) == 0.0
    law = ContactLaw.from_material(Material(restitution=0.5))
    for v0 in (0.05, 2.0):
        _, e = damped_hertz_impact(1e-5, 5e-4, law.e_star, law.gamma, v0, steps=50_000)
        assert e == pytest.approx(0.5, rel=2e-3)


def test_damped_step_factor_is_the_leapfrog_dashpot_limit():
    """The closed form against the characteristic roots of the damped leapfrog, at the limit and past it."""
    from dembench.physics.material import damped_step_factor

    for gamma in (0.0, 0.22, 2.27, 268.0):
        z, h = 0.5 * gamma, 2.0 * damped_step_factor(gamma)
        for scale, stable in ((0.999, True), (1.001, False)):
            roots = np.roots([1.0, (scale * h) ** 2 + 2 * z * scale * h - 2.0, 1.0 - 2 * z * scale * h])
            assert (np.abs(roots).max() <= 1.0 + 1e-9) == stable, (gamma, scale, roots)


def _head_on_at(fraction, e=1e-6):
    """Kinetic energy after / before of a head-on pair (1 m/s apart) run 40 us at `fraction` of the damped
    Hertz limit, or "stopped" when a guard ends the run."""
    from dembench.simulation import InstabilityError

    data = _two_spheres(e, v0=0.5)
    data["allow_unstable"] = True
    data["dt"] = fraction * Simulation.from_dict(data).critical.hertz
    sim = Simulation.from_dict(data)
    ke0 = sim.energy()["kinetic"]
    try:
        sim.run(int(4e-5 / data["dt"]))
    except InstabilityError:
        return "stopped"
    return sim.energy()["kinetic"] / ke0


def test_a_near_zero_restitution_is_stable_at_its_damped_step_and_not_past_it():
    assert _head_on_at(1.0) <= 1e-6                         # at rest: e^2 = 1e-12 of the energy is left
    assert _head_on_at(1.5) <= 1e-6                         # the limit errs on the safe side (docs/physics.md)
    past = _head_on_at(2.0)
    assert past == "stopped" or past > 1e-2                  # the dashpot keeps or pumps energy in
    assert _head_on_at(3.0) == "stopped"


def test_the_critical_step_counts_the_dashpot():
    soft = Simulation.from_dict(dict(_two_spheres(1e-6), allow_unstable=True)).critical
    stiff = Simulation.from_dict(_two_spheres(1.0)).critical
    assert soft.damping == pytest.approx(0.0037, abs=2e-4) and stiff.damping == 1.0
    assert soft.hertz == pytest.approx(stiff.hertz * soft.damping, rel=1e-12)


def test_sphere_resting_on_wall_has_hertz_static_overlap():
    r = 1e-3
    mat = dict(QUARTZ, restitution=0.3, friction=0.5)
    law = ContactLaw.from_material(Material(**mat))
    m = QUARTZ["density"] * 4 / 3 * math.pi * r ** 3
    g = 9.81
    # wall of the same material: E* = E / (2 (1 - nu^2)), R* = r
    delta = (m * g / (4 / 3 * law.e_star * math.sqrt(r))) ** (2 / 3)
    scene = {"dt": 1e-7, "steps": 0, "gravity": [0, 0, -g], "material": mat,
             "box": {"lo": [-0.01, -0.01, 0.0], "hi": [0.01, 0.01, 0.02], "walls": ["z-"]},
             "particle": [{"axes": [r], "position": [0, 0, r - 0.5 * delta]}]}
    sim = Simulation.from_dict(scene)
    sim.run(40000)
    depth = sim.wall_contacts.depth[: sim.wall_contacts.count]
    assert depth.size == 1
    assert depth[0] == pytest.approx(delta, rel=0.01), f"static overlap {depth[0]} vs Hertz {delta}"
    assert sim.wall_contacts.fn[0] == pytest.approx(m * g, rel=1e-3)


@pytest.mark.slow
def test_elastic_gas_conserves_energy():
    scene = {"dt": 1e-7, "steps": 20000, "gravity": [0, 0, 0], "seed": 3,
             "material": dict(QUARTZ, restitution=1.0, friction=0.0),
             "box": {"lo": [0, 0, 0], "hi": [0.024, 0.024, 0.024]},
             "generate": {"shape": "sphere", "count": 500, "axes": [1e-3], "size_spread": 0.2,
                          "speed": 1.0, "spacing": 1.2}}
    sim = Simulation.from_dict(scene)
    sim.run(0)
    e0 = sim.energy()["total"]
    sim.run()
    e1 = sim.energy()["total"]
    collisions = sim.counters["contacts"] + sim.counters["wall_contacts"]
    # contact-steps: about 70 steps per collision here, so this is several hundred collisions
    assert collisions > 20000, "too few contacts for the test to mean anything"
    assert abs(e1 - e0) / e0 < 1e-4, f"relative drift {(e1 - e0) / e0:.3g}"


def test_sliding_sphere_turns_to_rolling_at_five_sevenths():
    r, v0, g, mu = 1e-3, 0.1, 9.81, 0.3
    mat = dict(QUARTZ, restitution=0.5, friction=mu)
    law = ContactLaw.from_material(Material(**mat))
    m = QUARTZ["density"] * 4 / 3 * math.pi * r ** 3
    delta = (m * g / (4 / 3 * law.e_star * math.sqrt(r))) ** (2 / 3)
    scene = {"dt": 2e-7, "steps": 0, "gravity": [0, 0, -g], "material": mat,
             "box": {"lo": [-1.0, -0.01, 0.0], "hi": [1.0, 0.01, 0.02], "walls": ["z-"]},
             "particle": [{"axes": [r], "position": [0, 0, r - delta], "velocity": [v0, 0, 0]}]}
    sim = Simulation.from_dict(scene)
    t_slip = 2 * v0 / (7 * mu * g)
    sim.run(int(1.5 * t_slip / sim.scene.dt))
    v, w = sim.particles.v[0], sim.particles.w[0]
    assert v[0] == pytest.approx(5 / 7 * v0, rel=0.02)
    assert w[1] * r == pytest.approx(v[0], rel=0.02), "not rolling without slip"


def test_oblique_impact_tangential_force_never_exceeds_coulomb():
    r, mu = 1e-3, 0.4
    scene = {"dt": 5e-8, "steps": 0, "gravity": [0, 0, 0],
             "material": dict(QUARTZ, restitution=0.6, friction=mu),
             "box": {"lo": [-1, -1, 0], "hi": [1, 1, 1], "walls": ["z-"]},
             "particle": [{"axes": [r], "position": [0, 0, r + 1e-7], "velocity": [0.3, 0.1, -0.2],
                           "angular_velocity": [50.0, -20.0, 10.0]}]}
    sim = Simulation.from_dict(scene)
    ratios = []
    for _ in range(600):
        sim.run(1)
        wc = sim.wall_contacts
        if wc.count:
            fn, ft = wc.fn[0], np.linalg.norm(wc.ft[0])
            assert ft <= mu * fn * (1 + 1e-12) + 1e-300, f"|Ft| {ft} > mu Fn {mu * fn}"
            ratios.append(ft / max(fn, 1e-300))
    assert ratios, "the sphere never touched the wall"
    assert max(ratios) == pytest.approx(mu, rel=1e-9), "the impact never reached sliding"
    assert sim.particles.v[0, 2] > 0, "no rebound"
