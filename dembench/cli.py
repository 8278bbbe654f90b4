"""Command line: dembench run | sweep | bench-search. Thin: parse, call, print."""
from __future__ import annotations

import sys

import click

from .bench.beds import SHAPE_AXES
from .config import SceneError
from .search import STRATEGIES
from .shapes import RESOLVERS


def _err(msg: str, code: int):
    click.echo(f"dembench: {msg}", err=True)
    sys.exit(code)


def _int_list(ctx, param, value):
    try:
        out = [int(v) for v in str(value).split(",") if v.strip()]
    except ValueError:
        raise click.BadParameter(f"{value!r}: must be comma-separated integers, e.g. 50,150,500") from None
    if not out or any(v < 2 for v in out):
        raise click.BadParameter(f"{value!r}: every value must be an integer >= 2")
    return out


def _name_list(allowed):
    def check(ctx, param, value):
        names = [v.strip() for v in value.split(",") if v.strip()]
        bad = [v for v in names if v not in allowed]
        if bad or not names:
            raise click.BadParameter(f"{bad[0] if bad else value!r}: allowed: {', '.join(allowed)}")
        return names
    return check


class _Progress:
    """A rich progress bar on a terminal; one log line per update otherwise (CI logs)."""

    def __init__(self, total: int, label: str, echo_updates: bool = True):
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

        self.console = Console(stderr=True)
        self.tty = self.console.is_terminal
        self.label, self.total, self.echo_updates = label, total, echo_updates
        if self.tty:
            self.bar = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                                TimeRemainingColumn(), console=self.console, transient=True)
            self.task = self.bar.add_task(label, total=total)

    def __enter__(self):
        if self.tty:
            self.bar.__enter__()
        return self

    def __exit__(self, *exc):
        if self.tty:
            self.bar.__exit__(*exc)

    def update(self, done: int, label: str | None = None):
        if self.tty:
            self.bar.update(self.task, completed=done, description=label or self.label)
        elif self.echo_updates:
            click.echo(f"{label or self.label}: {done}/{self.total}", err=True)

    def log(self, msg: str):
        if self.tty:
            self.bar.console.print(msg, highlight=False)
        else:
            click.echo(msg, err=True)


@click.group()
@click.version_option(package_name="dembench")
def main():
    """dembench: DEM neighbor-search benchmarks for spheres, ellipsoids and poly-ellipsoids."""


@main.command()
@click.argument("scene", type=click.Path(dir_okay=False))
@click.option("--steps", type=click.IntRange(min=0), default=None, help="steps to run (default: the scene's)")
@click.option("--search", type=click.Choice(list(STRATEGIES)), default=None, help="override the scene's search")
def run(scene, steps, search):
    """Run a scene file (TOML) and print a summary."""
    from dataclasses import replace

    from .config import scene_from_toml
    from .scene import build_particles
    from .simulation import InstabilityError, Simulation

    try:
        sc = scene_from_toml(scene)
        if search:
            sc = replace(sc, search=search)
        sim = Simulation(sc, build_particles(sc))
    except SceneError as exc:
        _err(str(exc), 2)
    total = sc.steps if steps is None else steps
    every = max(total // 200, 1)
    try:
        with _Progress(total, f"{sc.name} ({sim.particles.n} particles, {sc.search})") as bar:
            sim.run(total, progress=lambda k: bar.update(k), progress_every=every if bar.tty else max(total // 10, 1))
    except InstabilityError as exc:
        _err(str(exc), 3)
    s = sim.summary()
    steps_per_s = 1.0 / s["t_step"] if s["t_step"] > 0 else float("inf")
    click.echo(f"scene        {sc.name}: {sim.particles.n} particles, {s['steps']} steps of {sc.dt:.3g} s "
               f"(critical {sim.critical.dt:.3g} s), search {sc.search}")
    click.echo(f"speed        {steps_per_s:.1f} steps/s, {s['t_step'] / max(sim.particles.n, 1) * 1e6:.3f} "
               f"us per particle-step")
    click.echo("phase times  " + ", ".join(f"{k} {s['t_' + k] * 1e6:.1f} us" for k in
                                           ("neighbor", "resolution", "force", "integrate")) + " per step")
    click.echo(f"contacts     {s['contacts']:.1f} particle-particle and {s['wall_contacts']:.1f} wall per step "
               f"(candidate pairs {s['pairs']:.1f})")
    click.echo(f"energy       kinetic {s['kinetic']:.4g} J; max overlap {s['max_overlap']:.3g} of the smaller radius")


@main.command()
@click.option("--shape", type=click.Choice(list(SHAPE_AXES)), default="sphere", show_default=True)
@click.option("--cg", "cgs", callback=_int_list, default="50,150,500,2000,5000", show_default=True,
              help="particles per core (serial: the bed size), comma-separated")
@click.option("--search", "searches", callback=_name_list(list(STRATEGIES)), default="brute,cells",
              show_default=True, help="search strategies, comma-separated")
@click.option("--steps", type=click.IntRange(min=1), default=None,
              help="timed steps per point [default: max(20, 10^6 / CG) spheres, max(20, 5 10^4 / CG) ellipsoids]")
@click.option("--warmup", type=click.IntRange(min=0), default=20, show_default=True, help="untimed steps first")
@click.option("--repeats", type=click.IntRange(min=1), default=3, show_default=True)
@click.option("--seed", type=click.IntRange(min=0), default=1, show_default=True, help="bed seed")
@click.option("--resolver", type=click.Choice(list(RESOLVERS)), default=None,
              help="contact resolver [default: the paper's: analytic for spheres, yan2010 for ellipsoids]")
@click.option("--experiment", default="adhoc", show_default=True, help="name recorded in every row")
@click.option("--out", type=click.Path(dir_okay=False), default=None,
              help="result CSV (appended atomically; points already in it are skipped)")
def sweep(shape, cgs, searches, steps, warmup, repeats, seed, resolver, experiment, out):
    """Time the step phases over granularity and search strategy on settled beds; write sweep rows."""
    from .bench.runner import summarize
    from .bench.runner import sweep as run_sweep

    total = len(cgs) * len(searches) * repeats
    with _Progress(total, f"sweep {shape}", echo_updates=False) as bar:
        rows = run_sweep(shape, cgs, searches, steps=steps, warmup=warmup, repeats=repeats, out=out,
                         experiment=experiment, seed=seed, log=bar.log, resolver=resolver,
                         progress=lambda done, tot, label: bar.update(done, label))
    if len(rows):
        table = summarize(rows)
        click.echo(table.to_string(index=False, float_format=lambda v: f"{v:.4g}"))


@main.command("bench-search")
@click.option("--input", "inputs", callback=_name_list(["bed", "cloud"]), default="bed,cloud", show_default=True,
              help="settled (tiled) sphere beds and/or random polydisperse clouds")
@click.option("--n", "sizes", callback=_int_list, default="50,64,75,100,150,300,500,2000,5000,20000,100000,1000000",
              show_default=True, help="particle counts, comma-separated")
@click.option("--memory-at", "memory_at", callback=_int_list, default="1000000", show_default=True,
              help="sizes at which each method's peak memory is measured (a fresh process each)")
@click.option("--repeats", type=click.IntRange(min=1), default=5, show_default=True)
@click.option("--out", type=click.Path(dir_okay=False), default=None,
              help="result CSV (appended atomically; points already in it are skipped); a .md table beside it")
@click.option("--force", is_flag=True, help="remeasure points already in --out")
def bench_search(inputs, sizes, memory_at, repeats, out, force):
    """Time every neighbor search and the peer libraries on the same inputs, one process, CPU time."""
    from pathlib import Path

    from .bench.search_bench import bench, markdown
    from .io.store import atomic_write_text, read_rows

    with _Progress(len(inputs) * len(sizes), "bench-search", echo_updates=False) as bar:
        rows = bench(inputs, sizes, out=out, memory_at=memory_at, repeats=repeats, log=bar.log, force=force)
    if out is not None:
        rows = read_rows(out).to_dict("records")
        atomic_write_text(Path(out).with_suffix(".md"), markdown(rows))
    if rows:
        click.echo(markdown(rows))


if __name__ == "__main__":
    main()
