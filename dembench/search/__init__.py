"""Neighbor estimate: one registry of strategies, all keeping the contract of `base.py`.

`STRATEGIES[name]` is a factory: `STRATEGIES[name](skin=...)` (skin in m: the verlet list's margin; the
others take none) gives a strategy with its own state; `make_strategy(name, skin)` checks the name first.
`builds` on each counts how often it built its structure (every call but for verlet). The CLI's choices
and a sweep's search axis are this dict's keys.
"""
from .auto import AutoSearch
from .base import SearchStrategy, sort_pairs
from .direct import DIRECT
from .verlet import SKIN_FRACTION, VerletList, default_skin

STRATEGIES: dict[str, type[SearchStrategy]] = {**DIRECT, VerletList.name: VerletList, AutoSearch.name: AutoSearch}


def make_strategy(name: str, skin: float | None = None) -> SearchStrategy:
    """A fresh strategy `name` with its own state; skin (m) sets the verlet skin (None: the default)."""
    if name not in STRATEGIES:
        raise ValueError(f"search = {name!r}: allowed: {', '.join(STRATEGIES)}")
    return STRATEGIES[name](skin=skin)

__all__ = ["SKIN_FRACTION", "STRATEGIES", "SearchStrategy", "default_skin", "make_strategy", "sort_pairs"]
