"""Multi-sphere clumps (issue 10, part 2): the fitted template, its mass properties against closed forms,
and the rigid clump in the engine (impacts, energy, resting, scene errors)."""
import math
from pathlib import Path

import numpy as np
import pytest

from dembench.config import SceneError
from dembench.shapes.clump import clump_template
from dembench.simulation import Simulation

AXES = [1e-3, 0.8e-3, 0.6e-3]


def test_a_one_member_clump_is_the_inscribed_sphere():
    t = clump_template((0.8, 0.6), 1)
    assert t.r[0] == pytest.approx(0.6, abs=2e-9) and np.abs(t.pos).max() < 1e-9    # 1e-9: _surface_distance
    assert t.volume == pytest.approx(4 / 3 * math.pi * 0.6 ** 3, rel=1e-3)
    assert t.inertia / t.volume == pytest.approx(np.full(3, 0.4 * 0.36), rel=2e-3)
    assert t.r_bound == pytest.approx(0.6, abs=2e-9)


def test_two_members_have_the_volume_of_two_overlapping_spheres():
    """Union of two spheres r1, r2 at distance d: V1 + V2 minus their lens (closed form)."""
    t = clump_template((0.8, 0.6), 2)
    (r1, r2), d = t.r, float(np.linalg.norm(t.pos[0] - t.pos[1]))
    lens = math.pi * (r1 + r2 - d) ** 2 * (d * d + 2 * d * (r1 + r2) - 3 * (r1 - r2) ** 2) / (12 * d)
    assert t.volume == pytest.approx(4 / 3 * math.pi * (r1 ** 3 + r2 ** 3) - lens, rel=2e-3)


@pytest.mark.parametrize("ratios", [(0.8, 0.6), (1.0, 0.1), (0.1, 0.1)])
def test_members_lie_inside_their_ellipsoid_and_fill_more_of_it_as_they_grow(ratios):
    ax = np.array([1.0, *ratios])
    u = np.random.default_rng(1).normal(size=(400, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    fills = []
    for k in (1, 2, 4, 8):
        t = clump_template(ratios, k)
        for p, r in zip(t.pos, t.r):
            surface = t.centre + (p + r * u) @ t.rotation.T           # back in the ellipsoid's frame
            assert (((surface / ax) ** 2).sum(axis=1)).max() <= 1 + 1e-6
        fills.append(t.fill)
    assert all(b > a for a, b in zip(fills, fills[1:])), fills


def test_sixteen_members_approach_the_ellipsoid_mass_properties():
    t = clump_template((0.8, 0.6), 16)
    assert t.fill > 0.9
    ellipsoid = np.array([0.8 ** 2 + 0.6 ** 2, 1 + 0.6 ** 2, 1 + 0.8 ** 2]) / 5   # I / V of the ellipsoid
    assert t.inertia / t.volume == pytest.approx(ellipsoid, rel=0.06)


def _pair(kind_axes, members, speed, restitution, friction=0.0, orientation=(1, 0, 0, 0)):
    a = kind_axes
    gap = 2 * (a[2] if members else a[0]) + 1e-5
    spec = {"members": members} if members else {}
    data = {"dt": 1e-9, "gravity": [0, 0, 0], "material": {"restitution": restitution, "friction": friction},
            "particle": [{"axes": a, "position": [0, 0, 0], "velocity": [0, 0, 0.5 * speed], **spec},
                         {"axes": a, "position": [0, 0, gap], "velocity": [0, 0, -0.5 * speed],
                          "orientation": list(orientation), **spec}]}
    data["dt"] = 0.05 * Simulation.from_dict(data).critical.dt
    return Simulation.from_dict(data)


def _impact(sim):
    """(restitution, contact time s) of a head-on impact along z, stepped until the bodies separate."""
    v0 = sim.particles.v[1, 2] - sim.particles.v[0, 2]
    steps, touching, started = 0, 0, False
    while steps < 200000:
        sim.run(1)
        steps += 1
        if sim.contacts.count:
            touching += 1
            started = True
        elif started:
            break
    return (sim.particles.v[1, 2] - sim.particles.v[0, 2]) / -v0, touching * sim.scene.dt


def test_a_one_member_clump_collides_like_the_sphere_it_is():
    """k = 1: the inscribed sphere (radius c); its restitution and Hertz contact time equal a sphere's of
    radius c (the mass differs by the grid's 1e-3 in volume)."""
    c = AXES[2]
    e_clump, t_clump = _impact(_pair(AXES, 1, 1.0, 0.7))
    e_sphere, t_sphere = _impact(_pair([c], 0, 1.0, 0.7))
    assert e_clump == pytest.approx(e_sphere, rel=1e-3) and e_clump == pytest.approx(0.7, rel=2e-3)
    assert t_clump == pytest.approx(t_sphere, rel=5e-3)


@pytest.mark.slow
def test_an_elastic_frictionless_clump_gas_conserves_energy():
    data = {"dt": 1e-9, "gravity": [0, 0, 0], "seed": 2, "material": {"restitution": 1.0, "friction": 0.0},
            "box": {"lo": [0, 0, 0], "hi": [0.012, 0.012, 0.012]},
            "generate": {"shape": "clump", "members": 4, "count": 100, "axes": AXES, "size_spread": 0.1,
                         "speed": 2.0, "spacing": 1.05}}
    data["dt"] = 0.2 * Simulation.from_dict(data).critical.dt
    sim = Simulation.from_dict(data)
    e0 = sim.energy()["total"]
    sim.run(20000)
    assert sim.counters["contacts"] > 2000, "the gas must collide"
    assert abs(sim.energy()["total"] / e0 - 1) < 1e-4


def test_a_clump_lying_on_the_floor_rests_on_two_members_with_their_own_springs():
    """The 2-sphere clump (the inscribed sphere and a smaller one off-centre, its centre of mass between
    them) tilted so both spheres touch the floor: with gravity and friction it stays at rest on both,
    its weight carried by the two member contacts, each with its own wall history slot."""
    from dembench.quaternion import from_matrix

    t = clump_template((0.8, 0.6), 2)
    a = AXES[0]
    d = t.pos[1] - t.pos[0]
    # tilt the line of centres so one plane touches both spheres: sin(tilt) = (r0 - r1) / |d|
    tilt = math.asin((t.r[0] - t.r[1]) / np.linalg.norm(d))
    u = d / np.linalg.norm(d)
    side = np.cross(u, [0.0, 0.0, 1.0]) if abs(u[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    side /= np.linalg.norm(side)
    up = np.cross(u, side)
    level = np.stack([u, side, up])                  # body frame -> a frame with u along x (a rotation)
    c, s_ = math.cos(tilt), math.sin(tilt)
    turn = np.array([[c, 0, s_], [0, 1, 0], [-s_, 0, c]])  # x tipped down by the tilt: sphere 1 lowered
    R = turn @ level
    z = max(float(t.r[m] - (R @ t.pos[m])[2]) for m in range(2)) * a
    data = {"dt": 1e-9, "gravity": [0, 0, -9.81], "material": {"restitution": 0.3, "friction": 0.5},
            "box": {"lo": [-0.004, -0.004, 0], "hi": [0.004, 0.004, 0.004]},
            "particle": [{"axes": AXES, "members": 2, "orientation": list(from_matrix(R)), "position": [0, 0, z]}]}
    data["dt"] = 0.2 * Simulation.from_dict(data).critical.dt
    sim = Simulation.from_dict(data)
    sim.run(20000)
    w = sim.wall_contacts
    floor = [k for k in range(w.count) if sim.walls.names[w.j[k]] == "z-"]
    assert sorted(int(w.sub[k]) for k in floor) == [0, 1]
    assert sum(float(w.fn[k]) for k in floor) == pytest.approx(float(sim.particles.mass[0]) * 9.81, rel=1e-3)
    assert np.linalg.norm(sim.particles.v[0]) < 1e-4
    assert np.count_nonzero(sim.history.wall_step[0] == sim.step_count) == 2      # one slot per member


@pytest.mark.parametrize("particles, message", [
    ([{"axes": AXES, "members": 4, "position": [0, 0, 0]}, {"axes": AXES, "position": [0.01, 0, 0]}],
     r"^clumps: mixed with ellipsoid; allowed: clumps with spheres only$"),
    ([{"axes": AXES, "members": 4, "position": [0, 0, 0]}, {"axes": AXES, "members": 2, "position": [0.01, 0, 0]}],
     r"^clumps: 2 shapes in one scene .*allowed: one"),
    ([{"axes": [1e-3], "members": 4, "position": [0, 0, 0]}],
     r"^particle\[0\]\.members = 4: a clump is fitted in an ellipsoid: give 3 axes \(got 1\)$"),
])
def test_clump_scenes_that_cannot_run_are_refused_in_one_line(particles, message):
    with pytest.raises(SceneError, match=message):
        Simulation.from_dict({"dt": 1e-9, "gravity": [0, 0, 0], "particle": particles})


def test_a_clump_snapshot_renders_its_member_spheres_and_counts_bodies_in_contact(tmp_path):
    from dembench.io.hdf5 import write_particles
    from dembench.report.render import contact_counts, render, surface_quads

    data = {"dt": 1e-9, "gravity": [0, 0, 0],
            "particle": [{"axes": AXES, "members": 4, "position": [0, 0, 0]},
                         {"axes": AXES, "members": 4, "position": [0, 0, 1.19e-3]},       # stacked, touching
                         {"axes": [0.5e-3], "position": [0.01, 0, 0]}]}
    p = Simulation.from_dict(data).particles
    quads, owner = surface_quads(p, 12, 7)
    assert np.bincount(owner).tolist() == [4 * 84, 4 * 84, 84]           # members drawn as spheres
    counts = contact_counts(p)
    assert counts.tolist()[:2] == [1.0, 1.0] and counts[2] == 0.0         # bodies, not member contacts
    path = tmp_path / "clumps.h5"
    write_particles(path, p, {})
    out = render(path, tmp_path / "clumps.png")
    assert Path(out).stat().st_size > 1000
