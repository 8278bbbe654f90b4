"""Command line: dembench run | sweep | table | bench-search. Thin: parse, call, print."""
from __future__ import annotations

import sys
from pathlib import Path

import click

from . import paths
from .config import SceneError
from .progress import Progress
from .validate import InputError


def _err(msg: str, code: int):
    click.echo(f"dembench: {msg}", err=True)
    sys.exit(code)


def _abort(comm, exc, code: int):
    """End the run on an error. Raised on every rank alike (`collective`): rank 0 says it and every rank
    exits. Else print it from the rank it happened on and abort the whole job (no rank left waiting)."""
    text = os_error_line(exc) if isinstance(exc, OSError) else " ".join(str(exc).split())
    if comm is None or getattr(exc, "collective", False):
        if comm is None or comm.Get_rank() == 0:
            click.echo(f"dembench: {text}", err=True)
        sys.exit(code)
    click.echo(f"dembench: rank {comm.Get_rank()}: {text}", err=True)
    sys.stderr.flush()
    comm.Abort(code)


def _int_list(ctx, param, value):
    try:
        out = [int(v) for v in _split(ctx, param, str(value))]
    except ValueError:
        raise click.BadParameter(f"{value!r}: must be comma-separated integers, e.g. 50,150,500") from None
    if not out or any(v < 2 for v in out):
        raise click.BadParameter(f"{value!r}: every value must be an integer >= 2")
    return out


def _split(ctx, param, value):
    """A comma-separated list as given (the spec validates it, with one-line errors); an empty item (50,,150
    or a trailing comma) is refused."""
    if value is None:
        return None
    items = [v.strip() for v in value.split(",")]
    if not all(items):
        raise click.BadParameter(f"{value!r}: an empty item in the comma-separated list (e.g. 50,150,500)")
    return items


def _split_ints(ctx, param, value):
    """A comma-separated list of integers; anything else is passed on for the spec to refuse in one line."""
    if value is None:
        return None
    out = []
    for v in _split(ctx, param, value):
        try:
            out.append(int(v))
        except ValueError:
            out.append(v)
    return out


def _strategy(value):
    """A search strategy's name, checked against the registry (imported only when one is given)."""
    if value is None:
        return None
    from .search import STRATEGIES

    if value not in STRATEGIES:
        raise click.BadParameter(f"{value!r}: allowed: {', '.join(STRATEGIES)}")
    return value


def _name_list(allowed):
    def check(ctx, param, value):
        names = [v.strip() for v in value.split(",") if v.strip()]
        bad = [v for v in names if v not in allowed]
        if bad or not names:
            raise click.BadParameter(f"{bad[0] if bad else value!r}: allowed: {', '.join(allowed)}")
        return names
    return check


def os_error_line(exc: OSError) -> str:
    """An OSError (the machine refusing a write or a read) in one line: what, and where when known."""
    import errno

    if exc.errno == errno.EFBIG or "file too large" in str(exc).lower():
        return "a file grew past this process's file-size limit (ulimit -f): nothing half-written was kept"
    if exc.errno == errno.ENOSPC:
        return "the disk is full: nothing half-written was kept"
    where = f": {exc.filename}" if getattr(exc, "filename", None) else ""
    text = f"{' '.join(str(exc.strerror or exc).split())[:300]}{where}"
    if "shared object" in text or "cannot allocate memory" in text.lower():
        text = f"cannot load its libraries{memory_limit_hint()} ({text[:120]})"
    return text


def memory_limit_hint() -> str:
    """', under an address-space limit of N MiB (ulimit -v)' when one is set, else ''."""
    import resource

    soft = resource.getrlimit(resource.RLIMIT_AS)[0]
    return "" if soft == resource.RLIM_INFINITY else f", out of memory under an address-space limit of " \
                                                       f"{soft / 2 ** 20:.0f} MiB (ulimit -v; it needs about 1 GiB)"


class _OneLineErrors(click.Group):
    """click's group, with a usage error (a bad option or argument) told in one line on stderr, exit 2."""

    def main(self, args=None, prog_name=None, **extra):
        try:
            code = super().main(args, prog_name, standalone_mode=False, **extra)
        except click.ClickException as exc:
            ctx = getattr(exc, "ctx", None)
            where = ctx.command_path if ctx is not None else "dembench"
            hint = f" (see {where} --help)" if isinstance(exc, click.UsageError) else ""
            click.echo(f"{where}: {' '.join(exc.format_message().split())}{hint}", err=True)
            sys.exit(exc.exit_code)
        except click.exceptions.Abort:
            click.echo("dembench: interrupted", err=True)
            sys.exit(130)
        except InputError as exc:           # an input refused deep in a command: still one line
            click.echo(f"dembench: {exc}", err=True)
            sys.exit(2)
        except OSError as exc:              # the machine refused: a full disk, a file-size limit, a lost folder
            click.echo(f"dembench: {os_error_line(exc)}", err=True)
            sys.exit(1)
        except MemoryError:
            click.echo(f"dembench: out of memory{memory_limit_hint() or ' (free memory is below what this needs)'}",
                       err=True)
            sys.exit(1)
        sys.exit(code if isinstance(code, int) else 0)


@click.group(cls=_OneLineErrors)
@click.version_option(package_name="dembench")
def main():
    """dembench: DEM neighbor-search benchmarks for spheres, ellipsoids and poly-ellipsoids."""
    from .io.meta import sitting

    sitting()           # this invocation's sitting, inherited by every process it starts


@main.command()
@click.argument("scene", type=click.Path(dir_okay=False))
@click.option("--steps", type=click.IntRange(min=0, max=10 ** 12), default=None,
              help="steps to run (default: the scene's)")
@click.option("--search", callback=lambda ctx, param, value: _strategy(value), default=None,
              help="override the scene's search: brute, cells, tree, verlet or auto")
@click.option("--output", type=click.Path(dir_okay=False), default=None,
              help="HDF5 snapshot (a run restarts from it) written atomically every --every steps and at the "
                   "end; with --every also one file per write, <stem>-<step>.h5, indexed by <stem>.xmf for "
                   "ParaView; under MPI the particles gathered to rank 0")
@click.option("--every", type=click.IntRange(min=1), default=None, help="steps between writes of --output "
              "[default: only at the end]")
@click.option("--restart", type=click.Path(exists=True, dir_okay=False), default=None,
              help="continue from a snapshot of --output of the same scene (checked: bodies, material, walls), "
                   "with its contact history, on any number of ranks: --steps more steps [default: the "
                   "scene's steps left]")
@click.option("--legacy", is_flag=True, default=False,
              help="accept a --restart snapshot without checksums or physics attribute (an older dembench's), "
                   "unchecked")
def run(scene, steps, search, output, every, restart, legacy):
    """Run a scene file (TOML) and print a summary; under mpiexec, on that many ranks.

    \b
    Example: dembench run dembench/examples/drop.toml --output out/drop.h5 --every 5000"""
    from .notices import run_notices
    from .parallel import world
    from .runs import load_scene, read_restart, simulation, steps_to_run, write_state
    from .simulation import COMM_PHASES, InstabilityError

    comm = world()
    rank = comm.Get_rank() if comm else 0
    try:
        sc = load_scene(scene, search)          # every rank reads it: a bad file fails on all alike
        if output:
            from .io.outputs import guard, guard_series

            # --output may be the --restart: a run continues its own snapshot (read whole before the first
            # write; every write atomic, so the previous one stays until the next is complete)
            inputs = {"the scene": scene}
            guard({"--output": output, "its XDMF index": Path(output).with_suffix(".xmf") if every else None},
                  inputs)
            inputs["--restart"] = restart
            if every:
                guard_series(output, inputs)
            _check_writable(output, "--output")
    except (SceneError, InputError) as exc:
        _err(str(exc), 2) if rank == 0 else sys.exit(2)
    resumed = None
    if restart:
        from .io.hdf5 import SnapshotError

        try:
            resumed = read_restart(restart, sc, legacy)        # every rank reads it
        except (SnapshotError, SceneError) as exc:
            _err(str(exc), 2) if rank == 0 else sys.exit(2)
    total = steps_to_run(sc, resumed[1] if resumed else None, steps)
    between = every or max(total, 1)
    written = 0
    try:
        sim = simulation(sc, comm, resumed)
        n = comm.allreduce(sim.n_owned) if comm else sim.particles.n
        for notice in run_notices(sim) if rank == 0 else ():
            click.echo(notice, err=True)
        label = f"{sc.name} ({n} particles, {sc.search}" + (f", {comm.Get_size()} ranks)" if comm else ")")
        with Progress(total, label, unit="steps", show=rank == 0) as bar:
            done = 0
            while done < total:
                chunk = min(between - done % between, total - done)
                sim.run(chunk, progress=lambda k, d=done: bar.update(d + k),
                        progress_every=max(total // 200, 1) if bar.tty else max(total, 1))
                done += chunk
                if output and (done % between == 0 or done == total):
                    write_state(sim, output, sc.name, series=every is not None)
                    written += 1
            if output and total == 0:
                write_state(sim, output, sc.name)
                written += 1
    except (SceneError, InstabilityError) as exc:
        _abort(comm, exc, 2 if isinstance(exc, SceneError) else 3)
    except Exception as exc:                  # noqa: BLE001 - one rank's failure must end them all
        _abort(comm, exc, 1)
    s = sim.summary()
    if rank != 0:
        return
    steps_per_s = 1.0 / s["t_step"] if s["t_step"] > 0 else float("inf")
    ranks = f", {comm.Get_size()} ranks (the slowest rank's times)" if comm else ""
    click.echo(f"scene        {sc.name}: {n} particles, {s['steps']} steps of {sc.dt:.3g} s "
               f"(critical {sim.critical.dt:.3g} s), search {sc.search}{ranks}")
    click.echo(f"speed        {steps_per_s:.1f} steps/s, {s['t_step'] / max(n, 1) * 1e6:.3f} "
               f"us per particle-step")
    click.echo("phase times  " + ", ".join(f"{k} {s['t_' + k] * 1e6:.1f} us" for k in
                                           ("neighbor", "resolution", "force", "integrate")) + " per step")
    if comm:
        click.echo("communication " + ", ".join(f"{k} {s['t_' + k] * 1e6:.1f} us" for k in COMM_PHASES)
                   + " per step")
    click.echo(f"contacts     {s['contacts']:.1f} particle-particle and {s['wall_contacts']:.1f} wall per step "
               f"(candidate pairs {s['pairs']:.1f})")
    click.echo(f"energy       kinetic {s['kinetic']:.4g} J; max overlap {s['max_overlap']:.3g} of the smaller radius")
    click.echo(f"resolution   {s['fallbacks']} pairs resolved by the fallback method, {s['dropped']} unresolved "
               "(dropped)" + (": contacts were missed" if s["dropped"] else ""))
    if output:
        click.echo(f"output       {written} writes of the state to {output}")


@main.command()
@click.option("--spec", "spec_path", type=click.Path(dir_okay=False), default=None,
              help="an experiment spec (TOML, see experiments/); the flags below override its fields")
@click.option("--shape", "shapes", callback=_split, default=None,
              help="shapes, comma-separated [default: sphere]")
@click.option("--cg", "cgs", callback=_split_ints, default=None,
              help="particles per core (serial: the bed size), comma-separated [default: 50,150,500,2000,5000]")
@click.option("--n", "ns", callback=_split_ints, default=None,
              help="bed sizes split over the ranks (strong scaling), instead of --cg")
@click.option("--ranks", "ranks", callback=_split_ints, default=None,
              help="MPI ranks per point, comma-separated [default: 1]; > 1 runs the point under mpiexec")
@click.option("--search", "searches", callback=_split, default=None,
              help="search strategies, comma-separated [default: brute,cells]")
@click.option("--resolver", "resolvers", callback=_split, default=None, help="paper (the paper's method per shape), fast, or resolver names [default: paper]")
@click.option("--steps", type=click.IntRange(min=1), default=None,
              help="timed steps per point [default: auto, max(20, 10^6 / CG) spheres, max(20, 5 10^4 / CG) others]")
@click.option("--warmup", type=click.IntRange(min=0), default=None, help="untimed steps first [default: 20]")
@click.option("--repeats", type=click.IntRange(min=1), default=None, help="[default: 3]")
@click.option("--seed", "seed", callback=_split_ints, default=None,
              help="bed seeds, comma-separated: every point on each seed's settled bed [default: 1]")
@click.option("--protocol", "protocol", callback=_split_ints, default=None,
              help="bed protocols, comma-separated: 1 settled to static equilibrium, 2 the paper code's "
                   "deposition (docs/beds.md); every point on each [default: the spec's, or 1]")
@click.option("--experiment", default=None, help="name recorded in every row [default: the spec's, or adhoc]")
@click.option("--out", type=click.Path(dir_okay=False), default=None,
              help="result CSV [default: the spec's, or runs/<experiment>.csv]; rows are appended "
                   "atomically and points already in it are skipped")
@click.option("--force", is_flag=True, help="remeasure points already in the CSV")
@click.option("--timeout", type=click.FloatRange(min=0.0, min_open=True), default=None,
              help="wall-clock seconds a point may run before it is killed and stored as failed [default: the "
                   "spec's, or 3600]")
@click.option("--replicate", is_flag=True, default=False,
              help="weak scaling (--cg) on one mirror copy of the cg bed per rank, the same work on each, instead "
                   "of a bed of cg x ranks deposited whole [default: the spec's, or off]")
def sweep(spec_path, shapes, cgs, ns, ranks, searches, resolvers, steps, warmup, repeats, seed, protocol, experiment,
          out, force, timeout, replicate):
    """Time the step phases over shape, granularity, search and resolver on settled beds, one process per
    point; write sweep rows. Under mpiexec, rank 0 drives the sweep and the other ranks sleep until it
    ends (each point is still a job of its own, with its own ranks).

    \b
    Example: dembench sweep --shape ellipsoid --cg 50,150,500"""
    from .parallel import wait_for_all, world

    comm = world()
    if comm is not None and comm.Get_rank() != 0:
        wait_for_all(comm)
        return
    try:
        _sweep(spec_path, shapes, cgs, ns, ranks, searches, resolvers, steps, warmup, repeats, seed, protocol,
               experiment, out, force, timeout, replicate)
    except SystemExit as exc:
        if comm is not None and exc.code:
            sys.stderr.flush()
            comm.Abort(int(exc.code))
        raise
    except Exception as exc:              # noqa: BLE001 - the sleeping ranks must not be left waiting
        if comm is None:
            raise
        _abort(comm, exc, 1)
    if comm is not None:
        wait_for_all(comm)


def _sweep(spec_path, shapes, cgs, ns, ranks, searches, resolvers, steps, warmup, repeats, seed, protocol, experiment,
           out, force, timeout, replicate=False):
    from .bench.runner import summarize
    from .bench.runner import sweep as run_sweep
    from .bench.spec import spec_from_dict
    from .config import load_toml

    try:
        data = load_toml(spec_path) if spec_path else {"shapes": ["sphere"], "cg": [50, 150, 500, 2000, 5000]}
    except SceneError as exc:
        _err(str(exc), 2)
    if ns is not None:
        data.pop("cg", None)
    if cgs is not None:
        data.pop("n", None)
    flags = {"shapes": shapes, "cg": cgs, "n": ns, "ranks": ranks, "search": searches, "resolver": resolvers,
             "warmup": warmup,
             "repeats": repeats, "seed": seed, "protocol": protocol, "name": experiment, "out": out,
             "timeout": timeout, "replicate": True if replicate else None}
    data = {**data, **{k: v for k, v in flags.items() if v is not None}}
    if steps is not None:
        data["steps"] = steps
    if out is None and experiment is not None:
        from .validate import name

        try:
            name("--experiment", experiment)
        except InputError as exc:
            _err(str(exc), 2)
        data["out"] = str(paths.study_csv(experiment))
    default_name = Path(spec_path).stem if spec_path else "adhoc"
    try:
        spec = spec_from_dict(data, name=default_name)
    except SceneError as exc:
        _err(str(exc), 2)
    _guard({"--out" if out else "out": spec.out}, {"--spec": spec_path})
    _check_writable(spec.out, "--out" if out else "out")
    from .io.store import ResultsError, read_sweep_rows

    try:
        read_sweep_rows(spec.out)          # rows are appended to it: it must be a sweep's CSV already
    except ResultsError as exc:
        _err(f"{exc}: choose another --out", 2)
    points = spec.points()
    from .bench.runner import estimate_seconds
    from .paths import reference_csv

    import pandas as pd

    studies = [p for p in map(reference_csv, ("paper_serial.csv", "parallel_strong.csv", "parallel_weak.csv")) if p]
    reference = pd.concat([read_sweep_rows(p) for p in studies], ignore_index=True) if studies else None
    seconds, unknown = estimate_seconds(spec, reference)
    guess = "no estimate (no committed point of this kind)"
    if unknown < len(points):
        guess = ((f"about {seconds / 60:.0f} min" if seconds >= 90 else f"about {seconds:.0f} s")
                 + f" (from the committed studies' step times in {studies[0].parent}, once the beds are there)")
        if unknown:
            guess += f" for {len(points) - unknown} points, and {unknown} with no committed point of their kind"
    from .bench.beds import check_cached, to_deposit

    beds_first = to_deposit(p.bed for p in points)        # reads the shipped manifest: a damaged one stops here
    check_cached(p.bed for p in points)                   # and a damaged cached bed
    click.echo(f"sweep {spec.name}: {len(points)} points x {spec.repeats} repeats -> {spec.out}; {guess}", err=True)
    if beds_first:
        click.echo(f"  first {len(beds_first)} beds to deposit (not shipped, not cached): {'; '.join(beds_first)}",
                   err=True)
    with Progress(len(points), f"sweep {spec.name}", unit="points") as bar:
        try:
            rows = run_sweep(spec, force=force, log=bar.stage, note=bar.note,
                             progress=lambda done, tot, label: bar.update(done, label))
        except KeyboardInterrupt:
            _err(f"interrupted; the finished rows are in {spec.out}: rerun the same command to finish", 130)
    if len(rows):
        from .io.store import ok_rows

        ok = ok_rows(rows)
        if len(ok):
            click.echo(summarize(ok).to_string(index=False, float_format=lambda v: f"{v:.4g}"))
        failed = rows[rows["status"] == "failed"]
        for _, r in failed.drop_duplicates(["shape", "cg", "search", "resolver", "ranks"]).iterrows():
            click.echo(f"failed: {r['shape']} cg={r['cg']} ranks={r['ranks']} {r['search']} {r['resolver']}: "
                       f"{r['reason']}", err=True)
        if len(failed):
            _err(f"{len(failed)} of {len(rows)} repeats failed (stored as failed in {spec.out}; a rerun of the "
                 "same command tries them again)", 1)
    click.echo(f"rows in {spec.out}", err=True)


@main.command()
@click.option("--spec", "spec_path", type=click.Path(dir_okay=False), default=None,
              help="an emulation spec (TOML; experiments/emulate_scale.toml) instead of the flags")
@click.option("--shape", default=None, help="sphere, ellipsoid or poly-ellipsoid")
@click.option("--n", type=click.IntRange(min=2), default=None,
              help="bodies in the bed: a whole number of tiles, laid out as near square as the factors allow")
@click.option("--tile", type=click.IntRange(min=2), default=None,
              help="the shipped settled bed the bed copies (its bodies) [default: 5000]")
@click.option("--tiles", default=None, help="KXxKY copies of the tile instead of --n (e.g. 20x10) [default: 1x1]")
@click.option("--ranks", "ranks", callback=_split_ints, default=None, help="comma-separated rank counts P")
@click.option("--nodes", "nodes", callback=_split_ints, default=None, help="node counts instead (16 ranks each)")
@click.option("--search", "searches", callback=_split, default=None, help="[default: brute,cells]")
@click.option("--resolver", "resolvers", callback=_split, default=None, help="paper, fast or a name [default: paper]")
@click.option("--grid", default=None, help="mpi (MPI's balanced grid, ParallelSimulation's default), least-halo, "
              "or PXxPYxPZ [default: mpi]")
@click.option("--weak", is_flag=True, help="weak scaling: one tile a node (--tile, --nodes), each split by its ranks")
@click.option("--steps", type=click.IntRange(min=1), default=None, help="timed steps [default: auto, from the "
              "rank's cost]")
@click.option("--warmup", type=click.IntRange(min=0), default=None, help="untimed steps first [default: auto]")
@click.option("--repeats", type=click.IntRange(min=1), default=None, help="[default: 1]")
@click.option("--experiment", default=None, help="name recorded in every row [default: the spec's, or emulated-adhoc]")
@click.option("--out", type=click.Path(dir_okay=False), default=None,
              help="the CSV of emulated rows (its name must start with emulated_) [default: runs/emulated_<name>.csv]")
@click.option("--force", is_flag=True, help="remeasure points already in the CSV")
@click.option("--dry-run", is_flag=True, help="check every point and print its grid; measure nothing")
@click.option("--check", is_flag=True, help="the emulation against real 2-rank runs on the 20,000 beds (every series, "
              "or those --shape, --search, --resolver name): runs/emulate_check.csv (make emulate-check: results/)")
def emulate(spec_path, shape, n, tile, tiles, ranks, nodes, searches, resolvers, grid, weak, steps, warmup, repeats,
            experiment, out, force, dry_run, check):
    """Emulate P-rank runs: each sampled rank of the link-block decomposition stepped alone on one core (its own
    rows and its halo, held still), communication counted exactly and modelled; one process per point, rows
    (emulated = true) in an emulated_*.csv, resumable.

    \b
    Example: dembench emulate --shape ellipsoid --n 150000 --ranks 16,32,64 --grid least-halo"""
    from .bench import emulate as em

    if check:
        return _emulate_check(shape, searches, resolvers, repeats)
    try:
        spec = em.spec_from_flags(spec_path, shape, n, tile, em.parse_tiles(tiles), ranks, nodes, searches, resolvers,
                                  em.parse_grid(grid), steps, warmup, repeats, out, experiment, weak)
        lines = em.check_points(spec)
        em.comm_row(spec.comm)
    except (SceneError, ValueError) as exc:
        _err(str(exc), 2)
    _check_writable(spec.out, "--out" if out else "out")
    click.echo(f"emulate {spec.name}: {len(spec.points)} points x {spec.repeats} repeats -> {spec.out}", err=True)
    if dry_run:
        click.echo("\n".join(lines))
        return
    with Progress(len(spec.points) * spec.repeats, f"emulate {spec.name}", unit="points") as bar:
        try:
            em.emulate(spec, force=force, log=bar.stage, progress=lambda done, tot, label: bar.update(done, label))
        except KeyboardInterrupt:
            _err(f"interrupted; the finished rows are in {spec.out}: rerun the same command to finish", 130)
    from .io.store import read_rows

    rows = read_rows(spec.out)
    system = em.system_rows(rows[rows["experiment"] == spec.name]) if len(rows) else rows
    if len(system):
        cols = ["shape", "search", "resolver", "n", "ranks", "grid", "t_compute", "t_step_here", "t_step_fdr",
                "imbalance_own", "imbalance_step"]
        click.echo("emulated P-rank steps (s; communication modelled):")
        click.echo(system[cols].to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    failed = rows[rows["status"] == "failed"] if len(rows) else rows
    if len(failed):
        for _, r in failed.iterrows():
            click.echo(f"failed: {r['shape']} n={r['n']} ranks={r['ranks']} {r['search']} {r['resolver']}: "
                       f"{r['reason']}", err=True)
        _err(f"{len(failed)} points failed (stored in {spec.out}; a rerun tries them again)", 1)
    click.echo(f"rows in {spec.out}", err=True)


@main.command("node-study")
@click.option("--budget", type=click.FloatRange(min=0.0, min_open=True), default=480.0, show_default=True,
              help="seconds the timed steps may take in all (each point an equal share; at least 3 steps each)")
@click.option("--ranks", callback=_split_ints, default=None, help="rank counts [default: 1, 2, 4, ... up to the cores]")
@click.option("--sizes", callback=_split_ints, default=None, help="strong-scaling beds [default: 20000,80000]")
@click.option("--weak-cg", "weak_cgs", callback=_split_ints, default=None,
              help="weak-scaling bodies a rank [default: 150,2500,20000]")
@click.option("--shape", "shapes", callback=_split, default=None, help="[default: sphere,ellipsoid,poly-ellipsoid]")
@click.option("--search", "searches", callback=_split, default=None, help="[default: brute,cells]")
@click.option("--calibration-cg", "calibration_cg", callback=_split_ints, default=None,
              help="one-rank beds for the model's compute curves [default: 150,500,2000,5000]")
@click.option("--out-dir", type=click.Path(file_okay=False), default=None,
              help="[default: runs/node/<machine id>; make node-study: results/node/<machine id>]")
def node_study(budget, ranks, sizes, weak_cgs, shapes, searches, calibration_cg, out_dir):
    """Strong and weak scaling on this machine's cores, and the emulation and the model tested on it: calibrate on
    1 and 2 ranks, write both predictions for every larger point (with their sha256), then measure and compare
    (node_model_check.csv in runs/, or results/ for make node-study). Resumable. With a system MPI: DEMBENCH_MPIEXEC and MPI4PY_LIBMPI.

    \b
    Example: dembench node-study --budget 480"""
    from .bench import node_study as ns

    given = {k: tuple(v) for k, v in (("ranks", ranks), ("sizes", sizes), ("weak_cgs", weak_cgs), ("shapes", shapes),
                                       ("searches", searches), ("calibration_cg", calibration_cg)) if v is not None}
    study = ns.NodeStudy(**given, budget=budget, out_dir=out_dir or "")
    with Progress(None, "node-study", unit="steps") as bar:
        study = ns.NodeStudy(**{**study.__dict__, "log": bar.stage})
        try:
            check = ns.run(study, paths.results_dir())
        except (SceneError, ValueError, RuntimeError) as exc:
            _err(f"node-study: {exc}", 2)
        except KeyboardInterrupt:
            _err("interrupted; rerun the same command to finish", 130)
    cols = ["shape", "search", "scaling", "size", "ranks", "t_measured", "t_model", "t_emulated", "error_model",
            "error_emulated", "oversubscribed"]
    click.echo(check[cols].to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    click.echo(f"-> {paths.results_dir() / 'node_model_check.csv'}", err=True)


def _emulate_check(shape, searches, resolvers, repeats):
    from .bench import emulate_check as ec

    series = [s for s in ec.SERIES if (shape is None or s[0] == shape) and (searches is None or s[1] in searches)
              and (resolvers is None or s[2] in resolvers)]
    if not series:
        _err("--check: no series left by --shape, --search, --resolver (series: "
             f"{'; '.join(' '.join(s) for s in ec.SERIES)})", 2)
    folder = paths.results_dir()
    measured, emulated, out = (folder / "emulate_check_measured.csv", folder / "emulated_check.csv",
                               folder / "emulate_check.csv")
    for path in (measured, emulated, out):
        _check_writable(str(path), "the check's CSVs")
    repeats = repeats or 5
    with Progress(len(series) * repeats, "emulate --check", unit="runs") as bar:
        try:
            frame = ec.run_check(str(measured), str(emulated), str(out), repeats, series, log=bar.stage,
                                 progress=lambda done, tot, label: bar.update(done, label))
        except KeyboardInterrupt:
            _err(f"interrupted; the finished rows are in {measured} and {emulated}: rerun to finish", 130)
    steps = frame[frame["phase"] == "step"]
    click.echo(steps[["shape", "search", "resolver", "rank", "t_measured", "t_emulated", "error"]].to_string(
        index=False, float_format=lambda v: f"{v:.4g}"))
    bad = steps[steps["error"].abs() > ec.BOUND]
    click.echo(f"{len(steps) - len(bad)} of {len(steps)} rank steps within {ec.BOUND:.0%} -> {out}", err=True)
    if len(bad):
        _err(f"{len(bad)} rank steps off by more than {ec.BOUND:.0%}", 1)


def _guard(outputs: dict, inputs: dict | None = None):
    """Refuse, before any work, an output that is one of the command's inputs or another of its outputs."""
    from .io.outputs import guard

    try:
        guard(outputs, inputs)
    except InputError as exc:
        _err(str(exc), 2)


def _check_writable(path, what: str):
    """Refuse, before any work, an output that cannot be written (a probe file is created beside it)."""
    from .io.atomic import probe_writable

    why = probe_writable(path)
    if why:
        _err(f"{what} {path}: cannot be written ({why})", 2)


@main.command("table")
@click.argument("number", type=click.IntRange(1, 7))
@click.option("--from", "sources", multiple=True, type=click.Path(exists=True, dir_okay=False),
              help="sweep CSVs (repeatable) [default: the study that defines the table under --results: "
                   "paper_serial.csv for 1-5, parallel_strong.csv for 6, parallel_weak.csv for 7]")
@click.option("--results", "results_dir", type=click.Path(file_okay=False), default=None,
              help="the folder tables are written to and studies read from [default: $DEMBENCH_RESULTS, or runs; "
              "a study not there is read from the committed results/]")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help="where tableN.md is written [default: <--results>/tables for the defining study; beside "
                   "the first --from CSV, as <stem>-tableN.md, for a CSV of your own]")
@click.option("--model", "model_csv", is_flag=False, flag_value="model.csv", default=None,
              type=click.Path(dir_okay=False), help="Table 6 at the paper's scale from the performance model "
              "(model.csv of `dembench model`) [flag: model.csv of --results, else the committed one]")
@click.option("--n", "model_n", type=click.IntRange(min=1), default=1_000_000, show_default=True,
              help="with --model or --emulated: the particle count")
@click.option("--emulated", "emulated_csv", is_flag=False, flag_value="emulated_scale.csv", default=None,
              help="Table 6 at the paper's scale from the emulation (an emulated_*.csv of `dembench emulate`) beside "
              "the paper and the model [flag: <results>/emulated_scale.csv]")
@click.option("--shape", "table_shape", default="ellipsoid", show_default=True, help="with --emulated: the shape")
def table_cmd(number, sources, results_dir, out_dir, model_csv, model_n, emulated_csv, table_shape):
    """Print Table NUMBER rebuilt from sweep rows: the paper's 1-5 (serial) and 6 (strong scaling) with the
    paper's values beside ours, and 7 (weak scaling); `6 --model`: Table 6 predicted at the paper's scale.

    \b
    Example: dembench table 1 --from runs/adhoc.csv"""
    import pandas as pd

    from .io.atomic import atomic_write_text
    from .io.store import read_rows, read_sweep_rows
    from .report import model_table6, table

    results = paths.results_dir(results_dir)

    def read_path(name: str) -> Path:
        """A file a table reads: a path as given, else in --results, else (no --results) the reference's."""
        if Path(name).is_file():
            return Path(name)
        if results_dir:
            return results / name
        return paths.reference_csv(name) or results / name

    if emulated_csv is not None:
        from .paper import PAPER_RESOLVER
        from .report.tables import emulated_table6

        if number != 6:
            _err(f"--emulated: only Table 6 (got {number})", 2)
        source = read_path(emulated_csv)
        if not source.exists() or not source.name.startswith("emulated_"):
            _err(f"--emulated {emulated_csv}: no emulated_*.csv there (make emulate writes results/emulated_scale.csv)", 2)
        model_rows = read_rows(read_path("model.csv"))
        try:
            text = emulated_table6(read_rows(source), model_rows if len(model_rows) else None, table_shape,
                                   PAPER_RESOLVER.get(table_shape, "yan2010"), model_n)
        except (ValueError, KeyError) as exc:
            _err(str(exc), 2)
        suffix = "" if (model_n, table_shape) == (1_000_000, "ellipsoid") else f"_{table_shape}_{model_n}"
        path = Path(out_dir or paths.tables_dir(results)) / f"table6_emulated{suffix}.md"
        atomic_write_text(path, text + "\n")
        click.echo(text)
        return
    if model_csv is not None:
        if number != 6:
            _err(f"--model: only Table 6 (got {number})", 2)
        try:
            model_csv = read_path(model_csv)
            text = model_table6(read_rows(model_csv), n=model_n)
        except (ValueError, KeyError) as exc:
            _err(str(exc), 2)
        path = Path(out_dir or paths.tables_dir(results)) / ("table6_model.md" if model_n == 1_000_000
                                                       else f"table6_model_{model_n}.md")
        atomic_write_text(path, text + "\n")
        click.echo(text)
        return

    own_sources = bool(sources)
    if sources:
        first = Path(sources[0])
        path = Path(out_dir) / f"table{number}.md" if out_dir else first.with_name(f"{first.stem}-table{number}.md")
    else:
        study = read_path(f"{paths.TABLE_STUDY[number]}.csv")
        if not study.exists():
            _err(f"{study}: no such file (the study that defines Table {number}); give --from a sweep CSV", 2)
        sources = (study,)
        path = Path(out_dir or paths.tables_dir(results)) / f"table{number}.md"
    _guard({"--out": path}, {"--from": list(sources)})
    _check_writable(path, "--out")
    beside_path = read_path("paper_code_beds.csv") if not own_sources and number <= 5 else None
    try:
        rows = pd.concat([read_sweep_rows(s) for s in sources], ignore_index=True)
        beside = read_sweep_rows(beside_path) if beside_path is not None and beside_path.exists() else None
        text = table(number, rows, beside)
    except ValueError as exc:              # ResultsError among them
        _err(str(exc), 2)
    atomic_write_text(path, text + "\n")
    click.echo(text)
    click.echo(f"(from {', '.join(map(str, sources))}; written to {path})", err=True)


@main.command("compile")
@click.option("--jobs", type=click.IntRange(min=1), default=None,
              help="processes at a time [default: one per kernel group, 2]")
def compile_cmd(jobs):
    """Compile the numba kernels into numba's cache ahead of a run, the kernel groups in parallel processes
    (a kernel already cached is loaded: seconds). Worth it before the first run of a fresh checkout, the test
    suite (make test does it) or an mpiexec job, whose every process would otherwise compile its own copy.

    Example: dembench compile
    """
    from .compile import compile_kernels

    click.echo("compiling the numba kernels (once per checkout: LLVM for the largest, then the cache)", err=True)
    try:
        seconds = compile_kernels(jobs, log=lambda m: click.echo(m, err=True))
    except RuntimeError as exc:
        _err(str(exc), 1)
    click.echo(f"kernels ready in {seconds:.0f} s", err=True)


@main.command()
@click.option("--quick", is_flag=True, help="smaller inputs and 7 repeats (CI: well under a minute)")
@click.option("--update", is_flag=True, help="measure afresh and rewrite the bands")
@click.option("--baseline", type=click.Path(dir_okay=False), default=None,
              help="the bands [default: reading, runs/baseline/ratios.toml where --update wrote one, else the "
              "committed results/baseline/ratios.toml; --update writes $DEMBENCH_RESULTS/baseline/ratios.toml, "
              "runs/ unless set (make check-update: results/)]")
def check(quick, update, baseline):
    """Performance regression gate on timing ratios measured in one process; exits 1 on a failure.

    \b
    Example: dembench check --quick"""
    import math

    from .bench import check as gate

    if update:
        baseline = baseline or str(paths.baseline())
        history = gate.load_sittings(baseline) or gate.load_sittings(paths.REFERENCE / "baseline" / "ratios.toml")
        values = gate.measure_rounds(quick, log=lambda m: click.echo(m, err=True))
        try:
            bands = gate.write_bands(values, baseline, history=history)
        except SceneError as exc:
            _err(str(exc), 1)
        for r in gate.RATIOS:
            lo, hi = bands[r.name]
            click.echo(f"{r.name:36s} {min(values[r.name]):9.3f}-{max(values[r.name]):<9.3f} "
                       + (f">= {lo:.3g}" if r.better == "higher" else f"<= {hi:.3g}"))
        click.echo(f"a sitting added to {len(history)} earlier one(s); bands written to {baseline}", err=True)
        return
    try:
        bands = gate.load_bands(baseline or paths.reference_baseline())
    except SceneError as exc:
        _err(str(exc), 2)
    ok, rows = gate.run(quick, bands, log=lambda m: click.echo(m, err=True))
    click.echo(f"{'ratio':36s} {'measured':>9s}  {'band':>17s}  verdict")
    for row in rows:
        lo, hi = row["band"]
        band = f">= {lo:.3g}" if math.isinf(hi) else f"<= {hi:.3g}"
        click.echo(f"{row['ratio']:36s} {row['measured']:9.3f}  {band:>17s}  {row['verdict']}")
    if not ok:
        _err(f"performance regression: a ratio is outside its band (measured again {gate.RETRIES} times; "
             f"{gate.load_report()})", 1)


@main.command()
@click.option("--from", "src", type=click.Path(exists=True), default=None,
              help="a results folder (every figure its CSVs give), or a sweep CSV of your own (the figures its "
                   "rows give) [default: the committed results/]")
@click.option("--results", "results_dir", type=click.Path(file_okay=False), default=None,
              help="with the committed results/ as --from: its figures go to <results>/figures [default: "
              "$DEMBENCH_RESULTS, or runs]; another folder's go into it")
@click.option("--out", type=click.Path(file_okay=False), default=None,
              help="where the PNGs are written, all drawn before any is written [default: <folder>/figures for a "
                   "results folder, runs/figures for the committed one; <stem>-figures beside a CSV of your own]")
def figures(src, results_dir, out):
    """Draw the paper's figures (and ours) from result CSVs alone; no simulation is run.

    \b
    Example: dembench figures --from my_sweep.csv      (writes my_sweep-figures/)"""
    from .report.figures import render_all, render_sweep
    from .io.hdf5 import SnapshotError
    from .io.store import ResultsError

    src = Path(src) if src else paths.REFERENCE
    if not src.exists():
        _err(f"{src}: no such results folder; give --from a folder or a sweep CSV", 2)
    own = src.is_file()
    if out is None and own:
        out = src.with_name(f"{src.stem}-figures")
    elif out is None:          # a folder's figures go into it, the reference's into the runs folder
        reference = src.resolve() == paths.REFERENCE.resolve()
        out = paths.figures_dir(results_dir) if reference or results_dir else src / "figures"
    out = Path(out)
    _check_writable(out / "figure.png", "--out")
    try:
        written = (render_sweep if own else render_all)(src, out, log=lambda m: click.echo(m, err=True))
    except (ResultsError, SnapshotError) as exc:
        _err(str(exc), 2)
    click.echo(f"{len(written)} figures in {out}")


@main.command()
@click.argument("snapshot", type=click.Path(exists=True, dir_okay=False))
@click.option("-o", "--out", type=click.Path(dir_okay=False), default=None,
              help="the PNG to write [default: the snapshot's name with .png]")
@click.option("--color-by", type=click.Choice(["contacts", "speed"]), default="contacts", show_default=True,
              help="colour each body by its particle-particle contacts or its speed")
@click.option("--max", "max_particles", type=click.IntRange(min=1), default=3000, show_default=True,
              help="draw at most this many bodies (the highest ones)")
@click.option("--legacy", is_flag=True, default=False,
              help="accept a file without checksums (an older dembench's), unchecked")
def render(snapshot, out, color_by, max_particles, legacy):
    """Draw the particles of an HDF5 snapshot (a settled bed, or `run --output`) as shaded surfaces.

    \b
    Example: dembench render out/run.h5 --color-by speed"""
    from .io.hdf5 import SnapshotError
    from .report.render import render as draw

    label = "-o" if out else "the PNG (the snapshot's name with .png)"
    out = out or str(Path(snapshot).with_suffix(".png"))
    _guard({label: out}, {"the snapshot": snapshot})
    _check_writable(out, "-o")
    try:
        click.echo(draw(snapshot, out, color_by=color_by, max_particles=max_particles, legacy=legacy))
    except SnapshotError as exc:
        _err(str(exc), 2)


@main.command()
@click.argument("scene", type=click.Path(exists=True, dir_okay=False))
@click.option("--tolerance", "tolerances", multiple=True, metavar="NAME=VALUE",
              help="force=0.01 (per-contact force error), energy=1e-4 (elastic energy error over 2 ms), "
                   "bulk=0.05 (packing, coordination, deposit angle); repeatable")
@click.option("--from", "src", type=click.Path(file_okay=False, exists=True), default=None,
              help="the measured tables [default: the committed results/]")
def advise(scene, tolerances, src):
    """The cheapest representation, resolver, time step and search that meet SCENE's stated accuracy,
    with the expected cost, from the measured tables.

    \b
    Example: dembench advise experiments/advise/sand_bed.toml --tolerance force=0.01"""
    from dataclasses import replace

    from .advise import Tolerance, advise as advise_scene, load_tables
    from .config import scene_from_toml
    from .scene import build_particles
    from .simulation import Simulation

    try:
        tol = Tolerance.parse(tolerances)
        sc = scene_from_toml(scene)
        particles = build_particles(sc)
        critical = Simulation(replace(sc, allow_unstable=True), particles).critical.dt
    except (ValueError, SceneError) as exc:
        _err(str(exc), 2)
    try:
        advice = advise_scene(sc, particles, load_tables(Path(src) if src else paths.REFERENCE), tol, critical)
    except ValueError as exc:             # ResultsError: a table that is not what it should be
        _err(str(exc), 2)
    click.echo(f"# {sc.name}: {particles.n} bodies; tolerances force {tol.force:g}, energy {tol.energy:g}, "
               f"bulk {tol.bulk:g}")
    for line in advice.lines():
        click.echo(line)


@main.command()
@click.option("--spec", "spec_path", type=click.Path(dir_okay=False), default="experiments/model.toml",
              show_default=True, help="the model's scales (TOML)")
@click.option("--from", "src", type=click.Path(file_okay=False, exists=True), default=None,
              help="the measured tables (paper_serial, parallel_strong, parallel_weak) [default: the committed results/]")
@click.option("--comm", type=click.Path(dir_okay=False, exists=True), default=None,
              help="the communication calibration [default: comm.csv of $DEMBENCH_RESULTS or runs/ where `make "
              "model` calibrated, else --from's]")
@click.option("--out", type=click.Path(dir_okay=False), default=None,
              help="the predictions at the spec's scales [default: $DEMBENCH_RESULTS/model.csv, runs/ unless set]")
@click.option("--validation", type=click.Path(dir_okay=False), default=None,
              help="the model beside every measured point [default: model_validation.csv beside --out]")
@click.option("--loo", type=click.Path(dir_okay=False), default=None,
              help="the model tested leave-one-CG-out: each point predicted without the measured CG nearest it "
              "(and without itself in the jitter fit) [default: model_loo.csv beside --validation]")
def model(spec_path, src, comm, out, validation, loo):
    """The performance model: predictions at the spec's scales, and beside every measured point.

    \b
    Example: dembench model --out /tmp/model.csv --validation /tmp/validation.csv"""
    from .bench.beds import to_deposit
    from .io.store import ResultsError
    from .model.study import beds_needed, load_inputs, run_model

    src = src or str(paths.REFERENCE)
    comm = comm or (str(paths.comm_csv()) if paths.comm_csv().is_file() else None)
    out = out or str(paths.model_csv())
    validation = validation or str(Path(out).with_name("model_validation.csv"))
    loo = loo or str(Path(validation).with_name("model_loo.csv"))
    from .io.outputs import guard_kind
    from .model.scales import MODEL_COLUMNS
    from .model.study import STUDIES

    _guard({"--out": out, "--validation": validation, "--loo": loo},
           {"--spec": spec_path, "--comm": comm, "--from": [Path(src) / f"{n}.csv" for n in STUDIES]})
    try:
        guard_kind("--out", out, tuple(MODEL_COLUMNS), "model predictions")
        guard_kind("--validation", validation, ("t_measured", "t_model"), "the model's validation")
        guard_kind("--loo", loo, ("t_measured", "t_model"), "the model's leave-one-CG-out test")
    except InputError as exc:
        _err(str(exc), 2)
    for path, what in ((out, "--out"), (validation, "--validation"), (loo, "--loo")):
        _check_writable(path, what)
    try:
        spec, measured, comm = load_inputs(spec_path, src, comm)
    except (SceneError, ResultsError) as exc:
        _err(f"model: {exc}", 2)
    needed = beds_needed(spec, measured)
    beds_first = to_deposit(needed)
    click.echo(f"model: {len(spec['series'])} series at {len(spec['n'])} sizes, and beside the measured "
               f"multi-rank points on {len(needed) - len(spec['series'])} beds"
               + (f"; first {len(beds_first)} beds to deposit (not shipped, not cached): {'; '.join(beds_first)}"
                  if beds_first else ""), err=True)
    frame, check, jitter, crossovers = run_model(spec, measured, comm, out, validation, loo)
    per_node = int(spec["ranks_per_node"])
    click.echo(f"{len(frame)} predictions -> {out}; {len(check)} measured points beside the model -> {validation} "
               f"(largest error {100 * check['error'].abs().max():.1f}%); rank jitter {100 * jitter:.2g}% (measured)")
    for _, c in crossovers.iterrows():
        where = (f"brute faster from {int(c['ranks'])} ranks ({c['ranks'] / per_node:g} nodes, CG {c['cg']:.0f})"
                 if c["ranks"] == c["ranks"] else "cells faster at every rank count")
        click.echo(f"  {c['shape']} ({c['resolver']}), n = {int(c['n']):,}: {where}")


@main.group()
def beds():
    """The settled beds every timing starts from: shipped with dembench (dembench/data/beds), cached
    ($DEMBENCH_CACHE or ~/.cache/dembench, shared by clones), or deposited from the bed protocol.

    \b
    Example: dembench beds list"""


from .paper import SHAPES as _SHAPES  # noqa: E402  (the beds' shapes)


@beds.command("list")
def beds_list():
    """The shipped beds and their statistics, then the cached ones that are not shipped.

    \b
    Example: dembench beds list"""
    from .bench import shipped_beds
    from .bench.beds import cache_dir

    shipped = shipped_beds.manifest()
    click.echo(f"{'shape':15s} {'n':>7s} {'seed':>4s} {'prot.':>5s} {'MB':>6s} {'packing':>8s} {'coord.':>7s} "
               f"{'pairs/p':>7s} {'walls':>6s}  deposited")
    for b in shipped.values():
        st, dep = b["statistics"], b["deposited"]
        made = f"{dep['git']} on {dep['host']}, {dep['build_seconds'] / 60:.1f} min"
        if dep.get("tiles"):
            made += f" ({dep['tiles'][0]}x{dep['tiles'][1]} tiles of {dep['tile_n']:,})"
        click.echo(f"{b['shape']:15s} {b['n']:7d} {b['seed']:4d} {b['protocol']:5d} {b['bytes'] / 1e6:6.2f} "
                   f"{st['packing_fraction']:8.4f} {st['coordination']:7.3f} {st['pairs_per_particle']:7.3f} {st['wall_contacts']:6d}  {made}")
    click.echo(f"{len(shipped)} shipped beds, {shipped_beds.sizes() / 1e6:.1f} MB in {shipped_beds.SHIPPED_DIR}")
    files = sorted(p.name for p in cache_dir().glob("*.h5") if p.name not in shipped)
    cached = [f for f in files if not f.endswith(".partial.h5")]
    click.echo(f"cached in {cache_dir()}, not shipped: {', '.join(cached) if cached else 'none'}")
    partial = [f.removesuffix(".partial.h5") for f in files if f.endswith(".partial.h5")]
    if partial:
        click.echo(f"interrupted depositions (resumed when that bed is next needed): {', '.join(partial)}")


@beds.command("verify")
@click.option("--no-statistics", is_flag=True, help="check the sha256 sums only (seconds), not the statistics")
def beds_verify(no_statistics):
    """Check every shipped bed against the manifest: its sha256, and its statistics recomputed from the file
    (packing fraction, coordination, candidate pairs and wall contacts per particle).

    \b
    Example: dembench beds verify"""
    from .bench import shipped_beds

    entries = list(shipped_beds.manifest().values())
    problems = []
    with Progress(len(entries), "verifying shipped beds", unit="beds") as bar:
        for k, entry in enumerate(entries):
            found = shipped_beds.verify(entry, statistics=not no_statistics)
            problems += found
            (bar.stage if found else bar.note)(f"{entry['file']}: {'; '.join(found) if found else 'ok'}")
            bar.update(k + 1)
    if problems:
        _err(f"{len(problems)} of {len(entries)} shipped beds do not match the manifest", 1)
    click.echo(f"{len(entries)} shipped beds match the manifest"
               + (" (sha256 only)" if no_statistics else " (sha256 and statistics)"))


@beds.command("deposit")
@click.option("--shape", type=click.Choice(_SHAPES), required=True, help="the bodies' shape")
@click.option("--n", type=click.IntRange(min=2), required=True, help="bodies in the bed")
@click.option("--seed", type=click.IntRange(min=0), default=1, show_default=True, help="the bed's seed")
@click.option("--protocol", type=click.IntRange(min=1, max=2), default=1, show_default=True,
              help="1 settled to static equilibrium, 2 the paper code's deposition (docs/beds.md)")
def beds_deposit(shape, n, seed, protocol):
    """Deposit one bed afresh from the bed protocol (into the cache, replacing a cached one) and compare its
    statistics with the shipped bed's. Across machines (another CPU, numba or libm) the deposition, a chaotic
    process, takes another path: expect statistics within a few percent, not the same bits.

    \b
    Example: dembench beds deposit --shape sphere --n 150"""
    from .bench import shipped_beds
    from .bench.beds import rebuild

    try:
        scene, particles, info = rebuild(shape, n, seed, log=lambda m: click.echo(m, err=True), protocol=protocol)
    except ValueError as exc:           # InputError, a protocol's limits
        _err(str(exc), 2)
    entry = shipped_beds.find(shape, n, seed, protocol)
    now = shipped_beds.loaded_statistics(scene, particles)
    click.echo(f"deposited in {info['build_seconds'] / 60:.1f} min -> the cache")
    click.echo(f"{'statistic':20s} {'deposited':>10s} {'shipped':>10s} {'difference':>10s}")
    for k in shipped_beds.STATISTICS:
        if entry is None:
            click.echo(f"{k:20s} {now[k]:10.4f} {'-':>10s} {'-':>10s}")
            continue
        want = entry["statistics"][k]
        diff = f"{100 * (now[k] / want - 1):+9.2f}%" if want else f"{now[k] - want:+10.4g}"
        click.echo(f"{k:20s} {now[k]:10.4f} {want:10.4f} {diff:>10s}")
    if entry is None:
        click.echo(f"no shipped {shape} bed of {n} (seed {seed}, protocol {protocol}) to compare with")


@beds.command("ship")
@click.option("--shape", type=click.Choice(_SHAPES), required=True, help="the bodies' shape")
@click.option("--n", type=click.IntRange(min=2), required=True, help="bodies in the bed")
@click.option("--seed", type=click.IntRange(min=0), default=1, show_default=True, help="the bed's seed")
@click.option("--protocol", type=click.IntRange(min=1, max=2), default=1, show_default=True,
              help="the bed's protocol (dembench beds deposit --help)")
def beds_ship(shape, n, seed, protocol):
    """Add a cached bed to the shipped set and its manifest (for maintainers: commit dembench/data/beds after).
    Refused when the bed was deposited by a source tree with uncommitted changes.

    \b
    Example: dembench beds ship --shape sphere --n 150"""
    from .bench import shipped_beds
    from .bench.beds import settled_bed

    scene, particles, info = settled_bed(shape, n, seed, shipped=False, log=lambda m: click.echo(m, err=True),
                                         protocol=protocol)
    if str(info.get("git", "")).endswith("+") or info.get("git") in (None, "unknown"):
        _err(f"the cached {shape} bed of {n} was deposited at commit {info.get('git')!r}, not a clean tree: "
             "deposit it again from a clean checkout (dembench beds deposit)", 1)
    entry = shipped_beds.add(scene, particles, info, shipped_beds.loaded_statistics(scene, particles))
    click.echo(f"{entry['file']}: {entry['bytes'] / 1e6:.2f} MB, packing {entry['statistics']['packing_fraction']:.4f}, "
               f"coordination {entry['statistics']['coordination']:.3f}; {shipped_beds.sizes() / 1e6:.1f} MB shipped")


@main.command("bench-search")
@click.option("--input", "inputs", callback=_name_list(["bed", "cloud"]), default="bed,cloud", show_default=True,
              help="settled (tiled) sphere beds and/or random polydisperse clouds")
@click.option("--n", "sizes", callback=_int_list, default="50,64,75,100,150,300,500,2000,5000,20000,100000,1000000",
              show_default=True, help="particle counts, comma-separated")
@click.option("--memory-at", "memory_at", callback=_int_list, default="1000000", show_default=True,
              help="sizes at which each method's peak memory is measured (a fresh process each)")
@click.option("--repeats", type=click.IntRange(min=1), default=5, show_default=True,
              help="timings per method and size (the best is kept)")
@click.option("--out", type=click.Path(dir_okay=False), default=None,
              help="result CSV (appended atomically; points already in it are skipped); a .md table beside it")
@click.option("--force", is_flag=True, help="remeasure points already in --out")
def bench_search(inputs, sizes, memory_at, repeats, out, force):
    """Time every neighbor search and the peer libraries on the same inputs, one process, CPU time.

    \b
    Example: dembench bench-search --input cloud --n 500,5000 --memory-at 5000 --out /tmp/search.csv"""
    from pathlib import Path

    from .bench.search_bench import bench, markdown
    from .io.atomic import atomic_write_text
    from .io.store import read_rows

    with Progress(len(inputs) * len(sizes), "bench-search", unit="sizes") as bar:
        rows = bench(inputs, sizes, out=out, memory_at=memory_at, repeats=repeats, log=bar.stage, force=force,
                     progress=bar.update)
    if out is not None:
        rows = read_rows(out).to_dict("records")
        atomic_write_text(Path(out).with_suffix(".md"), markdown(rows))
    if rows:
        click.echo(markdown(rows))


if __name__ == "__main__":
    main()
