"""The paper code's own beds: ParaEllip3d's files read back to the same bodies, and shipped as protocol 3."""
import numpy as np
import pytest

from dembench.bench import shipped_beds
from dembench.bench.beds import PAPER_CODE_BEDS, settled_bed
from dembench.bench.paper_code_beds import PaperCodeBedError, read_bed
from dembench.quaternion import matrices, random_unit

COLUMNS = ("id type radius_a radius_b radius_c position_x position_y position_z axle_a_x axle_a_y axle_a_z axle_b_x "
           "axle_b_y axle_b_z axle_c_x axle_c_y axle_c_z velocity_x velocity_y velocity_z omga_x omga_y omga_z "
           "force_x force_y force_z moment_x moment_y moment_z")


def _write(folder, n, R, x):
    rows = []
    for k in range(n):
        angles = np.arccos(np.clip(R[k], -1, 1))          # column j: body axis j against world x, y, z
        rows.append([k + 1, 0, 1.2e-3, 0.96e-3, 0.72e-3, *x[k], *angles[:, 0], *angles[:, 1], *angles[:, 2],
                     0.01, 0, 0, 0, 0, 1.0, 0, 0, 0, 0, 0, 0])
    text = f"{n}\n{COLUMNS}\n" + "\n".join(" ".join(f"{v:.6e}" for v in r) for r in rows) + "\n"
    (folder / f"ell_n{n}_settled.particle").write_text(text)
    (folder / f"ell_n{n}_settled.boundary").write_text("-1e-2 -1e-2 0 1e-2 1e-2 3e-2\n\n5\n")


def test_the_files_read_back_to_the_same_bodies(tmp_path):
    rng = np.random.default_rng(3)
    R = matrices(random_unit(rng, 4))
    x = rng.uniform(-5e-3, 5e-3, (4, 3)) + [0, 0, 1e-2]
    _write(tmp_path, 4, R, x)
    box, p = read_bed(tmp_path, 4)
    assert box == {"lo": [0.0, 0.0, 0.0], "hi": [pytest.approx(0.02), pytest.approx(0.02), pytest.approx(0.03)]}
    assert np.allclose(p.x, x + [1e-2, 1e-2, 0], atol=1e-9)              # shifted so the box starts at 0
    assert np.allclose(matrices(p.q), R, atol=1e-6)                      # 7 printed digits
    assert np.allclose(p.axes[0], [1.2e-3, 1.2e-3, 0.96e-3, 0.96e-3, 0.72e-3, 0.72e-3])
    assert np.allclose(p.v[:, 0], 0.01) and np.allclose(p.w[:, 2], 1.0)
    (tmp_path / "ell_n4_settled.boundary").write_text("0 0 0 -1 1 1\n")
    with pytest.raises(PaperCodeBedError, match="x_lo y_lo z_lo x_hi y_hi z_hi"):
        read_bed(tmp_path, 4)


def test_the_four_beds_ship_with_the_paper_codes_pair_counts_and_are_never_deposited():
    for n, pairs in ((150, 3.00), (500, 3.40), (2000, 3.65), (5000, 3.72)):   # the paper code's README
        entry = shipped_beds.find("ellipsoid", n, 1, PAPER_CODE_BEDS)
        assert entry is not None and round(entry["statistics"]["pairs_per_particle"], 2) == pairs
    scene, p, info = settled_bed("ellipsoid", 150, protocol=PAPER_CODE_BEDS)
    assert p.n == 150 and info["protocol"] == PAPER_CODE_BEDS and scene["gravity"][2] == pytest.approx(-9.8)
    with pytest.raises(ValueError, match="imported, not deposited"):
        settled_bed("ellipsoid", 300, protocol=PAPER_CODE_BEDS)
