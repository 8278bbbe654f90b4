"""Communication time per step from measured latency and bandwidth.

A halo refresh sends `messages` messages per rank, each of rows x ROW_BYTES (the packed state: x, v, w,
q as 13 float64); the step's one reduction is an allreduce whose latency grows as log2 of the ranks.
Latency (s), bandwidth (bytes/s) and allreduce latency (s) are measured by `calibrate.py` (ping-pong and
allreduce on 2 ranks of this machine)."""
from __future__ import annotations

import math
from dataclasses import dataclass

ROW_BYTES = 13 * 8


@dataclass(frozen=True)
class CommModel:
    latency: float            # s per point-to-point message
    bandwidth: float          # bytes / s
    allreduce: float          # s per allreduce at 2 ranks

    def halo(self, rows: float, messages: float) -> float:
        """Seconds for one halo refresh of `rows` halo rows spread over `messages` messages."""
        if messages == 0:
            return 0.0
        return messages * self.latency + rows * ROW_BYTES / self.bandwidth

    def reduction(self, ranks: int) -> float:
        """Seconds for the step's allreduce over `ranks` ranks (recursive doubling: log2 p rounds)."""
        return 0.0 if ranks <= 1 else self.allreduce * math.ceil(math.log2(ranks))
