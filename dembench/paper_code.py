"""The paper's own code (ParaEllip3d) as run on this project's machines: not the paper's printed numbers
(dembench/paper.py holds those), and not measured by dembench; copied from the project's notes, each with
where it comes from.

- PAPER_MD_*: `../shared/PAPER.md`, ParaEllip3d's serial O(n^2) path on packed beds of its reference
  deposition input (one core of a project machine): wall s per step by N, and the beds' bounding-sphere
  candidate pairs per particle (its range over the beds).
- SETTLED_BEDS_*: `../shared/peers/paraellip3d/README.md`, the same code on the four settled beds it deposited
  (shipped there), 2026-12-24, AMD EPYC 2-core VM, one sitting: wall s per step and candidate pairs per body.
"""
from __future__ import annotations

PAPER_MD_SECONDS = {150: 3.72e-3, 500: 1.39e-2, 2000: 7.17e-2, 5000: 2.35e-1}
PAPER_MD_PAIRS_PER_PARTICLE = (3.0, 3.7)
SETTLED_BEDS_SECONDS = {150: 4.82e-3, 500: 1.82e-2, 2000: 9.03e-2, 5000: 2.90e-1}
SETTLED_BEDS_PAIRS_PER_PARTICLE = {150: 3.00, 500: 3.40, 2000: 3.65, 5000: 3.72}
