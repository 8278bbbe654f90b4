"""Command line: each command parses its options and calls the function that does the work (named in its
docstring, callable from Python with the command's names), then prints what it returns. Failures are one
line on stderr (errors.py)."""
from __future__ import annotations

import click

from .cli_options import FILE, FOLDER, INPUT, bed_options, int_list, name_list, opt as _opt, strategy, study_options
from .errors import OneLineErrors, fail, inputs_on_every_rank, rank_zero_drives, refused, resumable, work_on_every_rank
from .progress import Progress


def _echo(lines, err: bool = False):
    """Each non-empty line (or one string) echoed, to stderr with `err`."""
    text = "\n".join(line for line in ([lines] if isinstance(lines, str) else lines) if line)
    if text:
        click.echo(text, err=err)


def _log(line: str):
    click.echo(line, err=True)


def _finish(table: str, notes: list, error, done: str | None = None):
    """A command's end: its table, its notes (stderr: failed points), then exit 1 on `error`, else `done`."""
    _echo(table)
    _echo(notes, err=True)
    fail(error, 1) if error else _echo(done or [], err=True)


@click.group(cls=OneLineErrors)
@click.version_option(package_name="dembench")
def main():
    """dembench: DEM neighbor-search benchmarks for spheres, ellipsoids and poly-ellipsoids."""
    from .io.meta import sitting

    sitting()           # this invocation's sitting, inherited by every process it starts


# ---- runs -----------------------------------------------------------------------------------------------
@main.command()
@click.argument("scene", type=FILE)
@_opt("--steps", type=click.IntRange(min=0, max=10 ** 12), help="steps to run (default: the scene's)")
@_opt("--search", callback=strategy, help="override the scene's search: brute, cells, tree, verlet or auto")
@_opt("--output", type=FILE, help="HDF5 snapshot to restart from, written every --every steps and at the end; with "
      "--every also <stem>-<step>.h5 indexed by <stem>.xmf (ParaView)")
@_opt("--every", type=click.IntRange(min=1), help="steps between writes of --output [default: only at the end]")
@_opt("--restart", type=INPUT, help="continue from a snapshot of --output of this scene (checked), on any number "
      "of ranks: --steps more [default: those left]")
@_opt("--legacy", is_flag=True, help="accept a --restart snapshot without checksums (an older dembench's), unchecked")
def run(scene, steps, search, output, every, restart, legacy):
    """Run a scene file (TOML) and print a summary; under mpiexec, on that many ranks (runs.run).

    \b
    Example: dembench run dembench/examples/drop.toml --output out/drop.h5 --every 5000"""
    from . import runs
    from .notices import run_notices
    from .parallel import world

    comm = world()
    with inputs_on_every_rank(comm):                # every rank reads them: all fail alike
        sc = runs.load_scene(scene, search, output, every, restart)
        resumed = runs.read_restart(restart, sc, legacy) if restart else None
    total = runs.steps_to_run(sc, resumed[1] if resumed else None, steps)
    with work_on_every_rank(comm):
        sim = runs.simulation(sc, comm, resumed)
        first = comm is None or comm.Get_rank() == 0
        _echo(run_notices(sim) if first else [], err=True)
        with Progress(total, runs.label(sim, sc), unit="steps", show=first) as bar:
            written = runs.run(sim, total, output, every, bar.update, max(total // 200, 1) if bar.tty else 0)
        lines = runs.summary_lines(sim, sc, output, written)
    _echo(lines if first else [])


# ---- sweeps and emulation -------------------------------------------------------------------------------
@main.command()
@_opt("--spec", "spec_path", type=FILE, help="an experiment spec (TOML, experiments/); flags override its fields")
@_opt("--shape", "shapes", list="names", help="shapes, comma-separated [default: sphere]")
@_opt("--cg", "cgs", list="ints", help="particles per core (serial: the bed size) [default: 50,150,500,2000,5000]")
@_opt("--n", "ns", list="ints", help="bed sizes split over the ranks (strong scaling), instead of --cg")
@_opt("--ranks", list="ints", help="MPI ranks per point [default: 1]; > 1 runs the point under mpiexec")
@study_options("adhoc", repeats=3, warmup="20", steps="auto, max(20, 10^6 / CG) spheres, max(20, 5 10^4 / CG) others")
@_opt("--seed", list="ints", help="bed seeds: every point on each seed's settled bed [default: 1]")
@_opt("--protocol", list="ints", help="bed protocols: 1 settled, 2 the paper code's deposition (docs/beds.md) [1]")
@_opt("--out", type=FILE, help="result CSV, appended to; its points are skipped [default: runs/<experiment>.csv]")
@_opt("--timeout", type=click.FloatRange(min=0.0, min_open=True), help="seconds a point may run before it is "
      "stored as failed [default: 3600]")
@_opt("--replicate", is_flag=True, help="weak scaling on a mirror copy of the cg bed per rank, not one bed of cg x ranks")
def sweep(spec_path, force, **flags):
    """Time the step phases over shape, granularity, search and resolver on settled beds, a process a point
    (bench.sweeps, bench.runner.sweep); resumable. Under mpiexec rank 0 drives, the others sleep.

    Example: dembench sweep --shape ellipsoid --cg 50,150,500"""
    from .bench import runner, sweeps

    with rank_zero_drives() as driving:
        if driving:
            spec = sweeps.spec_from_flags(spec_path, **flags)
            _echo(sweeps.plan_lines(spec), err=True)
            with Progress(len(spec.points()), f"sweep {spec.name}", unit="points") as bar, resumable(spec.out):
                rows = runner.sweep(spec, force=force, log=bar.stage, note=bar.note,
                                    progress=lambda done, tot, label: bar.update(done, label))
            _finish(*sweeps.outcome(rows, spec), f"rows in {spec.out}")


@main.command()
@_opt("--spec", "spec_path", type=FILE, help="an emulation spec (TOML; experiments/emulate_scale.toml)")
@_opt("--shape", help="sphere, ellipsoid or poly-ellipsoid")
@_opt("--n", type=click.IntRange(min=2), help="bodies in the bed: a whole number of tiles, as near square as may be")
@_opt("--tile", type=click.IntRange(min=2), help="the shipped settled bed the bed copies [default: 5000]")
@_opt("--tiles", help="KXxKY copies of the tile instead of --n (e.g. 20x10) [default: 1x1]")
@_opt("--ranks", list="ints", help="comma-separated rank counts P")
@_opt("--nodes", list="ints", help="node counts instead (16 ranks each)")
@_opt("--grid", help="mpi (MPI's balanced grid, ParallelSimulation's default), least-halo, or PXxPYxPZ [default: mpi]")
@_opt("--weak", is_flag=True, help="weak scaling: one tile a node (--tile, --nodes), each split by its ranks")
@study_options("emulated-adhoc", repeats=1, warmup="auto", steps="auto, from the rank's cost")
@_opt("--out", type=FILE, help="the CSV of emulated rows, named emulated_* [default: runs/emulated_<name>.csv]")
@_opt("--dry-run", is_flag=True, help="check every point and print its grid; measure nothing")
@_opt("--check", is_flag=True, help="the emulation against real 2-rank runs on the 20,000 beds (every series, or "
      "those --shape, --search, --resolver name): runs/emulate_check.csv (make emulate-check: results/)")
def emulate(spec_path, tiles, grid, force, dry_run, check, **flags):
    """Emulate P-rank runs: each sampled rank stepped alone on one core (own rows and halo, held still),
    communication counted and modelled; rows (emulated) in an emulated_*.csv, resumable (bench.emulate).

    \b
    Example: dembench emulate --shape ellipsoid --n 150000 --ranks 16,32,64 --grid least-halo"""
    from .bench import emulate as em

    if check:
        return _emulate_check(flags["shape"], flags["searches"], flags["resolvers"], flags["repeats"])
    with refused(ValueError):
        spec = em.spec_from_flags(spec_path, tiles=em.parse_tiles(tiles), grid=em.parse_grid(grid), **flags)
        lines = em.plan(spec)
    click.echo(f"emulate {spec.name}: {len(spec.points)} points x {spec.repeats} repeats -> {spec.out}", err=True)
    if dry_run:
        return _echo(lines)
    with Progress(len(spec.points) * spec.repeats, f"emulate {spec.name}", unit="points") as bar, resumable(spec.out):
        em.emulate(spec, force=force, log=bar.stage, progress=lambda done, tot, label: bar.update(done, label))
    _finish(*em.outcome(spec), f"rows in {spec.out}")


def _emulate_check(shape, searches, resolvers, repeats):
    """`emulate --check` (bench.emulate_check.check)."""
    from .bench import emulate_check as ec

    series = ec.selected(shape, searches, resolvers)
    with Progress(len(series) * (repeats or 5), "emulate --check", unit="runs") as bar, resumable("the check's CSVs"):
        frame, out = ec.check(series, repeats or 5, log=bar.stage,
                              progress=lambda done, tot, label: bar.update(done, label))
    table, line, error = ec.verdict(frame, out)
    _finish(table, [line], error)


@main.command("node-study")
@_opt("--budget", type=click.FloatRange(min=0.0, min_open=True), default=480.0, show_default=True,
      help="seconds the timed steps may take in all (each point an equal share; at least 3 steps each)")
@_opt("--ranks", list="ints", help="rank counts [default: 1, 2, 4, ... up to the cores]")
@_opt("--sizes", list="ints", help="strong-scaling beds [default: 20000,80000]")
@_opt("--weak-cg", "weak_cgs", list="ints", help="weak-scaling bodies a rank [default: 150,2500,20000]")
@_opt("--shape", "shapes", list="names", help="[default: sphere,ellipsoid,poly-ellipsoid]")
@_opt("--search", "searches", list="names", help="[default: brute,cells]")
@_opt("--calibration-cg", list="ints", help="one-rank beds for the model's curves [default: 150,500,2000,5000]")
@_opt("--out-dir", type=FOLDER, help="[default: runs/node/<machine id>; make node-study: results/node/<machine id>]")
def node_study(**options):
    """Strong and weak scaling on this machine's cores, the emulation's and the model's predictions written
    first, then tested (bench.node_study.node_study); resumable. A system MPI: DEMBENCH_MPIEXEC, MPI4PY_LIBMPI.

    Example: dembench node-study --budget 480"""
    from .bench.node_study import node_study as study

    with Progress(None, "node-study", unit="steps") as bar, resumable("the node study's folder"):
        table, path = study(**options, log=bar.stage)
    _finish(table, [], None, f"-> {path}")


# ---- tables, figures, pictures, advice, the model -------------------------------------------------------
@main.command("table")
@click.argument("number", type=click.IntRange(1, 7))
@_opt("--from", "sources", multiple=True, type=INPUT, help="sweep CSVs "
      "(repeatable) [default: the study that defines the table: paper_serial.csv for 1-5, parallel_strong.csv "
      "for 6, parallel_weak.csv for 7]")
@_opt("--results", "results_dir", type=FOLDER, help="the folder tables go to and studies are read from [default: "
      "$DEMBENCH_RESULTS, or runs; a study not there is read from results/]")
@_opt("--out", "out_dir", type=FOLDER, help="where tableN.md goes [default: <--results>/tables; beside --from]")
@_opt("--model", "model_csv", is_flag=False, flag_value="model.csv", type=FILE, help="Table 6 at the paper's scale "
      "from the performance model (model.csv of `dembench model`)")
@_opt("--n", "model_n", type=click.IntRange(min=1), default=1_000_000, help="with --model or --emulated: bodies [1000000]")
@_opt("--emulated", "emulated_csv", is_flag=False, flag_value="emulated_scale.csv", help="Table 6 at the paper's "
      "scale from the emulation (an emulated_*.csv) beside the paper and the model [flag: emulated_scale.csv]")
@_opt("--shape", default="ellipsoid", show_default=True, help="with --emulated: the shape")
def table_cmd(number, **options):
    """Print and write Table NUMBER from sweep rows, the paper's values beside ours: 1-5 serial, 6 strong and
    7 weak scaling; `6 --model` / `6 --emulated`: at the paper's scale (report.table_files.write_table).

    Example: dembench table 1 --from runs/adhoc.csv"""
    from .report.table_files import write_table

    text, path, read_from = write_table(number, **options)
    click.echo(text)
    if read_from:
        click.echo(f"(from {', '.join(read_from)}; written to {path})", err=True)


@main.command()
@_opt("--from", "src", type=click.Path(exists=True), help="a results folder (every figure its CSVs give), or a "
      "sweep CSV of your own (the figures its rows give) [default: the committed results/]")
@_opt("--results", "results_dir", type=FOLDER, help="the committed figures go to <results>/figures [default: runs]")
@_opt("--out", type=FOLDER, help="where the PNGs are written, all drawn before any is "
      "written [default: <folder>/figures; runs/figures for the committed one; <stem>-figures beside a CSV]")
def figures(src, results_dir, out):
    """Draw the paper's figures (and ours) from result CSVs alone; no simulation is run (report.figures.draw).

    \b
    Example: dembench figures --from my_sweep.csv      (writes my_sweep-figures/)"""
    from .report.figures import draw

    written, folder = draw(src, results_dir, out, log=_log)
    click.echo(f"{len(written)} figures in {folder}")


@main.command()
@click.argument("snapshot", type=INPUT)
@_opt("-o", "--out", type=FILE, help="the PNG to write [default: the snapshot's name with .png]")
@_opt("--color-by", type=click.Choice(["contacts", "speed"]), default="contacts", show_default=True,
      help="colour each body by its particle-particle contacts or its speed")
@_opt("--max", "max_particles", type=click.IntRange(min=1), default=3000, show_default=True,
      help="draw at most this many bodies (the highest ones)")
@_opt("--legacy", is_flag=True, help="accept a file without checksums (an older dembench's), unchecked")
def render(snapshot, out, color_by, max_particles, legacy):
    """Draw the bodies of an HDF5 snapshot (a bed, `run --output`) as shaded surfaces (report.render).

    Example: dembench render out/run.h5 --color-by speed"""
    from .report.render import render_file

    click.echo(render_file(snapshot, out, color_by=color_by, max_particles=max_particles, legacy=legacy))


@main.command()
@click.argument("scene", type=INPUT)
@_opt("--tolerance", "tolerances", multiple=True, metavar="NAME=VALUE", help="force=0.01 (per-contact force "
      "error), energy=1e-4 (elastic energy error over 2 ms), bulk=0.05 (packing, coordination, deposit angle)")
@_opt("--from", "src", type=click.Path(file_okay=False, exists=True), help="the measured tables [default: results/]")
def advise(scene, tolerances, src):
    """The cheapest representation, resolver, time step and search meeting SCENE's accuracy, with the expected
    cost, from the measured tables (advise.advise_file).

    \b
    Example: dembench advise experiments/advise/sand_bed.toml --tolerance force=0.01"""
    from .advise import advise_file

    with refused(ValueError):
        _echo(advise_file(scene, tolerances, src))


@main.command()
@_opt("--spec", "spec_path", type=FILE, default="experiments/model.toml", show_default=True,
      help="the model's scales (TOML)")
@_opt("--from", "src", type=click.Path(file_okay=False, exists=True), help="the measured tables (paper_serial, "
      "parallel_strong, parallel_weak) [default: the committed results/]")
@_opt("--comm", type=click.Path(dir_okay=False, exists=True), help="the communication calibration [default: "
      "comm.csv of $DEMBENCH_RESULTS or runs/ where `make model` calibrated, else --from's]")
@_opt("--out", type=FILE, help="the predictions [default: $DEMBENCH_RESULTS/model.csv, runs/]")
@_opt("--validation", type=FILE, help="the model beside every measured point [default: "
      "model_validation.csv beside --out]")
@_opt("--loo", type=FILE, help="the model tested leave-one-CG-out [default: model_loo.csv "
      "beside --validation]")
def model(**options):
    """The performance model: predictions at the spec's scales and beside every measured point (model.study).

    \b
    Example: dembench model --out /tmp/model.csv --validation /tmp/validation.csv"""
    from .model.study import model_command

    _echo(model_command(**options, log=_log))


# ---- the gate and the kernels ---------------------------------------------------------------------------
@main.command()
@_opt("--quick", is_flag=True, help="smaller inputs and 7 repeats (CI: well under a minute)")
@_opt("--update", is_flag=True, help="measure afresh and rewrite the bands")
@_opt("--baseline", type=FILE, help="the bands [default: reading, the committed "
      "results/baseline/ratios.toml; --update writes $DEMBENCH_RESULTS/baseline/ratios.toml, runs/ unless set]")
def check(quick, update, baseline):
    """The regression gate on timing ratios measured in one process; exit 1 on a failure (bench.check).

    Example: dembench check --quick"""
    from .bench import check as gate
    from .config import SceneError

    if update:
        with refused(SceneError, code=1):
            lines = gate.update(quick, baseline, log=_log)
        return _finish("\n".join(lines[:-1]), [], None, lines[-1])
    lines, failure = gate.gate(quick, baseline, log=_log)
    _finish("\n".join(lines), [], failure)


@main.command("compile")
@_opt("--jobs", type=click.IntRange(min=1), help="processes at a time [default: one per kernel group, 2]")
def compile_cmd(jobs):
    """Compile the numba kernels into numba's cache, the groups in parallel processes, before a fresh
    checkout's first run, the tests or an mpiexec job (compile.compile_kernels; cached ones load in seconds).

    Example: dembench compile"""
    from .compile import compile_kernels

    click.echo("compiling the numba kernels (once per checkout: LLVM for the largest, then the cache)", err=True)
    with refused(RuntimeError, code=1):
        seconds = compile_kernels(jobs, log=_log)
    click.echo(f"kernels ready in {seconds:.0f} s", err=True)


# ---- beds -----------------------------------------------------------------------------------------------
@main.group()
def beds():
    """The settled beds every timing starts from: shipped (dembench/data/beds), cached ($DEMBENCH_CACHE or
    ~/.cache/dembench), or deposited from the bed protocol (bench.bed_catalogue).

    Example: dembench beds list"""


@beds.command("list")
def beds_list():
    """The shipped beds and their statistics, then the cached ones that are not shipped.

    Example: dembench beds list"""
    from .bench.bed_catalogue import listing

    _echo(listing())


@beds.command("verify")
@_opt("--no-statistics", is_flag=True, help="check the sha256 sums only (seconds), not the statistics")
def beds_verify(no_statistics):
    """Check every shipped bed's sha256 and statistics (recomputed from the file) against the manifest.

    Example: dembench beds verify"""
    from .bench.bed_catalogue import verify_all
    from .bench.shipped_beds import manifest

    with Progress(len(manifest()), "verifying shipped beds", unit="beds") as bar:
        count, problems = verify_all(not no_statistics,
                                     each=lambda k, line, bad: ((bar.stage if bad else bar.note)(line), bar.update(k)))
    _finish("", [], f"{len(problems)} of {count} shipped beds do not match the manifest" if problems else None)
    click.echo(f"{count} shipped beds match the manifest ({'sha256 only' if no_statistics else 'sha256 and statistics'})")


@beds.command("deposit")
@bed_options
def beds_deposit(shape, n, seed, protocol):
    """Deposit one bed afresh into the cache and compare its statistics with the shipped bed's (on another
    CPU, numba or libm the chaotic deposition takes another path: a few percent apart, not the same bits).

    Example: dembench beds deposit --shape sphere --n 150"""
    from .bench.bed_catalogue import deposit_and_compare

    with refused(ValueError):
        _echo(deposit_and_compare(shape, n, seed, protocol, log=_log))


@beds.command("ship")
@bed_options
def beds_ship(shape, n, seed, protocol):
    """Add a cached bed to the shipped set and its manifest (maintainers: commit dembench/data/beds after);
    refused for a bed deposited by a tree with uncommitted changes.

    Example: dembench beds ship --shape sphere --n 150"""
    from .bench.bed_catalogue import NotCommitted, ship

    with refused(NotCommitted, code=1):
        click.echo(ship(shape, n, seed, protocol, log=_log))


# ---- the searches alone ---------------------------------------------------------------------------------
@main.command("bench-search")
@_opt("--input", "inputs", callback=name_list(["bed", "cloud"]), default="bed,cloud", show_default=True,
      help="settled (tiled) sphere beds and/or random polydisperse clouds")
@_opt("--n", "sizes", callback=int_list, default="50,64,75,100,150,300,500,2000,5000,20000,100000,1000000",
      show_default=True, help="particle counts, comma-separated")
@_opt("--memory-at", callback=int_list, default="1000000", show_default=True,
      help="sizes at which each method's peak memory is measured (a fresh process each)")
@_opt("--repeats", type=click.IntRange(min=1), default=5, show_default=True,
      help="timings per method and size (the best is kept)")
@_opt("--out", type=FILE, help="result CSV (appended atomically; points already in it are "
      "skipped); a .md table beside it")
@_opt("--force", is_flag=True, help="remeasure points already in --out")
def bench_search(inputs, sizes, **options):
    """Time every neighbor search and the peer libraries on the same inputs (bench.search_bench.bench_table).

    \b
    Example: dembench bench-search --input cloud --n 500,5000 --memory-at 5000 --out /tmp/search.csv"""
    from .bench.search_bench import bench_table

    with Progress(len(inputs) * len(sizes), "bench-search", unit="sizes") as bar:
        click.echo(bench_table(inputs, sizes, **options, log=bar.stage, progress=bar.update))


if __name__ == "__main__":
    main()
