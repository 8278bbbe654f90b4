"""Stability where methods fail (issue 10, part 3): the failures found by the studies in experiments/,
each reproduced with the weak method and shown absent with the robust one."""
import math

import numpy as np
import pytest

from dembench.simulation import Simulation

AXES = [1e-3, 0.8e-3, 0.6e-3]


def resting_pair(resolver: str, offset: float, paper: bool = False) -> Simulation:
    """A 1 x 0.8 x 0.6 mm ellipsoid lying flat on another on the floor, released touching, the scene
    `offset` m from the world origin along x and y; dt = 0.2 dt_crit; paper: the paper code's thresholds."""
    c, o = AXES[2], offset
    data = {"dt": 1e-12, "gravity": [0, 0, -9.81], "resolver": resolver, "paper_thresholds": paper,
            "material": {"restitution": 0.5, "friction": 0.5},
            "box": {"lo": [o, o, 0], "hi": [o + 6e-3, o + 6e-3, 6e-3]},
            "particle": [{"axes": AXES, "position": [o + 3e-3, o + 3e-3, c]},
                         {"axes": AXES, "position": [o + 3e-3, o + 3e-3, 3 * c]}]}
    data["dt"] = 0.2 * Simulation.from_dict(data).critical.dt
    return Simulation.from_dict(data)


def highest_rise(sim: Simulation, steps: int, chunks: int = 20) -> float:
    """The top body's largest rise above its start over `steps` steps, relative to its thickness c."""
    z0, rise = float(sim.particles.x[1, 2]), 0.0
    for _ in range(chunks):
        sim.run(steps // chunks)
        rise = max(rise, float(sim.particles.x[1, 2]) - z0)
    return rise / AXES[2]


def test_a_low_precision_solver_in_world_coordinates_makes_resting_grains_explode():
    """The paper's section 2.3: "a low-precision solver can lead to numerical instability or spurious
    explosion of particles". Reproduced: yan2010-f32-world (float32 quadrics in world coordinates, as a
    float32 build of the paper's code would see the bodies) throws a resting 1 mm grain 10 cm from the
    origin off its neighbour (its surface misplaced by ~eps32 (|x|/a)^2 a, ~10x the 1.6e-9 m resting
    overlap). Absent with yan2010 and support there, and with float32 in a frame centred on the pair."""
    steps = 3000
    assert highest_rise(resting_pair("yan2010-f32-world", 0.1), steps) > 1e-2
    for resolver in ("yan2010", "support", "yan2010-f32"):
        sim = resting_pair(resolver, 0.1)
        assert highest_rise(sim, steps) < 1e-4, resolver
        assert np.linalg.norm(sim.particles.v[1]) < 1e-3 * math.sqrt(9.81 * AXES[2]), resolver
        assert sim.contacts.count == 1, resolver


def test_the_same_resting_pair_near_the_origin_does_not_explode_with_world_float32():
    """The failure is the frame's: with the scene at the origin (|x|/a ~ 5) the same solver holds the
    grain (overlap within 20% of yan2010's)."""
    weak, exact = resting_pair("yan2010-f32-world", 0.0), resting_pair("yan2010", 0.0)
    assert highest_rise(weak, 3000) < 1e-4
    exact.run(3000)
    assert weak.contacts.depth[0] == pytest.approx(exact.contacts.depth[0], rel=0.2)


def test_run_time_notices_name_the_measured_limits_of_the_chosen_resolver():
    """yan2010 on non-spherical ellipsoids, the float32 study variants and the paper's thresholds on
    grains whose self-weight overlap is below its 1e-8 m quantum each get a one-line notice; support on
    the same scene gets none."""
    from dembench.notices import run_notices

    def notices(resolver, paper=False):
        return run_notices(resting_pair(resolver, 0.1, paper))

    assert notices("support") == []
    (yan,) = notices("yan2010")
    assert "not the common normal" in yan and "'support' conserves energy" in yan
    world = notices("yan2010-f32-world")
    assert any("misplaces surfaces by ~" in n and "0.103 m from the origin" in n for n in world)
    assert any("below ~1e-7" in n for n in notices("yan2010-f32"))
    assert any("rounds overlaps to 1e-08 m, above the self-weight overlap" in n for n in notices("yan2010", paper=True))

