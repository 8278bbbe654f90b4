"""Run-time notices: one line each, printed by `dembench run` before it steps, when a scene's choice of
shape or resolver meets a limit measured in results/RESULTS.md (issue 10). A notice never stops a run
(the guards in simulation.py do that); it names the measured consequence and the cheaper or safer
choice."""
from __future__ import annotations

import math

import numpy as np

from .particles import ELLIPSOID, POLY_ELLIPSOID, Particles
from .shapes.yan2010 import PAPER_OVERLAP_QUANTUM

NEAR_SPHERE = 0.01        # ellipsoids whose axes all lie within this fraction of each other get a notice


def ellipsoid_spread(particles: Particles) -> float:
    """The largest a / c - 1 among the ellipsoids of `particles` (0 without ellipsoids)."""
    ax = particles.axes[particles.kind == ELLIPSOID][:, 0::2]
    return float((ax.max(axis=1) / ax.min(axis=1)).max()) - 1.0 if len(ax) else 0.0


def _sphere_saving() -> str:
    """How much cheaper a sphere pair resolves than an ellipsoid pair: the median of the gate's values."""
    import tomllib

    from .paths import REFERENCE

    try:
        data = tomllib.loads((REFERENCE / "baseline" / "ratios.toml").read_text())
        return f"~{data['ratios']['resolution_ellipsoid_over_sphere']['median']:.0f}x cheaper"
    except (OSError, KeyError, ValueError):
        return "far cheaper"


def near_sphere_notice(particles: Particles) -> str | None:
    """When every non-sphere of `particles` is an ellipsoid within NEAR_SPHERE of a sphere: spheres
    resolve far cheaper per candidate pair (dembench check's resolution_ellipsoid_over_sphere, the median of
    its recorded values) at a surface error below that fraction of the radius. None otherwise."""
    kinds = set(np.unique(particles.kind).tolist())
    if ELLIPSOID not in kinds or POLY_ELLIPSOID in kinds:
        return None
    spread = ellipsoid_spread(particles)
    if spread >= NEAR_SPHERE:
        return None
    count = int(np.count_nonzero(particles.kind == ELLIPSOID))
    return (f"notice: all {count} ellipsoids are within {100 * spread:.2g}% of spherical (largest axis ratio "
            f"{1 + spread:.4g}): as spheres (generate.shape = \"sphere\", the volume-equivalent radius) they "
            f"would resolve {_sphere_saving()} per pair, with surfaces off by at most {100 * spread:.2g}% of the "
            "radius")


def resolver_notices(sim) -> list[str]:
    """Notices for the resolver a simulation uses on its ellipsoids (`sim`: a built Simulation)."""
    p, name, out = sim.particles, sim.resolver.name, []
    ell = p.axes[p.kind == ELLIPSOID][:, 0::2]
    if name.startswith("yan2010") and ellipsoid_spread(p) > NEAR_SPHERE:
        out.append(f"notice: resolver = {name!r} takes the normal along the line between the two deepest points, "
                   "which is not the common normal of two ellipsoids: elastic impacts gained energy on 1:0.8:0.6 "
                   "ellipsoids and 1:1:0.1 disks (the energy guard stops them) and lost 22% on 1:0.1:0.1 needles "
                   "(results/impact.csv); 'support' conserves energy, ~10x cheaper")
    if name == "yan2010-f32-world":
        reach = float(np.abs(p.x).max()) if p.n else 0.0
        a = float(ell.min()) if len(ell) else float(p.r_bound.min())
        drift = 2.0 ** -24 * (reach / a) ** 2 * a / 2.0
        out.append(f"notice: resolver = 'yan2010-f32-world' (a study variant) misplaces surfaces by ~{drift:.1g} m "
                   f"at this scene's farthest body ({reach:.3g} m from the origin): resting grains explode where this "
                   "exceeds their overlap (results/bed_stability.csv)")
    elif name == "yan2010-f32":
        out.append("notice: resolver = 'yan2010-f32' (a study variant) misses or misjudges overlaps below ~1e-7 of "
                   "the smallest semi-axis (results/resolver_accuracy.csv)")
    if sim.scene.paper_thresholds:
        g = float(np.linalg.norm(sim.g))
        if g > 0.0 and p.n:
            k = int(np.argmin(p.mass))
            r = float(p.r_bound[k]) if p.kind[k] != ELLIPSOID else float(np.prod(p.axes[k, 0::2])) ** (1 / 3)
            rest = (float(p.mass[k]) * g / (4.0 / 3.0 * sim.law.e_star * math.sqrt(0.5 * r))) ** (2.0 / 3.0)
            if rest < PAPER_OVERLAP_QUANTUM:
                out.append(f"notice: paper_thresholds = true rounds overlaps to {PAPER_OVERLAP_QUANTUM:g} m, above the "
                           f"self-weight overlap of the lightest body (~{rest:.1g} m): resting contacts are lost "
                           "and chatter (results/resting.csv)")
    if sim.scene.hertz_radius == "local" and not sim.spheres_only:
        out.append("notice: hertz_radius = 'local' re-evaluates R* at the geometric depth every step, so elastic "
                   "contacts that roll make or lose energy (25-200x 'tracked' and 'first-touch' on a rocking "
                   "ellipsoid, results/hertz_radius_energy.csv); 'tracked' follows the curvature and keeps it")
    return out


def run_notices(sim) -> list[str]:
    """Every notice for a built Simulation, in print order."""
    sphere = near_sphere_notice(sim.particles)
    return ([sphere] if sphere else []) + resolver_notices(sim)
