"""`dembench beds` as functions: the shipped and cached beds listed (`listing`), the shipped ones checked
against their manifest (`verify_all`), one deposited afresh and compared with the shipped one
(`deposit_and_compare`), and a cached one added to the shipped set (`ship`). Each returns the lines the
command prints."""
from __future__ import annotations

from ..validate import InputError
from . import shipped_beds
from .beds import cache_dir, rebuild, settled_bed


def listing() -> list[str]:
    """A line per shipped bed (shape, n, seed, protocol, size, statistics, where it was deposited), then the
    cached beds that are not shipped and the interrupted depositions."""
    shipped = shipped_beds.manifest()
    lines = [f"{'shape':15s} {'n':>7s} {'seed':>4s} {'prot.':>5s} {'MB':>6s} {'packing':>8s} {'coord.':>7s} "
             f"{'pairs/p':>7s} {'walls':>6s}  deposited"]
    for b in shipped.values():
        st, dep = b["statistics"], b["deposited"]
        made = f"{dep['git']} on {dep['host']}, {dep['build_seconds'] / 60:.1f} min"
        if dep.get("tiles"):
            made += f" ({dep['tiles'][0]}x{dep['tiles'][1]} tiles of {dep['tile_n']:,})"
        lines.append(f"{b['shape']:15s} {b['n']:7d} {b['seed']:4d} {b['protocol']:5d} {b['bytes'] / 1e6:6.2f} "
                     f"{st['packing_fraction']:8.4f} {st['coordination']:7.3f} {st['pairs_per_particle']:7.3f} "
                     f"{st['wall_contacts']:6d}  {made}")
    lines.append(f"{len(shipped)} shipped beds, {shipped_beds.sizes() / 1e6:.1f} MB in {shipped_beds.SHIPPED_DIR}")
    files = sorted(p.name for p in cache_dir().glob("*.h5") if p.name not in shipped)
    cached = [f for f in files if not f.endswith(".partial.h5")]
    lines.append(f"cached in {cache_dir()}, not shipped: {', '.join(cached) if cached else 'none'}")
    partial = [f.removesuffix(".partial.h5") for f in files if f.endswith(".partial.h5")]
    if partial:
        lines.append(f"interrupted depositions (resumed when that bed is next needed): {', '.join(partial)}")
    return lines


def verify_all(statistics: bool = True, each=None) -> tuple[int, list[str]]:
    """(beds checked, problems) of every shipped bed against the manifest: its sha256 and (`statistics`)
    its statistics recomputed from the file; each(k, line, found) after the k-th bed."""
    entries = list(shipped_beds.manifest().values())
    problems = []
    for k, entry in enumerate(entries):
        found = shipped_beds.verify(entry, statistics=statistics)
        problems += found
        if each:
            each(k + 1, f"{entry['file']}: {'; '.join(found) if found else 'ok'}", bool(found))
    return len(entries), problems


def deposit_and_compare(shape: str, n: int, seed: int = 1, protocol: int = 1, log=None) -> list[str]:
    """Deposit one bed afresh (into the cache, replacing a cached one: beds.rebuild) and return its statistics
    beside the shipped bed's, a line each."""
    scene, particles, info = rebuild(shape, n, seed, log=log, protocol=protocol)
    entry = shipped_beds.find(shape, n, seed, protocol)
    now = shipped_beds.loaded_statistics(scene, particles)
    lines = [f"deposited in {info['build_seconds'] / 60:.1f} min -> the cache",
             f"{'statistic':20s} {'deposited':>10s} {'shipped':>10s} {'difference':>10s}"]
    for k in shipped_beds.STATISTICS:
        if entry is None:
            lines.append(f"{k:20s} {now[k]:10.4f} {'-':>10s} {'-':>10s}")
            continue
        want = entry["statistics"][k]
        diff = f"{100 * (now[k] / want - 1):+9.2f}%" if want else f"{now[k] - want:+10.4g}"
        lines.append(f"{k:20s} {now[k]:10.4f} {want:10.4f} {diff:>10s}")
    if entry is None:
        lines.append(f"no shipped {shape} bed of {n} (seed {seed}, protocol {protocol}) to compare with")
    return lines


class NotCommitted(InputError):
    """A cached bed deposited by a source tree with uncommitted changes (or an unknown one): not shipped."""


def ship(shape: str, n: int, seed: int = 1, protocol: int = 1, log=None) -> str:
    """Add the cached bed (deposited first if not cached) to the shipped set and its manifest; returns the
    line saying what was shipped. NotCommitted when the bed came from a tree with uncommitted changes."""
    scene, particles, info = settled_bed(shape, n, seed, shipped=False, log=log, protocol=protocol)
    if str(info.get("git", "")).endswith("+") or info.get("git") in (None, "unknown"):
        raise NotCommitted(f"the cached {shape} bed of {n} was deposited at commit {info.get('git')!r}, not a clean "
                           "tree: deposit it again from a clean checkout (dembench beds deposit)")
    entry = shipped_beds.add(scene, particles, info, shipped_beds.loaded_statistics(scene, particles))
    return (f"{entry['file']}: {entry['bytes'] / 1e6:.2f} MB, packing {entry['statistics']['packing_fraction']:.4f}, "
            f"coordination {entry['statistics']['coordination']:.3f}; {shipped_beds.sizes() / 1e6:.1f} MB shipped")
