"""Neighbor estimate: one registry of strategies, all keeping the contract of `base.py`.

`STRATEGIES[name]` is a ready instance; `STRATEGIES[name].new()` or `make_strategy(name, skin)` gives one
with its own state. `builds` on each counts how often it built its structure (every call but for verlet).
The CLI's choices and a sweep's search axis are this dict's keys.
"""
from .base import SearchStrategy, sort_pairs
from .brute import BruteForce
from .cells import LinkCells
from .tree import BoundingVolumeTree

STRATEGIES: dict[str, SearchStrategy] = {s.name: s for s in (BruteForce(), LinkCells(), BoundingVolumeTree())}

from .verlet import VerletList  # noqa: E402  (built over the strategies above)
from .auto import AutoSearch  # noqa: E402

STRATEGIES.update({s.name: s for s in (VerletList(), AutoSearch())})


def make_strategy(name: str, skin: float | None = None) -> SearchStrategy:
    """A fresh strategy with its own state; skin (m) sets the verlet skin (ignored by the others)."""
    if name not in STRATEGIES:
        raise ValueError(f"search = {name!r}: allowed: {', '.join(STRATEGIES)}")
    return VerletList(skin=skin) if name == "verlet" else STRATEGIES[name].new()

__all__ = ["STRATEGIES", "SearchStrategy", "make_strategy", "sort_pairs"]
