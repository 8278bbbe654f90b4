"""The accuracy and stability studies' words: representations, resolver accuracy, elastic impacts, the time
step, resting contacts, the Hertz radius's life and energy, and `dembench advise`'s answers for the text."""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from ..paths import CHECKOUT
from . import words
from .csv_text import Csv
from .formats import from_reason, sci, span
from .serial_text import ResolverCost, _shape


class Representation(Csv):
    """representation.csv: each rung of the shape ladder (sphere, clump-k, ellipsoid) by part: contacts
    (errors at the settled 500-ellipsoid bed's contacts), bed (its own settled bed), heap (a column collapse)."""

    LABELS = {"sphere": "sphere (volume-equivalent)", "clump-1": "clump-1 (the inscribed sphere)",
              "ellipsoid": "ellipsoid (support)"}

    def contact(self, rep: str, col: str, lying: bool = False) -> float:
        """A contacts-part value of a rung: at the bed's poses as they lie, or pushed to a matched overlap."""
        r = self.where(part="contacts", representation=rep)
        r = r[r["overlap"].astype(str).str.startswith("as it lies" if lying else "matched")]
        return float(r[col].iloc[0])

    def bed(self, rep: str, col: str) -> float:
        """A bed-part value (column `col`) of rung `rep`."""
        return float(self.one(col, part="bed", representation=rep))

    def heap(self, rep: str, col: str = "angle_of_repose") -> float:
        """A heap-part value of rung `rep` (default its angle of repose, degrees)."""
        return float(self.one(col, part="heap", representation=rep))

    def over_ellipsoid(self, rep: str, col: str, part: str = "bed") -> float:
        """A rung's `col` over the ellipsoid's, in its bed (or heap)."""
        get = self.bed if part == "bed" else self.heap
        return get(rep, col) / get("ellipsoid", col)

    @property
    def rungs(self) -> list[str]:
        """sphere, the clumps by members, ellipsoid."""
        clumps = self.where(part="bed").sort_values("members")["representation"]
        return ["sphere"] + [c for c in clumps if c.startswith("clump")] + ["ellipsoid"]

    def table(self) -> str:
        """The ladder as Markdown, a row per rung: fill, force and torque errors at a matched overlap, packing
        fraction, coordination, deposit angle (°) and µs per step per grain."""
        lines = ["| rung | fill | force error | torque error | packing fraction | coordination | deposit angle | "
                 "µs per step per grain |", "|---|---:|---:|---:|---:|---:|---:|---:|"]

        def short(v, spec):
            return "1" if spec == "fill" and abs(v - 1) < 1e-9 else "0" if v == 0 else format(v, ".2f")

        for rep in self.rungs:
            fill = self.contact(rep, "fill")
            lines.append(f"| {self.LABELS.get(rep, rep)} | {short(fill, 'fill')} | "
                         f"{short(self.contact(rep, 'force_error_median'), '')} | "
                         f"{short(self.contact(rep, 'torque_error_median'), '')} | "
                         f"{self.bed(rep, 'packing_fraction'):.3f} | {self.bed(rep, 'coordination'):.2f} | "
                         f"{self.heap(rep):.1f}° | {1e6 * self.bed(rep, 't_step_per_grain'):.2f} |")
        return "\n".join(lines)


class ResolverAccuracy(Csv):
    """resolver_accuracy.csv: each resolver against the 50-digit reference of its own definition, per pose
    (pair, seed) and overlap (of the pair's smallest semi-axis); relative depth and force errors, missed."""

    def poses(self, resolver: str, poly: bool = False) -> pd.DataFrame:
        """The resolver's rows of the poly-ellipsoid pairs (poly) or of the others."""
        r = self.where(resolver=resolver)
        return r[r["pair"].astype(str).str.startswith("poly") == poly]

    def worst(self, resolver, col="force_error", poly=False, overlap_min=0.0, overlap=None) -> float:
        """The largest `col` over the poses at overlaps >= overlap_min (or at one overlap)."""
        r = self.poses(resolver, poly)
        r = r[r["overlap"] == overlap] if overlap is not None else r[r["overlap"] >= overlap_min]
        return float(r[col].max())

    def between(self, resolver, poly=False, overlap_min=0.0, overlap_max=1.0) -> pd.DataFrame:
        """The resolver's rows (poly or not) at overlaps in [overlap_min, overlap_max]."""
        r = self.poses(resolver, poly)
        return r[(r["overlap"] >= overlap_min) & (r["overlap"] <= overlap_max)]

    def missed(self, resolver, poly=False, overlap_min=0.0, overlap_max=1.0) -> int:
        """How many cases at overlaps in [overlap_min, overlap_max] the resolver missed."""
        return int(self.between(resolver, poly, overlap_min, overlap_max)["missed"].astype(bool).sum())

    def worst_overlap(self, resolver, col="depth_error", poly=False) -> float:
        """The overlap at which `col` is worst."""
        r = self.poses(resolver, poly)
        return float(r.loc[r[col].idxmax(), "overlap"])

    def depth_over_reference(self, resolver, poly=False, overlap_max=1.0) -> float:
        """The largest depth / reference depth of the contacts found at overlaps up to overlap_max."""
        r = self.between(resolver, poly, 0.0, overlap_max)
        r = r[~r["missed"].astype(bool)]
        return float((r["depth"] / r["depth_ref"]).max())

    def cases(self, poly: bool = False) -> int:
        """How many pose-overlap cases each resolver is tried on."""
        return int(self.poses("support", poly).shape[0])

    def pose_count(self, poly: bool = False) -> int:
        """How many poses (pair, seed) each resolver is tried on (support's rows counted)."""
        return int(self.poses("support", poly).groupby(["pair", "seed"]).ngroups)

    def cells(self, resolver, cost: "ResolverCost", poly=False) -> str:
        """One row's measured cells as Markdown: µs per pair on the settled 2,000 bed (cost), worst force error
        at overlaps >= 1e-6, worst depth error at 1e-8 (with the misses among them), missed, bed contacts."""
        shape = "poly-ellipsoid" if poly else "ellipsoid"
        c = cost.where(shape=shape, resolver=resolver, cg=2000)
        c = c[c["start"] == "warm"] if (c["start"] == "warm").any() else c

        def err(v, misses):
            return sci(v) + (f" ({misses} missed)" if misses else "")

        contacts = f"{int(c['contacts'].iloc[0]):,}"
        return " | ".join([f"{c['us_per_pair'].iloc[0]:.2f}",
                           err(self.worst(resolver, "force_error", poly, 1e-6), self.missed(resolver, poly, 1e-6)),
                           err(self.worst(resolver, "depth_error", poly, overlap=1e-8),
                               self.missed(resolver, poly, 1e-8, 1e-8)),
                           str(self.missed(resolver, poly)),
                           contacts])


class Impact(Csv):
    """impact.csv: one elastic impact per row by resolver, shape, size (1 mm, 10 µm), speed and pose; its
    relative energy change and outcome. Hertz contact without gravity is scale-free, so where a resolver's
    two sizes give the same outcome in every case they are one case seen at two scales."""

    SIZES = (1e-3, 1e-5)

    def _pairs(self, resolver: str) -> pd.DataFrame:
        key = ["shape", "speed", "pose", "seed"]
        r = self.where(resolver=resolver)
        a, b = (r[r["size"] == z].set_index(key) for z in self.SIZES)
        return a.merge(b, left_index=True, right_index=True, suffixes=("_a", "_b"))

    def scale_free(self, resolver: str) -> bool:
        """Whether every case of the resolver ends the same (outcome) at both sizes."""
        j = self._pairs(resolver)
        return bool((j["outcome_a"] == j["outcome_b"]).all())

    def scale_gap(self, resolver: str) -> float:
        """The largest |relative energy change at 1 mm − at 10 µm| over the resolver's cases run to the end."""
        j = self._pairs(resolver)
        return float((j["energy_change_a"] - j["energy_change_b"]).abs().max())

    def paired(self, resolver: str) -> int:
        """How many of the resolver's cases ran at both sizes."""
        return len(self._pairs(resolver))

    def agree(self, resolver: str) -> int:
        """How many of the resolver's cases end the same (outcome) at both sizes."""
        j = self._pairs(resolver)
        return int((j["outcome_a"] == j["outcome_b"]).sum())

    def cases(self, resolver: str, shape: str = "", **match) -> pd.DataFrame:
        """The resolver's distinct cases matching: one size where the sizes agree (scale_free), both otherwise."""
        r = _shape(self.where(resolver=resolver), shape)
        for k, v in match.items():
            r = r[r[k] == v]
        return r[r["size"] == self.SIZES[0]] if self.scale_free(resolver) else r

    def count(self, resolver: str, shape: str = "", **match) -> int:
        """How many distinct cases of the resolver match (cases)."""
        return len(self.cases(resolver, shape, **match))

    def energies(self, resolver: str, shape: str = "", **match) -> list[float]:
        """The relative energy changes of the distinct cases matching."""
        return list(self.cases(resolver, shape, **match)["energy_change"])


class TimeStep(Csv):
    """timestep.csv: one elastic gas run per row by shape (ellipsoid 1:0.8:0.6, disk 1:1:0.2), resolver and
    dt_fraction (of the critical step); relative energy change, wall s per simulated s; runs the energy guard
    stopped carry its reason."""

    def run(self, shape: str, dt: float, resolver: str = "support") -> pd.Series:
        """The first row, of any status, of one run: shape (a prefix), dt_fraction `dt` and resolver."""
        r = _shape(self.where_any(resolver=resolver, dt_fraction=dt), shape)
        return r.iloc[0]

    def err(self, shape: str, dt: float, resolver: str = "support") -> float:
        """The relative energy change of one run (run's arguments)."""
        return float(self.run(shape, dt, resolver)["relative_energy_change"])

    def grown(self, shape: str, dt: float, resolver: str = "support") -> float:
        """The energy a stopped run gained, as a fraction of its energy scale (the guard's reason)."""
        return from_reason(self.run(shape, dt, resolver)["reason"], "energy")

    def grown_span(self, shape: str, resolver: str) -> tuple[float, float]:
        """(min, max) over the resolver's runs of a shape of the energy each gained, a fraction of its energy
        scale (the guard's reason: every such run must have been stopped)."""
        r = _shape(self.where_any(resolver=resolver), shape)
        return span(from_reason(x, "energy") for x in r["reason"])

    def stopped_at(self, shape: str, dt: float, resolver: str = "support") -> int:
        """The step at which the guard stopped the run."""
        return int(from_reason(self.run(shape, dt, resolver)["reason"], "step"))


class Resting(Csv):
    """resting.csv: one body resting on another per row by resolver, shape, size (m) and offset from the
    origin (m); outcome, equilibrium overlap and rise (thrown), both over the smallest semi-axis c."""

    def v(self, resolver: str, shape: str, size: float, offset: float = 0.0, col: str = "overlap"):
        """`col` (default the overlap over c) of the first case at one resolver, shape, size (m) and offset
        (m)."""
        r = _shape(self.where(resolver=resolver, size=size, offset=offset), shape)
        return r[col].iloc[0]

    def values(self, col: str, resolver: str, **match) -> list:
        """`col` of every ok row of the resolver matching `match`."""
        return list(self.where(resolver=resolver, **match)[col])

    def describe(self, resolver: str, outcome: str, offset: float) -> str:
        """The cases with an outcome in words, by shape: '1 mm and 0.1 mm ellipsoids, 1 mm disks'."""
        r = self.where(resolver=resolver, outcome=outcome, offset=offset)
        words = []
        for shape in ("ellipsoid", "disk", "needle"):
            sizes = sorted(_shape(r, shape)["size"], reverse=True)
            if sizes:
                named = [f"{z * 1e3:g} mm" if z >= 1e-4 else f"{z * 1e6:g} µm" for z in sizes]
                words.append(" and ".join([", ".join(named[:-1]), named[-1]] if len(named) > 1 else named)
                             + f" {shape}s")
        return ", ".join(words)


class RadiusLife(Csv):
    """hertz_radius_life.csv: a rolling body's floor contact under each Hertz radius law, its stiffness and
    approach at its load against Hertz's for the curvature under it."""

    MIN_SAMPLES = 100            # a case that loses the floor at once (an unstable rest) says nothing

    def cases(self, law: str | None = None):
        """Per (law, shape, rests_on, rolls_about) with at least MIN_SAMPLES samples, of one law or all: samples,
        median and worst |stiffness error|, worst |approach error|, the largest angle turned (°)."""
        r = self.rows if law is None else self.where(law=law)
        r = r.assign(err=r["stiffness_error"].abs(), app=r["approach_error"].abs())
        g = r.groupby(["law", "shape", "rests_on", "rolls_about"], sort=False)
        out = g.agg(samples=("err", "size"), median=("err", "median"), worst=("err", "max"),
                    approach=("app", "max"), angle=("angle", "max")).reset_index()
        return out[out["samples"] >= self.MIN_SAMPLES]

    def table(self) -> str:
        """The cases with at least MIN_SAMPLES samples in contact, by law, as Markdown."""
        lines = ["| law | body | rests on | rolls about | samples in contact | turned by | stiffness error: "
                 "median | worst | approach error: worst, of the depth at rest |", "|---|---|---|---|---:|---:|---:|---:|---:|"]
        for c in self.cases().itertuples():
            lines.append(f"| {c.law} | {c.shape} | {c.rests_on} | {c.rolls_about} | {c.samples:,} | {c.angle:.0f}° | "
                         f"{sci(100 * c.median)}% | {sci(100 * c.worst)}% | {100 * c.approach:.1f}% |")
        return "\n".join(lines)

    def worst(self, law: str = "first-touch", column: str = "worst") -> float:
        """The largest error (a fraction) of `column` (worst: stiffness, approach) over the law's cases."""
        return float(self.cases(law)[column].max())


class RadiusEnergy(Csv):
    """hertz_radius_energy.csv: an elastic frictionless ellipsoid spinning on a floor, each law's largest
    change of the total energy relative to its starting kinetic energy."""

    def change(self, law: str, spin: float | None = None) -> float:
        """The largest |energy change| of the law's runs (at `spin` rad/s, or any)."""
        r = self.where(law=law) if spin is None else self.where(law=law, spin=spin)
        return float(r["energy_change"].abs().max())

    def table(self) -> str:
        """Every run as Markdown: law, spin (rad/s), samples in contact, R* over the run (mm) and the largest
        energy change over the starting kinetic energy."""
        lines = ["| law | spin (rad/s) | samples in contact | R* over the run (mm) | largest energy change / "
                 "starting kinetic |", "|---|---:|---:|---:|---:|"]
        for r in self.rows.itertuples():
            lines.append(f"| {r.law} | {r.spin:.0f} | {r.in_contact} of {r.samples} | {1e3 * r.radius_min:.2f}–"
                         f"{1e3 * r.radius_max:.2f} | {sci(abs(r.energy_change))} |")
        return "\n".join(lines)


def advice(results: Path, scene: str, *tolerances: str) -> str:
    """What `dembench advise experiments/advise/SCENE --tolerance ... --from results` prints."""
    from dataclasses import replace

    from ..advise import Tolerance, advise as advise_scene, load_tables
    from ..config import scene_from_toml
    from ..scene import build_particles
    from ..simulation import Simulation

    tol = Tolerance.parse(tolerances)
    sc = scene_from_toml(CHECKOUT / "experiments" / "advise" / scene)
    particles = build_particles(sc)
    critical = Simulation(replace(sc, allow_unstable=True), particles).critical.dt
    lines = [f"# {sc.name}: {particles.n} bodies; tolerances force {tol.force:g}, energy {tol.energy:g}, "
             f"bulk {tol.bulk:g}"]
    return "\n".join(lines + advise_scene(sc, particles, load_tables(results), tol, critical).lines())
