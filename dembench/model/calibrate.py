"""Measure the communication model's constants on this machine: run under `mpiexec -n 2`.

    .venv/bin/mpiexec -n 2 -bind-to core .venv/bin/python -m dembench.model.calibrate [--out runs/comm.csv; make model-reference: results/]

Ping-pong of float64 messages from 8 bytes to 1 MiB (one-way time = half the round trip, min over
repeats), fitted as t = latency + bytes / bandwidth by least squares over all sizes; the allreduce of
4 float64 (the step's reduction), median over repeats; and the halo refresh as the engine does it (pack
`rows` rows of state, Sendrecv with the other rank, unpack; parallel/simulation.py), median over repeats
for 10 to 10,000 rows, fitted as t = per message + rows x per row (the software's share: numba packing,
mpi4py's call, the copy). Rank 0 appends one row to --out."""
from __future__ import annotations

import argparse
import time

import numpy as np

from ..paths import comm_csv

SIZES = [1, 8, 64, 512, 4096, 32768, 131072]          # float64 per message
REPEATS = 200


def ping_pong(comm, count: int, repeats: int) -> float:
    """Seconds one way for a message of `count` float64 between ranks 0 and 1 (min over repeats)."""
    buf = np.zeros(count)
    best = float("inf")
    for _ in range(repeats):
        comm.Barrier()
        t = time.perf_counter()
        if comm.Get_rank() == 0:
            comm.Send(buf, dest=1)
            comm.Recv(buf, source=1)
        else:
            comm.Recv(buf, source=0)
            comm.Send(buf, dest=0)
        best = min(best, (time.perf_counter() - t) / 2)
    return best


def allreduce_time(comm, repeats: int) -> float:
    """Seconds for an allreduce (MAX) of 4 float64 over `comm`, median over `repeats`."""
    from mpi4py import MPI

    send, recv = np.zeros(4), np.zeros(4)
    times = []
    for _ in range(repeats):
        comm.Barrier()
        t = time.perf_counter()
        comm.Allreduce(send, recv, op=MPI.MAX)
        times.append(time.perf_counter() - t)
    return float(np.median(times))


HALO_ROWS = [10, 100, 1000, 3000, 10000]


def halo_refresh(comm, rows: int, repeats: int) -> float:
    """Seconds for one halo refresh of `rows` rows with the other rank, as the engine's (median)."""
    from ..parallel.pack import pack_state, unpack_state

    n = rows * 2
    rng = np.random.default_rng(0)
    x, v, w, q = rng.random((n, 3)), rng.random((n, 3)), rng.random((n, 3)), rng.random((n, 4))
    which = np.arange(rows, dtype=np.int64)
    send, recv = np.empty((rows, 13)), np.empty((rows, 13))
    other = 1 - comm.Get_rank()
    times = []
    for _ in range(repeats):
        comm.Barrier()
        t = time.perf_counter()
        pack_state(x, v, w, q, which, send)
        comm.Sendrecv(send, dest=other, recvbuf=recv, source=other)
        unpack_state(recv, rows, x, v, w, q)
        times.append(time.perf_counter() - t)
    return float(np.median(times))


def main():
    """Measures the constants on 2 ranks (module docstring); rank 0 appends their row to --out (comm.csv)."""
    from mpi4py import MPI

    from ..io.meta import metadata
    from ..io.store import append_rows

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(comm_csv()))
    a = ap.parse_args()
    comm = MPI.COMM_WORLD
    if comm.Get_size() != 2:
        raise SystemExit(f"calibrate: run on 2 ranks (mpiexec -n 2), not {comm.Get_size()}")
    times = [ping_pong(comm, n, REPEATS if n < 32768 else 40) for n in SIZES]
    reduce = allreduce_time(comm, REPEATS)
    halo_refresh(comm, 1, 3)                   # compile the packing kernels before timing
    refresh = [halo_refresh(comm, r, REPEATS if r < 3000 else 50) for r in HALO_ROWS]
    if comm.Get_rank() == 0:
        nbytes = np.array(SIZES, float) * 8
        slope, latency = np.polyfit(nbytes, times, 1)
        per_row, per_message = np.polyfit(np.array(HALO_ROWS, float), refresh, 1)
        row = dict(latency=float(max(latency, times[0] * 0.5)), bandwidth=float(1.0 / slope), allreduce=reduce,
                   halo_per_message=float(per_message), halo_per_row=float(per_row),
                   ping_8B=times[1], ping_1MiB=times[-1], **metadata())
        append_rows(a.out, [row], list(row))
        print(f"latency {row['latency'] * 1e6:.2f} us, bandwidth {row['bandwidth'] / 1e9:.2f} GB/s, "
              f"allreduce {reduce * 1e6:.2f} us (8 B one way {times[1] * 1e6:.2f} us, 1 MiB {times[-1] * 1e6:.1f} us); "
              f"halo refresh {per_message * 1e6:.2f} us per message + {per_row * 1e9:.1f} ns per row "
              f"({', '.join(f'{r}: {t * 1e6:.1f} us' for r, t in zip(HALO_ROWS, refresh))})")


if __name__ == "__main__":
    main()
