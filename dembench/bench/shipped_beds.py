"""The settled beds that ship with dembench: compressed HDF5 files under dembench/data/beds/ and their
manifest (manifest.json: per bed its file, sha256, size and statistics, and where it was deposited).

A shipped bed file holds what the physics needs and nothing it can derive (format SHIPPED_FORMAT):
    id         (n,)    int64    the bodies' ids
    x          (n,3)   float64  centres of mass (m)
    q          (n,4)   float64  principal frames, body -> world (w, x, y, z)
    v, w       (n,3)   float32  velocity (m/s), angular velocity (rad/s)
    axes_rows  (u,k)   float64  the bed's distinct semi-axes (m): k = 1 sphere (radius), 3 ellipsoid
                                (a, b, c), 6 poly-ellipsoid (a+, a-, b+, b-, c+, c-)
    axes_index (n,)    int32    each body's row of axes_rows
and, as JSON attributes, the bed's scene (the protocol's box, material and time step), its deposition
record (`info`: protocol, seed, stage steps, build time, commit, host) and the format. Mass, inertia,
bounding radius and a poly-ellipsoid's shape frame are rebuilt from the axes and the density, to the same
bits as the deposited bed's. Positions, frames and semi-axes are float64: an overlap is ~1e-7 of a grain's
size, below float32's resolution of a position. The residual velocities of a settled bed are float32
(7 digits): the rounding moves a body by |v| 6e-8 dt a step, at most 4e-15 m in the shipped beds, against
overlaps of ~1e-10 m (docs/beds.md).
The axes are stored once per distinct row: a tiled bed repeats its tile's k x k times (lossless, a fifth
of a tiled ellipsoid bed's bytes).
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

from ..io.atomic import atomic_write_text, locked
from ..io.hdf5 import SnapshotError, atomic_h5, open_h5, read_attrs, read_dataset, write_dataset
from ..particles import ELLIPSOID, SPHERE, Particles
from ..shapes.registry import shape_of

SHIPPED_DIR = Path(__file__).resolve().parents[1] / "data" / "beds"
MANIFEST = "manifest.json"
SHIPPED_FORMAT = 2
STATISTICS = ("packing_fraction", "coordination", "pairs_per_particle", "wall_contacts")


class ShippedBedError(SnapshotError):
    """A shipped bed does not match its manifest entry, or cannot be read (message: one line)."""


def bed_file(shape: str, n: int, seed: int, protocol: int) -> str:
    """The file name of a bed, shipped or cached."""
    return f"{shape}-n{n}-seed{seed}-p{protocol}.h5"


def file_sha256(path) -> str:
    """The SHA-256 of the file's bytes, hex, read in 1 MiB blocks."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def manifest(directory: Path = SHIPPED_DIR) -> dict:
    """{file name: entry} of the shipped beds (empty when there is no manifest)."""
    path = Path(directory) / MANIFEST
    if not path.exists():
        return {}
    try:
        beds = json.loads(path.read_text())["beds"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ShippedBedError(f"{path}: not a bed manifest ({exc})") from None
    return {b["file"]: b for b in beds}


def find(shape: str, n: int, seed: int, protocol: int, directory: Path = SHIPPED_DIR) -> dict | None:
    """The manifest entry of the shipped bed (shape, n, seed, protocol), or None."""
    return manifest(directory).get(bed_file(shape, n, seed, protocol))


def write(path, scene: dict, particles: Particles, info: dict):
    """Write a bed in the shipped format (gzip 9 with byte shuffling; every dataset with its checksum)."""
    kind = int(particles.kind[0]) if particles.n else SPHERE
    if np.any(particles.kind != kind) or np.any(particles.members != 0):
        raise ValueError("a shipped bed holds bodies of one kind and no clumps")
    shape = shape_of(kind)
    if set(shape.fields) - {"axes"}:              # the format keeps semi-axes only; its reader infers the kind
        raise ValueError(f"a shipped bed holds semi-axes only: a {shape.name} bed (its {', '.join(shape.fields)}) "
                         "stays in the bed cache")
    axes = particles.axes
    axes = axes[:, :1] if kind == SPHERE else axes[:, ::2] if kind == ELLIPSOID else axes
    rows, index = np.unique(axes, axis=0, return_inverse=True)
    packed = {"id": particles.id, "x": particles.x, "q": particles.q, "v": particles.v.astype(np.float32),
              "w": particles.w.astype(np.float32), "axes_rows": rows, "axes_index": index.reshape(-1).astype(np.int32)}
    with atomic_h5(path) as h:
        for name, data in packed.items():
            write_dataset(h, name, data, compression="gzip", compression_opts=9, shuffle=True)
        h.attrs["format"] = json.dumps(SHIPPED_FORMAT)
        h.attrs["scene"] = json.dumps(scene)
        h.attrs["info"] = json.dumps(info)


def read(path, entry: dict | None = None) -> tuple[dict, Particles, dict]:
    """(scene dict, Particles, info) of a shipped bed; with its manifest entry, the file's sha256 is checked
    against it first."""
    path = Path(path)
    if entry is not None:
        if not path.exists():
            raise ShippedBedError(f"{path}: listed in {MANIFEST} but missing (restore it: git checkout -- {path})")
        if file_sha256(path) != entry["sha256"]:
            raise ShippedBedError(f"{path}: does not match its sha256 in {MANIFEST}: the file is damaged or was "
                                  f"changed (restore it: git checkout -- {path}; check all: dembench beds verify)")
    with open_h5(path) as h:
        attrs = read_attrs(h, path)
        if attrs.get("format") != SHIPPED_FORMAT:
            raise ShippedBedError(f"{path}: not a shipped bed (format {attrs.get('format')!r}, expected "
                                  f"{SHIPPED_FORMAT})")
        got = {name: read_dataset(h, name, path) for name in ("id", "x", "q", "v", "w", "axes_rows", "axes_index")}
    rows, index = got["axes_rows"], got["axes_index"]
    if index.shape != got["id"].shape or (len(index) and not 0 <= index.min() <= index.max() < len(rows)):
        raise ShippedBedError(f"{path}: axes_index does not index axes_rows ({len(rows)} rows)")
    axes = rows[index]
    axes6 = np.repeat(axes, 6 // axes.shape[1], axis=1) if axes.shape[1] in (1, 3) else axes
    particles = Particles.build(got["id"], axes6, got["x"], attrs["scene"]["material"]["density"],
                                v=got["v"].astype(np.float64), w=got["w"].astype(np.float64))
    particles.q = got["q"]            # the stored principal frames, not rebuilt from the shape frames
    return attrs["scene"], particles, attrs["info"]


def add(scene: dict, particles: Particles, info: dict, statistics: dict, directory: Path = SHIPPED_DIR) -> dict:
    """Write the bed into the shipped set and record it in the manifest (replacing an entry of the same
    name); `statistics`: bed_statistics of the bed as it loads. Returns the entry."""
    directory = Path(directory)
    name = bed_file(info["shape"], info["n"], info["seed"], info["protocol"])
    path = directory / name
    write(path, scene, particles, info)
    entry = {"file": name, "shape": info["shape"], "n": info["n"], "seed": info["seed"],
             "protocol": info["protocol"], "sha256": file_sha256(path), "bytes": path.stat().st_size,
             "statistics": {k: statistics[k] for k in STATISTICS},
             "deposited": {k: info.get(k) for k in ("git", "host", "cpu", "timestamp", "build_seconds",
                                                     "stage_steps", "tiles", "tile_n")}}
    with locked(directory / MANIFEST):
        beds = manifest(directory)
        beds[name] = entry
        ordered = sorted(beds.values(), key=lambda b: (b["shape"], b["n"], b["seed"], b["protocol"]))
        atomic_write_text(directory / MANIFEST, json.dumps({"format": SHIPPED_FORMAT, "beds": ordered},
                                                           indent=1) + "\n")
    return entry


def loaded_statistics(scene: dict, particles: Particles) -> dict:
    """bed_statistics of the bed as a run starts from it (contacts at the stored state, nothing stepped)."""
    from ..config import scene_from_dict
    from ..simulation import Simulation
    from .bed_physics import bed_statistics

    sim = Simulation(scene_from_dict(scene), particles.copy())
    sim.run(0)
    return bed_statistics(sim)


def verify(entry: dict, directory: Path = SHIPPED_DIR, statistics: bool = True) -> list[str]:
    """What is wrong with one shipped bed (empty: nothing): its sha256, and with `statistics` the statistics
    recomputed from the file against the manifest's (equal to 1e-9 relative: the contacts of a static bed are
    found by the same arithmetic on every machine save for pairs at a round-off from touching)."""
    try:
        scene, particles, _ = read(Path(directory) / entry["file"], entry)
    except SnapshotError as exc:
        return [str(exc)]
    problems = []
    if particles.n != entry["n"]:
        problems.append(f"{entry['file']}: {particles.n} bodies, the manifest says {entry['n']}")
    if statistics:
        now = loaded_statistics(scene, particles)
        for k in STATISTICS:
            want, got = entry["statistics"][k], now[k]
            if not np.isclose(got, want, rtol=1e-9, atol=0.0):
                problems.append(f"{entry['file']}: {k} {got:.6g}, the manifest says {want:.6g}")
    return problems


def sizes(directory: Path = SHIPPED_DIR) -> int:
    """Bytes of all shipped bed files."""
    return sum(b["bytes"] for b in manifest(directory).values())

