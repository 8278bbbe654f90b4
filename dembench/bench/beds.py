"""Settled beds: the packed state every timing point starts from, deposited once and cached as HDF5.

The paper times steps on a packed bed (≈ 3-4 contacts per particle). Protocol (version BED_PROTOCOL):
1. n particles of the paper's material and sizes (radius or major semi-axis 1.0-1.4 mm, E = 45 GPa,
   nu = 0.25, mu = 0.5, rho = 2650, restitution 0.5) on a simple-cubic lattice (spacing 1.05 largest
   diameters, random jitter) filling a square column of k x k sites, k = ceil(n^(1/3)), walls on all faces.
2. Settle under gravity through the STAGES: first with the Young's modulus softened 100 times (so the
   time step, 0.2 of each stage's critical step, is 10 times longer while the bed falls), then stiffened
   10 times per stage with Cundall local damping 0.3 absorbing the energy each stiffening releases,
   and last at the real modulus with no local damping: the scene the timings run. Each stage runs until
   the mean kinetic energy per particle is below KE_BOUND * m g r (means over particles) and the
   unbalanced force (mean net force / mean contact force) is below UNBALANCED_BOUND: static equilibrium.
   Contacts hold the Hertz radius of their first touch (BED_HERTZ_RADIUS, the law protocol 1 was made
   with): a bed's scene, shipped, cached or new, carries it, so the timings run that law too.
   (A single jump from soft to stiff would release the soft overlaps' energy times the stiffening
   factor and blow the bed apart.)
3. Beds of more than TILE_MAX particles are not deposited whole (a 20,000-ellipsoid column takes hours on
   one core): the settled bed of ceil(n / k^2) particles is laid out k x k times side by side (k the
   smallest with n / k^2 <= TILE_MAX), every other copy mirrored so each seam is a plane of symmetry where
   a wall was (a plain translated copy would leave the particles that leaned on a wall with nothing to lean
   on, and they creep down the seam), the highest particles beyond n taken off the top, and the whole settled
   again through the last two STAGES, to the kinetic energy bound and an unbalanced force below
   TILED_UNBALANCED_BOUND: the seams' last relaxation from 0.05 to 0.01 takes ~10^5 steps, and is undone
   anyway each time a bed is loaded (the tangential springs are not stored, so every bed, tiled or not,
   starts a timing run near 0.5 and relaxes by micro-slips while it is timed).
Protocol PAPER_CODE_PROTOCOL (2) is the paper code's deposition instead (ParaEllip3d's generateParticle and
deposit with its reference input, ../shared/research/contact.md section 1.7), for beds like the paper's:
the same k x k column, bodies on the sites (no jitter) of a lattice of spacing exactly the largest diameter,
random orientations, major semi-axes from the reference input's five sieves drawn as that code
draws them (PAPER_CODE_SIEVES, discrete), the real modulus from the start, its contactDamp 0.55 on the Hertz
tangent stiffness (restitution 0.25 here; this engine also damps the tangential motion, which it does not),
no local damping, gravity amplified PAPER_CODE_GRAVITY times, run until
the translational kinetic energy has fallen PAPER_CODE_DECADES decades below its peak. The bed's scene keeps
that gravity, so it is timed as the paper code's deposition ran, packed under its own load: set back to g,
the bed springs loose (the 10 g overlaps release) and its coordination fell from 3.44 to 0.96 in the first
1,000 steps, recovering only over ~10^4 (150 ellipsoids). Translational, not total: spins about a contact
normal meet no twisting resistance in either code and kept a loose bed's total kinetic energy within 2.5
decades of its peak after 400,000 steps (60 ellipsoids), while the positions stopped changing long before.
(Both measured with restitution 0.126, before the damping was corrected to the paper code's.)
Such a bed is not in static equilibrium (protocol 1's bounds); it is what the paper's timings ran on.
A deposition saves a checkpoint beside the bed's file (Checkpoint) at each stage's start and every
CHECKPOINT_SECONDS: an interrupted one resumes there and ends bit-identical to one never interrupted.
Beds are keyed by (shape, n, seed, protocol) and stored with their provenance (steps, time, coordination
number, packing fraction, host, version).
"""
from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from ..config import scene_from_dict
from ..io.cache import cache_root
from ..io.hdf5 import read_particles, write_particles
from ..io.meta import git_commit, metadata
from ..particles import Particles, expand_axes
from ..progress import Progress
from ..quaternion import from_matrix, matrices, multiply
from ..simulation import Simulation
from . import shipped_beds
from ..shapes.registry import SHAPES, shape_named
from .bed_physics import (DEPOSITION_RESOLVER, PAPER_CODE_DAMPING_RATIO, PAPER_MATERIAL, bed_statistics,
                          paper_code_restitution)

BED_PROTOCOL = 1                        # the default: staged settling to static equilibrium
PAPER_CODE_PROTOCOL = 2                 # the paper code's deposition
PAPER_CODE_BEDS = 3                     # the paper code's own settled beds, imported (bench/paper_code_beds.py)
PROTOCOLS = {BED_PROTOCOL: "settled to static equilibrium (E/1000 to E, then undamped)",
             PAPER_CODE_PROTOCOL: "the paper code's deposition (10 g, real E, until the translational kinetic "
                                  "energy falls 3 decades; timed at 10 g)",
             PAPER_CODE_BEDS: "the paper code's own settled beds (ParaEllip3d's files, imported; timed at 1 g)"}
BED_HERTZ_RADIUS = "first-touch"        # scene key hertz_radius of every protocol's beds (physics/forces.py)
STAGES = ((1000.0, 0.0), (100.0, 0.3), (10.0, 0.3), (1.0, 0.3), (1.0, 0.0))   # (modulus divisor, local damping)
DT_FRACTION = 0.2
KE_BOUND = 1e-3
UNBALANCED_BOUND = 0.01
TILED_UNBALANCED_BOUND = 0.05
MAX_STEPS = 400_000
PAPER_CODE_MAX_STEPS = 2_000_000        # protocol 2 runs at the real modulus: 268,000 steps for 150 ellipsoids
CHECKPOINT_SECONDS = 300.0
TILE_MAX = 5000
# nominal semi-axes; sizes spread +-1/6: radius or major semi-axis 1.0-1.4 mm; ellipsoids b/a = 0.8,
# c/a = 0.6 (the paper code's reference input); poly-ellipsoids (a+, a-, b+, b-, c+, c-) = a (1, 0.8,
# 0.8, 0.6, 0.6, 0.5) (our choice: the paper gives no dimensions); non-spheres deposited with `support`
# 0.8, 0.6, 0.6, 0.5) (our choice: the paper gives no dimensions); any other shape its Shape.bed_axes
SHAPE_AXES = {s.name: list(s.bed_axes) for s in SHAPES if s.bed_axes}
SIZE_SPREAD = 1.0 / 6.0
LATTICE_SPACING = 1.05
# protocol 2: the reference input's sieves (major semi-axis m, fraction passing), drawn discretely; its
# gravity amplification, contactDamp (times 2 sqrt(m* k_n), k_n the Hertz tangent stiffness) and stopping rule
PAPER_CODE_SIEVES = ((1.0e-3, 0.1), (1.15e-3, 0.3), (1.2e-3, 0.6), (1.3e-3, 0.8), (1.4e-3, 1.0))
PAPER_CODE_GRAVITY = 10.0
PAPER_CODE_DECADES = 3.0


def cache_dir() -> Path:
    """The folder deposited beds are cached in: <cache root>/beds (io.cache.cache_root)."""
    return cache_root() / "beds"


def bed_scene(shape: str, n: int, seed: int, search: str = "cells", softening: float = 1.0,
              local_damping: float = 0.0, protocol: int = BED_PROTOCOL, gravity_factor: float = 1.0) -> dict:
    """The bed's scene as a dict: box, material (modulus divided by `softening`), generator (protocol 2:
    the paper code's sieves, spacing and damping), gravity times `gravity_factor`; dt is set to 0.2 of the
    critical step."""
    if shape not in SHAPE_AXES:
        raise ValueError(f"shape = {shape!r}: allowed: {', '.join(SHAPE_AXES)}")
    if protocol not in PROTOCOLS:
        raise ValueError(f"protocol = {protocol!r}: allowed: {', '.join(map(str, PROTOCOLS))}")
    if protocol == PAPER_CODE_BEDS:
        raise ValueError(f"protocol = {PAPER_CODE_BEDS}: the paper code's own beds are imported "
                         "(bench/paper_code_beds.py), not deposited: they have no deposition scene")
    paper_code = protocol == PAPER_CODE_PROTOCOL
    axes = SHAPE_AXES[shape]
    if paper_code:                       # the sieves give the major semi-axis; the others keep their ratios
        axes = [a * PAPER_CODE_SIEVES[-1][0] / axes[0] for a in axes]
    s = shape_named(shape)
    reach = s.reach_of(expand_axes(axes), s.form_of(dict(s.bed_keys)))
    spacing = (2.0 * reach if paper_code else LATTICE_SPACING * 2.0 * reach * (1.0 + SIZE_SPREAD))
    k = max(math.ceil(n ** (1.0 / 3.0)), 1)
    layers = math.ceil(n / (k * k))
    width = k * spacing
    height = (layers + 1) * spacing
    material = dict(PAPER_MATERIAL)
    material["youngs_modulus"] /= softening
    sizes = ({"gradation": [list(sieve) for sieve in PAPER_CODE_SIEVES], "sieving": "discrete", "spacing": 1.0,
              "jitter": 0.0}
             if paper_code else {"size_spread": SIZE_SPREAD, "spacing": LATTICE_SPACING})
    if paper_code:
        material["restitution"] = paper_code_restitution()
    scene = {"dt": 1.0, "steps": 0, "gravity": [0.0, 0.0, -9.81 * gravity_factor], "search": search,
             "seed": seed, "resolver": DEPOSITION_RESOLVER[shape],
             "material": material, "allow_unstable": True, "local_damping": local_damping,
             "hertz_radius": BED_HERTZ_RADIUS,
             "box": {"lo": [0.0, 0.0, 0.0], "hi": [width, width, height]},
             "generate": {"shape": shape, "count": n, "axes": list(axes), **sizes,
                          **dict(s.bed_keys)}}
    probe = Simulation.from_dict(scene)
    scene["dt"] = DT_FRACTION * probe.critical.dt
    scene["allow_unstable"] = False
    return scene


def unbalanced_force(sim: Simulation) -> float:
    """Mean net force on a particle over the mean contact normal force (the usual quasi-static
    equilibrium measure; Yade's unbalancedForce). inf when there are no contacts."""
    fn = np.concatenate([sim.contacts.fn[: sim.contacts.count], sim.wall_contacts.fn[: sim.wall_contacts.count]])
    if fn.size == 0 or fn.mean() == 0.0:
        return float("inf")
    return float(np.sqrt((sim.f ** 2).sum(axis=1)).mean() / fn.mean())


# A bed timed as settled must rest on its floor: with the tangential springs reset (a loaded bed stores
# none), the floor's normal forces carry the bed's weight within this band (a settled bed: 0.8-1.2; a bed
# lifted off its floor: 0). Its stored velocities: kinetic energy under protocol 1's KE_BOUND.
SUPPORT_BAND = (0.5, 1.5)


def settled_state(scene: dict, particles: Particles) -> dict:
    """Whether the bed (scene dict, Particles) is at rest as loaded, measured: settled_ke, its kinetic
    energy over protocol 1's bound KE_BOUND n m g r (means over bodies; <= 1 settled); settled_support, the
    floor's (z-) normal force over the bed's weight, from one force evaluation at the stored state (in
    SUPPORT_BAND settled); settled, both. Outside the timed steps."""
    sim = Simulation(scene_from_dict(dict(scene, allow_unstable=True)), particles.copy())
    sim.run(0)
    p = sim.particles
    g = float(np.linalg.norm(sim.g))
    bound = KE_BOUND * float(p.mass.mean()) * g * float(p.r_bound.mean()) * p.n
    ke = sim.energy()["kinetic"] / bound if bound > 0 else float("inf")
    wc = sim.wall_contacts
    names = list(sim.walls.names)
    floor = names.index("z-") if "z-" in names else -1
    held = float(wc.fn[: wc.count][wc.j[: wc.count] == floor].sum()) if floor >= 0 else 0.0
    weight = float(p.mass.sum()) * g
    support = held / weight if weight > 0 else float("nan")
    ok = bool(ke <= 1.0 and SUPPORT_BAND[0] <= support <= SUPPORT_BAND[1])
    return {"settled_ke": float(ke), "settled_support": support, "settled": ok}


def check_settled(scene: dict, particles: Particles, shape: str, n: int, seed: int, protocol: int) -> dict:
    """settled_state of a bed about to be timed; a bed of protocol 1 or 2 (settled by dembench: shipped, cached
    or tiled) that is not at rest is refused (InputError naming the bed and both measures); the paper code's
    imported beds are measured and recorded, not refused."""
    from ..validate import InputError

    state = settled_state(scene, particles)
    if not state["settled"] and protocol != PAPER_CODE_BEDS:
        raise InputError(f"the {shape} bed of {n} bodies (seed {seed}, protocol {protocol}) is not at rest: kinetic "
                         f"energy {state['settled_ke']:.3g} of its bound, its floor holds {state['settled_support']:.3g} "
                         f"of its weight (allowed: <= 1 and {SUPPORT_BAND[0]}-{SUPPORT_BAND[1]}); delete the cached "
                         "bed (dembench beds list) to deposit it again")
    return state


CHUNK = 500        # steps between two looks at a deposition stage's stopping rule (and its checkpoints)


def _run_until(sim: Simulation, log, label: str, look, max_steps: int, checkpoint=None) -> tuple[int | None, str]:
    """Run `sim` CHUNK steps at a time until look() -> (done, words) says done, at least two chunks; after each
    chunk `checkpoint(sim)` (when given) may save it. A bar with the words on a terminal, one line when the
    stage ends. Returns (steps, counting those of a restored `sim`, or None when max_steps ran out; the last
    words)."""
    steps = sim.step_count                        # a stage starts at step 0; a resumed one where it was saved
    words = ""
    with Progress(None, label, unit="steps", echo=log) as bar:
        while steps < max_steps:
            sim.run(CHUNK)
            steps += CHUNK
            done, words = look()
            bar.update(steps, f"{label}: {words}")
            if done and steps >= 2 * CHUNK:
                bar.stage(f"  {label}: {words}; done in {steps:,} steps, {time.perf_counter() - bar.t0:.0f} s")
                return steps, words
            if checkpoint is not None:
                checkpoint(sim)
    return None, words


def _settle(sim: Simulation, log, label: str, unbalanced_bound: float = UNBALANCED_BOUND,
            checkpoint=None) -> int:
    """Protocol 1's rule: run until the mean kinetic energy per particle is below KE_BOUND m g r and the
    unbalanced force is below `unbalanced_bound`; returns the steps taken (counting those of a restored
    `sim`)."""
    p = sim.particles
    g = float(np.linalg.norm(sim.g))
    bound = KE_BOUND * float(p.mass.mean()) * g * float(p.r_bound.mean()) * p.n

    def look():
        ke, unbalanced = sim.energy()["kinetic"], unbalanced_force(sim)
        return (ke < bound and unbalanced < unbalanced_bound,
                f"KE/bound {ke / bound:.2g}, unbalanced {unbalanced:.2g}/{unbalanced_bound:g}")

    steps, words = _run_until(sim, log, label, look, MAX_STEPS, checkpoint)
    if steps is None:
        raise RuntimeError(f"bed did not settle in {MAX_STEPS} steps ({label}): {words}")
    return steps


def _fall(sim: Simulation, log, label: str, memory: dict, checkpoint=None, max_steps: int = PAPER_CODE_MAX_STEPS) -> int:
    """Protocol 2's rule: run until the translational kinetic energy is PAPER_CODE_DECADES decades below its
    peak over the deposition (memory["peak"], J, kept in checkpoints); returns the steps taken (counting
    those of a restored `sim`)."""
    factor = 10.0 ** -PAPER_CODE_DECADES

    def look():
        ke = sim.energy()["translational"]
        memory["peak"] = max(memory.get("peak", 0.0), ke)
        fallen = math.log10(memory["peak"] / ke) if ke > 0 else math.inf
        return ke <= factor * memory["peak"], f"translational kinetic energy {fallen:.2f} decades below its peak"

    steps, words = _run_until(sim, log, label, look, max_steps, checkpoint)
    if steps is None:
        raise RuntimeError(f"bed did not come to rest in {max_steps} steps ({label}): {words}, not the "
                           f"{PAPER_CODE_DECADES:g} of protocol 2")
    return steps


class Checkpoint:
    """A deposition's progress, saved to <bed>.partial.h5 (a snapshot, io/snapshot.py: particles, forces,
    contact history) at each stage's start and every CHECKPOINT_SECONDS, so an interrupted deposition
    resumes where it was and ends with the bits it would have had. A checkpoint is resumed only by the
    same clean commit (another one, or uncommitted changes, may step differently) for the same bed; otherwise
    it is started over."""

    def __init__(self, bed: Path, key: dict, log):
        self.path = bed.with_name(bed.stem + ".partial.h5")
        self.key, self.log = dict(key, git=git_commit()), log
        self.t_last = time.perf_counter()
        self.t_start, self.seconds_before = self.t_last, 0.0
        self.stage, self.steps = 0, []
        self.memory = {}            # what a stopping rule carries across stages (protocol 2: the peak)

    def resume(self):
        """(stage, its Particles, state) of a checkpoint this deposition can continue, else None (and an
        unusable one is deleted, saying why). Sets the stage steps and the seconds already spent."""
        from ..io.hdf5 import SnapshotError
        from ..io.snapshot import read_snapshot

        if not self.path.exists():
            return None
        try:
            particles, state, attrs = read_snapshot(self.path)
            done = attrs["deposition"]
        except (SnapshotError, OSError, KeyError) as exc:
            self.log(f"  checkpoint {self.path} unreadable ({exc}): starting over")
            self.path.unlink()
            return None
        if done["key"] != self.key or self.key["git"].endswith("+"):
            why = (f"is of {done['key']}, not {self.key}" if done["key"] != self.key else
                   "was saved by uncommitted code (a commit ending in +), which may have changed since")
            self.log(f"  checkpoint {self.path} {why}: starting over")
            self.path.unlink()
            return None
        self.stage, self.steps, self.seconds_before = done["stage"], list(done["steps"]), done["seconds"]
        self.memory.update(done.get("memory", {}))
        self.log(f"  resuming from {self.path}: stage {self.stage + 1} of the deposition, step "
                 f"{int(state['step']):,} ({self.seconds_before / 60:.1f} min of work kept)")
        return self.stage, particles, state

    def seconds(self) -> float:
        """Seconds of work on the deposition so far, those before a resume included."""
        return self.seconds_before + time.perf_counter() - self.t_start

    def save(self, sim: Simulation, stage: int, steps: list[int]):
        """Writes the checkpoint: `sim`'s snapshot with the deposition's key, `stage`, its `steps`, seconds and
        memory; the next is due CHECKPOINT_SECONDS after this one."""
        from ..io.snapshot import write_snapshot

        self.stage, self.steps = stage, list(steps)
        write_snapshot(self.path, sim, {"deposition": {"key": self.key, "stage": stage, "steps": self.steps,
                                                        "seconds": self.seconds(), "memory": self.memory}})
        self.t_last = time.perf_counter()

    def __call__(self, sim: Simulation):
        if time.perf_counter() - self.t_last >= CHECKPOINT_SECONDS:
            self.save(sim, self.stage, self.steps)


def _run_stages(stages, start, checkpoint: Checkpoint | None, log) -> tuple[Simulation, list[int], float]:
    """Settle through `stages` ((scene dict, label, rule) each: rule(sim, checkpoint) runs the stage to its
    end and returns the steps taken); the first stage's simulation is
    start(scene dict), each next one continues from the last one's particles; from a checkpoint when there
    is one to resume. Returns the last simulation, the steps of each stage and the seconds spent in all."""
    t0 = time.perf_counter()
    resumed = checkpoint.resume() if checkpoint is not None else None
    first, steps = (resumed[0], checkpoint.steps) if resumed else (0, [])
    sim = None
    for k in range(first, len(stages)):
        scene, label, rule = stages[k]
        if resumed and k == first:
            sim = Simulation(scene_from_dict(scene), resumed[1]).restore(resumed[2])
        else:
            sim = start(scene) if sim is None else Simulation(scene_from_dict(scene), sim.particles)
            if checkpoint is not None:
                checkpoint.save(sim, k, steps)
        steps.append(rule(sim, checkpoint))
    return sim, steps, checkpoint.seconds() if checkpoint is not None else time.perf_counter() - t0


def _static(scene: dict, label: str, bound: float, log) -> tuple:
    """A protocol-1 stage for _run_stages: its scene, label, and the static-equilibrium rule (_settle)."""
    return scene, label, lambda sim, checkpoint: _settle(sim, log, label, bound, checkpoint)


def deposit(shape: str, n: int, seed: int, log=None, bed: Path | None = None,
            protocol: int = BED_PROTOCOL) -> tuple[dict, Particles, dict]:
    """Build a settled bed from scratch (the protocols of this module's docstring); with `bed` (the file it
    will be cached in), checkpointed beside it and resumed from there."""
    checkpoint = (Checkpoint(bed, {"bed": bed.name, "protocol": protocol}, log or (lambda m: None))
                  if bed is not None else None)
    if protocol == PAPER_CODE_PROTOCOL:
        memory = checkpoint.memory if checkpoint is not None else {}
        label = f"{PAPER_CODE_GRAVITY:g} g, real E"
        stages = [(bed_scene(shape, n, seed, protocol=protocol, gravity_factor=PAPER_CODE_GRAVITY), label,
                   lambda sim, cp: _fall(sim, log, label, memory, cp))]
        described = [[PAPER_CODE_GRAVITY, label]]
    else:
        stages = [_static(bed_scene(shape, n, seed, softening=softening, local_damping=damping),
                          f"E/{softening:g}, local damping {damping:g}", UNBALANCED_BOUND, log)
                  for softening, damping in STAGES]
        described = STAGES
    sim, steps, seconds = _run_stages(stages, Simulation.from_dict, checkpoint, log)
    info = {"shape": shape, "n": n, "seed": seed, "protocol": protocol, "stages": described,
            "stage_steps": steps, "dt": stages[-1][0]["dt"], "build_seconds": seconds,
            **bed_statistics(sim), **metadata()}
    if protocol == PAPER_CODE_PROTOCOL:           # the stopping rule's record: J, the peak and the end
        info["translational_peak"] = memory["peak"]
        info["translational_end"] = sim.energy()["translational"]
    return stages[-1][0], sim.gather(), info


def mirrored(p: Particles, axis: int, density: float) -> Particles:
    """The mirror images of bodies p in the plane x[axis] = 0: centres, velocities and spins reflected,
    each body's shape frame M -> P M F (P the world reflection, F the shape frame's x reflection, so M stays a
    rotation) with its x half-axes a+, a- swapped (the mirror of a poly-ellipsoid's octants)."""
    P = np.ones(3)
    P[axis] = -1.0
    M = matrices(multiply(p.q, p.shape_q)) * P[None, :, None] * np.array([-1.0, 1.0, 1.0])[None, None, :]
    q = np.array([from_matrix(m) for m in M])
    axes = p.axes[:, [1, 0, 2, 3, 4, 5]]
    return Particles.build(p.id, axes, p.x * P, density, v=p.v * P, w=-(p.w * P), q=q)


def mirror_copies(scene: dict, tile: Particles, kx: int, ky: int) -> tuple[dict, Particles]:
    """(scene, bodies) of kx x ky copies of the bed `tile` (its scene's box) side by side in x and y, every
    other copy mirrored so each seam is a plane of symmetry where a wall was; the box grows to hold them
    all, ids run 0..n-1 copy by copy (x-major)."""
    lo, hi = np.asarray(scene["box"]["lo"], float), np.asarray(scene["box"]["hi"], float)
    width = hi - lo
    density = scene["material"]["density"]
    copies = []
    for a in range(kx):
        for b in range(ky):
            c = tile.copy()
            for axis, flip in ((0, a % 2), (1, b % 2)):
                if flip:
                    c.x[:, axis] -= lo[axis] + width[axis]
                    c = mirrored(c, axis, density)
                    c.x[:, axis] += lo[axis]
            c.x += np.array([a * width[0], b * width[1], 0.0])
            copies.append(c)
    whole = Particles.concat(copies)
    whole.id = np.arange(whole.n, dtype=np.int64)
    box = {"lo": lo.tolist(), "hi": (lo + width * np.array([kx, ky, 1.0])).tolist()}
    return dict(scene, box=box, generate=dict(scene["generate"], count=whole.n)), whole


def replica_layout(copies: int) -> tuple[int, int]:
    """(px, py), px >= py, px py = copies, as near square as the factors allow (1 -> 1x1, 2 -> 2x1,
    4 -> 2x2, 8 -> 4x2, 16 -> 4x4, 6 -> 3x2)."""
    py = max(d for d in range(1, math.isqrt(copies) + 1) if copies % d == 0)
    return copies // py, py


def replicated_bed(shape: str, cg: int, copies: int, seed: int = 1, log=None,
                   protocol: int = BED_PROTOCOL) -> tuple[dict, Particles, dict]:
    """(scene dict, Particles, info) of a weak-scaling bed with the same work on every rank: `copies`
    mirror copies (mirror_copies) of the settled bed of cg bodies, px x py of them (replica_layout), not
    settled again. The block grid (px, py, 1) (info["grid"]) over the box itself (info["blocks"], the box's lo
    and hi: the seams are its block faces) gives each rank exactly one copy; blocks over the centres' bounding
    box would not, since a tile's gaps to its two walls differ.
    At a seam two mirror images touch where each touched the wall, with twice the wall overlap under the
    pair law instead of the wall's, so the seams relax over the warm-up steps; that, and a wall contact
    becoming a pair across a seam, are the work by which a rank differs from the one-rank bed.
    Built in memory when a point needs it (nothing to ship or deposit beyond the cg bed)."""
    scene, tile, info = settled_bed(shape, cg, seed, log=log, protocol=protocol)
    px, py = replica_layout(copies)
    if copies == 1:
        return scene, tile, dict(info, replicas=[1, 1], grid=[1, 1, 1], blocks=[scene["box"]["lo"], scene["box"]["hi"]])
    scene, whole = mirror_copies(scene, tile, px, py)
    info = dict(info, n=whole.n, replicas=[px, py], grid=[px, py, 1], blocks=[scene["box"]["lo"], scene["box"]["hi"]],
                tile_n=cg)
    return scene, whole, info


def tiled(shape: str, n: int, seed: int, log=None, cache: Path | None = None, shipped: bool = True,
          bed: Path | None = None) -> tuple[dict, Particles, dict]:
    """A bed of n > TILE_MAX particles from k x k copies of a settled smaller one (protocol step 3); with
    `bed`, its settling checkpointed beside that file (deposit())."""
    t0 = time.perf_counter()
    k = math.ceil(math.sqrt(n / TILE_MAX))
    base = math.ceil(n / (k * k))
    scene, tile, _ = settled_bed(shape, base, seed, log=log, cache=cache, shipped=shipped)
    scene, whole = mirror_copies(scene, tile, k, k)
    keep = np.sort(np.argsort(whole.x[:, 2] + whole.r_bound, kind="stable")[:n])    # the top ones taken off
    particles = whole.take(keep)
    particles.id = np.arange(n, dtype=np.int64)
    scene = dict(scene, generate=dict(scene["generate"], count=n))
    stages = [_static(dict(scene, local_damping=damping), f"{k}x{k} tiles of {base}, local damping {damping:g}",
                      TILED_UNBALANCED_BOUND, log) for _, damping in STAGES[-2:]]
    checkpoint = (Checkpoint(bed, {"bed": bed.name, "protocol": BED_PROTOCOL, "tiles": [k, base]},
                             log or (lambda m: None)) if bed is not None else None)
    prepared = time.perf_counter() - t0                   # the tile (read, or deposited) and its copies
    sim, steps, seconds = _run_stages(stages, lambda sc: Simulation(scene_from_dict(sc), particles), checkpoint, log)
    info = {"shape": shape, "n": n, "seed": seed, "protocol": BED_PROTOCOL, "tiles": [k, k], "tile_n": base,
            "unbalanced_bound": TILED_UNBALANCED_BOUND,
            "stages": STAGES[-2:], "stage_steps": steps, "dt": scene["dt"],
            "build_seconds": prepared + seconds,
            **bed_statistics(sim), **metadata()}
    return scene, sim.gather(), info


def deposit_estimate(shape: str, n: int, cache: Path, shipped: bool = True, protocol: int = BED_PROTOCOL) -> str:
    """How long depositing (or tiling) a bed of n bodies should take, from the largest deposited (not tiled)
    bed of the same shape, shipped or in `cache`, no larger than n (its recorded build time, scaled by
    n^(4/3): bodies times the settling steps, which grow with the column's height), in words."""
    import h5py

    if n > TILE_MAX:
        return f"tiled from a settled bed of at most {TILE_MAX:,} and settled again: tens of minutes"
    known = [(b["n"], b["deposited"]["build_seconds"]) for b in shipped_beds.manifest().values()
             if shipped and b["shape"] == shape and b["protocol"] == protocol and not b["deposited"].get("tiles")]
    for p in cache.glob(f"{shape}-n*-p{protocol}.h5"):
        try:
            with h5py.File(p, "r") as h:
                info = json.loads(h.attrs["info"])
        except (OSError, KeyError, ValueError):
            continue
        if not info.get("tiles"):
            known.append((info["n"], info.get("build_seconds")))
    known = [(m, t) for m, t in known if t and m <= n]
    if not known:
        return "no estimate (no smaller bed of this shape deposited here yet); tens of minutes from 5,000 bodies"
    m, t = max(known)
    seconds = t * (n / m) ** (4.0 / 3.0)
    return (f"about {seconds / 60:.0f} min (a {m:,}-body bed took {t / 60:.1f} min)" if seconds >= 90
            else f"about {seconds:.0f} s")


CHECK_BEFORE_MB = 200          # cached beds up to this size are read and checked before a sweep starts


def check_cached(needed, cache: Path | None = None):
    """Read and check (io/hdf5.check_particles: dtypes, finiteness, ids, kinds, quaternions) every cached bed
    of `needed` (to_deposit's tuples) that is not shipped, up to CHECK_BEFORE_MB each, so that a damaged
    one stops a sweep before anything is written (read_cached's error); larger ones are checked when their
    point reads them."""
    cache = cache or cache_dir()
    for shape, n, seed, protocol in sorted({tuple(b) + (BED_PROTOCOL,) * (4 - len(b)) for b in needed}):
        path = cache / shipped_beds.bed_file(shape, n, seed, protocol)
        if shipped_beds.find(shape, n, seed, protocol) is not None or not path.is_file():
            continue
        if path.stat().st_size > CHECK_BEFORE_MB * 2 ** 20:
            continue
        read_cached(path)


def read_cached(path: Path) -> tuple[Particles, dict]:
    """(particles, attributes) of a cached bed file, checked as every particle file is (io/hdf5); a damaged
    one: validate.InputError, one line, saying to delete it."""
    from .. import validate

    try:
        return read_particles(path)
    except (OSError, KeyError, ValueError) as exc:
        said = str(exc) if str(path) in str(exc) else f"{path}: {exc}"
        raise validate.InputError(f"cached bed {said}: delete it to deposit it again") from None


def to_deposit(needed, cache: Path | None = None) -> list[str]:
    """Of the beds `needed` ((shape, n, seed) or (shape, n, seed, protocol) tuples), those neither shipped
    nor cached, each as "shape n (estimate)": what a job will deposit before it starts its own work."""
    cache = cache or cache_dir()
    out = []
    for shape, n, seed, protocol in sorted({tuple(b) + (BED_PROTOCOL,) * (4 - len(b)) for b in needed}):
        name = shipped_beds.bed_file(shape, n, seed, protocol)
        if shipped_beds.find(shape, n, seed, protocol) is None and not (cache / name).exists():
            which = "" if protocol == BED_PROTOCOL else f", protocol {protocol}"
            out.append(f"{shape} {n:,}{which} ({deposit_estimate(shape, n, cache, protocol=protocol)})")
    return out


def rebuild(shape: str, n: int, seed: int = 1, log=None, protocol: int = BED_PROTOCOL) -> tuple[dict, Particles, dict]:
    """Deposit (or tile) the bed afresh, whatever is shipped or cached, and cache it (replacing a cached one);
    a tiled bed's tile comes from the shipped set when it is there."""
    return _deposit_into(cache_dir() / shipped_beds.bed_file(shape, n, seed, protocol), shape, n, seed, log, "",
                         protocol=protocol)


def settled_bed(shape: str, n: int, seed: int = 1, log=None, cache: Path | None = None, shipped: bool = True,
                protocol: int = BED_PROTOCOL):
    """(scene dict, Particles, info) of the settled bed of `protocol`: the shipped one (dembench/data/beds,
    checked against its manifest), else the cached one, else deposited now (announced with an estimate) and
    cached. shipped=False: skip the shipped set (tests of deposition)."""
    if protocol not in PROTOCOLS:
        raise ValueError(f"protocol = {protocol!r}: allowed: {', '.join(map(str, PROTOCOLS))}")
    entry = shipped_beds.find(shape, n, seed, protocol) if shipped else None
    if entry is not None:
        scene, particles, info = shipped_beds.read(shipped_beds.SHIPPED_DIR / entry["file"], entry)
        return _protocol_law(scene), particles, info
    path = (cache or cache_dir()) / shipped_beds.bed_file(shape, n, seed, protocol)
    if path.exists():
        particles, attrs = read_cached(path)
        return _protocol_law(attrs["scene"]), particles, attrs["info"]
    return _deposit_into(path, shape, n, seed, log, ": not shipped (dembench beds list) and not cached", cache,
                         shipped, protocol)


def _check_deposit(path: Path, n: int):
    """Before a deposition starts: the bed's size within bounds and memory, and its cache folder writable
    (not a file, not read-only), so that minutes of work are not lost at the end (InputError, one line)."""
    from .. import validate
    from ..config import BYTES_PER_BODY
    from ..io.atomic import probe_writable

    validate.number("n", n, lo=2, hi=validate.MAX_BODIES, integer=True)
    validate.fits_in_memory("n", n, n * BYTES_PER_BODY, f"{BYTES_PER_BODY} bytes per body")
    why = probe_writable(path)
    if why:
        raise validate.InputError(f"the bed cache {path.parent} (DEMBENCH_CACHE) cannot be written ({why})")


def _protocol_law(scene: dict) -> dict:
    """The bed's scene with the contact law it was settled under (beds stored before the scene key existed
    were settled under BED_HERTZ_RADIUS)."""
    return dict(scene, hertz_radius=scene.get("hertz_radius", BED_HERTZ_RADIUS))


def _deposit_into(path: Path, shape: str, n: int, seed: int, log, why: str, cache: Path | None = None,
                  shipped: bool = True, protocol: int = BED_PROTOCOL):
    log = log or (lambda m: print(m, file=sys.stderr, flush=True))     # a deposition is never silent
    if protocol == PAPER_CODE_BEDS:
        from .paper_code_beds import SIZES

        raise ValueError(f"protocol = {PAPER_CODE_BEDS}: the paper code's own beds are imported, not deposited: "
                         f"shape = ellipsoid, seed = 1, n in {', '.join(map(str, SIZES))} (got {shape}, seed {seed}, "
                         f"n = {n})")
    if n > TILE_MAX and protocol != BED_PROTOCOL:
        raise ValueError(f"n = {n}: protocol {protocol} beds are deposited whole, up to {TILE_MAX:,} bodies "
                         f"(only protocol {BED_PROTOCOL} tiles larger ones)")
    _check_deposit(path, n)
    which = "" if protocol == BED_PROTOCOL else f", protocol {protocol}: {PROTOCOLS[protocol]}"
    log(f"depositing a {shape} bed of {n} particles (seed {seed}{which}) -> {path}{why}; "
        f"{deposit_estimate(shape, n, path.parent, shipped, protocol)}")
    scene, particles, info = (deposit(shape, n, seed, log, bed=path, protocol=protocol) if n <= TILE_MAX
                              else tiled(shape, n, seed, log, cache, shipped, bed=path))
    write_particles(path, particles, {"scene": scene, "info": info})
    path.with_name(path.stem + ".partial.h5").unlink(missing_ok=True)
    return scene, particles, info
