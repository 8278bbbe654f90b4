"""The serial step loop with one timer per phase.

Step (velocity-Verlet form of central difference; `integrate` is timed as one phase of two halves):
    integrate   v += F/m dt/2; x += v dt
    neighbor    pairs = search.pairs(x, r_bound)             candidate pairs (bounding spheres overlap)
    resolution  contacts = resolve(pairs) and wall contacts   depth, normal, point, R*
    force       F = m g + contact forces (tangential springs carried in ContactHistory)
    integrate   v += F/m dt/2
A run that goes unstable raises InstabilityError naming the step, the particle and the reason.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from .config import Scene, SceneError, scene_from_dict, scene_from_toml
from .validate import MAX_STEPS, number
from .particles import CLUMP, SPHERE, Particles
from .shapes.clump import clump_ratios
from .shapes.registry import NAMES as KIND_NAMES
from .quaternion import matrices
from .physics import ContactHistory, ContactLaw, critical_time_step
from .physics.forces import HERTZ_RADIUS_LAWS, pair_forces, wall_forces
from .physics.integrate import kick, kick_drift, largest_travel, reset_forces
from .scene import build_particles, walls_of
from .search import make_strategy
from .search.verlet import VerletList
from .shapes import RESOLVERS, Contacts, WallList, default_resolver
from .shapes.contacts import rows_for
from .shapes.clump import clump_template
from .shapes.driver import SPHERES, ContactModel


@dataclass(frozen=True)
class System:
    """What every rank of a run must agree on about all its bodies, whatever each holds at a moment: the
    kinds present (they choose the contact model) and the clump template's key (None without clumps)."""
    kinds: frozenset
    clump_key: tuple | None

    @classmethod
    def of(cls, particles: Particles) -> "System":
        """What `particles` show: the kinds present and the clump template's key (clump_key)."""
        return cls(frozenset(np.unique(particles.kind).tolist()), clump_key(particles))


def clump_key(particles: Particles):
    """(ellipsoid ratios, members) of the scene's clumps, or None without clumps. All clumps of a scene
    share one template (shapes/clump.py); clumps mix with spheres only."""
    rows = np.nonzero(particles.kind == CLUMP)[0]
    if not len(rows):
        return None
    keys = {(clump_ratios(particles.axes[i]), int(particles.members[i])) for i in rows}
    if len(keys) > 1:
        raise SceneError(f"clumps: {len(keys)} shapes in one scene ({sorted(keys)[:2]} ...); allowed: one "
                         "(the same axis ratios and members; sizes may differ)")
    others = set(np.unique(particles.kind).tolist()) - {SPHERE, CLUMP}
    if others:
        raise SceneError(f"clumps: mixed with {', '.join(KIND_NAMES[k] for k in sorted(others))}; allowed: "
                         "clumps with spheres only")
    return keys.pop()

def scene_resolver(scene: Scene, kinds: set):
    """The RESOLVERS entry the scene's bodies (their `kinds`) are resolved with; SceneError when the scene
    names one that cannot resolve them."""
    resolver = RESOLVERS[scene.resolver or default_resolver(kinds)]
    if not kinds <= set(resolver.kinds):
        shapes = ", ".join(KIND_NAMES[k] for k in sorted(kinds - set(resolver.kinds)))
        raise SceneError(f"resolver = {resolver.name!r}: cannot resolve {shapes} (allowed for this scene: "
                         f"{', '.join(n for n, r in RESOLVERS.items() if kinds <= set(r.kinds))})")
    return resolver


PHASES = ("neighbor", "resolution", "force", "integrate")
# MPI communication, timed apart from the phases: halo refresh and exchange, migration (with the relayout's
# buffers), the step's one reduction (largest displacement and the finite check; the wait for the slowest
# rank lands here), and gathers to rank 0 (output; outside the step)
COMM_PHASES = ("halo", "migration", "reduction", "gather")
ENERGY_CHECK_EVERY = 100      # steps between energy checks
# Nothing in a scene (fixed walls, gravity, dissipative contacts) adds energy, so a run whose total
# energy (kinetic + elastic + gravity) grows by more than this fraction of its energy scale (the kinetic
# and elastic energy it starts with plus the gravity drop of all its mass across the box) is unstable.
# An elastic gas's time-step error is 1e-4 of it at dt_crit (results/timestep.csv); the bounds this
# replaced (kinetic + elastic over 10x, then 2x the scale) let a disk gas at 4 dt_crit gain 3.7x its
# energy, and a bed 10 cm from the origin boil under yan2010-f32-world (results/RESULTS.md).
ENERGY_GAIN_FRACTION = 0.01


class InstabilityError(RuntimeError):
    """The run went unstable: `step`, `particle` (global id) and `reason` say where and why. `collective`:
    raised on every rank of an MPI run alike (so no rank is left waiting). The command line exits 3."""

    exit_code = 3

    def __init__(self, step: int, particle, reason: str, collective: bool = False):
        self.step, self.particle, self.reason, self.collective = step, particle, reason, collective
        super().__init__(f"unstable at step {step}, particle {particle}: {reason}")


def _one_rank(comm):
    """Raises SceneError when comm has several ranks: a Simulation is serial (parallel/simulation.py)."""
    if comm is not None and comm.Get_size() > 1:
        raise SceneError(f"comm: {comm.Get_size()} ranks given to Simulation; build a parallel run with "
                         "dembench.ParallelSimulation.from_dict(data, comm)")


class Simulation:
    """A DEM run of one scene. `particles` is the live state (rows may be reordered; `gather()` sorts by id).

    timers, cpu_timers: wall and process-CPU seconds per phase over all steps run (JIT is never included);
    wall_time / cpu_time: seconds of whole steps (phases plus the driver between them).
    counters: totals over the steps run of candidate pairs, contacts, wall contacts, pairs resolved by
    the other method because the resolver's own failed (fallbacks), pairs no method resolved, left out of
    the contacts (dropped; shapes/resolve.py), and search structure builds (search_builds: every step,
    except where a verlet list was reused).
    """

    def __init__(self, scene: Scene, particles: Particles, comm=None, system: System | None = None):
        """system: all the run's bodies' System (a parallel run gives every rank the same); default: that of
        `particles`."""
        if type(self) is Simulation:
            _one_rank(comm)
        system = system or System.of(particles)
        self.clump = clump_template(*system.clump_key) if system.clump_key else None
        self.members = self.clump.k if self.clump else 1     # contact slots per body and wall
        self.resolver = scene_resolver(scene, set(system.kinds))
        self.scene, self.particles, self.comm = scene, particles, comm
        self.n_owned = particles.n          # rows after n_owned are halo copies (MPI); serially none
        self.law = ContactLaw.from_material(scene.material)
        self.walls = walls_of(scene)
        self.search = make_strategy(scene.search, scene.skin)
        self.wall_list = WallList(self.walls, scene.skin)
        self._walls_follow_search = isinstance(self.search, VerletList)   # one displacement check for both
        n = particles.n
        self.contact_model = ContactModel(system.kinds, self.resolver, self.clump, scene.paper_thresholds, rows_for(n))
        self.wall_contacts = Contacts(max(n * self.walls.count, 1))
        self.history = ContactHistory(n, self.walls.count * self.members)
        self.f = np.zeros((n, 3))
        self.t = np.zeros((n, 3))
        self.g = np.asarray(scene.gravity, dtype=np.float64)
        self.time = 0.0
        self.step_count = 0
        self.timers = dict.fromkeys(PHASES, 0.0)
        self.cpu_timers = dict.fromkeys(PHASES, 0.0)   # process CPU time per phase
        self.wall_time = 0.0          # whole steps, phases and the driver between them
        self.comm_timers = dict.fromkeys(COMM_PHASES, 0.0)
        self.cpu_time = 0.0
        self.counters = {"steps": 0, "pairs": 0, "contacts": 0, "wall_contacts": 0, "fallbacks": 0,
                         "dropped": 0, "search_builds": 0}
        self.max_overlap = 0.0        # largest overlap / smaller radius seen
        self._elastic = 0.0
        self._primed = False
        self._warm = False
        self._inv_smallest2 = self._smallest_radii() ** -2.0   # (n,) m^-2, the travel guard's yardstick
        self.critical = self._critical_step()
        if scene.dt > self.critical.dt and not scene.allow_unstable:
            c = self.critical
            raise SceneError(f"dt = {scene.dt:.4g}: above the critical time step {c.dt:.4g} s (Rayleigh "
                             f"{c.rayleigh:.4g} s, Hertz limit {c.hertz:.4g} s at {c.speed:.3g} m/s); use "
                             f"dt <= {c.dt:.4g} (0.1-0.3 of it is typical) or set allow_unstable = true")
        self._energy_start = self._energy_scale = None

    @property
    def contacts(self) -> Contacts:
        """This step's particle-particle contacts (the contact model's)."""
        return self.contact_model.contacts

    @property
    def spheres_only(self) -> bool:
        """Whether every body is a sphere (the contact model's SPHERES mode)."""
        return self.contact_model.mode == SPHERES

    def contact_count(self) -> int:
        """Particle-particle contacts now."""
        return int(self.contacts.count)

    # ---- construction -------------------------------------------------------------------------
    @classmethod
    def from_dict(cls, data: dict, comm=None, name: str = "scene") -> "Simulation":
        """A run of the scene dict (a serial one; ParallelSimulation.from_dict for several ranks)."""
        return cls.from_scene(scene_from_dict(data, name=name), comm)

    @classmethod
    def from_toml(cls, path, comm=None) -> "Simulation":
        """A run of the scene TOML file at `path` (a serial one; ParallelSimulation.from_toml for several ranks)."""
        return cls.from_scene(scene_from_toml(path), comm)

    @classmethod
    def from_scene(cls, scene: Scene, comm=None) -> "Simulation":
        """A run of `scene`, its particles built from it (build_particles); SceneError when comm has several
        ranks."""
        _one_rank(comm)
        return cls(scene, build_particles(scene), comm=comm)

    def _critical_step(self):
        """Critical step of the smallest body: its smallest contact radius and its mass (physics.material)."""
        p = self.particles
        smallest = self._smallest_radii()
        k = int(np.argmin(smallest))
        speed = 2.0 * float(np.sqrt((p.v ** 2).sum(axis=1)).max()) if p.n else 0.0
        box = self.scene.box
        if box is not None:
            height = float(np.max(np.abs(np.asarray(box.hi) - np.asarray(box.lo))))
            speed += math.sqrt(2.0 * float(np.linalg.norm(self.g)) * height)
        return critical_time_step(float(smallest[k]), float(p.mass[k]), self.scene.material, self.law, speed)

    def _smallest_radii(self) -> np.ndarray:
        """(n,) m: each body's smallest semi-axis, a clump's its smallest member's radius."""
        p = self.particles
        smallest = p.axes.min(axis=1)
        if self.clump is not None:
            smallest = np.where(p.kind == CLUMP, float(self.clump.r.min()) * p.axes[:, 0], smallest)
        return smallest

    # ---- the step -------------------------------------------------------------------------------
    def _contacts_and_forces(self, reset: bool = True):
        """Neighbor estimate, resolution and forces at the current positions, each phase's wall and CPU
        time added to the timers. reset=False: f and t already hold gravity and zero (kick_drift set them)."""
        p, sc, law = self.particles, self.scene, self.law
        t0, c0 = time.perf_counter(), time.process_time()
        builds = self.search.builds
        pairs = self.search.pairs(p.x, p.r_bound, self.n_owned)
        t1, c1 = time.perf_counter(), time.process_time()
        built = self.search.builds - builds
        self.counters["search_builds"] += built
        con = self.contact_model.resolve(p, pairs)
        self.counters["fallbacks"] += self.contact_model.fallbacks
        self.counters["dropped"] += self.contact_model.dropped
        follows = self._walls_follow_search
        if follows and self.wall_list.skin is None:
            self.wall_list.skin = self.search.skin
        rows, n_rows = self.wall_list.rows(p.x, p.r_bound, self.n_owned, rebuild=built > 0 if follows else None)
        wcon = self.contact_model.resolve_walls(p, rows, n_rows, self.walls.normals, self.walls.offsets,
                                                self.wall_contacts)
        t2, c2 = time.perf_counter(), time.process_time()
        tangential = law.friction > 0.0
        track = tangential or not self.spheres_only     # springs, or R* held over a contact's life
        law_r = HERTZ_RADIUS_LAWS[sc.hertz_radius]
        h = self.history
        while True:
            if reset:
                reset_forces(self.f, self.t, p.mass, self.g, self.n_owned)
            reset = True                   # a retry with more history slots starts from scratch
            nc, npart, nspring, nrad, noff = h.next_buffers
            e_pair, need, worst, worst_c = pair_forces(
                p.id, p.x, p.v, p.w, p.mass, p.r_bound, self.n_owned, con.i, con.j, con.sub, con.depth, con.normal,
                con.point, con.radius, con.count, law.e_star, law.g_star, law.gamma, law.friction, sc.dt, tangential, track,
                law_r, h.count, h.partner, h.spring, h.radius, h.offset, nc, npart, nspring, nrad, noff, self.f, self.t,
                con.fn, con.ft)
            if need <= npart.shape[1]:
                break
            h.grow(2 * need)
        h.swap()
        e_wall, wworst, wworst_c = wall_forces(
            p.x, p.v, p.w, p.mass, p.r_bound, wcon.i, wcon.j, wcon.sub, self.members, wcon.depth, wcon.normal,
            wcon.point, wcon.radius, wcon.count, law.e_star, law.g_star, law.gamma, law.friction, sc.dt, tangential,
            law_r, self.step_count, h.wall_spring, h.wall_radius, h.wall_offset, h.wall_step, self.f, self.t, wcon.fn,
            wcon.ft)
        t3, c3 = time.perf_counter(), time.process_time()
        tm, cm = self.timers, self.cpu_timers
        tm["neighbor"] += t1 - t0
        tm["resolution"] += t2 - t1
        tm["force"] += t3 - t2
        cm["neighbor"] += c1 - c0
        cm["resolution"] += c2 - c1
        cm["force"] += c3 - c2
        self._elastic = e_pair + e_wall
        n_pairs, n_contacts = pairs.shape[0], con.count
        if self.n_owned < p.n:             # MPI: a pair with a halo row is counted on both ranks, half here
            n_pairs -= 0.5 * int(np.count_nonzero(pairs[:, 1] >= self.n_owned))
            n_contacts -= 0.5 * int(np.count_nonzero(con.j[:con.count] >= self.n_owned))
        self.counters["pairs"] += n_pairs
        self.counters["contacts"] += n_contacts
        self.counters["wall_contacts"] += wcon.count
        self._check_overlap(worst, worst_c, wworst, wworst_c)

    def _check_overlap(self, worst, worst_c, wworst, wworst_c):
        self.max_overlap = max(self.max_overlap, worst, wworst)
        limit = self.scene.max_overlap
        if worst <= limit and wworst <= limit:
            return
        p = self.particles
        if worst >= wworst:
            a, b = p.id[self.contacts.i[worst_c]], p.id[self.contacts.j[worst_c]]
            what, ratio = f"pair ({a}, {b})", worst
        else:
            a = p.id[self.wall_contacts.i[wworst_c]]
            what, ratio = f"wall {self.walls.names[self.wall_contacts.j[wworst_c]]}", wworst
        if self.step_count == 0:
            why = ("the bodies are placed overlapping at the start: move them apart (a [[particle]] position, "
                   "or the [generate] region's distance from the walls)")
        else:
            why = (f"time step {self.scene.dt:.3g} s too large for the impact speeds (critical "
                   f"{self.critical.dt:.3g} s)")
        self._fail(self.step_count, int(a), f"overlap {ratio:.3g} of the smaller radius in {what} exceeds "
                                            f"max_overlap = {limit:g}: {why}")

    def _check_travel(self, travel: float):
        """Stop when a body moved more than scene.max_travel of its smallest radius in the last drift
        (travel: the largest such fraction): a faster body can pass through another between two steps
        without ever touching it."""
        if travel > self.scene.max_travel:
            p, k = self.particles, self.n_owned
            speed2 = (p.v[:k] ** 2).sum(axis=1) + (p.w[:k] ** 2).sum(axis=1) * p.r_bound[:k] ** 2
            row = int(np.argmax(speed2 * self._inv_smallest2[:k]))
            self._fail(self.step_count, int(p.id[row]),
                       f"moved {travel:.3g} of its smallest radius in one step (max_travel = "
                       f"{self.scene.max_travel:g}): bodies this fast can pass through each other unseen; "
                       f"reduce dt = {self.scene.dt:.3g} s (critical {self.critical.dt:.3g} s) or the speeds")

    def _fail(self, step: int, particle: int, reason: str):
        """A guard tripped: stop the run (under MPI the fault is raised on every rank together)."""
        raise InstabilityError(step, particle, reason)

    def _prime(self):
        """Forces at the initial state (the first half-kick needs them); not timed."""
        self.step_count = 0
        self._contacts_and_forces()
        self.reset_timers()
        self._energy_start = self.energy()["total"]
        self._energy_scale = self.energy_scale()
        self._primed = True

    def energy_scale(self) -> float:
        """J: kinetic + elastic energy now plus the gravity drop of all mass across the box (its largest
        side), the scale against which the energy check measures a gain."""
        e = self.energy()
        g = float(np.linalg.norm(self.g))
        mass = self._sum_over_ranks((float(self.particles.mass[:self.n_owned].sum()),))[0]
        if self.scene.box is not None:
            drop = float(np.max(np.asarray(self.scene.box.hi) - np.asarray(self.scene.box.lo)))
        else:                       # no box: the bodies' extent and a metre below it
            lo, hi = self._bounds_over_ranks()
            drop = (float(np.max(hi - lo)) if np.all(hi >= lo) else 0.0) + 1.0
        return e["kinetic"] + e["elastic"] + mass * g * drop + 1e-300

    def _step(self):
        p, dt = self.particles, self.scene.dt
        t0, c0 = time.perf_counter(), time.process_time()
        bad = kick_drift(p.x, p.v, p.w, p.q, self.f, self.t, p.mass, p.inertia, p.kind, self.g, 0.5 * dt, dt,
                         self.n_owned, self.scene.local_damping)
        travel = dt * largest_travel(p.v, p.w, p.r_bound, self._inv_smallest2, self.n_owned)
        t1, c1 = time.perf_counter(), time.process_time()
        self.step_count += 1
        self.time += dt
        self._stop_if_not_finite(bad)
        self._check_travel(travel)
        reset = self._exchange()                # times itself into comm_timers
        self._contacts_and_forces(reset=reset)
        t3, c3 = time.perf_counter(), time.process_time()
        p = self.particles                 # an exchange may have laid the rows out anew
        kick(p.v, p.w, self.f, self.t, p.mass, p.inertia, p.q, p.kind, 0.5 * dt, self.n_owned,
             self.scene.local_damping)
        t4, c4 = time.perf_counter(), time.process_time()
        self.cpu_time += c4 - c0
        self.wall_time += t4 - t0
        self.timers["integrate"] += (t1 - t0) + (t4 - t3)
        self.cpu_timers["integrate"] += (c1 - c0) + (c4 - c3)
        self.counters["steps"] += 1
        if self.step_count % ENERGY_CHECK_EVERY == 0:
            self._check_energy()

    @property
    def comm_time(self) -> float:
        """Seconds of the steps' communication (MPI): halo, migration and the step's reduction, no gathers."""
        return sum(self.comm_timers[k] for k in COMM_PHASES if k != "gather")

    def _stop_if_not_finite(self, bad: int):
        """Stop when the motion update left row `bad` (>= 0) with a non-finite state."""
        if bad >= 0:
            self._fail(self.step_count, int(self.particles.id[bad]), "position or orientation is not finite "
                       "(NaN or inf)")

    def _exchange(self) -> bool:
        """Between the motion update and the forces: halo and migration under MPI (see parallel/);
        serially nothing. Returns True when the rows were laid out anew (forces must be reset)."""
        return False

    def _check_energy(self):
        total = self.energy()["total"]
        gain = total - self._energy_start
        if not math.isfinite(total) or gain > ENERGY_GAIN_FRACTION * self._energy_scale:
            p, n = self.particles, self.n_owned
            ke = 0.5 * p.mass[:n] * (p.v[:n] ** 2).sum(axis=1)
            k = int(np.nanargmax(np.where(np.isfinite(ke), ke, np.inf))) if n else -1
            _, fastest = self._largest_over_ranks(float(ke[k]) if n else -np.inf, int(p.id[k]) if n else -1)
            self._fail(self.step_count, fastest,
                       f"energy grew by {gain:.3g} J, {gain / self._energy_scale:.2g} of the run's energy scale "
                       f"{self._energy_scale:.3g} J, with no energy source (spurious energy: from the contact "
                       f"geometry, or dt = {self.scene.dt:.3g} s against the critical {self.critical.dt:.3g} s)")

    def warm_up(self):
        """Compile every kernel the step uses by stepping a throwaway run of a few of the particles (one of
        each kind at least: the kernels' types, not the sizes, decide what is compiled), so no JIT lands
        in a timer and no second copy of a large scene is ever made."""
        if not self._warm and self.n_owned:
            p = self.particles.take(slice(0, self.n_owned))
            kinds = np.unique(p.kind, return_index=True)[1]
            rows = np.unique(np.concatenate([np.arange(min(p.n, 64)), kinds])).astype(np.int64)
            clone = Simulation(replace(self.scene, max_overlap=1.0, allow_unstable=True), p.take(rows))
            clone._warm = True
            try:
                clone.run(1)
            except InstabilityError:
                pass
            self._warm = True
        return self

    def reset_timers(self):
        """Zero the phase timers and counters (e.g. after warm-up steps that should not be measured)."""
        self.timers = dict.fromkeys(PHASES, 0.0)
        self.cpu_timers = dict.fromkeys(PHASES, 0.0)
        self.wall_time = self.cpu_time = 0.0
        self.comm_timers = dict.fromkeys(COMM_PHASES, 0.0)
        for k in self.counters:
            self.counters[k] = 0

    def run(self, steps: int | None = None, progress=None, progress_every: int = 100) -> "Simulation":
        """Advance `steps` steps (default: the scene's; an integer in [0, validate.MAX_STEPS]). `progress(k)`
        is called with steps done so far. The energy check runs every ENERGY_CHECK_EVERY steps and at the
        end of the run."""
        steps = self.scene.steps if steps is None else number("steps", steps, lo=0, hi=MAX_STEPS, integer=True)
        self.warm_up()
        if not self._primed:
            self._prime()
        for k in range(steps):
            self._step()
            if progress is not None and ((k + 1) % progress_every == 0 or k + 1 == steps):
                progress(k + 1)
        if steps and self.step_count % ENERGY_CHECK_EVERY:
            self._check_energy()          # a run shorter than the cadence, or its tail, is checked too
        return self

    # ---- restart ---------------------------------------------------------------------------------
    STATE_CONTACT_FIELDS = ("i", "j", "sub", "depth", "normal", "point", "radius", "fn", "ft")

    def state(self) -> dict:
        """Everything the next step reads besides the particles and the scene, as arrays (restore()):
        step and time, the forces of the last evaluation (the next half-kick uses them), the contact
        history (springs and held R*), the last step's contacts (the resolver's warm starts; with their
        forces: the contact network) and the energy check's reference."""
        if not self._primed:
            self.run(0)
        h, con, wcon = self.history, self.contacts, self.wall_contacts
        out = {"step": np.int64(self.step_count), "time": np.float64(self.time), "ids": self.particles.id,
               "f": self.f, "t": self.t,
               "energy_start": np.float64(self._energy_start), "energy_scale": np.float64(self._energy_scale),
               "elastic": np.float64(self._elastic), "max_overlap": np.float64(self.max_overlap),
               "history/count": h.count, "history/partner": h.partner, "history/spring": h.spring,
               "history/radius": h.radius, "history/offset": h.offset, "history/wall_spring": h.wall_spring,
               "history/wall_radius": h.wall_radius, "history/wall_offset": h.wall_offset,
               "history/wall_step": h.wall_step}
        for name, c in (("contacts", con), ("wall_contacts", wcon)):
            for f in self.STATE_CONTACT_FIELDS:
                out[f"{name}/{f}"] = getattr(c, f)[:c.count]
        return out

    def snapshot(self):
        """(particles, state()): what a snapshot holds (the parallel run gathers them to rank 0)."""
        return self.particles, self.state()

    def restore(self, state: dict):
        """Continue from state() of a run of the same scene and particles (the particles set already, in
        the snapshot's row order)."""
        n = self.particles.n
        self.step_count, self.time = int(state["step"]), float(state["time"])
        self.f, self.t = np.array(state["f"], float).reshape(n, 3), np.array(state["t"], float).reshape(n, 3)
        h = self.history
        h.count, h.partner = np.array(state["history/count"]), np.array(state["history/partner"])
        h.spring, h.radius = np.array(state["history/spring"]), np.array(state["history/radius"])
        h.wall_spring, h.wall_radius = np.array(state["history/wall_spring"]), np.array(state["history/wall_radius"])
        h.wall_step = np.array(state["history/wall_step"])
        h.offset, h.wall_offset = np.array(state["history/offset"]), np.array(state["history/wall_offset"])
        h.grow(h.slots)
        for name in ("contacts", "wall_contacts"):
            c = getattr(self, name)
            count = len(state[f"{name}/i"])
            c.reserve(count)
            for f in self.STATE_CONTACT_FIELDS:
                getattr(c, f)[:count] = state[f"{name}/{f}"]
            c.count = count
        self._energy_start, self._energy_scale = float(state["energy_start"]), float(state["energy_scale"])
        self._elastic, self.max_overlap = float(state["elastic"]), float(state["max_overlap"])
        self.warm_up()
        self._primed = True
        return self

    # ---- observables ----------------------------------------------------------------------------
    def energy(self) -> dict:
        """Energies (J): kinetic (translational + rotational), elastic (contact springs at the last force
        evaluation), potential (gravity, relative to the origin) and their total."""
        p, k = self.particles, self.n_owned
        trans = 0.5 * float(np.dot(p.mass[:k], (p.v[:k] ** 2).sum(axis=1)))
        w_body = np.einsum("nji,nj->ni", matrices(p.q[:k]), p.w[:k])     # R^T w
        rot = 0.5 * float((p.inertia[:k] * w_body ** 2).sum())
        pot = -float(np.dot(p.mass[:k], p.x[:k] @ self.g))
        trans, rot, pot, elastic = self._sum_over_ranks((trans, rot, pot, self._elastic))
        return {"kinetic": trans + rot, "translational": trans, "rotational": rot, "elastic": elastic,
                "potential": pot, "total": trans + rot + elastic + pot}

    def _sum_over_ranks(self, values):
        """Sums over all ranks of the given floats (serially: the values)."""
        return values

    def _largest_over_ranks(self, value: float, particle: int):
        """(value, particle) of the rank with the largest value (serially: as given)."""
        return value, particle

    def _bounds_over_ranks(self):
        """(lo, hi) (3,) m: the bounding box of all own particles' centres (inf, -inf when there are none)."""
        x = self.particles.x[:self.n_owned]
        return (x.min(axis=0), x.max(axis=0)) if len(x) else (np.full(3, np.inf), np.full(3, -np.inf))

    def gather(self) -> Particles:
        """All particles sorted by id (serial: a sorted copy of `particles`)."""
        return self.particles.sorted_by_id()

    def summary(self) -> dict:
        """Per-step means over the steps run so far: phase times t_<phase> and cpu_<phase> (s), t_step,
        t_comm (the steps' communication); candidate pairs, contacts and wall contacts per step; totals of
        fallbacks and dropped pairs; kinetic energy (J), the largest overlap seen, the body count n. Under
        MPI the system's (parallel/simulation.py): times the slowest rank's, counts summed over ranks."""
        s = max(self.counters["steps"], 1)
        e = self.energy()
        c = self.counters
        out = {f"t_{k}": v / s for k, v in self.timers.items()}
        out.update({f"cpu_{k}": v / s for k, v in self.cpu_timers.items()})
        out.update({f"t_{k}": v / s for k, v in self.comm_timers.items()})
        out.update(steps=c["steps"], t_step=self.wall_time / s, cpu_step=self.cpu_time / s,
                   t_comm=self.comm_time / s, pairs=c["pairs"] / s, contacts=c["contacts"] / s,
                   wall_contacts=c["wall_contacts"] / s, fallbacks=c["fallbacks"], dropped=c["dropped"],
                   search_builds=c["search_builds"] / s, kinetic=e["kinetic"], max_overlap=self.max_overlap,
                   n=self.n_owned)
        out.update(t_step_mean=out["t_step"], t_comm_mean=out["t_comm"])
        return out
