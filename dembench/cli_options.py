"""The command line's option vocabulary: comma-separated lists (names, integers), search names, and the
options several commands share (a sweep's and an emulation's), so each is declared and worded once."""
from __future__ import annotations

import click

FILE = click.Path(dir_okay=False)                   # a file the command writes (or reads, if it is there)
INPUT = click.Path(exists=True, dir_okay=False)     # a file it reads
FOLDER = click.Path(file_okay=False)

def split(ctx, param, value):
    """A comma-separated list as given (the spec validates it); an empty item (50,,150) is refused."""
    if value is None:
        return None
    items = [v.strip() for v in value.split(",")]
    if not all(items):
        raise click.BadParameter(f"{value!r}: an empty item in the comma-separated list (e.g. 50,150,500)")
    return items


def _int_or_text(v: str):
    try:
        return int(v)
    except ValueError:
        return v


def split_ints(ctx, param, value):
    """A comma-separated list of integers; anything else is passed on for the spec to refuse in one line."""
    return None if value is None else [_int_or_text(v) for v in split(ctx, param, value)]


def int_list(ctx, param, value):
    """Comma-separated integers, each >= 2."""
    out = split_ints(ctx, param, str(value))
    if not out or any(not isinstance(v, int) or v < 2 for v in out):
        raise click.BadParameter(f"{value!r}: must be comma-separated integers >= 2, e.g. 50,150,500")
    return out


def name_list(allowed):
    """A callback for a comma-separated list of names, each one of `allowed`."""
    def check(ctx, param, value):
        names = [v.strip() for v in value.split(",") if v.strip()]
        bad = [v for v in names if v not in allowed]
        if bad or not names:
            raise click.BadParameter(f"{bad[0] if bad else value!r}: allowed: {', '.join(allowed)}")
        return names
    return check


def strategy(ctx, param, value):
    """A search strategy's name, checked against the registry."""
    from .search import STRATEGIES

    if value is not None and value not in STRATEGIES:
        raise click.BadParameter(f"{value!r}: allowed: {', '.join(STRATEGIES)}")
    return value


def opt(*decls, **kw):
    """click.option, default None unless given; list="names" or "ints": a comma-separated list."""
    kind = kw.pop("list", None)
    if kind:
        kw["callback"] = split if kind == "names" else split_ints
    kw.setdefault("default", None)
    return click.option(*decls, **kw)


def options(*decorators):
    """Several options as one decorator (applied so that --help lists them in the order given)."""
    def apply(f):
        for d in reversed(decorators):
            f = d(f)
        return f
    return apply


def study_options(name: str, repeats: int, steps: str, warmup: str, resolvers: str = "paper"):
    """What a sweep and an emulation share: searches, resolvers, steps, warm-up, repeats, the experiment's
    name, the CSV and --force (`name`: the default experiment name; the other strings their defaults)."""
    return options(
        opt("--search", "searches", list="names", help="search strategies [default: brute,cells]"),
        opt("--resolver", "resolvers", list="names", help=f"paper (the paper's method per shape), fast, or "
            f"resolver names [default: {resolvers}]"),
        opt("--steps", type=click.IntRange(min=1), help=f"timed steps per point [default: {steps}]"),
        opt("--warmup", type=click.IntRange(min=0), help=f"untimed steps first [default: {warmup}]"),
        opt("--repeats", type=click.IntRange(min=1), help=f"[default: {repeats}]"),
        opt("--experiment", help=f"name recorded in every row [default: the spec's, or {name}]"),
        opt("--force", is_flag=True, default=False, help="remeasure points already in the CSV"))


def bed_options(f):
    """The options naming one settled bed: --shape, --n, --seed, --protocol."""
    from .bench.beds import SHAPE_AXES

    return options(
        opt("--shape", type=click.Choice(tuple(SHAPE_AXES)), required=True, help="the bodies' shape"),
        opt("--n", type=click.IntRange(min=2), required=True, help="bodies in the bed"),
        opt("--seed", type=click.IntRange(min=0), default=1, show_default=True, help="the bed's seed"),
        opt("--protocol", type=click.IntRange(min=1, max=2), default=1, show_default=True,
            help="1 settled to static equilibrium, 2 the paper code's deposition (docs/beds.md)"))(f)
