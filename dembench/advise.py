"""`dembench advise`: the cheapest model a scene can afford, read off the measured tables in results/.

For a scene and the accuracy its user states (Tolerance), one recommendation per choice, each with the
measured row that decided it:
    representation  volume-equivalent spheres when the grains are within the tolerances of spherical;
                    for the measured grain (1:0.8:0.6) the cheapest rung of representation.csv whose
                    bulk errors and contact force error are within them; else the true shape
    resolver        (non-spheres) the cheapest in resolver_cost.csv whose worst force error in
                    resolver_accuracy.csv at the scene's overlap scale is within the force tolerance with
                    nothing missed, and whose every elastic impact in impact.csv conserved energy (to the
                    study's 1e-3: the time step's share of the error is the time step's choice)
    time step       the largest dt / dt_crit whose elastic-gas energy error (timestep.csv) is within the
                    energy tolerance, for the scene's shape class
    search          the strategy with the least measured time per step (paper_serial.csv) at the
                    particles-per-core nearest the scene's
and the expected cost: wall seconds per simulated second, from that time per step and the step.
Only measured rows decide; where the tables hold nothing for the scene's shape the advice says so.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .io.store import ok_rows
from .notices import ellipsoid_spread
from .particles import CLUMP, ELLIPSOID, POLY_ELLIPSOID, SPHERE, Particles
from .shapes import default_resolver
from .shapes.registry import NAMES as KIND_NAMES

TABLES = ("representation.csv", "resolver_accuracy.csv", "resolver_cost.csv", "timestep.csv", "impact.csv",
          "paper_serial.csv")
MEASURED_RATIOS = (0.8, 0.6)        # the grain of representation.csv
RATIO_MATCH = 0.05                  # grains within this of the measured ratios use its ladder
STUDY_VARIANTS = ("yan2010-f32", "yan2010-f32-world", "support-cold", "support-few")   # never advised


@dataclass(frozen=True)
class Tolerance:
    """What the user's scene can afford (relative errors)."""

    force: float = 0.01     # per-contact normal force against the true shape / a 50-digit reference
    energy: float = 1e-4    # energy error of elastic contacts over 2 ms (timestep.csv, impact.csv)
    bulk: float = 0.05      # packing fraction, coordination number, deposit angle against the true shape

    @classmethod
    def parse(cls, items) -> "Tolerance":
        """From ["force=0.05", "energy=1e-6", ...]; unknown names or bad numbers raise ValueError naming them."""
        values = {}
        for item in items or ():
            name, _, value = item.partition("=")
            if name not in cls.__dataclass_fields__:
                raise ValueError(f"--tolerance {item!r}: allowed names: {', '.join(cls.__dataclass_fields__)}")
            try:
                values[name] = float(value)
            except ValueError:
                raise ValueError(f"--tolerance {item!r}: {value!r} is not a number") from None
            if not values[name] > 0:
                raise ValueError(f"--tolerance {item!r}: must be > 0")
        return cls(**values)


@dataclass
class Choice:
    """One recommendation: its value and why, in words (the measured row that decided it)."""
    value: object
    why: str


@dataclass
class Advice:
    """The advice for a scene: a Choice each for representation, resolver, time step (dt_fraction) and
    search, the advised step dt (s), the expected time per step t_step (s) and notes."""
    representation: Choice
    resolver: Choice
    dt_fraction: Choice
    search: Choice
    dt: float = math.nan                      # s
    t_step: float = math.nan                  # s per step, expected
    notes: list = field(default_factory=list)

    @property
    def wall_per_simulated_second(self) -> float:
        """Wall seconds per simulated second, t_step / dt (nan without a positive dt)."""
        return self.t_step / self.dt if self.dt > 0 else math.nan

    def lines(self) -> list[str]:
        """The advice as `dembench advise` prints it: a `name = value   # why` line per choice, the expected
        cost, then the notes."""
        out = [f"representation = {self.representation.value}   # {self.representation.why}",
               f"resolver = {self.resolver.value}   # {self.resolver.why}",
               f"dt = {self.dt:.3g} s ({self.dt_fraction.value:g} dt_crit)   # {self.dt_fraction.why}",
               f"search = {self.search.value}   # {self.search.why}",
               f"expected cost: {self.t_step * 1e3:.3g} ms per step, {self.wall_per_simulated_second:.3g} wall s "
               f"per simulated s (one core)"]
        return out + [f"note: {n}" for n in self.notes]


def load_tables(src: Path) -> dict:
    """The measured tables under `src` that exist, by file name."""
    from .io.store import read_rows

    src = Path(src)
    return {name: read_rows(src / name) for name in TABLES if (src / name).exists()}


def grain(particles: Particles) -> dict:
    """What the advice needs of the scene's bodies: kinds, the largest axis spread (a/c - 1) among the
    ellipsoids, their mean ratios (b/a, c/a), the least semi-axis c (m) and mass (kg) of the smallest body."""
    kinds = set(np.unique(particles.kind).tolist())
    ax = particles.axes[:, 0::2]
    ell = ax[particles.kind == ELLIPSOID]
    spread = ellipsoid_spread(particles)
    ratios = tuple(np.mean(ell[:, 1:] / ell[:, :1], axis=0)) if len(ell) else (1.0, 1.0)
    k = int(np.argmin(ax.min(axis=1)))
    return {"kinds": kinds, "spread": spread, "ratios": ratios, "c": float(ax[k].min()), "mass": float(particles.mass[k]),
            "flat": min(ratios) <= 0.3}


def choose_representation(g: dict, tables: dict, tol: Tolerance) -> Choice:
    """The representation of the scene's bodies (g: grain's) within `tol`: spheres where they are spheres or
    within the tolerances of spherical, poly-ellipsoids and clumps as given, else the cheapest rung of
    representation.csv within the tolerances, or the true shape (ellipsoid)."""
    if g["kinds"] <= {SPHERE}:
        return Choice("sphere", "the scene's bodies are spheres")
    if g["kinds"] & {POLY_ELLIPSOID, CLUMP}:
        return Choice("as given", "poly-ellipsoids and clumps are not on a measured ladder: kept as the scene has them")
    if g["kinds"] - {SPHERE, ELLIPSOID}:
        names = ", ".join(KIND_NAMES[k] for k in sorted(g["kinds"] - {SPHERE, ELLIPSOID}))
        return Choice("as given", f"{names}: not on a measured ladder: kept as the scene has them")
    if g["spread"] <= min(tol.force, tol.bulk):
        return Choice("sphere", f"the ellipsoids are within {100 * g['spread']:.2g}% of spherical, inside the force "
                      f"and bulk tolerances: volume-equivalent spheres resolve ~50x cheaper per pair")
    ladder = tables.get("representation.csv")
    if ladder is None:
        return Choice("ellipsoid", "no representation table: the true shape")
    if max(abs(r - m) for r, m in zip(g["ratios"], MEASURED_RATIOS)) > RATIO_MATCH:
        return Choice("ellipsoid", f"grains 1:{g['ratios'][0]:.2g}:{g['ratios'][1]:.2g} are not on the measured "
                      "ladder (1:0.8:0.6, results/representation.csv): the true shape")
    bed = ladder[ladder["part"] == "bed"].set_index("representation")
    heap = ladder[ladder["part"] == "heap"].set_index("representation")
    con = ladder[(ladder["part"] == "contacts") & ladder["overlap"].astype(str).str.startswith("matched")]
    con = con.set_index("representation")
    ref, ref_heap = bed.loc["ellipsoid"], heap.loc["ellipsoid"] if "ellipsoid" in heap.index else None
    fits = []
    for rep in bed.index:
        errors = {"packing fraction": abs(bed.loc[rep, "packing_fraction"] / ref["packing_fraction"] - 1),
                  "coordination": abs(bed.loc[rep, "coordination"] / ref["coordination"] - 1),
                  "contact force": float(con.loc[rep, "force_error_median"]) if rep in con.index else math.inf}
        if ref_heap is not None and rep in heap.index:
            errors["deposit angle"] = abs(heap.loc[rep, "angle_of_repose"] / ref_heap["angle_of_repose"] - 1)
        limits = {"contact force": tol.force}
        worst = max(errors, key=lambda k: errors[k] / limits.get(k, tol.bulk))
        ok = all(v <= limits.get(k, tol.bulk) for k, v in errors.items())
        fits.append((float(bed.loc[rep, "t_step_per_grain"]), rep, ok, worst, errors[worst]))
    passing = sorted(f for f in fits if f[2])
    ref_cost = float(ref["t_step_per_grain"])
    cheaper = sorted(f for f in fits if f[0] < ref_cost and f[1] != "ellipsoid")
    if not passing or passing[0][1] == "ellipsoid":
        misses = ", ".join(f"{rep} {worst} error {err:.2g}" for _, rep, _, worst, err in cheaper)
        return Choice("ellipsoid", "no cheaper rung is within the tolerances (" + (misses or "none cheaper") +
                      "; results/representation.csv)")
    cost, rep, _, worst, err = passing[0]
    return Choice(rep, f"the cheapest rung within the tolerances ({worst} error {err:.2g}; "
                  f"{cost / ref_cost:.2g}x the ellipsoid's cost per grain, results/representation.csv)")


def overlap_scale(g: dict, scene, e_star: float) -> float:
    """The smallest overlap the scene must resolve, relative to the least semi-axis c: the self-weight
    overlap of its smallest body under gravity (a sphere of radius c on a plane), else 1e-6."""
    gravity = float(np.linalg.norm(scene.gravity))
    if gravity == 0.0:
        return 1e-6
    delta = (g["mass"] * gravity / (4.0 / 3.0 * e_star * math.sqrt(g["c"]))) ** (2.0 / 3.0)
    return delta / g["c"]


def choose_resolver(rep: str, g: dict, tables: dict, tol: Tolerance, scale: float) -> Choice:
    """The resolver for representation `rep`: analytic for spheres, support for poly-ellipsoids, else the
    cheapest in resolver_cost.csv whose worst force error in resolver_accuracy.csv at overlaps >= 0.1 `scale` is
    within tol.force with none missed and whose every impact in impact.csv conserved energy (support if none is)."""
    if rep == "sphere" or (rep == "as given" and g["kinds"] <= {SPHERE, CLUMP}):
        return Choice("analytic", "spheres (and clumps of spheres) resolve in closed form")
    if POLY_ELLIPSOID in g["kinds"]:
        return Choice("support", "poly-ellipsoids: the common-normal resolver (yan2010's octant pairs are the "
                      "paper's method, kept for comparison)")
    if g["kinds"] - {SPHERE, ELLIPSOID, CLUMP}:
        names = ", ".join(KIND_NAMES[k] for k in sorted(g["kinds"] - {SPHERE, ELLIPSOID, CLUMP}))
        return Choice(default_resolver(g["kinds"]), f"{names}: the default resolver (the accuracy and cost tables "
                      "rank the ellipsoid's resolvers only)")
    acc, cost = tables.get("resolver_accuracy.csv"), tables.get("resolver_cost.csv")
    if acc is None or cost is None:
        return Choice("support", "no accuracy or cost table: the default")
    band = acc[acc["overlap"] >= 0.1 * scale]            # the scene's overlaps and above (a decade below)
    impacts = tables.get("impact.csv")
    kept, dropped = [], []
    for name, d in band.groupby("resolver"):
        base = name.split("+")[0]
        if base in STUDY_VARIANTS:
            continue
        rows = cost[(cost["shape"] == "ellipsoid") & (cost["resolver"] == name)]
        if rows.empty:
            continue
        worst, missed = float(d["force_error"].max()), int(d["missed"].astype(bool).sum())
        if missed or worst > tol.force:
            dropped.append(f"{name}: force error {worst:.2g}, {missed} missed")
            continue
        if impacts is not None:
            hits = impacts[impacts["resolver"] == name]
            if hits.empty:
                dropped.append(f"{name}: no elastic impacts measured")
                continue
            bad = hits[hits["outcome"] != "conserves"]
            if len(bad):
                dropped.append(f"{name}: {len(bad)} of {len(hits)} elastic impacts did not conserve energy")
                continue
        kept.append((float(rows["us_per_pair"].min()), name, worst))
    if not kept:
        return Choice("support", "no resolver meets the tolerances (" + "; ".join(dropped) + "): the most "
                      "accurate measured")
    us, name, worst = sorted(kept)[0]
    why = f"cheapest within the tolerances ({us:.2g} us per pair, worst force error {worst:.1g} at overlaps >= " \
          f"{0.1 * scale:.1g} c)"
    return Choice(name, why + (f"; not: {'; '.join(dropped)}" if dropped else ""))


def choose_time_step(g: dict, resolver: str, tables: dict, tol: Tolerance) -> Choice:
    """The dt / dt_crit to advise: the largest in timestep.csv whose elastic-gas energy change is within
    tol.energy for the scene's shape class (disk or ellipsoid) and `resolver` (else support's rows); 0.2 without
    the table, 0.03 when no measured step is within it."""
    ts = tables.get("timestep.csv")
    if ts is None:
        return Choice(0.2, "no time-step table: the usual 0.2")
    shape = "disk 1:1:0.2" if g["flat"] else "ellipsoid 1:0.8:0.6"
    probe = resolver if resolver in set(ts["resolver"]) else "support"
    d = ok_rows(ts[(ts["shape"] == shape) & (ts["resolver"] == probe)])
    d = d[d["relative_energy_change"].abs() <= tol.energy]
    if d.empty:
        return Choice(0.03, f"no measured step keeps the energy within {tol.energy:g} ({shape} gas): the smallest measured")
    best = d.sort_values("dt_fraction").iloc[-1]
    return Choice(float(best["dt_fraction"]), f"the largest measured step with the {shape} gas's energy error "
                  f"({abs(best['relative_energy_change']):.1g}) within {tol.energy:g} (results/timestep.csv, {probe})")


def timing_shape(rep: str, kinds: set) -> str:
    """The shape of paper_serial.csv whose timings stand for representation `rep` of bodies of `kinds`
    (clumps have none of their own there: the ellipsoid's)."""
    if rep == "sphere":
        return "sphere"
    return "poly-ellipsoid" if POLY_ELLIPSOID in kinds else "ellipsoid"


def choose_search(shape: str, resolver: str, n: int, tables: dict) -> tuple[Choice, float]:
    """(the search, its measured seconds per step scaled to n particles) for `shape` (timing_shape)."""
    serial = tables.get("paper_serial.csv")
    if serial is None:
        return Choice("cells", "no timing table: the default"), math.nan
    d = ok_rows(serial[serial["shape"] == shape])
    if resolver in set(d["resolver"]):
        d = d[d["resolver"] == resolver]
    if d.empty:
        return Choice("cells", f"no timings for {shape}: the default"), math.nan
    cg = min(d["cg"].unique(), key=lambda c: abs(math.log(c / max(n, 1))))
    at = d[d["cg"] == cg].groupby("search")["t_step"].median()
    best = at.idxmin()
    t = float(at[best]) * n / cg
    others = ", ".join(f"{s} {1e3 * v:.3g} ms" for s, v in at.items() if s != best)
    return Choice(best, f"least time per step at {cg} particles per core ({1e3 * at[best]:.3g} ms; {others}; "
                  f"results/paper_serial.csv)"), t


def advise(scene, particles: Particles, tables: dict, tol: Tolerance, critical_dt: float) -> Advice:
    """The advice for a scene (its Scene, built Particles and critical time step, s) from the measured
    tables. dt is the advised fraction of the scene's critical step as given (for spheres advised in
    place of ellipsoids, conservative: theirs is longer)."""
    from .physics import ContactLaw

    g = grain(particles)
    e_star = ContactLaw.from_material(scene.material).e_star
    rep = choose_representation(g, tables, tol)
    resolver = choose_resolver(rep.value, g, tables, tol, overlap_scale(g, scene, e_star))
    frac = choose_time_step(g, resolver.value, tables, tol)
    search, t_step = choose_search(timing_shape(rep.value, g["kinds"]), resolver.value, particles.n, tables)
    notes = []
    if rep.value.startswith("clump"):
        ladder = tables["representation.csv"]
        bed = ladder[ladder["part"] == "bed"].set_index("representation")
        t_step = float(bed.loc[rep.value, "t_step_per_grain"]) * particles.n
        notes.append("the clump's cost per step is its settled bed's (results/representation.csv); the search "
                     "timings are the ellipsoid's")
    if g["kinds"] & {ELLIPSOID} and rep.value == "ellipsoid" and not (g["flat"] or abs(g["ratios"][1] - 0.6) < 0.2):
        notes.append("time-step rows are for 1:0.8:0.6 ellipsoids and 1:1:0.2 disks: the nearer class was used")
    return Advice(representation=rep, resolver=resolver, dt_fraction=frac, search=search, t_step=t_step,
                  dt=frac.value * critical_dt, notes=notes)


def advise_file(scene_path, tolerances=(), src=None) -> list[str]:
    """`dembench advise`: the advice's lines for the scene file `scene_path` (TOML) under `tolerances`
    ("force=0.01" ..., Tolerance.parse) from the tables in `src` (default the committed results/); a bad
    scene, tolerance or table raises ValueError (InputError) in one line."""
    from dataclasses import replace

    from . import paths
    from .config import scene_from_toml
    from .scene import build_particles
    from .simulation import Simulation

    tol = Tolerance.parse(tolerances)
    sc = scene_from_toml(scene_path)
    particles = build_particles(sc)
    critical = Simulation(replace(sc, allow_unstable=True), particles).critical.dt
    advice = advise(sc, particles, load_tables(Path(src) if src else paths.REFERENCE), tol, critical)
    return [f"# {sc.name}: {particles.n} bodies; tolerances force {tol.force:g}, energy {tol.energy:g}, "
            f"bulk {tol.bulk:g}"] + list(advice.lines())
