"""Experiment specs: what a sweep measures, as a TOML file under experiments/ or from the CLI's flags.

    name = "paper-serial"                  # recorded in every row as `experiment`
    out = "results/paper_serial.csv"       # the result CSV (relative to the working directory)
    shapes = ["sphere", "ellipsoid", "poly-ellipsoid"]
    cg = [50, 150, 500, 2000, 5000]        # particles per rank (weak scaling: the bed has cg x ranks), or
    # n = [20000]                          # the bed size, split over the ranks (strong scaling)
    search = ["brute", "cells"]
    resolver = ["paper", "fast"]           # "paper" (the paper's method for the shape), "fast" (the default
                                           # resolver), or resolver names; a shape takes those it can use
    ranks = [1]                            # > 1: the point runs under the venv's mpiexec
    steps = "auto"                         # timed steps per point, or an integer
    warmup = 20                            # untimed steps before them (after JIT warm-up)
    repeats = 3
    seed = [1, 2, 3]                       # the settled beds' seeds (one, or several: every point on each)
    protocol = [1, 2]                      # the beds' protocols (bench/beds.py): 1 settled, 2 the paper code's
    interleave = true                      # repeat k of every point before repeat k + 1 of any (default false)
    replicate = true                       # weak scaling: ranks mirror copies of the cg bed, one per rank,
                                           # instead of a bed of cg x ranks deposited whole (default false)
    per_rank = true                        # a row per rank of each multi-rank point, with its own phase times
                                           # (default false: one row, the system's)
    timeout = 3600                         # wall-clock seconds a point may run before it is killed (failed)

Every point (shape, cg, search, resolver, ranks) runs on the settled bed of its shape and size
(bench/beds.py: the paper's deposition scene), or with `replicate` on its ranks' mirror copies of the cg bed
(beds.replicated_bed), in a process of its own. Bad fields raise SceneError
with one line naming the field and what is allowed.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from .. import paper, paths, validate
from ..config import SceneError, _Table, load_toml
from .beds import SHAPE_AXES

RESOLVER_ALIASES = ("paper", "fast")
# A point's wall-clock limit unless the spec gives one. The timed steps of the slowest committed point
# take 86 s over its repeats (parallel_strong.csv: 20,000 ellipsoids, brute, yan2010); a point whose bed
# is not cached deposits it first, which takes tens of minutes at 20,000 bodies.
DEFAULT_TIMEOUT = 3600.0


@dataclass(frozen=True)
class Point:
    """One sweep point: shape, n (the whole bed), search, resolver, ranks, and the settled bed's seed and
    protocol (or, replicated, `ranks` mirror copies of the cg bed)."""
    shape: str
    n: int              # particles in the whole bed
    search: str
    resolver: str
    ranks: int = 1
    seed: int = 1       # the settled bed's seed
    protocol: int = 1   # the settled bed's protocol (bench/beds.py PROTOCOLS)
    replicated: bool = False   # the bed: `ranks` mirror copies of the settled cg bed (beds.replicated_bed)

    @property
    def cg(self) -> int:
        """Particles per rank."""
        return self.n // self.ranks

    @property
    def bed(self) -> tuple[str, int, int, int]:
        """(shape, n, seed, protocol) of the settled bed the point reads: its own, or the cg bed it replicates."""
        return self.shape, self.cg if self.replicated else self.n, self.seed, self.protocol


@dataclass(frozen=True)
class Spec:
    """A sweep spec (spec_from_dict): its name, the CSV `out`, shapes, sizes (cgs, or ns for strong scaling),
    searches, resolvers, ranks, the beds, and how each point is timed."""
    name: str
    out: str
    shapes: tuple[str, ...]
    cgs: tuple[int, ...]                # particles per rank (weak scaling), or () with ns
    searches: tuple[str, ...]
    resolvers: tuple[str, ...] = ("paper",)
    ranks: tuple[int, ...] = (1,)
    steps: int | None = None            # None: auto_steps(shape, cg)
    warmup: int = 20
    repeats: int = 3
    seeds: tuple[int, ...] = (1,)       # settled beds of these seeds, each point on each
    protocols: tuple[int, ...] = (1,)   # beds of these protocols (bench/beds.py PROTOCOLS), each point on each
    interleave: bool = False            # repeat k of every point before repeat k + 1 of any (drift spreads evenly)
    ns: tuple[int, ...] = ()            # whole-bed sizes split over the ranks (strong scaling)
    timeout: float = DEFAULT_TIMEOUT    # s of wall clock per point (all its repeats) before it is killed
    replicate: bool = False             # weak scaling on mirror copies of the cg bed, one per rank
    per_rank: bool = False              # a row per rank of a multi-rank point (its own times), not the system's

    def points(self) -> list[Point]:
        """Every point of the sweep, in order: shape, cg, resolver, search, ranks, seed (aliases resolved per
        shape, duplicates dropped: a sphere has one resolver)."""
        out = []
        for shape in self.shapes:
            resolvers = []
            for r in self.resolvers:
                name = resolver_for(shape, r)
                if name is not None and name not in resolvers:
                    resolvers.append(name)
            sizes = [(n, None) for n in self.ns] if self.ns else [(None, cg) for cg in self.cgs]
            for n, cg in sizes:
                for resolver in resolvers:
                    for search in self.searches:
                        for ranks in self.ranks:
                            for protocol in self.protocols:
                                for seed in self.seeds:
                                    out.append(Point(shape, n if n is not None else cg * ranks, search, resolver,
                                                     ranks, seed, protocol, self.replicate))
        return out


def resolver_for(shape: str, name: str) -> str | None:
    """The resolver a point of `shape` uses for the spec's entry `name` (None: it cannot resolve shape)."""
    from ..shapes import RESOLVERS, default_resolver
    from ..shapes.registry import shape_named
    from ..paper import PAPER_RESOLVER

    kind = shape_named(shape).code
    if name == "paper":                  # a shape none of the paper's codes has: its default
        return PAPER_RESOLVER.get(shape, default_resolver((kind,)))
    if name == "fast":
        return default_resolver((kind,))
    if default_resolver((kind,)) == "analytic":
        return "analytic"
    return name if kind in RESOLVERS[name].kinds else None


def _names(t: _Table, key: str, allowed, default=None) -> tuple:
    t.used.add(key)
    v = t.data.get(key, default)
    if v is None:
        raise SceneError(f"{key}: missing (required)")
    if isinstance(v, str):
        v = [v]
    if not isinstance(v, list) or not v:
        raise SceneError(f"{key} = {v!r}: must be a non-empty list of names from {', '.join(allowed)}")
    for name in v:
        if name not in allowed:
            raise SceneError(f"{key} = {name!r}: allowed: {', '.join(allowed)}")
    return tuple(dict.fromkeys(v))


def _ints(t: _Table, key: str, default=None, lo: int = 1, hi: int = validate.MAX_BODIES) -> tuple:
    t.used.add(key)
    v = t.data.get(key, default)
    if v is None:
        raise SceneError(f"{key}: missing (required)")
    if isinstance(v, int) and not isinstance(v, bool):
        v = [v]
    if (not isinstance(v, list) or not v
            or not all(isinstance(c, int) and not isinstance(c, bool) for c in v)):
        raise SceneError(f"{key} = {v!r}: must be a non-empty list of integers")
    for c in v:
        if c < lo:
            raise SceneError(f"{key} = {c}: must be >= {lo}")
        if c > hi:
            raise SceneError(f"{key} = {c}: must be <= {hi:,}")
    return tuple(dict.fromkeys(v))


def spec_from_dict(data: dict, name: str = "adhoc") -> Spec:
    """Validate a spec dict (the TOML's content)."""
    from ..search import STRATEGIES
    from ..shapes import RESOLVERS

    if "n" in data and "cg" in data:
        raise SceneError("cg and n: give one (cg: particles per rank, weak scaling; n: the bed, strong scaling)")
    t = _Table(data, "")
    try:
        spec_name = validate.name("name" if "name" in data else "experiment", t.raw("name", name))
    except validate.InputError as exc:
        raise SceneError(str(exc)) from None
    out = t.raw("out", str(paths.study_csv(spec_name)))
    if not isinstance(out, str) or not out.endswith(".csv"):
        raise SceneError(f"out = {out!r}: must be a path ending in .csv")
    steps = t.raw("steps", "auto")
    if steps != "auto" and (isinstance(steps, bool) or not isinstance(steps, int)
                            or not 1 <= steps <= validate.MAX_STEPS):
        raise SceneError(f"steps = {steps!r}: must be \"auto\" or an integer in [1, {validate.MAX_STEPS:.0e}]")
    spec = Spec(
        name=spec_name, out=out,
        shapes=_names(t, "shapes", tuple(SHAPE_AXES), list(paper.SHAPES)),
        cgs=_ints(t, "cg", lo=2) if "n" not in data else (),
        ns=_ints(t, "n", lo=2) if "n" in data else (),
        searches=_names(t, "search", tuple(STRATEGIES), ["brute", "cells"]),
        resolvers=_names(t, "resolver", RESOLVER_ALIASES + tuple(RESOLVERS), ["paper"]),
        ranks=_ints(t, "ranks", [1], hi=validate.MAX_RANKS),
        steps=None if steps == "auto" else steps,
        warmup=t.number("warmup", 20, lo=0, hi=validate.MAX_STEPS, integer=True),
        repeats=t.number("repeats", 3, lo=1, hi=10 ** 6, integer=True),
        seeds=_ints(t, "seed", [1], lo=0),
        protocols=_protocols(t),
        interleave=t.boolean("interleave", False),
        timeout=t.number("timeout", DEFAULT_TIMEOUT, lo=0.0, lo_open=True, hi=1e7),
        replicate=t.boolean("replicate", False),
        per_rank=t.boolean("per_rank", False),
    )
    t.finish()
    if spec.replicate and spec.ns:
        raise SceneError("replicate = true: weak scaling only (give cg, not n: each rank holds one copy of the cg bed)")
    _check_memory(spec)
    if not spec.points():
        raise SceneError(f"resolver = {list(spec.resolvers)}: none of them resolves "
                         f"{', '.join(spec.shapes)}")
    return spec


def _protocols(t: _Table) -> tuple[int, ...]:
    """The spec's bed protocols (one, or a list), each one of bench/beds.py PROTOCOLS."""
    from .beds import PROTOCOLS

    protocols = _ints(t, "protocol", [1])
    for p in protocols:
        if p not in PROTOCOLS:
            raise SceneError(f"protocol = {p}: allowed: {', '.join(map(str, PROTOCOLS))}")
    return protocols


# Memory of one rank's process beyond its bodies' arrays: the interpreter, numpy and the JIT's code
# (the 20,000-body points of results/parallel_strong.csv peak at 264-283 MB, ~200 MB of it this).
BYTES_PER_PROCESS = 200 * 2 ** 20


def _check_memory(spec: Spec):
    """Refuse up front a point whose bed, or whose ranks' processes, cannot fit in the memory free here."""
    from ..config import BYTES_PER_BODY

    biggest = max(spec.ns) if spec.ns else max(spec.cgs) * max(spec.ranks)
    key = "n" if spec.ns else "cg"
    try:
        validate.fits_in_memory(key, max(spec.ns or spec.cgs), biggest * BYTES_PER_BODY,
                                f"a bed of {biggest:,} bodies, {BYTES_PER_BODY} bytes per body")
        validate.fits_in_memory("ranks", max(spec.ranks), max(spec.ranks) * BYTES_PER_PROCESS,
                                f"{BYTES_PER_PROCESS // 2 ** 20} MiB per rank's process")
    except validate.InputError as exc:
        raise SceneError(str(exc)) from None


def spec_from_toml(path) -> Spec:
    """The sweep spec of a TOML file (spec_from_dict), named after the file's stem."""
    return spec_from_dict(load_toml(path), name=Path(path).stem)
