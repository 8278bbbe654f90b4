"""Bed protocol 2, the paper code's deposition: its scene, its stopping rule, and sweeps that choose it."""
import math
import os

import numpy as np
import pytest

from dembench.bench import beds
from dembench.bench.runner import LEGACY_PROTOCOL, with_legacy_key
from dembench.bench.spec import spec_from_dict
from dembench.config import SceneError
from dembench.simulation import Simulation


@pytest.fixture()
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("DEMBENCH_CACHE", str(tmp_path))
    return tmp_path


def test_the_paper_code_scene_has_its_lattice_sieves_damping_and_gravity():
    scene = beds.bed_scene("ellipsoid", 60, 1, protocol=beds.PAPER_CODE_PROTOCOL,
                           gravity_factor=beds.PAPER_CODE_GRAVITY)
    g = scene["generate"]
    assert g["sieving"] == "discrete" and g["spacing"] == 1.0 and "size_spread" not in g
    assert [s for s, _ in g["gradation"]] == [1.0e-3, 1.15e-3, 1.2e-3, 1.3e-3, 1.4e-3]
    assert g["axes"] == pytest.approx([1.4e-3, 1.12e-3, 0.84e-3])          # b/a 0.8, c/a 0.6
    assert scene["gravity"][2] == pytest.approx(-98.1)
    assert scene["material"]["restitution"] == pytest.approx(0.248, abs=1e-3)   # contactDamp 0.55 on Hertz
    assert scene["local_damping"] == 0.0 and scene["material"]["youngs_modulus"] == 4.5e10
    p = Simulation.from_dict(scene).particles
    sizes = set(np.round(p.axes[:, 0], 12))
    assert sizes <= {1.0e-3, 1.15e-3, 1.2e-3, 1.3e-3, 1.4e-3}
    gaps = np.diff(np.unique(np.round(p.x[:, 0], 9)))
    assert gaps.min() == pytest.approx(2.8e-3, rel=1e-6)                  # spacing: the largest diameter
    with pytest.raises(ValueError, match="protocol = 4: allowed: 1, 2, 3"):
        beds.bed_scene("sphere", 8, 1, protocol=4)
    with pytest.raises(ValueError, match="imported .* not deposited"):
        beds.bed_scene("ellipsoid", 150, 1, protocol=3)


def test_a_paper_code_bed_falls_until_its_translational_energy_is_three_decades_below_the_peak(cache):
    scene, particles, info = beds.settled_bed("sphere", 12, seed=1, shipped=False, protocol=beds.PAPER_CODE_PROTOCOL)
    assert info["protocol"] == 2 and len(info["stage_steps"]) == 1
    assert scene["gravity"][2] == pytest.approx(-98.1)                     # timed under the load it settled in
    assert (cache / "beds" / "sphere-n12-seed1-p2.h5").exists()
    ke = 0.5 * float(np.dot(particles.mass, (particles.v ** 2).sum(axis=1)))
    assert ke == pytest.approx(info["translational_end"], rel=1e-9)
    assert info["translational_end"] <= 1e-3 * info["translational_peak"]
    layer = float(particles.mass.min()) * 98.1 * 1e-3                      # one body falling 1 mm at 10 g
    assert info["translational_peak"] > layer                              # the peak is the fall's
    assert particles.x[:, 2].max() < scene["box"]["hi"][2] - 2.8e-3        # it fell
    with pytest.raises(ValueError, match="protocol 2 beds are deposited whole"):
        beds.settled_bed("sphere", beds.TILE_MAX + 1, shipped=False, protocol=2)


def test_a_spec_chooses_the_protocol_and_rows_record_it():
    base = {"name": "s", "out": "/tmp/unused.csv", "shapes": ["sphere"], "cg": [50], "search": ["cells"]}
    assert {p.protocol for p in spec_from_dict(base).points()} == {1}
    assert {p.protocol for p in spec_from_dict({**base, "protocol": 2}).points()} == {2}
    both = spec_from_dict({**base, "protocol": [1, 2]}).points()
    assert [p.protocol for p in both] == [1, 2]              # the same point on each protocol's bed, side by side
    with pytest.raises(SceneError, match="protocol = 4: allowed: 1, 2, 3"):
        spec_from_dict({**base, "protocol": 4})
    import pandas as pd

    old = pd.DataFrame([{"shape": "sphere", "t_step": 1.0}])
    assert with_legacy_key(old)[["seed", "protocol"]].values.tolist() == [[1, LEGACY_PROTOCOL]]


def test_to_deposit_names_the_protocol_of_a_bed_it_would_deposit(cache):
    todo = beds.to_deposit([("sphere", 50, 1, 2), ("sphere", 50, 1)])
    assert todo[0].startswith("sphere 50, protocol 2 (") and len(todo) == 1   # protocol 1's sphere 50 is shipped


def test_the_paper_codes_damping_is_its_contact_damp_on_the_hertz_tangent_stiffness():
    from dembench.physics.material import damping_for_restitution

    assert damping_for_restitution(beds.paper_code_restitution(0.55)) == pytest.approx(1.1, rel=1e-6)   # 2 zeta
    assert beds.paper_code_restitution(0.55) > math.exp(-math.pi * 0.55 / math.sqrt(1 - 0.55 ** 2))   # not linear
    assert os.path.basename(beds.shipped_beds.bed_file("ellipsoid", 50, 1, 2)) == "ellipsoid-n50-seed1-p2.h5"
