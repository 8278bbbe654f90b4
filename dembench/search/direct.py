"""The strategies that build their structure afresh at every call, by name: brute, cells, tree. `verlet`
keeps a list built by one of them and `auto` picks one of them by n, so both read this table (not the
package's STRATEGIES, which holds them too)."""
from .brute import BruteForce
from .cells import LinkCells
from .tree import BoundingVolumeTree

DIRECT = {s.name: s for s in (BruteForce, LinkCells, BoundingVolumeTree)}
