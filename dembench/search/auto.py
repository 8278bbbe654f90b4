"""`auto`: the fastest of `brute`, `cells` and `tree` for the input at hand, from a calibration measured
on this machine.

Calibration (once per machine and dembench version, cached as JSON under the cache root's `search/`):
each strategy is timed, process CPU time, min over repeats, on random clouds of spheres at packing
fraction 0.3 for n in CAL_N and size spreads in CAL_SPREAD. The spread that matters is r_max / r_median
(link cells are sized by the largest sphere, so a few coarse grains among fines fill every cell with
fines), and the calibration clouds are bimodal: 1% of the spheres (at least one) `spread` times larger.
Rule (`choose`): take the calibrated spread nearest the input's r_max / r_median in log scale; estimate each strategy's time
at the input's n by log-log interpolation between the two calibrated n around it (outside the range: the
nearest calibrated n, scaled by n / n_calibrated); use the fastest. The choice is remade only when n
changes (radii are fixed in a run); after it, a call costs one length check more than the chosen
strategy's. `choice` holds the current one.
"""
from __future__ import annotations

import json
import math
import socket
import time

import numpy as np

from .. import __version__
from ..io.cache import cache_root
from ..io.atomic import atomic_write_text
from .base import SearchStrategy, checked
from .direct import DIRECT

CANDIDATES = ("brute", "cells", "tree")
CAL_N = (16, 32, 48, 64, 96, 128, 256, 512, 1024, 4096)
CAL_SPREAD = (1.0, 3.0, 10.0, 30.0)


def calibration_cloud(n: int, spread: float, seed: int = 0):
    """Centres (n,3) and radii (n,) of a random cloud: radius 1 (scale-free), 1% of them (at least one)
    `spread`; box sized for a sphere packing fraction of 0.3."""
    rng = np.random.default_rng(seed)
    r = np.ones(n)
    if spread > 1.0:
        r[rng.permutation(n)[:max(1, n // 100)]] = spread
    side = (4.0 / 3.0 * math.pi * float((r ** 3).sum()) / 0.3) ** (1.0 / 3.0)
    return rng.uniform(0.0, side, (n, 3)), r


def cpu_seconds_per_call(fn, budget=0.02, repeats=5, warm=True):
    """Min over repeats of the process CPU seconds of one call of fn, each repeat looping for at least
    `budget` s (warm: one untimed call first)."""
    if warm:
        fn()
    best = math.inf
    for _ in range(repeats):
        calls, t0 = 0, time.process_time()
        while True:
            fn()
            calls += 1
            t = time.process_time() - t0
            if t >= budget:
                break
        best = min(best, t / calls)
    return best


def measure_calibration() -> dict:
    """{"n": [...], "spread": [...], "seconds": {strategy: [[s per call for each n] per spread]}, host, version}."""
    seconds = {name: [] for name in CANDIDATES}
    for spread in CAL_SPREAD:
        clouds = [calibration_cloud(n, spread) for n in CAL_N]
        for name in CANDIDATES:
            s = DIRECT[name]()
            seconds[name].append([cpu_seconds_per_call(lambda: s.pairs(x, r)) for x, r in clouds])
    return {"n": list(CAL_N), "spread": list(CAL_SPREAD), "seconds": seconds, "host": socket.gethostname(),
            "version": __version__}


def calibration_path():
    """Where this machine's calibration of the searches is cached (JSON, per host and dembench version)."""
    return cache_root() / "search" / f"auto-{socket.gethostname()}-{__version__}.json"


def calibration(refresh: bool = False) -> dict:
    """The cached calibration of this machine, measured now if missing (or refresh)."""
    path = calibration_path()
    if path.exists() and not refresh:
        return json.loads(path.read_text())
    table = measure_calibration()
    atomic_write_text(path, json.dumps(table, indent=1))
    return table


def _nearest_log(values, v):
    return min(range(len(values)), key=lambda k: abs(math.log(values[k]) - math.log(max(v, 1e-300))))


def _estimate(ns, ts, n):
    """Time at n from calibrated times ts at sizes ns (ascending): log-log interpolation inside the range,
    proportional to n outside it."""
    if n <= ns[0]:
        return ts[0] * n / ns[0]
    if n >= ns[-1]:
        return ts[-1] * n / ns[-1]
    k = next(k for k in range(1, len(ns)) if ns[k] >= n)
    f = math.log(n / ns[k - 1]) / math.log(ns[k] / ns[k - 1])
    return math.exp((1 - f) * math.log(ts[k - 1]) + f * math.log(ts[k]))


def choose(table: dict, n: int, spread: float) -> str:
    """The strategy `auto` uses for n particles of size spread r_max / r_median (the module's rule)."""
    if n < 2:
        return "brute"
    s = _nearest_log(table["spread"], spread)
    times = {name: _estimate(table["n"], table["seconds"][name][s], n) for name in table["seconds"]}
    return min(times, key=times.get)


class AutoSearch(SearchStrategy):
    """`auto` over a calibration table (None: this machine's cached one, measured at the first call)."""

    name = "auto"
    complexity = "that of the strategy it picks"

    def __init__(self, table: dict | None = None, skin: float | None = None):   # no buffers of its own
        self.table = table
        self.choice = None
        self._n = -1
        self._strategies = {}
        self._inner = None

    @property
    def calls(self):
        """Calls of the strategies it chose."""
        return sum(s.calls for s in self._strategies.values())

    @property
    def builds(self):
        """Structure builds of the strategies it chose."""
        return sum(s.builds for s in self._strategies.values())

    def pairs(self, x: np.ndarray, r_bound: np.ndarray, n_owned: int | None = None) -> np.ndarray:
        """SearchStrategy.pairs by the strategy the table picks for n bodies of this size spread (chosen
        again when n changes)."""
        if len(x) != self._n:
            self._choose(*checked(x, r_bound, n_owned)[:2])
        return self._inner.pairs(x, r_bound, n_owned)

    def _choose(self, x, r):
        if self.table is None:
            self.table = calibration()
        positive = r[r > 0]
        spread = float(positive.max() / np.median(positive)) if positive.size else 1.0
        self.choice, self._n = choose(self.table, x.shape[0], spread), x.shape[0]
        if self.choice not in self._strategies:
            self._strategies[self.choice] = DIRECT[self.choice]()
        self._inner = self._strategies[self.choice]
