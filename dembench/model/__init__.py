"""The performance model (issue 11): per-rank step time T(n, p) = compute(CG + halo) + comm(n, p), with
compute measured across CG on this machine (compute.py), the halo the block decomposition implies
(halo.py) and communication from measured latency and bandwidth (comm.py); predict.py combines them."""
