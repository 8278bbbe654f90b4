"""The same DEM step on MPI: each rank owns the particles of its block and keeps halo copies of its
neighbours' border particles (decomposition.py).

Step on every rank: kick and drift its own particles; then, as a Verlet list does, either refresh the
halo copies' state along the last exchange's plan (the same rows, only x, v, w, q travel) or, once some
particle has moved more than half the halo skin since the last relayout, relayout: re-fit the blocks to
the global bounding box (the paper's step 9), migrate the particles whose centre left the block, with their
contact history, to the block's owner (one all-to-all) and exchange the halo in three forwarded sweeps,
the border one largest bounding diameter plus the skin wide. Then find
and resolve contacts among own + halo rows (pairs of two halo rows are never formed) and apply forces to
own rows only (an own-halo contact is resolved on both ranks, identically, so no force is communicated);
kick. Springs are kept by the lower-id body, or by the other when that one is a halo copy here, so each
rank holds the history of all its particles' contacts; before a migration both bodies of an own-own
contact get a copy, so it travels with whichever leaves. Energies and contact
counts are reduced over ranks (a contact with a halo copy counts one half on each side).
The communicator is passed in (`ParallelSimulation(scene, particles, comm)`); rank 0 passes all particles,
the others None.
"""
from __future__ import annotations

import time
from dataclasses import fields, replace

import numpy as np

from ..particles import MAX_MEMBERS, Particles
from ..physics.material import critical_time_step
from ..shapes.contacts import rows_for
from ..shapes.planes import max_displacement
from ..config import SceneError
from ..scene import build_particles
from ..simulation import InstabilityError, Simulation, System, scene_resolver
from ..search.verlet import default_skin
from .decomposition import BlockGrid, grid_dims, halo_width
from .pack import pack_state, unpack_state


def collectively(comm, make):
    """make() on rank 0; an exception it raises (SceneError, ValueError) is raised on every rank, marked
    `collective`, so no rank waits for rank 0 in vain. Returns make()'s value on rank 0, None elsewhere."""
    value, error = None, None
    if comm.Get_rank() == 0:
        try:
            value = make()
        except (SceneError, ValueError) as exc:
            error = exc
    error = comm.bcast(error, root=0)
    if error is not None:
        error.collective = True
        raise error
    return value


def _ordered(i, j, values: dict, pairs: bool):
    """Contacts (rows i, j and their per-contact values) as the engine keeps them: for body pairs i < j (a
    swapped contact's normal, tangential force and member pair turned round), sorted by (i, j)."""
    if pairs:
        flip = i > j
        i, j = np.where(flip, j, i), np.where(flip, i, j)
        values["normal"][flip] *= -1.0
        values["ft"][flip] *= -1.0
        values["sub"][flip] = (values["sub"][flip] % MAX_MEMBERS) * MAX_MEMBERS + values["sub"][flip] // MAX_MEMBERS
    sort = np.lexsort((j, i))
    return i[sort], j[sort], {f: v[sort] for f, v in values.items()}


class ParallelSimulation(Simulation):
    """A Simulation over MPI ranks: rank 0 splits the bodies into blocks (parallel.decomposition), each rank
    steps its own and a halo of copies (parallel.decomposition.halo_width) refreshed every step, bodies
    migrate when the Verlet displacement bound allows a relayout; one Allreduce per step carries the
    largest displacement and the guards' faults. Every rank calls every method (they are collective).
    dims: the block grid (None: MPI's balanced one); blocks: (lo, hi) m, a fixed box the blocks split for the
    whole run (a replicated bed's, whose copies meet on the block faces), instead of the bodies' bounding box
    refitted at each relayout."""
    def __init__(self, scene, particles: Particles | None, comm, dims=None, blocks=None):
        from mpi4py import MPI

        self._MPI = MPI
        self.rank, self.size = comm.Get_rank(), comm.Get_size()
        def decompose():
            system = System.of(particles)
            resolver = scene_resolver(scene, set(system.kinds)).name
            skin = scene.skin or default_skin(particles.r_bound)
            width = halo_width(float(particles.r_bound.max()), skin)
            grid = (BlockGrid(grid_dims(self.size, dims), tuple(map(float, blocks[0])), tuple(map(float, blocks[1])))
                    if blocks is not None else BlockGrid.around(particles.x, grid_dims(self.size, dims), margin=width))
            grid.check_width(width)
            owner = grid.owner(particles.x)
            parts = [particles.take(np.nonzero(owner == r)[0]) for r in range(self.size)]
            return parts, (resolver, system, width, skin, grid)

        parts, shared = collectively(comm, decompose) or (None, None)
        resolver, system, self.width, self.halo_skin, self.grid = comm.bcast(shared, root=0)
        self.fixed_blocks = blocks is not None
        owned = comm.scatter(parts, root=0)
        try:             # the system's kinds choose the kernels: the same on every rank, whatever it holds now
            super().__init__(replace(scene, resolver=resolver), owned, comm=comm, system=system)
        except SceneError as exc:          # the critical time step is the system's: every rank raises it
            exc.collective = True
            raise
        self.relayouts = 0
        self._moved = np.zeros(4)      # (largest displacement, a guard tripped: 1 else 0): this rank's, all's
        self._fault = None             # (step, particle id, reason) of the first guard that tripped here
        self._relayout(owned, [self.history.take(np.arange(owned.n))])

    @classmethod
    def from_scene(cls, scene, comm=None) -> "ParallelSimulation":
        """The parallel run of a scene (from_dict, from_toml likewise): every rank calls it, rank 0 builds the
        particles and scatters them."""
        return cls(scene, collectively(comm, lambda: build_particles(scene)), comm)

    # ---- decomposition ----------------------------------------------------------------------------
    def _relayout(self, owned: Particles, history_parts):
        """Own rows `owned` (with their history), then the halo; every per-row buffer resized."""
        t0 = time.perf_counter()
        halo = self._exchange_halo(owned)
        self.comm_timers["halo"] += time.perf_counter() - t0
        old_ids = self.particles.id
        self.particles = Particles.concat([owned, halo])
        self.n_owned = owned.n
        n = self.particles.n
        self.history.rebuild(history_parts, n)
        self.f, self.t = np.zeros((n, 3)), np.zeros((n, 3))
        self._carry_warm_starts(old_ids, rows_for(n))
        self.contact_model.previous.reserve(rows_for(n))
        self.wall_contacts.reserve(max(n * self.walls.count, 1))
        self._x_ref = self.particles.x[:self.n_owned].copy()
        self._inv_smallest2 = self._smallest_radii() ** -2.0
        self.relayouts += 1

    def _carry_warm_starts(self, old_ids, capacity: int):
        """Last step's contacts (the resolver's warm starts) renumbered from the old rows (ids `old_ids`) to
        the new layout, re-sorted by (i, j); contacts with a body no longer here are dropped."""
        con = self.contacts
        c = con.count if not self.spheres_only else 0
        a, b, nrm = old_ids[con.i[:c]], old_ids[con.j[:c]], con.normal[:c].copy()
        con.reserve(capacity)
        ids = self.particles.id
        order = np.argsort(ids, kind="stable")
        rows = []
        for q in (a, b):
            at = np.minimum(np.searchsorted(ids[order], q), len(ids) - 1)
            rows.append(np.where(ids[order][at] == q, order[at], -1) if len(ids) else np.full(len(q), -1))
        i, j = rows
        keep = (i >= 0) & (j >= 0)
        i, j, nrm = i[keep], j[keep], nrm[keep]
        flip = i > j
        i, j = np.where(flip, j, i), np.where(flip, i, j)
        nrm[flip] *= -1.0
        s = np.lexsort((j, i))
        m = len(s)
        con.i[:m], con.j[:m], con.normal[:m] = i[s], j[s], nrm[s]
        con.count = m

    def _exchange_halo(self, owned: Particles) -> Particles | None:
        """The halo for own rows `owned` by three forwarded sweeps; records the plan (which rows go where
        and where the answers land) for `_update_halo` to repeat with fresh positions."""
        MPI = self._MPI
        held, offsets = [owned], [0]           # own rows, then what each sweep brought (never re-copied)
        self._plan = []
        end = owned.n
        for axis in range(3):
            incoming = []
            for step in (-1, 1):
                to = self.grid.neighbour(self.rank, axis, step)
                frm = self.grid.neighbour(self.rank, axis, -step)
                send, rows = None, np.zeros(0, dtype=np.int64)
                if to is not None:
                    local = [self.grid.border_rows(h.x, self.rank, axis, step, self.width) for h in held]
                    send = Particles.concat([h.take(r) for h, r in zip(held, local)])
                    rows = np.concatenate([off + r for off, r in zip(offsets, local)])
                got = self.comm.sendrecv(send, dest=MPI.PROC_NULL if to is None else to,
                                        source=MPI.PROC_NULL if frm is None else frm)
                count = got.n if got is not None else 0
                if to is not None or frm is not None:
                    # (destination, source, rows sent, first row of the answer, send and receive buffers)
                    self._plan.append((MPI.PROC_NULL if to is None else to, MPI.PROC_NULL if frm is None else frm,
                                       rows, end + sum(g.n for g in incoming), np.empty((len(rows), 13)),
                                       np.empty((count, 13))))
                if count:
                    incoming.append(got)
            for g in incoming:
                offsets.append(end)
                held.append(g)
                end += g.n
        return Particles.concat(held[1:]) if len(held) > 1 else None

    def _update_halo(self):
        """Refresh the halo rows' state (x, v, w, q) from their owners along the recorded plan."""
        t0 = time.perf_counter()
        p = self.particles
        for to, frm, rows, start, send, recv in self._plan:
            pack_state(p.x, p.v, p.w, p.q, rows, send)
            self.comm.Sendrecv(send, dest=to, recvbuf=recv, source=frm)
            unpack_state(recv, start, p.x, p.v, p.w, p.q)
        self.comm_timers["halo"] += time.perf_counter() - t0

    def _migrate(self):
        """Blocks refitted to the particles' bounding box (unless fixed); own rows whose centre left the block
        go to its owner with their history. Returns the new own particles and their history parts."""
        p, k = self.particles, self.n_owned
        self.history.share_own_pairs(p.id, k)
        if not self.fixed_blocks:
            lo, hi = np.empty(3), np.empty(3)
            self.comm.Allreduce(p.x[:k].min(axis=0) if k else np.full(3, np.inf), lo, op=self._MPI.MIN)
            self.comm.Allreduce(p.x[:k].max(axis=0) if k else np.full(3, -np.inf), hi, op=self._MPI.MAX)
            grid = BlockGrid.around(np.stack([lo, hi]), self.grid.dims, margin=self.width)
            edge = (np.array(grid.hi) - np.array(grid.lo)) / np.array(grid.dims)
            if all(edge[a] >= self.width or grid.dims[a] == 1 for a in range(3)):
                self.grid = grid                  # else keep the old blocks: they are still valid
        owner = self.grid.owner(p.x[:k])
        out = []
        for r in range(self.size):
            rows = np.nonzero(owner == r)[0]
            out.append(None if r == self.rank else (p.take(rows), self.history.take(rows)))
        got = self.comm.alltoall(out)
        stay = np.nonzero(owner == self.rank)[0]
        arrived = [g for g in got if g is not None and g[0].n]
        if len(stay) == k and not arrived:    # nobody left or came: the own rows as they are
            return Particles(**{f.name: getattr(p, f.name)[:k] for f in fields(Particles)}), \
                [self.history.take(slice(0, k))]
        owned = [p.take(stay)] + [g[0] for g in arrived]
        history = [self.history.take(stay)] + [g[1] for g in arrived]
        return Particles.concat(owned), history

    def warm_up(self):
        """The serial kernels (Simulation.warm_up), then the MPI step's own, on empty arrays."""
        if not self._warm:
            p = self.particles
            buf, none = np.empty((0, 13)), np.zeros(0, dtype=np.int64)
            pack_state(p.x, p.v, p.w, p.q, none, buf)
            unpack_state(buf, 0, p.x, p.v, p.w, p.q)
            max_displacement(p.x[:0], self._x_ref[:0])
        return super().warm_up()

    # ---- the step's MPI parts ------------------------------------------------------------------------
    def _fail(self, step: int, particle: int, reason: str):
        """A guard tripped on this rank: noted here and raised on every rank together at the next reduction
        (the step's one collective, or the end of run()), so no rank is left waiting."""
        if self._fault is None:
            self._fault = (step, particle, reason)

    def _raise_fault(self):
        """Every rank raises the InstabilityError of the lowest rank whose guard tripped (a collective)."""
        faults = self.comm.allgather(self._fault)
        step, particle, reason = next(f for f in faults if f is not None)
        raise InstabilityError(step, particle, reason, collective=True)

    def run(self, steps=None, progress=None, progress_every: int = 100):
        """Simulation.run on every rank; a guard tripped on any rank during the last force phase raises the
        same InstabilityError on all (collective)."""
        super().run(steps, progress, progress_every)
        if self.comm.allreduce(self._fault is not None, op=self._MPI.LOR):   # one tripped in the last forces
            self._raise_fault()
        return self

    def _exchange(self) -> bool:
        p, k = self.particles, self.n_owned
        t0 = time.perf_counter()
        mine, every = self._moved[:2], self._moved[2:]
        mine[0], mine[1] = max_displacement(p.x[:k], self._x_ref), 0.0 if self._fault is None else 1.0
        self.comm.Allreduce(mine, every, op=self._MPI.MAX)     # the step's one collective: ranks wait here
        t1 = time.perf_counter()
        self.comm_timers["reduction"] += t1 - t0
        if every[1] > 0:
            self._raise_fault()
        relayout = every[0] > 0.5 * self.halo_skin
        if relayout:                              # migration and the new buffers; the halo part apart
            halo = self.comm_timers["halo"]
            self._relayout(*self._migrate())
            self.comm_timers["migration"] += time.perf_counter() - t1 - (self.comm_timers["halo"] - halo)
        else:
            self._update_halo()                   # the same rows: only their state travels
        return relayout

    # ---- reductions ---------------------------------------------------------------------------------
    def _sum_over_ranks(self, values):
        total = np.empty(len(values))
        self.comm.Allreduce(np.array(values, dtype=np.float64), total, op=self._MPI.SUM)
        return tuple(float(v) for v in total)

    def _largest_over_ranks(self, value: float, particle: int):
        return max(self.comm.allgather((value, particle)))

    def _bounds_over_ranks(self):
        lo, hi = super()._bounds_over_ranks()
        all_lo, all_hi = np.empty(3), np.empty(3)
        self.comm.Allreduce(lo, all_lo, op=self._MPI.MIN)
        self.comm.Allreduce(hi, all_hi, op=self._MPI.MAX)
        return all_lo, all_hi

    def _critical_step(self):
        p = self.particles
        smallest = self._smallest_radii() if p.n else np.array([np.inf])
        k = int(np.argmin(smallest))
        local = (float(smallest[k]), float(p.mass[k]) if p.n else 0.0)
        body = min(self.comm.allgather(local))
        speed = 2.0 * self.comm.allreduce(float(np.sqrt((p.v ** 2).sum(axis=1)).max()) if p.n else 0.0,
                                         op=self._MPI.MAX)
        box = self.scene.box
        if box is not None:
            height = float(np.max(np.abs(np.asarray(box.hi) - np.asarray(box.lo))))
            speed += float(np.sqrt(2.0 * float(np.linalg.norm(self.g)) * height))
        return critical_time_step(body[0], body[1], self.scene.material, self.law, speed)

    def summary(self) -> dict:
        """Simulation.summary() for the whole system (a collective): phase and communication times the
        slowest rank's (t_step_mean, t_comm_mean: the mean over ranks), counts summed over ranks (a contact
        with a halo copy counted one half on each side), the largest overlap over ranks, n all bodies, and
        halo_mean the halo rows per rank."""
        MPI = self._MPI
        s = super().summary()
        times = [k for k in s if k.startswith(("t_", "cpu_")) and not k.endswith("_mean")]
        counts = ["pairs", "contacts", "wall_contacts", "fallbacks", "dropped", "n"]
        mine = np.array([s[k] for k in times])
        top, total = np.empty_like(mine), np.empty_like(mine)
        self.comm.Allreduce(mine, top, op=MPI.MAX)
        self.comm.Allreduce(mine, total, op=MPI.SUM)
        summed = self._sum_over_ranks([s[k] for k in counts] + [self.particles.n - self.n_owned])
        out = dict(s, **dict(zip(times, top.tolist())), **dict(zip(counts, summed)))
        out["n"], out["fallbacks"], out["dropped"] = (int(round(out[k])) for k in ("n", "fallbacks", "dropped"))
        out["t_step_mean"] = float(total[times.index("t_step")]) / self.size
        out["t_comm_mean"] = float(total[times.index("t_comm")]) / self.size
        out["halo_mean"] = summed[-1] / self.size
        out["max_overlap"] = self.comm.allreduce(self.max_overlap, op=MPI.MAX)
        out["search_builds"] = self.comm.allreduce(s["search_builds"], op=MPI.MAX)
        return out

    def rank_summaries(self) -> list[dict] | None:
        """Every rank's own Simulation.summary() (its phase and communication times, its counts; n its own
        rows) with `rank` and `halo` (its halo rows), as a list on rank 0 (None elsewhere; a collective)."""
        s = dict(Simulation.summary(self), rank=self.rank, halo=self.particles.n - self.n_owned)
        return self.comm.gather(s, root=0)

    def contact_count(self) -> int:
        """Particle-particle contacts of the whole system at the last force evaluation."""
        con, k = self.contacts, self.n_owned
        i, j = con.i[:con.count], con.j[:con.count]
        both = int(np.count_nonzero((i < k) & (j < k)))
        half = con.count - both
        return int(round(self.comm.allreduce(both + 0.5 * half, op=self._MPI.SUM)))

    # ---- restart ---------------------------------------------------------------------------------
    def snapshot(self):
        """(particles sorted by id, state) on rank 0, (None, None) elsewhere (a collective): the serial
        state() with rows in id order and contacts named by those rows, so a serial run or any number of
        ranks can restart from it. Own rows' forces and history; each contact once (kept by the rank that
        owns its lower-id body); the elastic energy summed."""
        if not self._primed:
            self.run(0)
        k, p, h = self.n_owned, self.particles, self.history
        own = np.arange(k)
        part = {"particles": p.take(slice(0, k)), "f": self.f[:k].copy(), "t": self.t[:k].copy(),
                "history": h.take(own)}
        for name in ("contacts", "wall_contacts"):
            c = getattr(self, name)
            i, j = c.i[:c.count], c.j[:c.count]
            if name == "contacts":
                low = np.where(p.id[i] < p.id[j], i, j)
                keep = low < k
                ids = np.stack([p.id[i], p.id[j]], axis=1)[keep]
            else:
                keep = i < k
                ids = np.stack([p.id[i], j], axis=1)[keep]
            part[name] = (ids, {f: getattr(c, f)[:c.count][keep] for f in self.STATE_CONTACT_FIELDS if f not in ("i", "j")})
        elastic = self._sum_over_ranks((self._elastic,))[0]
        parts = self.comm.gather(part, root=0)
        if self.rank != 0:
            return None, None
        particles = Particles.concat([q["particles"] for q in parts])
        order = np.argsort(particles.id, kind="stable")
        particles = particles.take(order)
        slots = max(q["history"]["partner"].shape[1] for q in parts)
        def pad(a, width):
            if a.shape[1] == width:
                return a
            fill = -1 if a.dtype.kind == "i" else 0.0
            out = np.full((a.shape[0], width) + a.shape[2:], fill, dtype=a.dtype)
            out[:, :a.shape[1]] = a
            return out
        hist = {key: np.concatenate([pad(q["history"][key], slots) if key in ("partner", "spring", "radius", "offset")
                                     else q["history"][key] for q in parts])[order] for key in parts[0]["history"]}
        state = {"step": np.int64(self.step_count), "time": np.float64(self.time), "ids": particles.id,
                 "f": np.concatenate([q["f"] for q in parts])[order], "t": np.concatenate([q["t"] for q in parts])[order],
                 "energy_start": np.float64(self._energy_start), "energy_scale": np.float64(self._energy_scale),
                 "elastic": np.float64(elastic), "max_overlap": np.float64(self.max_overlap)}
        state.update({f"history/{key}": v for key, v in hist.items()})
        row_of = np.empty(int(particles.id.max()) + 1 if particles.n else 0, dtype=np.int64)
        row_of[particles.id] = np.arange(particles.n)
        for name in ("contacts", "wall_contacts"):
            ids = np.concatenate([q[name][0] for q in parts]).reshape(-1, 2)
            fields_ = {f: np.concatenate([q[name][1][f] for q in parts]) for f in parts[0][name][1]}
            i = row_of[ids[:, 0]]
            j = row_of[ids[:, 1]] if name == "contacts" else ids[:, 1]
            i, j, fields_ = _ordered(i, j, fields_, name == "contacts")
            state[f"{name}/i"], state[f"{name}/j"] = i, j
            for f, v in fields_.items():
                state[f"{name}/{f}"] = v
        return particles, state

    def restore(self, state: dict):
        """Continue from a snapshot's state (any rank count wrote it): every rank picks its rows by id."""
        p, k = self.particles, self.n_owned
        ids = p.id
        file_ids = np.asarray(state["ids"], dtype=np.int64)
        total = len(file_ids)
        row_of = np.full(int(max(file_ids.max(), ids.max())) + 1 if total else 0, -1, dtype=np.int64)
        row_of[file_ids] = np.arange(total)
        own = row_of[ids[:k]]
        self.step_count, self.time = int(state["step"]), float(state["time"])
        self.f[:k], self.t[:k] = state["f"][own], state["t"][own]
        hist = {key: state[f"history/{key}"][own] for key in ("count", "partner", "spring", "radius", "offset",
                                                               "wall_spring", "wall_radius", "wall_offset",
                                                               "wall_step")}
        self.history.rebuild([hist], p.n)
        here = np.full(total, -1, dtype=np.int64)
        here[row_of[ids]] = np.arange(p.n)
        for name in ("contacts", "wall_contacts"):
            c = getattr(self, name)
            i = here[state[f"{name}/i"]]
            j = here[state[f"{name}/j"]] if name == "contacts" else state[f"{name}/j"]
            keep = (i >= 0) & (j >= 0) & ((i < k) | ((j < k) if name == "contacts" else False))
            count = int(keep.sum())
            c.reserve(count)
            vals = {f: state[f"{name}/{f}"][keep] for f in self.STATE_CONTACT_FIELDS if f not in ("i", "j")}
            ii, jj, vals = _ordered(i[keep], j[keep], vals, name == "contacts")
            c.i[:count], c.j[:count] = ii, jj
            for f, v in vals.items():
                getattr(c, f)[:count] = v
            c.count = count
        self._energy_start, self._energy_scale = float(state["energy_start"]), float(state["energy_scale"])
        self._elastic = float(state["elastic"]) if self.rank == 0 else 0.0
        self.max_overlap = float(state["max_overlap"])
        self.warm_up()
        self._primed = True
        return self

    def gather(self) -> Particles | None:
        """All particles sorted by id on rank 0 (None elsewhere)."""
        t0 = time.perf_counter()
        parts = self.comm.gather(self.particles.take(slice(0, self.n_owned)), root=0)
        out = Particles.concat(parts).sorted_by_id() if self.rank == 0 else None
        self.comm_timers["gather"] += time.perf_counter() - t0
        return out
