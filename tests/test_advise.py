"""`dembench advise` (issue 10, part 5): each rule on small synthetic tables (the rule, not the timings),
and the example scenes' different recommendations from the committed tables."""
from pathlib import Path

import pandas as pd
import pytest
from click.testing import CliRunner

from dembench.advise import (Tolerance, choose_representation, choose_resolver, choose_search, choose_time_step,
                             grain)
from dembench.cli import main
from dembench.config import scene_from_dict
from dembench.scene import build_particles

ROOT = Path(__file__).resolve().parents[1]


def _grain(axes, count=20):
    sc = scene_from_dict({"dt": 1e-7, "box": {"lo": [0, 0, 0], "hi": [0.02] * 3},
                          "generate": {"shape": "ellipsoid", "count": count, "axes": axes}})
    return grain(build_particles(sc))


def test_tolerances_parse_and_refuse_bad_names_in_one_line():
    assert Tolerance.parse(["force=0.2", "energy=1e-6"]) == Tolerance(force=0.2, energy=1e-6, bulk=0.05)
    with pytest.raises(ValueError, match=r"^--tolerance 'speed=1': allowed names: force, energy, bulk$"):
        Tolerance.parse(["speed=1"])
    with pytest.raises(ValueError, match=r"'x' is not a number"):
        Tolerance.parse(["force=x"])


def test_near_spherical_grains_become_spheres_only_within_the_tolerances():
    g = _grain([1e-3, 0.997e-3, 0.995e-3])
    assert choose_representation(g, {}, Tolerance()).value == "sphere"
    assert choose_representation(g, {}, Tolerance(force=1e-3)).value == "ellipsoid"


def _ladder():
    rows = []
    for rep, cost, phi, z, angle, force in (("sphere", 0.2, 0.55, 3.6, 1.0, 0.23), ("clump-4", 0.7, 0.56, 3.9, 9.0, 0.26),
                                            ("clump-16", 1.5, 0.562, 4.05, 9.8, 0.24), ("ellipsoid", 2.0, 0.563, 4.1, 10.0, 0.0)):
        rows.append(dict(part="bed", representation=rep, t_step_per_grain=cost * 1e-6, packing_fraction=phi, coordination=z))
        rows.append(dict(part="heap", representation=rep, angle_of_repose=angle))
        rows.append(dict(part="contacts", representation=rep, overlap="matched overlap 0.001 c", force_error_median=force))
    return {"representation.csv": pd.DataFrame(rows)}


def test_the_cheapest_rung_within_the_bulk_and_force_tolerances_is_chosen():
    g = _grain([1.2e-3, 0.96e-3, 0.72e-3])
    assert choose_representation(g, _ladder(), Tolerance(force=0.3, bulk=0.15)).value == "clump-4"
    assert choose_representation(g, _ladder(), Tolerance(force=0.3, bulk=0.03)).value == "clump-16"
    assert choose_representation(g, _ladder(), Tolerance(force=0.01)).value == "ellipsoid"     # contact force
    assert choose_representation(_grain([1e-3, 1e-3, 0.2e-3]), _ladder(), Tolerance(force=0.3, bulk=0.5)).value \
        == "ellipsoid"                                                       # not the measured grain


def _resolver_tables(yan_conserves=False):
    acc = pd.DataFrame([dict(resolver=r, overlap=o, force_error=e, missed=m)
                        for r, e, m in (("support", 1e-8, False), ("yan2010", 1e-8, False), ("support-plain", 1e-8, False),
                                        ("yan2010-f32", 1e-8, False), ("yan2010+paper-thresholds", 1.0, True))
                        for o in (1e-8, 1e-6, 1e-4)])
    cost = pd.DataFrame([dict(shape="ellipsoid", resolver=r, us_per_pair=u)
                         for r, u in (("support", 0.4), ("yan2010", 0.3), ("support-plain", 0.35), ("yan2010-f32", 0.1),
                                      ("yan2010+paper-thresholds", 0.2))])
    impact = pd.DataFrame([dict(resolver=r, outcome=o) for r, o in
                           (("support", "conserves"), ("yan2010", "conserves" if yan_conserves else "gains energy"),
                            ("yan2010+paper-thresholds", "stopped"))])
    return {"resolver_accuracy.csv": acc, "resolver_cost.csv": cost, "impact.csv": impact}


def test_the_resolver_is_the_cheapest_that_is_accurate_and_conserves_energy_in_impacts():
    g = _grain([1.2e-3, 0.96e-3, 0.72e-3])
    got = choose_resolver("ellipsoid", g, _resolver_tables(), Tolerance(), 1e-6)
    assert got.value == "support"                 # yan2010 gains energy, support-plain's impacts unmeasured,
    assert "yan2010: 1 of 1 elastic impacts did not conserve" in got.why      # f32 a study variant
    assert "support-plain: no elastic impacts measured" in got.why
    assert choose_resolver("ellipsoid", g, _resolver_tables(yan_conserves=True), Tolerance(), 1e-6).value == "yan2010"
    assert choose_resolver("sphere", g, _resolver_tables(), Tolerance(), 1e-6).value == "analytic"


def test_the_time_step_is_the_largest_within_the_energy_tolerance_for_the_shape_class():
    ts = pd.DataFrame([dict(shape=s, resolver="support", dt_fraction=f, status="ok", relative_energy_change=e)
                       for s, k in (("ellipsoid 1:0.8:0.6", 1.0), ("disk 1:1:0.2", 10.0))
                       for f, e in ((0.1, 1e-6), (0.2, 1e-5), (0.5, 5e-5), (1.0, 1e-4))
                       for e in [e * k]])
    tables = {"timestep.csv": ts}
    sand, disks = _grain([1.2e-3, 0.96e-3, 0.72e-3]), _grain([1e-3, 1e-3, 0.2e-3])
    assert choose_time_step(sand, "support", tables, Tolerance(energy=6e-5)).value == 0.5
    assert choose_time_step(disks, "support", tables, Tolerance(energy=6e-5)).value == 0.1
    assert choose_time_step(disks, "support", tables, Tolerance(energy=1e-9)).value == 0.03    # none: smallest


def test_the_search_is_the_fastest_measured_at_the_nearest_granularity():
    serial = pd.DataFrame([dict(status="ok", shape="sphere", resolver="analytic", search=s, cg=cg, t_step=t)
                           for s, cg, t in (("brute", 50, 1.0), ("cells", 50, 2.0), ("brute", 2000, 90.0),
                                            ("cells", 2000, 3.0))])
    assert choose_search("sphere", "analytic", 60, {"paper_serial.csv": serial})[0].value == "brute"
    choice, t = choose_search("sphere", "analytic", 4000, {"paper_serial.csv": serial})
    assert choice.value == "cells" and t == pytest.approx(6.0)          # scaled from 2000 to 4000 per core


@pytest.mark.parametrize("args, expect", [
    (["near_spheres.toml"], {"representation = sphere", "resolver = analytic"}),
    (["sand_bed.toml"], {"representation = ellipsoid", "resolver = support "}),
    (["disk_gas.toml", "--tolerance", "energy=1e-6"], {"representation = ellipsoid", "(0.1 dt_crit)"}),
])
def test_the_example_scenes_get_different_justified_recommendations(args, expect):
    res = CliRunner().invoke(main, ["advise", str(ROOT / "experiments" / "advise" / args[0]), *args[1:],
                                    "--from", str(ROOT / "results")])
    assert res.exit_code == 0, res.output
    for text in expect:
        assert text in res.output, res.output
    assert all("# " in line for line in res.output.splitlines()[1:5])       # every choice says why


def test_a_bad_tolerance_is_one_line_with_exit_2():
    res = CliRunner().invoke(main, ["advise", str(ROOT / "experiments" / "advise" / "sand_bed.toml"),
                                    "--tolerance", "speed=2"])
    assert res.exit_code == 2 and "allowed names: force, energy, bulk" in res.output
