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
    """A machine's communication constants (calibrate.py): latency s per message, bandwidth bytes/s, the
    2-rank allreduce s, and the halo refresh's s per row."""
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


# The paper's interconnect, FDR InfiniBand 4X (Mellanox ConnectX-3), for messages between nodes: the
# latency is the ConnectX-3 product brief's MPI figure ("0.7 us"); the bandwidth the FDR 4X data rate,
# 4 lanes x 14.0625 Gb/s x 64/66 = 54.5 Gb/s = 6.82 GB/s, the link's ceiling (osu_bw reaches ~6 GB/s).
FDR_LATENCY = 0.7e-6          # s per message
FDR_BANDWIDTH = 6.82e9        # bytes / s
RANKS_PER_NODE = 16           # the paper's nodes: 2 x 8-core Xeon E5-2670


@dataclass(frozen=True)
class MessageCosts:
    """A link's costs: alpha s per message, beta bytes/s, gamma s per row packed or unpacked (the software's
    share of a refresh: numba packing, the copy out of the receive buffer), and the allreduce's s per
    round (recursive doubling: ceil(log2 p) rounds)."""
    alpha: float
    beta: float
    gamma: float
    round: float

    @classmethod
    def calibrated(cls, row) -> "MessageCosts":
        """This machine's, from a results/comm.csv row (calibrate.py, 2 ranks, shared memory): gamma is the
        refresh's measured cost per row beyond the wire's bytes / bandwidth, half for the row packed and half
        for it unpacked."""
        bandwidth = float(row["bandwidth"])
        software = max(float(row.get("halo_per_row", 0.0)) - ROW_BYTES / bandwidth, 0.0)
        return cls(float(row["latency"]), bandwidth, 0.5 * software, float(row["allreduce"]))

    def message(self, sent_bytes: int, received_bytes: int, rows: int) -> float:
        """Seconds of one Sendrecv: alpha + the larger direction's bytes / beta + gamma per row packed or
        unpacked (`rows`: sent + received)."""
        return self.alpha + max(sent_bytes, received_bytes) / self.beta + self.gamma * rows


@dataclass(frozen=True)
class Network:
    """Where the messages go: within a node (`node`: its shared memory) and between nodes (`wire`), ranks
    placed `per_node` to a node in rank order (MPI's block placement). name: how rows label it."""
    name: str
    node: MessageCosts
    wire: MessageCosts
    per_node: int = RANKS_PER_NODE

    @classmethod
    def here(cls, row) -> "Network":
        """Every message at this machine's calibrated shared-memory costs."""
        costs = MessageCosts.calibrated(row)
        return cls("here", costs, costs)

    @classmethod
    def fdr(cls, row) -> "Network":
        """The paper's cluster: within a node this machine's shared-memory costs, between nodes FDR
        InfiniBand's latency and bandwidth (the packing stays this machine's gamma; a round of the
        allreduce across nodes costs the wire's latency)."""
        node = MessageCosts.calibrated(row)
        return cls("fdr", node, MessageCosts(FDR_LATENCY, FDR_BANDWIDTH, node.gamma, FDR_LATENCY))

    def refresh(self, rank: int, messages) -> float:
        """Seconds of one halo refresh of `rank` (its layout.Message list)."""
        total = 0.0
        for m in messages:
            far = any(other is not None and other // self.per_node != rank // self.per_node
                      for other in (m.to, m.source))
            total += (self.wire if far else self.node).message(m.bytes_sent, m.bytes_received, m.sent + m.received)
        return total

    def allreduce(self, ranks: int) -> float:
        """Seconds of one allreduce over `ranks` ranks: the rounds within a node at its costs, the rest on
        the wire."""
        if ranks <= 1:
            return 0.0
        rounds = math.ceil(math.log2(ranks))
        inside = min(rounds, math.ceil(math.log2(min(ranks, self.per_node)))) if self.per_node > 1 else 0
        return inside * self.node.round + (rounds - inside) * self.wire.round
