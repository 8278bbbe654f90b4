"""Communication time per step from measured latency and bandwidth.

A halo refresh sends `messages` messages per rank, each of rows x ROW_BYTES (the packed state: x, v, w,
q as 13 float64), and packs and unpacks every row; the step's one reduction is an allreduce whose latency
grows as log2 of the ranks. Latency (s), bandwidth (bytes/s), allreduce latency (s) and the refresh's
cost per row (s: the packing, the call and the copy, which exceed the wire's bytes / bandwidth) are
measured by `calibrate.py` on 2 ranks of this machine. Not in it: the wait for a slower rank (load
imbalance), which lands in the measured communication timers (parallel/simulation.py)."""
from __future__ import annotations

import math
from dataclasses import dataclass

ROW_BYTES = 13 * 8


@dataclass(frozen=True)
class CommModel:
    latency: float            # s per point-to-point message
    bandwidth: float          # bytes / s
    allreduce: float          # s per allreduce at 2 ranks
    per_row: float = 0.0      # s per halo row packed, sent and unpacked (0: the wire's bytes only)

    @classmethod
    def from_row(cls, row) -> "CommModel":
        """From a results/comm.csv row (calibrate.py)."""
        return cls(float(row["latency"]), float(row["bandwidth"]), float(row["allreduce"]),
                   float(row.get("halo_per_row", 0.0)))

    def halo(self, rows: float, messages: float) -> float:
        """Seconds for one halo refresh of `rows` halo rows spread over `messages` messages."""
        if messages == 0:
            return 0.0
        return messages * self.latency + rows * max(ROW_BYTES / self.bandwidth, self.per_row)

    def reduction(self, ranks: int) -> float:
        """Seconds for the step's allreduce over `ranks` ranks (recursive doubling: log2 p rounds)."""
        return 0.0 if ranks <= 1 else self.allreduce * math.ceil(math.log2(ranks))
