"""Neighbor estimate: one registry of strategies, all keeping the contract of `base.py`.

`STRATEGIES[name]` is a ready instance; `STRATEGIES[name].new()` gives one with its own state.
The CLI's choices and a sweep's search axis are this dict's keys.
"""
from .base import SearchStrategy, sort_pairs
from .brute import BruteForce
from .cells import LinkCells

STRATEGIES: dict[str, SearchStrategy] = {s.name: s for s in (BruteForce(), LinkCells())}

__all__ = ["STRATEGIES", "SearchStrategy", "sort_pairs"]
