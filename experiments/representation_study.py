"""The shape representation ladder (issue 10, part 2): the paper's 1:0.8:0.6 ellipsoid grain modelled as
its volume-equivalent sphere, as clumps of k spheres fitted inside it, and as itself; per representation
the force and torque error on the same contacts, the cost per contact, and bulk outcomes (packing
fraction and coordination number of a settled bed, angle of repose of a heap).

usage: python experiments/representation_study.py [--part contacts|bed|heap|all] [--out results/representation.csv]

Grains: the beds' ellipsoid (major semi-axis 1.2 mm +- 1/6, b/a 0.8, c/a 0.6, quartz, restitution 0.5,
friction 0.5). A poly-ellipsoid with equal halves is this ellipsoid (dembench resolves it as one), so the
ladder's last rung is the ellipsoid itself; poly-ellipsoids proper are other grains (not on this ladder).
- contacts: the 1,035 contacts of the settled 500-ellipsoid bed (`dembench sweep`'s). Each representation
  at the same poses (the sphere at the centre, a clump's members placed in the ellipsoid's frame): how many
  of the contacts it has at all (`as it lies`); then, the same grains, orientations and approach direction
  (the contact normal) but each representation moved along it to its own touching distance and pushed
  1e-3 c further (`matched overlap`, c the smaller grain's least semi-axis): its normal force (Hertz,
  summed over member contacts) and the force's torque about body a against the ellipsoid's, error
  |F - F_ref| / |F_ref| and |T - T_ref| / (|F_ref| a).
- bed: each representation deposited by the beds' protocol (bench/beds.py: 500 grains, E softened then
  stiffened, settled to static equilibrium); packing fraction of its own solid sampled below the rough
  top and away from the walls, grains per unit volume there, coordination number (bodies in contact),
  and the cost: wall seconds per step per grain at the real modulus.
- heap: a quasi-static column collapse. 420 grains on a lattice 5 x 6 sites wide (14 high) against the end
  wall of a channel 6 lattice sites wide and 60 long, E / 1000, Cundall local damping 0.7 (the collapse
  without its inertia: the static angle, not a runout), released and settled (mean kinetic energy per
  grain below 1e-3 m g r, or 600,000 steps); the angle of repose from a line fitted to the deposit's
  surface (the highest grain top in bins half a lattice site long) where it lies between 10% and 90% of
  its highest.
"""
from __future__ import annotations

import argparse
import math
import time

import numpy as np

from dembench.bench.beds import DT_FRACTION, PAPER_MATERIAL, SHAPE_AXES, SIZE_SPREAD, STAGES, _settle
from dembench.config import scene_from_dict
from dembench.io.meta import metadata
from dembench.io.store import append_rows
from dembench.particles import CLUMP
from dembench.paths import study_csv
from dembench.progress import Progress
from dembench.quaternion import matrices
from dembench.shapes import contact
from dembench.shapes.clump import clump_template
from dembench.shapes.contacts import bodies_in_contact
from dembench.simulation import Simulation

ELLIPSOID_AXES = SHAPE_AXES["ellipsoid"]
RATIOS = (ELLIPSOID_AXES[1] / ELLIPSOID_AXES[0], ELLIPSOID_AXES[2] / ELLIPSOID_AXES[0])
R_EQ = float(np.prod(ELLIPSOID_AXES)) ** (1 / 3)
MEMBERS = (1, 2, 4, 8, 16)
REPRESENTATIONS = ("sphere", *[f"clump-{k}" for k in MEMBERS], "ellipsoid")
COLUMNS = ["part", "representation", "members", "fill", "cases", "found", "force_error_median", "force_error_p90",
           "torque_error_median", "torque_error_p90", "overlap", "packing_fraction", "number_density",
           "coordination", "angle_of_repose", "t_step_per_grain", "steps", "version", "git", "host", "cpu",
           "timestamp"]


def generate_block(rep: str) -> dict:
    if rep == "sphere":
        return {"shape": "sphere", "axes": [R_EQ]}
    if rep == "ellipsoid":
        return {"shape": "ellipsoid", "axes": list(ELLIPSOID_AXES)}
    return {"shape": "clump", "axes": list(ELLIPSOID_AXES), "members": int(rep.split("-")[1])}


# ---- contacts -------------------------------------------------------------------------------------
def _hertz(depth, radius, e_star):
    return 4.0 / 3.0 * e_star * math.sqrt(radius) * depth ** 1.5


def _member_world(t, x, R, a):
    """World centres (k,3) and radii (k,) of a clump fitted in the ellipsoid at x with axes R (3,3)
    (the ellipsoid's frame) and major semi-axis a (m)."""
    body = t.centre + t.pos @ t.rotation.T                 # member centres in the ellipsoid's frame, /a
    return x + a * body @ R.T, a * t.r


def force_torque(rep, xa, qa, aa, xb, qb, ab, e_star):
    """Normal force on body b (3,) and its torque about a's centre (3,) for two grains (centres x, shape
    quaternions q, ellipsoid semi-axes (3,)) in representation `rep`."""
    f, tq = np.zeros(3), np.zeros(3)
    if rep == "ellipsoid":
        got = contact(1, aa, qa, xa, 1, ab, qb, xb, method="support")
        if got is not None:
            f = _hertz(got.depth, got.radius, e_star) * got.normal
            tq = np.cross(got.point - xa, f)
        return f, tq
    if rep == "sphere":
        ra, rb = float(np.prod(aa)) ** (1 / 3), float(np.prod(ab)) ** (1 / 3)
        d = xb - xa
        dist = float(np.linalg.norm(d))
        depth = ra + rb - dist
        if depth > 0:
            n = d / dist
            f = _hertz(depth, ra * rb / (ra + rb), e_star) * n
            tq = np.cross((ra - 0.5 * depth) * n, f)
        return f, tq
    t = clump_template(RATIOS, int(rep.split("-")[1]))
    Ra, Rb = matrices(np.array([qa]))[0], matrices(np.array([qb]))[0]
    ca, ra = _member_world(t, xa, Ra, aa[0])
    cb, rb = _member_world(t, xb, Rb, ab[0])
    for i in range(len(ra)):
        d = cb - ca[i]
        dist = np.linalg.norm(d, axis=1)
        for j in np.nonzero(dist < ra[i] + rb)[0]:
            depth = ra[i] + rb[j] - dist[j]
            n = d[j] / dist[j]
            fc = _hertz(depth, ra[i] * rb[j] / (ra[i] + rb[j]), e_star) * n
            f += fc
            tq += np.cross(ca[i] + (ra[i] - 0.5 * depth) * n - xa, fc)
    return f, tq


def _touching_shift(rep, xa, qa, aa, xb, qb, ab, n, e_star, reach):
    """The shift s (m) along n at which body b at xb + s n first touches a in representation `rep`
    (bisection between s = -reach, overlapping, and s = reach, apart)."""
    lo, hi = -reach, reach
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        f, _ = force_torque(rep, xa, qa, aa, xb + mid * n, qb, ab, e_star)
        lo, hi = (mid, hi) if np.any(f) else (lo, mid)
    return hi


def contacts_part(out, overlap=1e-3):
    from dembench.bench.beds import settled_bed

    scene, p, _ = settled_bed("ellipsoid", 500)
    sim = Simulation(scene_from_dict(scene), p.copy())
    sim.run(0)
    con = sim.contacts
    e_star = sim.law.e_star
    cases = []
    for k in range(con.count):
        i, j = int(con.i[k]), int(con.j[k])
        cases.append((p.x[i], p.q[i], p.axes[i, 0::2], p.x[j], p.q[j], p.axes[j, 0::2], con.normal[k].copy(),
                      float(min(p.axes[i].min(), p.axes[j].min()))))
    with Progress(len(REPRESENTATIONS), "representation contacts", unit="representations", announce=True) as bar:
        bar.note(f"each on {len(cases)} contacts")
        for k, rep in enumerate(REPRESENTATIONS, 1):
            t = clump_template(RATIOS, int(rep.split("-")[1])) if rep.startswith("clump") else None
            fill = t.fill if t else (1.0 if rep == "ellipsoid" else R_EQ ** 3 / float(np.prod(ELLIPSOID_AXES)))
            base = dict(part="contacts", representation=rep, members=t.k if t else 0, fill=fill)
            found = sum(bool(np.any(force_torque(rep, *case[:6], e_star)[0])) for case in cases)
            append_rows(out, [dict(base, cases=len(cases), found=found, overlap="as it lies", **metadata())], COLUMNS)
            ferr, terr = [], []
            for xa, qa, aa, xb, qb, ab, n, c in cases:
                reach = 2.0 * float(aa[0] + ab[0])
                ref_s = _touching_shift("ellipsoid", xa, qa, aa, xb, qb, ab, n, e_star, reach)
                f_ref, t_ref = force_torque("ellipsoid", xa, qa, aa, xb + (ref_s - overlap * c) * n, qb, ab, e_star)
                s = _touching_shift(rep, xa, qa, aa, xb, qb, ab, n, e_star, reach)
                f, tq = force_torque(rep, xa, qa, aa, xb + (s - overlap * c) * n, qb, ab, e_star)
                scale = float(np.linalg.norm(f_ref))
                ferr.append(float(np.linalg.norm(f - f_ref)) / scale)
                terr.append(float(np.linalg.norm(tq - t_ref)) / (scale * float(aa[0])))
            row = dict(base, cases=len(ferr), found=len(ferr), overlap=f"matched overlap {overlap:g} c",
                       force_error_median=float(np.median(ferr)), force_error_p90=float(np.quantile(ferr, 0.9)),
                       torque_error_median=float(np.median(terr)), torque_error_p90=float(np.quantile(terr, 0.9)))
            append_rows(out, [dict(row, **metadata())], COLUMNS)
            bar.note(f"contacts, {rep}: {found}/{len(cases)} found as they lie; at a matched overlap force error "
                     f"median {row['force_error_median']:.3g} p90 {row['force_error_p90']:.3g}, torque error median "
                     f"{row['torque_error_median']:.3g} p90 {row['torque_error_p90']:.3g}")
            bar.update(k)


# ---- bed ------------------------------------------------------------------------------------------
def bed_scene(rep: str, n: int, softening: float, damping: float) -> dict:
    """The beds' deposition scene (bench/beds.py) for the ellipsoid grain in representation `rep`."""
    spacing = 1.05 * 2.0 * ELLIPSOID_AXES[0] * (1 + SIZE_SPREAD)
    k = math.ceil(n ** (1 / 3))
    layers = math.ceil(n / (k * k))
    material = dict(PAPER_MATERIAL, youngs_modulus=PAPER_MATERIAL["youngs_modulus"] / softening)
    gen = dict(generate_block(rep), count=n, size_spread=SIZE_SPREAD, spacing=1.05 * ELLIPSOID_AXES[0] /
               (R_EQ if rep == "sphere" else ELLIPSOID_AXES[0]))
    scene = {"dt": 1.0, "gravity": [0, 0, -9.81], "seed": 1, "material": material, "allow_unstable": True,
             "local_damping": damping, "box": {"lo": [0, 0, 0], "hi": [k * spacing, k * spacing, (layers + 1) * spacing]},
             "generate": gen}
    scene["dt"] = DT_FRACTION * Simulation.from_dict(scene).critical.dt
    scene["allow_unstable"] = False
    return scene


def solid_fraction(sim, samples=20000):
    """(packing fraction of the bodies' own solid, grains per m^3) in the bed below its rough top (two
    grain sizes under the highest surface) and one grain size in from the side walls."""
    p = sim.particles
    d = 2.0 * ELLIPSOID_AXES[0]
    lo = np.asarray(sim.scene.box.lo) + np.array([d, d, 0.0])
    hi = np.array([sim.scene.box.hi[0] - d, sim.scene.box.hi[1] - d, float((p.x[:, 2] + p.r_bound).max()) - d])
    pts = np.random.default_rng(0).uniform(lo, hi, (samples, 3))
    R = matrices(p.q)
    inside = np.zeros(samples, dtype=bool)
    t = sim.clump
    for b in range(p.n):
        near = np.nonzero(np.abs(pts - p.x[b]).max(axis=1) < p.r_bound[b])[0]
        if not len(near):
            continue
        y = (pts[near] - p.x[b]) @ R[b]                    # in the body frame
        if p.kind[b] == CLUMP:
            c, r = t.pos * p.axes[b, 0], t.r * p.axes[b, 0]
            hit = (((y[:, None, :] - c[None]) ** 2).sum(axis=2) < r[None] ** 2).any(axis=1)
        else:
            hit = ((y / p.axes[b, 0::2]) ** 2).sum(axis=1) < 1.0
        inside[near[hit]] = True
    centres = np.all((p.x >= lo) & (p.x <= hi), axis=1).sum()
    return float(inside.mean()), float(centres / np.prod(hi - lo))


def coordination(sim) -> float:
    """Bodies in contact per body: 2 x distinct touching body pairs / n (a clump's members count once)."""
    con = sim.contacts
    return float(bodies_in_contact(con.i[:con.count], con.j[:con.count], sim.particles.n).mean())


def bed_part(out, n=500):
    with Progress(len(REPRESENTATIONS), "representation bed", unit="runs", announce=True) as bar:
        for k, rep in enumerate(REPRESENTATIONS, 1):
            t0 = time.perf_counter()
            particles, steps = None, 0
            for softening, damping in STAGES:
                scene = bed_scene(rep, n, softening, damping)
                sim = (Simulation.from_dict(scene) if particles is None
                       else Simulation(scene_from_dict(scene), particles))
                steps += _settle(sim, None, f"{rep} E/{softening:g}")
                particles = sim.particles
            sim.reset_timers()
            sim.run(500)
            t_step = sim.wall_time / 500 / sim.particles.n
            phi, density = solid_fraction(sim)
            t = sim.clump
            row = dict(part="bed", representation=rep, members=t.k if t else 0, fill=t.fill if t else float("nan"),
                       packing_fraction=phi, number_density=density, coordination=coordination(sim),
                       t_step_per_grain=t_step, steps=steps, cases=n)
            append_rows(out, [dict(row, **metadata())], COLUMNS)
            bar.note(f"bed {rep}: packing {phi:.3f}, {density:.4g} grains/m^3, coordination {row['coordination']:.2f}, "
                     f"{1e6 * t_step:.2f} us per step per grain, {steps} steps, {time.perf_counter() - t0:.0f} s")
            bar.update(k)


# ---- heap -----------------------------------------------------------------------------------------
HEAP_DAMPING = 0.7


def heap_scene(rep: str, n: int = 420) -> dict:
    d = 2.0 * ELLIPSOID_AXES[0] * (1 + SIZE_SPREAD) * 1.05          # the lattice spacing
    layers = math.ceil(n / 30)
    material = dict(PAPER_MATERIAL, youngs_modulus=PAPER_MATERIAL["youngs_modulus"] / 1000.0)
    gen = dict(generate_block(rep), count=n, size_spread=SIZE_SPREAD,
               spacing=1.05 * ELLIPSOID_AXES[0] / (R_EQ if rep == "sphere" else ELLIPSOID_AXES[0]),
               lo=[0.0, 0.0, 0.0], hi=[5 * d, 6 * d, (layers + 0.5) * d])
    scene = {"dt": 1.0, "gravity": [0, 0, -9.81], "seed": 1, "material": material, "allow_unstable": True,
             "local_damping": HEAP_DAMPING,
             "box": {"lo": [0, 0, 0], "hi": [60 * d, 6 * d, (layers + 2) * d]}, "generate": gen}
    scene["dt"] = DT_FRACTION * Simulation.from_dict(scene).critical.dt
    scene["allow_unstable"] = False
    return scene


def angle_of_repose(sim) -> float:
    """Degrees: the slope of the deposit's surface (the highest grain top in bins half a lattice site long
    along the channel), fitted where it lies between 10% and 90% of its highest; nan with under 3 bins."""
    p = sim.particles
    d = 0.5 * 2.0 * ELLIPSOID_AXES[0] * (1 + SIZE_SPREAD) * 1.05
    top = p.x[:, 2] + p.r_bound
    bins = np.floor(p.x[:, 0] / d).astype(int)
    xs, hs = [], []
    for b in np.unique(bins):
        xs.append((b + 0.5) * d)
        hs.append(float(top[bins == b].max()))
    xs, hs = np.array(xs), np.array(hs)
    sel = (hs >= 0.1 * hs.max()) & (hs <= 0.9 * hs.max())
    if sel.sum() < 3:
        return float("nan")
    return float(np.degrees(np.arctan(-np.polyfit(xs[sel], hs[sel], 1)[0])))


def heap_part(out, n=420, only=None):
    reps = only or REPRESENTATIONS
    with Progress(len(reps), "representation heap", unit="runs", announce=True) as bar:
        for k, rep in enumerate(reps, 1):
            t0 = time.perf_counter()
            sim = Simulation.from_dict(heap_scene(rep, n))
            g = 9.81
            bound = 1e-3 * float(sim.particles.mass.mean()) * g * float(sim.particles.r_bound.mean()) * n
            steps = 0
            while steps < 600_000:
                sim.run(1000)
                steps += 1000
                if steps > 20_000 and sim.energy()["kinetic"] < bound:
                    break
            row = dict(part="heap", representation=rep, members=sim.clump.k if sim.clump else 0, cases=n,
                       angle_of_repose=angle_of_repose(sim), steps=steps, coordination=coordination(sim))
            append_rows(out, [dict(row, **metadata())], COLUMNS)
            bar.note(f"heap {rep}: angle of repose {row['angle_of_repose']:.1f} deg, {steps} steps, "
                     f"{time.perf_counter() - t0:.0f} s")
            bar.update(k)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--part", default="all", choices=("contacts", "bed", "heap", "all"))
    ap.add_argument("--out", default=str(study_csv("representation")))
    ap.add_argument("--only", default=None, help="comma-separated representations (heap part)")
    a = ap.parse_args()
    if a.part in ("contacts", "all"):
        contacts_part(a.out)
    if a.part in ("bed", "all"):
        bed_part(a.out)
    if a.part in ("heap", "all"):
        heap_part(a.out, only=a.only.split(",") if a.only else None)


if __name__ == "__main__":
    main()
