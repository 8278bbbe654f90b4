"""The Simulation contract of DESIGN.md, the examples, and instability detection."""
import re
from importlib import resources

import numpy as np
import pytest

from dembench.particles import Particles
from dembench.search import STRATEGIES
from dembench.simulation import PHASES, InstabilityError, Simulation

SCENE = {"dt": 1e-7, "steps": 50, "seed": 2,
         "material": {"restitution": 0.5, "friction": 0.5},
         "box": {"lo": [0, 0, 0], "hi": [0.01, 0.01, 0.01]},
         "generate": {"shape": "sphere", "count": 60, "axes": [1e-3], "size_spread": 0.1, "speed": 0.5}}


def test_contract_fields_and_methods():
    sim = Simulation.from_dict(SCENE, comm=None)
    p = sim.particles
    for name, shape, dtype in [("id", (60,), np.int64), ("kind", (60,), np.int64), ("axes", (60, 6), np.float64),
                               ("x", (60, 3), np.float64), ("v", (60, 3), np.float64), ("w", (60, 3), np.float64),
                               ("q", (60, 4), np.float64), ("mass", (60,), np.float64),
                               ("inertia", (60, 3), np.float64), ("r_bound", (60,), np.float64)]:
        arr = getattr(p, name)
        assert arr.shape == shape and arr.dtype == dtype, name
    assert np.all(p.kind == 0) and np.allclose(p.axes, p.axes[:, :1])
    sim.run()
    assert sim.step_count == 50 and sim.time == pytest.approx(50 * 1e-7)
    assert set(sim.timers) == set(PHASES) and all(v > 0 for v in sim.timers.values())
    e = sim.energy()
    assert {"kinetic", "elastic"} <= set(e) and e["kinetic"] > 0
    g = sim.gather()
    assert isinstance(g, Particles) and np.array_equal(g.id, np.sort(p.id))


def test_from_toml_runs_the_shipped_examples():
    for name in ("two_spheres.toml", "drop.toml", "ellipsoids.toml"):
        path = resources.files("dembench") / "examples" / name
        sim = Simulation.from_toml(path)
        sim.run(200)
        assert np.all(np.isfinite(sim.particles.x))


def test_every_search_gives_the_same_trajectory():
    runs = {}
    for name in STRATEGIES:
        sim = Simulation.from_dict({**SCENE, "search": name})
        sim.run(300)
        runs[name] = sim.gather()
        builds = sim.counters["search_builds"]
        if name == "verlet":
            assert builds < 30, f"verlet rebuilt {builds} times in 300 steps"     # moves ~0.1 skin
        else:
            assert builds == 300
    ref = runs.pop("brute")
    for name, p in runs.items():
        assert np.array_equal(p.x, ref.x), f"{name} trajectory differs from brute"


def test_nan_stops_with_step_particle_and_reason():
    sim = Simulation.from_dict(SCENE)
    sim.run(5)
    sim.particles.v[7, 1] = np.nan
    with pytest.raises(InstabilityError, match=r"unstable at step 6, particle 7: position or orientation is not finite") as info:
        sim.run(5)
    assert info.value.step == 6 and info.value.particle == 7


def test_huge_overlap_stops_the_run():
    scene = {"dt": 1e-7, "gravity": [0, 0, 0], "material": {"friction": 0.0},
             "particle": [{"axes": [1e-3], "position": [0, 0, 0], "velocity": [20.0, 0, 0]},
                          {"axes": [1e-3], "position": [2.001e-3, 0, 0], "velocity": [-20.0, 0, 0]}],
             "max_overlap": 0.02}   # this impact peaks at 0.041 of the radius
    sim = Simulation.from_dict(scene)
    with pytest.raises(InstabilityError, match=r"overlap 0.0[2-4]\d* of the smaller radius in pair \(0, 1\) exceeds max_overlap = 0.02"):
        sim.run(2000)


def test_bodies_that_would_cross_in_one_step_stop_the_run_naming_the_faster():
    """Two spheres 3 mm apart, one at 3 km/s with dt = 1 us: it would jump through the other unseen."""
    scene = {"dt": 1e-6, "gravity": [0, 0, 0], "allow_unstable": True,
             "particle": [{"axes": [1e-3], "position": [0.003, 0, 0]},
                          {"axes": [1e-3], "position": [0, 0, 0], "velocity": [3000.0, 0, 0]}]}
    with pytest.raises(InstabilityError, match=r"unstable at step 1, particle 1: moved 3 of its smallest radius in "
                                               r"one step \(max_travel = 0.1\)"):
        Simulation.from_dict(scene).run(5)
    slow = {**scene, "particle": [scene["particle"][0], {**scene["particle"][1], "velocity": [90.0, 0, 0]}]}
    Simulation.from_dict(slow).run(5)      # 0.09 of its radius per step: allowed
    spin = {**scene, "particle": [scene["particle"][0], {"axes": [1e-3, 1e-4, 1e-4], "position": [0, 0, 0],
                                                           "angular_velocity": [0.0, 0.0, 2e4]}]}
    with pytest.raises(InstabilityError, match=r"particle 1: moved 0.2 of its smallest radius"):   # a needle's tip
        Simulation.from_dict(spin).run(5)


def test_bodies_placed_overlapping_are_told_so_not_a_time_step():
    scene = {"dt": 1e-7, "gravity": [0, 0, 0],
             "particle": [{"axes": [1e-3], "position": [0, 0, 0]}, {"axes": [1e-3], "position": [1e-3, 0, 0]}]}
    with pytest.raises(InstabilityError, match=r"step 0, .*placed overlapping at the start"):
        Simulation.from_dict(scene).run(1)


def test_too_large_time_step_blows_up_and_is_caught():
    scene = {**SCENE, "dt": 2e-5, "allow_unstable": True, "max_overlap": 1.0}
    sim = Simulation.from_dict(scene)
    with pytest.raises(InstabilityError, match=r"unstable at step \d+, particle \d+: "):
        sim.run(5000)


@pytest.mark.slow
def test_an_energy_gain_below_a_blow_up_is_caught_by_the_energy_guard():
    """Found by experiments/timestep_study.py: an elastic disk gas at 4 dt_crit gains 3.7x its energy
    without any overlap past max_overlap; the energy guard (a gain of 1% of the run's energy scale)
    stops it, naming the reason."""
    crit_scene = {"dt": 1e-9, "gravity": [0, 0, 0], "seed": 3,
                  "material": {"restitution": 1.0, "friction": 0.0}, "max_overlap": 0.2,
                  "box": {"lo": [0, 0, 0], "hi": [0.016, 0.016, 0.016]},
                  "generate": {"shape": "ellipsoid", "count": 200, "axes": [1e-3, 1e-3, 0.2e-3],
                               "size_spread": 0.1, "speed": 1.0, "spacing": 1.2}}
    crit = Simulation.from_dict(crit_scene).critical.dt
    sim = Simulation.from_dict({**crit_scene, "dt": 4 * crit, "allow_unstable": True})
    steps = int(2e-3 / (4 * crit))
    with pytest.raises(InstabilityError, match=r"energy grew by .* J, .* of the run's energy scale .* J, with no "
                                               r"energy source"):
        sim.run(steps)


def test_a_many_rank_communicator_given_to_the_serial_class_is_refused_clearly():
    from dembench.config import scene_from_dict
    from dembench.scene import build_particles

    class TwoRanks:
        def Get_size(self):
            return 2
    scene = scene_from_dict(SCENE)
    with pytest.raises(ValueError, match="2 ranks given to Simulation; build a parallel run with"):
        Simulation(scene, build_particles(scene), comm=TwoRanks())


def test_wall_list_gives_the_same_trajectory_as_testing_every_row():
    """A fast gas in a walled box: the wall list (rebuilt as rows move) finds every wall contact that
    testing every row against every wall finds, step by step (bit-identical trajectories)."""
    from dembench.shapes import WallList

    scene = {**SCENE, "generate": {**SCENE["generate"], "speed": 5.0}}
    runs = []
    for skin in (None, 1.0):          # default skin; a skin wider than the box lists every row
        sim = Simulation.from_dict(scene)
        sim.wall_list = WallList(sim.walls, skin)
        sim.run(2000)
        runs.append((sim.gather(), sim.wall_list.builds, sim.counters["wall_contacts"]))
    (a, builds, contacts), (b, _, contacts_all) = runs
    assert contacts == contacts_all > 100
    assert builds > 3, f"wall list built {builds} times: the test does not exercise rebuilds"
    assert np.array_equal(a.x, b.x)
    follow = Simulation.from_dict({**scene, "search": "verlet"})     # the wall list rebuilt with the verlet list
    follow.run(2000)
    assert follow._walls_follow_search and follow.counters["wall_contacts"] == contacts
    assert follow.wall_list.builds == follow.search.builds
    assert np.array_equal(follow.gather().x, a.x)


def test_near_spherical_ellipsoids_are_told_so_and_others_are_not(tmp_path):
    from click.testing import CliRunner

    from dembench.cli import main
    from dembench.config import scene_from_dict
    from dembench.scene import build_particles
    from dembench.notices import near_sphere_notice

    def particles(axes):
        return build_particles(scene_from_dict({"dt": 1e-7, "box": {"lo": [0, 0, 0], "hi": [0.01] * 3},
                                                "generate": {"shape": "ellipsoid", "count": 8, "axes": axes}}))
    notice = near_sphere_notice(particles([1e-3, 0.997e-3, 0.995e-3]))
    assert notice is not None and "within 0.5% of spherical" in notice and re.search(r"~\d+x cheaper", notice)
    assert near_sphere_notice(particles([1e-3, 0.8e-3, 0.6e-3])) is None
    scene = tmp_path / "round.toml"
    scene.write_text('dt = 1e-7\nsteps = 2\n[box]\nlo = [0.0, 0.0, 0.0]\nhi = [0.01, 0.01, 0.01]\n'
                     '[generate]\nshape = "ellipsoid"\ncount = 8\naxes = [1e-3, 0.997e-3, 0.995e-3]\n')
    res = CliRunner().invoke(main, ["run", str(scene)])
    assert res.exit_code == 0 and "notice: all 8 ellipsoids are within 0.5% of spherical" in res.output
