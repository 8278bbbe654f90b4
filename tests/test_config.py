"""Bad scenes stop with one line naming the field, the value and what is allowed."""
import pytest

from dembench.config import SceneError, scene_from_dict, scene_from_toml
from dembench.simulation import Simulation

GOOD = {"dt": 1e-7, "steps": 10,
        "box": {"lo": [0, 0, 0], "hi": [0.01, 0.01, 0.01]},
        "generate": {"shape": "sphere", "count": 8, "axes": [1e-3]}}


def _with(path, value):
    import copy
    d = copy.deepcopy(GOOD)
    *head, last = path.split(".")
    t = d
    for k in head:
        t = t.setdefault(k, {})
    t[last] = value
    return d


@pytest.mark.parametrize("path, value, pattern", [
    ("dt", -1.0, r"^dt = -1.0: must be in \[1e-15, 1.0\] \(s\)$"),
    ("dt", float("nan"), r"^dt = nan: must be finite$"),
    ("dt", 5e-324, r"^dt = 5e-324: must be in \[1e-15, 1.0\] \(s\)$"),
    ("material.youngs_modulus", 5e-324, r"^material.youngs_modulus = 5e-324: must be in \[1000.0, 1e\+13\] \(Pa\)$"),
    ("material.density", 1e308, r"^material.density = 1e\+308: must be in \[1.0, 100000.0\] \(kg/m\^3\)$"),
    ("gravity", [0, 0, 1e308], r"^gravity = \[0.0, 0.0, 1e\+308\]: every value must be in \[-10000.0, 10000.0\] \(m/s\^2\)$"),
    ("steps", 2 ** 63 - 1, r"^steps = 9223372036854775807: must be in \[0, 1000000000000\]$"),
    ("dt", "fast", r"^dt = 'fast': must be a number$"),
    ("steps", 1.5, r"^steps = 1.5: must be an integer$"),
    ("search", "octree", r"^search = 'octree': allowed: brute, cells, tree, verlet, auto$"),
    ("skin", 0.0, r"^skin = 0.0: must be in \[1e-09, 1000.0\] \(m\)$"),
    ("material.poisson_ratio", 0.7, r"^material.poisson_ratio = 0.7: must be in \[0.0, 0.5\)$"),
    ("material.restitution", 0.0, r"^material.restitution = 0.0: must be in \(0.0, 1.0\]$"),
    ("material.density", 0, r"^material.density = 0: must be in \[1.0, 100000.0\] \(kg/m\^3\)$"),
    ("material.colour", "red", r"^material.colour: unknown key \(allowed: .*density.*\)$"),
    ("box.walls", ["x-", "w+"], r"^box.walls = \['x-', 'w\+'\]: allowed: true, false or a list"),
    ("box.hi", [0.01, -1, 0.01], r"^box.hi = \[0.01, -1.0, 0.01\]: must exceed box.lo"),
    ("box.lo", [0, 0], r"^box.lo = \[0, 0\]: must be a list of 3 numbers$"),
    ("generate.shape", "cube", r"^generate.shape = 'cube': allowed: sphere, ellipsoid, poly-ellipsoid, clump, superquadric$"),
    ("generate.shape", "poly-ellipsoid", r"^generate.axes = \[0.001\]: must be a list of 6 numbers$"),
    ("generate.orientation", "up", r'^generate.orientation = .up.: allowed: "random" or a non-zero quaternion'),
    ("resolver", "newton", r"^resolver = 'newton': allowed: analytic, yan2010, support, yan2010-f32, yan2010-f32-world, support-cold, support-few, support-plain$"),
    ("generate.count", 10 ** 6, r"^generate.count = 1000000: only \d+ lattice sites fit"),
    ("generate.size_spread", 1.5, r"^generate.size_spread = 1.5: must be in \[0.0, 1.0\)$"),
    ("gravity", [0, 0], r"^gravity = \[0, 0\]: must be a list of 3 numbers$"),
    ("dtt", 1, r"^dtt: unknown key \(allowed: .*\)$"),
])
def test_bad_field_gives_one_line_naming_it(path, value, pattern):
    with pytest.raises(SceneError, match=pattern) as info:
        Simulation.from_dict(_with(path, value))
    assert "\n" not in str(info.value)


def test_missing_dt_and_no_particles():
    d = dict(GOOD)
    del d["dt"]
    with pytest.raises(SceneError, match=r"^dt: missing \(required\)$"):
        scene_from_dict(d)
    with pytest.raises(SceneError, match="no particles"):
        scene_from_dict({"dt": 1e-7})


def test_particle_outside_box_and_bad_axes():
    d = {"dt": 1e-7, "box": GOOD["box"], "particle": [{"axes": [1e-3], "position": [1, 0, 0]}]}
    with pytest.raises(SceneError, match=r"^particle\[0\].position = \[1.0, 0.0, 0.0\]: outside the box"):
        scene_from_dict(d)
    d["particle"] = [{"axes": [1e-3, 2e-3], "position": [0.005] * 3}]
    with pytest.raises(SceneError, match=r"^particle\[0\].axes = \[0.001, 0.002\]: must be a list of 1 or 3 or 6"):
        scene_from_dict(d)


def test_too_large_time_step_is_refused_unless_allowed():
    with pytest.raises(SceneError, match=r"^dt = 1e-05: above the critical time step .* allow_unstable = true$"):
        Simulation.from_dict(_with("dt", 1e-5))
    sim = Simulation.from_dict({**_with("dt", 1e-5), "allow_unstable": True})
    assert sim.scene.dt > sim.critical.dt


def test_toml_errors(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("dt = = 1\n")
    with pytest.raises(SceneError, match=r"bad.toml: not valid TOML"):
        scene_from_toml(bad)
    with pytest.raises(SceneError, match=r"nope.toml: no such file"):
        scene_from_toml(tmp_path / "nope.toml")


def test_a_sieve_gradation_draws_the_sizes_it_describes():
    """The paper code's five sieves (10, 30, 60, 80, 100% passing 1.0, 1.15, 1.2, 1.3, 1.4 mm): the drawn
    major semi-axes follow the curve, the other semi-axes keep their ratios, and a bad curve is refused."""
    import numpy as np

    from dembench.scene import build_particles

    sieves = [[1.0e-3, 0.1], [1.15e-3, 0.3], [1.2e-3, 0.6], [1.3e-3, 0.8], [1.4e-3, 1.0]]
    base = {"dt": 1e-7, "steps": 1, "box": {"lo": [0, 0, 0], "hi": [0.1, 0.1, 0.1]}}
    sc = scene_from_dict({**base, "generate": {"shape": "ellipsoid", "count": 4000, "axes": [1.4e-3, 1.12e-3, 0.84e-3],
                                               "gradation": sieves, "spacing": 1.0}})
    a = build_particles(sc).axes
    for size, passing in sieves:
        assert abs(np.mean(a[:, 0] <= size + 1e-12) - passing) < 0.03, (size, passing)
    assert np.allclose(a[:, 2] / a[:, 0], 0.8) and np.allclose(a[:, 4] / a[:, 0], 0.6)
    for bad, message in (([[1.2e-3, 0.5], [1.0e-3, 1.0]], "sizes .* must be positive and increasing"),
                         ([[1.0e-3, 0.5], [1.2e-3, 0.9]], "fractions passing .* must increase in \\(0, 1\\] to 1"),
                         ([1.0e-3, 1.0], "must be a list of \\[size \\(m\\), fraction passing\\] pairs")):
        with pytest.raises(SceneError, match=message):
            scene_from_dict({**base, "generate": {"shape": "sphere", "count": 5, "axes": [1e-3], "gradation": bad}})
    with pytest.raises(SceneError, match="give one of them"):
        scene_from_dict({**base, "generate": {"shape": "sphere", "count": 5, "axes": [1e-3], "gradation": sieves,
                                              "size_spread": 0.1}})
    with pytest.raises(SceneError, match="generate.sieving = 'steps': allowed: linear, discrete"):
        scene_from_dict({**base, "generate": {"shape": "sphere", "count": 5, "axes": [1e-3], "gradation": sieves,
                                              "sieving": "steps"}})
    with pytest.raises(SceneError, match="generate.sieving: only with a generate.gradation"):
        scene_from_dict({**base, "generate": {"shape": "sphere", "count": 5, "axes": [1e-3], "sieving": "discrete"}})


def test_discrete_sieving_draws_only_the_sieves_sizes_each_with_its_step_of_the_curve():
    """The paper code's draw: 10% of bodies at 1.0 mm, 20% at 1.15, 30% at 1.2, 20% at 1.3, 20% at 1.4."""
    import numpy as np

    from dembench.scene import build_particles, sieve_sizes

    sieves = [[1.0e-3, 0.1], [1.15e-3, 0.3], [1.2e-3, 0.6], [1.3e-3, 0.8], [1.4e-3, 1.0]]
    assert sieve_sizes(sieves, np.array([0.0, 0.1, 0.1001, 0.3, 0.59, 0.61, 0.999]), "discrete").tolist() == [
        1.0e-3, 1.0e-3, 1.15e-3, 1.15e-3, 1.2e-3, 1.3e-3, 1.4e-3]
    base = {"dt": 1e-7, "steps": 1, "box": {"lo": [0, 0, 0], "hi": [0.1, 0.1, 0.1]}}
    sc = scene_from_dict({**base, "generate": {"shape": "ellipsoid", "count": 4000, "axes": [1.4e-3, 1.12e-3, 0.84e-3],
                                               "gradation": sieves, "sieving": "discrete", "spacing": 1.0}})
    a = build_particles(sc).axes[:, 0]
    sizes, counts = np.unique(np.round(a, 12), return_counts=True)
    assert np.allclose(sizes, [s for s, _ in sieves])
    assert np.allclose(counts / len(a), [0.1, 0.2, 0.3, 0.2, 0.2], atol=0.03)
