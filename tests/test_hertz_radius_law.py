"""The Hertz radius over a contact's life (scene key hertz_radius, physics/forces.py): the tracked law keeps a
contact's elastic energy when R* changes, follows the curvature under a rolling contact, and is the
first-touch law wherever R* cannot change; the local law (the paper code's) is the one that does not keep
energy."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dembench.config import HERTZ_RADIUS, SceneError, scene_from_dict
from dembench.physics.forces import HERTZ_RADIUS_LAWS, elastic_offset
from dembench.quaternion import multiply
from dembench.shapes import wall_contact
from dembench.simulation import Simulation

MATERIAL = {"density": 2650.0, "youngs_modulus": 4.5e10, "poisson_ratio": 0.25}
AXES = [1.2e-3, 0.96e-3, 0.72e-3]


def _body_on_floor(law, spin, gravity, friction, restitution):
    """One ellipsoid resting on its c pole on a floor, spun about its long axis (world x), at 0.2 of the
    critical step."""
    scene = {"dt": 1.0, "gravity": [0.0, 0.0, -gravity], "resolver": "support", "hertz_radius": law,
             "material": dict(MATERIAL, friction=friction, restitution=restitution), "allow_unstable": True,
             "box": {"lo": [-0.05, -0.05, 0.0], "hi": [0.05, 0.05, 0.05], "walls": ["z-"]},
             "particle": [{"axes": AXES, "position": [0.0, 0.0, AXES[2] - 1e-8],
                           "angular_velocity": [spin, 0.0, 0.0]}]}
    scene["dt"] = 0.2 * Simulation.from_dict(scene).critical.dt
    scene["allow_unstable"] = False
    return Simulation.from_dict(scene)


def test_the_laws_are_the_scene_keys_and_a_wrong_one_is_refused_in_one_line():
    assert set(HERTZ_RADIUS) == set(HERTZ_RADIUS_LAWS)
    base = {"dt": 1e-7, "particle": [{"axes": [1e-3], "position": [0, 0, 0]}]}
    assert scene_from_dict(base).hertz_radius == "tracked"
    with pytest.raises(SceneError, match=r"^hertz_radius = 'held': allowed: tracked, first-touch, local$"):
        scene_from_dict(dict(base, hertz_radius="held"))


def test_the_local_law_on_non_spheres_gets_a_notice():
    from dembench.notices import run_notices

    def notices(law, axes):
        return [n for n in run_notices(Simulation.from_dict({
            "dt": 1e-7, "hertz_radius": law, "particle": [{"axes": axes, "position": [0, 0, 0]}]}))
            if "hertz_radius" in n]
    assert len(notices("local", AXES)) == 1 and "make or lose energy" in notices("local", AXES)[0]
    assert notices("tracked", AXES) == [] and notices("local", [1e-3]) == []


@settings(max_examples=200, deadline=None)
@given(depth=st.floats(1e-12, 1e-6), offset=st.floats(-5e-7, 5e-7), held=st.floats(1e-5, 1e-2),
       local=st.floats(1e-5, 1e-2))
def test_a_new_radius_keeps_the_elastic_energy(depth, offset, held, local):
    new = elastic_offset(depth, offset, held, local)
    before, after = depth + offset, depth + new
    if before <= 0.0:                                     # nothing stored: nothing to keep
        assert new == offset
        return
    # U = 8/15 E* sqrt(R*) d_e^2.5
    assert math.sqrt(local) * after ** 2.5 == pytest.approx(math.sqrt(held) * before ** 2.5, rel=1e-12)
    assert elastic_offset(depth, offset, held, held) == offset


@pytest.mark.parametrize("law", ["tracked", "local"])
def test_spheres_run_bit_identical_under_every_law(law):
    """A sphere's R* never changes, so every law is the first-touch one, to the bit."""
    def run(hertz_radius):
        sim = Simulation.from_dict({
            "dt": 1e-7, "steps": 3000, "seed": 2, "hertz_radius": hertz_radius,
            "box": {"lo": [0, 0, 0], "hi": [0.01, 0.01, 0.01]},
            "generate": {"shape": "sphere", "count": 60, "axes": [5e-4], "size_spread": 0.2, "speed": 2.0,
                         "spacing": 1.05}})
        sim.run()
        assert sim.counters["contacts"] > 100
        return sim.particles
    a, b = run("first-touch"), run(law)
    assert np.array_equal(a.x, b.x) and np.array_equal(a.w, b.w)


@pytest.mark.slow
def test_only_the_local_law_makes_or_loses_energy_as_the_radius_changes():
    """An elastic frictionless ellipsoid spun at 1500 rad/s on a floor under 200 g rocks far enough to hop,
    its floor contact's R* running over a third of its range: the first-touch and tracked laws keep the total
    energy to 2e-7 of the kinetic, the local one changes it 250 times more (measured: 1.9e-7, 1.9e-7,
    5.0e-5 over 10,000 steps)."""
    change = {}
    for law in HERTZ_RADIUS:
        sim = _body_on_floor(law, 1500.0, 2000.0, friction=0.0, restitution=1.0)
        sim.run(1)
        e0 = sim.energy()
        radii, worst = [], 0.0
        for _ in range(100):
            sim.run(100)
            worst = max(worst, abs(sim.energy()["total"] - e0["total"]) / e0["kinetic"])
            if sim.wall_contacts.count:
                radii.append(sim.wall_contacts.radius[0])
        assert max(radii) / min(radii) > 1.3
        change[law] = worst
    assert change["first-touch"] < 1e-6 and change["tracked"] < 1e-6, change
    assert change["local"] > 1e-5, change


@pytest.mark.slow
def test_a_rolling_contact_is_as_stiff_as_the_curvature_under_it():
    """An ellipsoid rolling on its floor contact (friction 0.5) through ~60 degrees: the tracked law's R* is
    the one under the contact, so its stiffness at the load is Hertz's there; the first-touch law's is the
    first touch's, 11% too stiff. Neither has Hertz's approach at that load: first-touch's is off by the R*,
    tracked's by the offset that kept the energy (measured: 7.2% and 9.0% of the depth at rest; the local
    law has both right and keeps no energy, the test above)."""
    worst = {}
    for law in ("first-touch", "tracked"):
        sim = _body_on_floor(law, 300.0, 9.81, friction=0.5, restitution=0.5)
        errors, approach, rest = [], [], None
        for _ in range(400):
            sim.run(50)
            con = sim.wall_contacts
            if not con.count:
                continue
            p = sim.particles
            here = wall_contact(int(p.kind[0]), p.axes[0], multiply(p.q, p.shape_q)[0], p.x[0], [0, 0, 1], 0.0)
            used, offset = sim.history.wall_radius[0, con.j[0]], sim.history.wall_offset[0, con.j[0]]
            depth = con.depth[0]
            if rest is None:                 # Hertz's depth under the body's weight at the first touch
                rest = (3.0 * sim.particles.mass[0] * 9.81 / (4.0 * sim.law.e_star * math.sqrt(here.radius))) ** (2 / 3)
            errors.append((used / here.radius) ** (1 / 3) - 1.0)                # stiffness at the load
            approach.append(depth - (depth + offset) * (used / here.radius) ** (1 / 3))     # m, from Hertz's
        assert len(errors) > 300
        worst[law] = (max(np.abs(errors)), max(np.abs(approach)) / rest)
    assert worst["tracked"][0] < 1e-9, worst
    assert worst["first-touch"][0] > 0.05 and worst["first-touch"][1] > 0.05, worst
    assert worst["tracked"][1] < 0.2, worst
