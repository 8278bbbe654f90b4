"""`dembench check`: the performance regression gate, on timing *ratios* measured in one process.

Absolute times on a shared 2-core machine drift by tens of percent; ratios of two kernels timed in the
same process, interleaved, with process CPU time and the minimum over repeats, hold to a few percent.
Each ratio encodes something dembench must keep true:

    neighbor_brute_over_cells_5000   O(n) must stay far ahead of O(n^2) at 5,000 particles   (higher is better)
    neighbor_brute_over_cells_50     ... and not fall behind it at 50                        (lower is better)
    resolution_ellipsoid_over_sphere an ellipsoid pair (support) per sphere pair             (lower is better)
    resolution_poly_over_ellipsoid   a poly-ellipsoid pair per ellipsoid pair (support)      (lower is better)
    resolution_yan2010_over_support  the fast resolver's speed-up over the paper's           (higher is better)
    step_over_kernels                whole step / its four phases: the driver's overhead     (lower is better)
    parallel_speedup_2_ranks         one rank's step time / two ranks' (MPI, bound to cores)  (higher is better)

Inputs are synthetic and need no settled bed (a fresh CI machine has none): random polydisperse clouds
(bench-search's) for the searches, jittered lattices of randomly oriented bodies, overlapping their
neighbours, for the resolvers, a lattice of spheres settling in a box for the step, and a lattice gas of
ellipsoids for the MPI ratio (the one ratio measured in one mpiexec job of two ranks, bench/parallel_ratio.py,
rather than in this process; skipped, not failed, on a machine with one core). Bands live in
results/baseline/ratios.toml with every sitting they were set from (machine, time, UPDATE_ROUNDS values of
each ratio); `update` adds a sitting and sets each band from the last MAX_SITTINGS' values (band_from): the
worst value widened by its measured spread, at least FLOOR of it; the 2-rank speedup must exceed MIN_GAIN. A ratio outside
its band is measured again, up to RETRIES times, before it fails; each failure is reported with the
machine's load, and a ratio that needs both cores (the MPI one) is measured again only once the other
processes' load has fallen below QUIET_CORES (waiting up to QUIET_WAIT seconds).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from .. import paths

import numpy as np

UPDATE_ROUNDS = 5        # measurements of every ratio in one `--update` sitting
MAX_SITTINGS = 6         # the sittings a band is set from (the newest)
SPREAD_WIDTH = 1.0       # a band reaches this many measured spreads beyond the worst value
FLOOR = 0.10             # ... and at least this fraction of the median
MIN_GAIN = 1.10          # a ratio that must show a gain: two ranks at least 10% faster than one
RETRIES = 3
QUIET_CORES = 0.3        # cores busy with other work below which the machine counts as quiet
QUIET_WAIT = 180.0       # s: the longest wait for quiet before measuring anyway
NEEDS_ALL_CORES = ("parallel_speedup_2_ranks",)


@dataclass(frozen=True)
class Ratio:
    """One ratio `dembench check` gates: its name, which way is `better` ("higher" or "lower"), what it is
    `about`, and whether it must show a gain (above MIN_GAIN whatever its spread)."""
    name: str
    better: str          # "higher" or "lower"
    about: str
    gain: bool = False   # must exceed MIN_GAIN whatever its spread


RATIOS = (
    Ratio("neighbor_brute_over_cells_5000", "higher", "neighbor estimate, brute / cells, N = 5,000 cloud"),
    Ratio("neighbor_brute_over_cells_50", "lower", "neighbor estimate, brute / cells, N = 50 cloud"),
    Ratio("resolution_ellipsoid_over_sphere", "lower", "resolution per candidate pair, ellipsoid / sphere"),
    Ratio("resolution_poly_over_ellipsoid", "lower", "resolution per candidate pair, poly / ellipsoid"),
    Ratio("resolution_yan2010_over_support", "higher", "resolution per candidate pair, yan2010 / support"),
    Ratio("step_over_kernels", "lower", "whole step CPU / sum of its four phases' CPU"),
    Ratio("parallel_speedup_2_ranks", "higher", "step wall time, 1 rank / 2 ranks, ellipsoid lattice gas", gain=True),
)


def lattice_bodies(shape: str, n: int, seed: int = 0):
    """Particles of one shape (major semi-axis 1 mm, the beds' aspect ratios) on a jittered cubic lattice,
    randomly oriented, spaced so neighbours' bounding spheres overlap and about half of them touch."""
    from ..bench.beds import SHAPE_AXES
    from ..particles import Particles, expand_axes
    from ..quaternion import random_unit

    rng = np.random.default_rng(seed)
    axes = np.asarray(SHAPE_AXES[shape]) / max(SHAPE_AXES[shape]) * 1e-3
    spacing = (1.98 if shape == "sphere" else 1.55) * 1e-3
    k = math.ceil(n ** (1 / 3))
    grid = np.stack(np.meshgrid(*[np.arange(k)] * 3, indexing="ij"), axis=-1).reshape(-1, 3)[:n]
    x = grid * spacing + rng.normal(0.0, 0.01 * spacing, (n, 3))
    return Particles.build(np.arange(n), np.tile(expand_axes(axes), (n, 1)), x, 2650.0, q=random_unit(rng, n))


def _resolution_timers(n: int):
    """Functions () -> None resolving the candidate pairs of each lattice as the engine does (its contact
    model: the bodies' frames, then the pairs, warm-started from the same pairs' last normals), and their
    pair counts."""
    from ..search import STRATEGIES
    from ..shapes import RESOLVERS, ContactModel

    out = {}
    for shape, names in (("sphere", ("analytic",)), ("ellipsoid", ("support", "yan2010")),
                         ("poly-ellipsoid", ("support",))):
        p = lattice_bodies(shape, n)
        pairs = STRATEGIES["cells"]().pairs(p.x, p.r_bound)
        for name in names:
            model = ContactModel(set(p.kind.tolist()), RESOLVERS[name], capacity=len(pairs) + 1)
            model.resolve(p, pairs)                   # last step's contacts: the warm starts
            out[shape if shape == "sphere" else f"{shape}:{name}"] = (
                lambda model=model, p=p, pairs=pairs: model.resolve(p, pairs), len(pairs))
    return out


def _step_sim(n: int):
    from ..simulation import Simulation

    side = 1.2 * 2.4e-3 * math.ceil(n ** (1 / 3))
    sim = Simulation.from_dict({
        "dt": 5e-8, "gravity": [0, 0, -9.81], "seed": 3,
        "material": {"restitution": 0.5, "friction": 0.5},
        "box": {"lo": [0, 0, 0], "hi": [side, side, side]},
        "generate": {"shape": "sphere", "count": n, "axes": [1e-3], "size_spread": 0.2, "speed": 0.2}})
    sim.run(20)
    return sim


def measure(quick: bool = True, names=None) -> dict:
    """{ratio name: value} of the ratios `names` (default all) measured once: the in-process ones
    interleaved, CPU time, min over >= 7 repeats; the MPI one by its own job."""
    names = set(names or (r.name for r in RATIOS))
    out = {}
    if "parallel_speedup_2_ranks" in names:
        out["parallel_speedup_2_ranks"] = parallel_speedup(quick)
    if names - {"parallel_speedup_2_ranks"}:
        out.update({k: v for k, v in _in_process(quick).items() if k in names})
    return out


def _in_process(quick: bool) -> dict:
    from ..bench.search_bench import cloud_input
    from ..search import STRATEGIES
    from ..search.auto import cpu_seconds_per_call

    repeats, budget = (7, 0.02) if quick else (15, 0.05)
    brute, cells = STRATEGIES["brute"](), STRATEGIES["cells"]()
    clouds = {n: cloud_input(n, seed=4) for n in (50, 5000)}
    timers = _resolution_timers(500 if quick else 2000)
    sim = _step_sim(1000 if quick else 4000)
    best = {}

    def keep(key, seconds):
        best[key] = min(best.get(key, math.inf), seconds)

    for _ in range(repeats):                       # interleaved: one repeat of everything per round
        for n, (x, r) in clouds.items():
            keep(("brute", n), cpu_seconds_per_call(lambda: brute.pairs(x, r), budget, 1, warm=False))
            keep(("cells", n), cpu_seconds_per_call(lambda: cells.pairs(x, r), budget, 1, warm=False))
        for key, (fn, pairs) in timers.items():
            keep(key, cpu_seconds_per_call(fn, budget, 1, warm=False) / pairs)
        sim.reset_timers()
        sim.run(20 if quick else 50)
        keep("step", sim.cpu_time / sum(sim.cpu_timers.values()))
    return {"neighbor_brute_over_cells_5000": best[("brute", 5000)] / best[("cells", 5000)],
            "neighbor_brute_over_cells_50": best[("brute", 50)] / best[("cells", 50)],
            "resolution_ellipsoid_over_sphere": best["ellipsoid:support"] / best["sphere"],
            "resolution_poly_over_ellipsoid": best["poly-ellipsoid:support"] / best["ellipsoid:support"],
            "resolution_yan2010_over_support": best["ellipsoid:yan2010"] / best["ellipsoid:support"],
            "step_over_kernels": best["step"]}


def parallel_speedup(quick: bool = True) -> float:
    """Serial / 2-rank wall time per step of the ellipsoid lattice gas, from one mpiexec job (NaN when this
    machine has fewer than two cores: the ratio is then skipped)."""
    import json
    import os
    import subprocess
    import sys

    from ..parallel import job_free_environment, launcher

    if (os.cpu_count() or 1) < 2:
        return math.nan
    n, steps, rounds = (8000, 20, 7) if quick else (20000, 20, 9)
    cmd = launcher(2) + [sys.executable, "-m", "dembench.bench.parallel_ratio", str(n), str(steps), str(rounds)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=job_free_environment())
    if proc.returncode != 0:
        raise RuntimeError(f"parallel ratio: {' '.join(cmd)} failed: {proc.stderr.strip()[-500:]}")
    best = json.loads(proc.stdout.strip().splitlines()[-1])
    return best["serial"] / best["parallel"]


def band_from(ratio: Ratio, values) -> tuple[float, float]:
    """(lo, hi) from every recorded measurement of a ratio (all sittings): its worst value widened, on the
    failing side, by SPREAD_WIDTH x its measured spread (max - min), at least FLOOR x its median; open on the
    other side. A ratio that must show a gain has its lower end at MIN_GAIN or above."""
    v = np.asarray(values, dtype=float)
    width = max(SPREAD_WIDTH * float(v.max() - v.min()), FLOOR * float(np.median(v)))
    if ratio.better == "higher":
        lo = float(v.min()) - width
        return (max(lo, MIN_GAIN) if ratio.gain else lo), math.inf
    return 0.0, float(v.max()) + width


def passes(band, value) -> bool:
    """Inside the band, or not measurable on this machine (NaN: skipped)."""
    return math.isnan(value) or band[0] <= value <= band[1]


def load_bands(path=None) -> dict:
    """Each ratio's band (lo, hi) from the baseline TOML (default paths.reference_baseline(); lo 0 and hi inf
    where unset); SceneError (one line) when the file or a ratio is missing."""
    import tomllib

    from ..config import SceneError

    path = path or paths.reference_baseline()
    try:
        data = tomllib.loads(Path(path).read_text())
    except FileNotFoundError:
        raise SceneError(f"{path}: no baseline (run `dembench check --update` to measure one)") from None
    bands = {}
    for r in RATIOS:
        entry = data.get("ratios", {}).get(r.name)
        if entry is None:
            raise SceneError(f"{path}: ratios.{r.name}: missing (run `dembench check --update`)")
        bands[r.name] = (float(entry.get("lo", 0.0)), float(entry.get("hi", math.inf)))
    return bands


def load_sittings(path) -> list[dict]:
    """The sittings recorded in a bands file: each {"machine": {...}, "values": {ratio: [values]}}; [] when
    there is no such file."""
    import tomllib

    try:
        data = tomllib.loads(Path(path).read_text())
    except FileNotFoundError:
        return []
    return [{"machine": {k: v for k, v in s.items() if k != "values"}, "values": s["values"]}
            for s in data.get("sitting", [])]


def measure_rounds(quick: bool = True, rounds: int = UPDATE_ROUNDS, log=None) -> dict:
    """{ratio: [values]}: `rounds` measurements of every ratio, one sitting's."""
    out: dict = {r.name: [] for r in RATIOS}
    for k in range(rounds):
        if log:
            log(f"measuring round {k + 1} of {rounds}")
        for name, v in measure(quick).items():
            out[name].append(v)
    return out


def write_bands(values: dict, path=None, history=None) -> dict:
    """Record a sitting ({ratio: [values]}, or {ratio: value}) after the last MAX_SITTINGS - 1 of `history`
    (default: those already in `path`), and write every ratio's band from all their values (band_from).
    Returns the bands. SceneError when a ratio that must show a gain measured none."""
    from ..config import SceneError
    from ..io.atomic import atomic_write_text
    from ..io.meta import machine, metadata

    path = Path(path or paths.baseline())
    values = {k: [float(x) for x in (v if isinstance(v, (list, tuple)) else [v])] for k, v in values.items()}
    history = load_sittings(path) if history is None else history
    sittings = history[-(MAX_SITTINGS - 1):] + [{"machine": {**metadata(), **machine()}, "values": values}]
    for r in RATIOS:
        if r.gain and not any(math.isnan(x) for x in values[r.name]) and max(values[r.name]) < MIN_GAIN:
            raise SceneError(f"{r.name}: measured {max(values[r.name]):.3g}, below the required gain {MIN_GAIN:g} "
                             "on this machine: no band written")
    lines = ["# Bands of `dembench check` (regenerate: make check-update, which adds a sitting).",
             f"# A band is the worst value of the last {MAX_SITTINGS} sittings widened, on the failing side, by "
             f"{SPREAD_WIDTH:g} x their spread (max - min),",
             f"# at least {FLOOR:.0%} of their median; a ratio that must show a gain (the 2-rank speedup) is held at "
             f">= {MIN_GAIN:g}.", ""]
    bands = {}
    for r in RATIOS:
        every = [x for st in sittings for x in st["values"].get(r.name, []) if not math.isnan(x)]
        lo, hi = band_from(r, every)
        bands[r.name] = (lo, hi)
        lines += [f"[ratios.{r.name}]", f'about = "{r.about}"', f'better = "{r.better}"',
                  f"median = {float(np.median(every)):.4g}", f"spread = {(max(every) - min(every)) / np.median(every):.3f}",
                  f"values = {len(every)}", f"lo = {lo:.4g}" if r.better == "higher" else f"hi = {hi:.4g}", ""]
    for st in sittings:
        lines += ["[[sitting]]"] + [f'{k} = "{v}"' for k, v in st["machine"].items()] + ["[sitting.values]"]
        lines += [f"{k} = [{', '.join(f'{x:.4g}' for x in v)}]" for k, v in st["values"].items()] + [""]
    atomic_write_text(path, "\n".join(lines))
    return bands


def cores_busy(seconds: float = 1.0) -> float:
    """Cores busy over the next `seconds` (/proc/stat, all processes: niced work too, which still slows the
    two-rank ratio), or the 1-minute load average where there is no /proc/stat."""
    import os
    import time

    def sample():
        with open("/proc/stat") as fh:
            v = [int(x) for x in fh.readline().split()[1:]]
        return sum(v), v[3] + (v[4] if len(v) > 4 else 0)     # total; idle + iowait (jiffies)

    try:
        t0, i0 = sample()
        time.sleep(seconds)
        t1, i1 = sample()
    except (OSError, ValueError, IndexError):
        return os.getloadavg()[0]
    return (os.cpu_count() or 1) * (1.0 - (i1 - i0) / max(t1 - t0, 1))


def load_report() -> str:
    """The machine's load in words: cores busy now (cores_busy) of the cores, and the 1-minute load average."""
    import os

    return (f"machine load: {cores_busy():.2f} of {os.cpu_count()} cores busy now, 1-minute load average "
            f"{os.getloadavg()[0]:.2f}")


def wait_for_quiet(log, limit: float = QUIET_WAIT) -> float:
    """Wait until under QUIET_CORES cores are busy (this process waits idle) or `limit` s pass; returns the
    cores busy at the end."""
    import time

    t0 = time.perf_counter()
    busy = cores_busy(2.0)
    if busy > QUIET_CORES:
        log(f"waiting for the machine to be quiet ({busy:.2f} cores busy; up to {limit:.0f} s)")
        while busy > QUIET_CORES and time.perf_counter() - t0 < limit:
            busy = cores_busy(5.0)
        log(f"{busy:.2f} cores busy after {time.perf_counter() - t0:.0f} s")
    return busy


def run(quick: bool = True, bands: dict | None = None, log=print) -> tuple[bool, list[dict]]:
    """Measure, compare with the bands, re-measure failures up to RETRIES times (a ratio that needs every
    core after the machine is quiet). Returns (ok, table rows)."""
    bands = bands or load_bands()
    log(f"measuring {len(RATIOS)} timing ratios")
    values = measure(quick)
    attempts = 1
    while attempts <= RETRIES and not all(passes(bands[k], v) for k, v in values.items()):
        failing = [k for k, v in values.items() if not passes(bands[k], v)]
        log(f"outside the band: {', '.join(failing)}; {load_report()}; measuring again ({attempts}/{RETRIES})")
        if any(k in NEEDS_ALL_CORES for k in failing):
            wait_for_quiet(log)
        again = measure(quick, failing)
        for k in failing:                   # a ratio counts as failed only if it fails every time
            if _closer(bands[k], again[k], values[k]):
                values[k] = again[k]
        attempts += 1
    rows = [dict(ratio=r.name, measured=values[r.name], band=bands[r.name], better=r.better,
                 verdict="skipped" if math.isnan(values[r.name]) else
                 "pass" if passes(bands[r.name], values[r.name]) else "FAIL") for r in RATIOS]
    return all(row["verdict"] != "FAIL" for row in rows), rows


def _closer(band, new, old) -> bool:
    """True when `new` lies nearer the band than `old` (the better of two noisy measurements)."""
    def dist(v):
        return max(band[0] - v, v - band[1], 0.0)
    return dist(new) < dist(old)


def update(quick: bool = True, baseline=None, log=print) -> list[str]:
    """`dembench check --update`: a sitting measured (UPDATE_ROUNDS rounds) and added to the bands file
    `baseline` (default paths.baseline(); its earlier sittings, else the committed file's, kept); returns a
    line per ratio (the values' range and the band) and the closing line. SceneError: no band written."""
    baseline = baseline or str(paths.baseline())
    history = load_sittings(baseline) or load_sittings(paths.REFERENCE / "baseline" / "ratios.toml")
    values = measure_rounds(quick, log=log)
    bands = write_bands(values, baseline, history=history)
    lines = [f"{r.name:36s} {min(values[r.name]):9.3f}-{max(values[r.name]):<9.3f} "
             + (f">= {bands[r.name][0]:.3g}" if r.better == "higher" else f"<= {bands[r.name][1]:.3g}") for r in RATIOS]
    return lines + [f"a sitting added to {len(history)} earlier one(s); bands written to {baseline}"]


def gate(quick: bool = True, baseline=None, log=print) -> tuple[list[str], str | None]:
    """`dembench check`: every ratio measured against the bands of `baseline` (default the committed
    results/baseline/ratios.toml); returns (the table's lines, the failure to end on or None)."""
    ok, rows = run(quick, load_bands(baseline or paths.reference_baseline()), log=log)
    lines = [f"{'ratio':36s} {'measured':>9s}  {'band':>17s}  verdict"]
    for row in rows:
        lo, hi = row["band"]
        band = f">= {lo:.3g}" if math.isinf(hi) else f"<= {hi:.3g}"
        lines.append(f"{row['ratio']:36s} {row['measured']:9.3f}  {band:>17s}  {row['verdict']}")
    failure = None if ok else (f"performance regression: a ratio is outside its band (measured again {RETRIES} "
                               f"times; {load_report()})")
    return lines, failure
