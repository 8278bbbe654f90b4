"""Scene specs: TOML or a dict -> frozen dataclasses, through the shared checks of dembench/validate.py.

A bad field raises `SceneError` with one line naming the field, the value given and what is allowed,
e.g. ``material.poisson_ratio = 0.7: must be in [0, 0.5)``. Units are SI throughout; every number is
finite and within its physical range (validate.RANGES).
"""
from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from . import validate
from .particles import MAX_MEMBERS
from .shapes.registry import SHAPES as SHAPE_TABLE, shape_named
from .validate import InputError

FACES = ("x-", "x+", "y-", "y+", "z-", "z+")
SHAPES = tuple(s.name for s in SHAPE_TABLE)  # shapes the engine can run (shapes/registry.py)
SIEVING = ("linear", "discrete")      # how [generate] gradation draws a size (scene.sieve_sizes)
HERTZ_RADIUS = ("tracked", "first-touch", "local")   # the laws of R* over a contact's life (physics/forces.py)


class SceneError(InputError):
    """A scene or experiment field is missing, malformed or out of range (message: one line)."""


@dataclass(frozen=True)
class Material:
    """The bodies' (and walls') material: density kg/m^3, Young's modulus Pa, Poisson ratio, friction,
    restitution."""
    density: float = 2650.0          # kg/m^3
    youngs_modulus: float = 4.5e10   # Pa
    poisson_ratio: float = 0.25
    friction: float = 0.5            # Coulomb coefficient, particle-particle and particle-wall
    restitution: float = 0.7         # normal coefficient of restitution; 1.0 = undamped


@dataclass(frozen=True)
class Box:
    """The simulation box, corners lo and hi (m), and the faces (FACES) that carry a rigid wall."""
    lo: tuple[float, float, float]
    hi: tuple[float, float, float]
    walls: tuple[str, ...] = FACES   # faces that carry a rigid wall of the particles' material


@dataclass(frozen=True)
class ParticleSpec:
    """One body placed explicitly: semi-axes (m), position (m), velocity (m/s), orientation, angular velocity
    (rad/s), clump members, and its shape when the axes do not say it (with that shape's keys' form)."""
    axes: tuple[float, ...]                      # 1 value (sphere), 3 (ellipsoid) or 6 (poly-ellipsoid), m
    position: tuple[float, float, float]
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    orientation: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)   # unit quaternion (w, x, y, z)
    angular_velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    members: int = 0                             # > 0: a clump of this many spheres fitted in the ellipsoid axes
    shape: str | None = None                     # None: the simplest shape the axes allow (or a clump)
    form: tuple[float, float] = (2.0, 2.0)       # the shape's form exponents (a superquadric's blockiness)


@dataclass(frozen=True)
class Generate:
    """Bodies generated on a jittered lattice: shape, count, nominal semi-axes (m), a size spread or a sieve
    gradation, speed (m/s), spacing, region and orientation."""
    shape: str
    count: int
    axes: tuple[float, ...]          # nominal semi-axes, m
    size_spread: float = 0.0         # sizes uniform in axes * [1 - s, 1 + s]
    speed: float = 0.0               # each velocity component uniform in [-speed, speed], m/s
    spacing: float = 1.05            # lattice spacing as a multiple of the largest diameter
    jitter: float = 0.25             # each centre moved uniformly by +-jitter of its free gap (0: on its site)
    lo: tuple[float, float, float] | None = None   # region filled by the lattice (default: the box)
    hi: tuple[float, float, float] | None = None
    orientation: tuple[float, float, float, float] | None = None   # None: uniformly random
    members: int = 0                 # shape "clump": spheres per clump, fitted in the ellipsoid `axes`
    form: tuple[float, float] = (2.0, 2.0)   # the shape's form exponents (a superquadric's blockiness)
    # a sieve curve instead of size_spread: ((size m, fraction passing), ...) by increasing size, the last
    # passing 1; a body's first semi-axis is drawn from it (linear between sieves, the fraction passing the
    # smallest sieve at its size) and its other semi-axes scaled with it
    gradation: tuple[tuple[float, float], ...] = ()
    sieving: str = "linear"          # "linear" between sieves, or "discrete": a sieve's own size (the paper code's)


@dataclass(frozen=True)
class Scene:
    """A validated scene (scene_from_dict): the time step dt (s), steps, material, gravity (m/s^2), search,
    box, bodies (explicit or generated), contact resolver and the run's guards."""
    dt: float
    steps: int
    material: Material = field(default_factory=Material)
    gravity: tuple[float, float, float] = (0.0, 0.0, -9.81)
    search: str = "cells"
    skin: float | None = None        # verlet search skin (m); None: 0.2 of the largest bounding radius
    seed: int = 1
    box: Box | None = None
    particles: tuple[ParticleSpec, ...] = ()
    generate: Generate | None = None
    resolver: str | None = None      # contact resolver for non-spheres (None: the default for the shapes)
    paper_thresholds: bool = False   # yan2010 with the paper code's absolute tolerances and overlap quantum
    allow_unstable: bool = False     # run even when dt is above the critical time step
    max_overlap: float = 0.05        # stop when an overlap exceeds this fraction of the smaller radius
    max_travel: float = 0.1          # stop when a body moves more than this fraction of its smallest radius
                                     # in one step (faster bodies can pass through each other unseen)
    local_damping: float = 0.0       # Cundall local damping coefficient, for quasi-static preparation only
    hertz_radius: str = "tracked"    # R* over a contact's life: tracked, first-touch or local (physics/forces.py)
    name: str = "scene"


REQUIRED = object()      # a key's default that makes it required (None is a default like any other)


class _Table:
    """Typed reads from one TOML table; remembers which keys were used so unknown ones are refused."""

    def __init__(self, data: dict, where: str):
        if not isinstance(data, dict):
            raise SceneError(f"{where or 'scene'} = {data!r}: must be a table")
        self.data, self.where, self.used = data, where, set()

    def _name(self, key):
        return f"{self.where}.{key}" if self.where else key

    def has(self, key):
        return key in self.data

    def raw(self, key, default=None):
        self.used.add(key)
        return self.data.get(key, default)

    def _checked(self, key, default, check):
        """check(field name, value) of the value at `key` (default when absent: REQUIRED refuses its absence;
        None is a default like any other); validate's InputError as a SceneError."""
        self.used.add(key)
        if key not in self.data:
            if default is REQUIRED:
                raise SceneError(f"{self._name(key)}: missing (required)")
            return default
        try:
            return check(self._name(key), self.data[key])
        except InputError as exc:
            raise SceneError(str(exc)) from None

    def number(self, key, default=REQUIRED, *, lo=None, hi=None, lo_open=False, hi_open=False, integer=False,
               kind=None):
        """The number at `key`, finite and in [lo, hi] narrowed by the physical range validate.RANGES[kind]."""
        return self._checked(key, default, lambda name, v: validate.number(
            name, v, lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open, integer=integer, kind=kind))

    def vector(self, key, length, default=REQUIRED, *, sizes=None, positive=False, kind=None):
        """The list of `length` (or one of `sizes`) numbers at `key`, each finite and in the physical range
        of `kind` (validate.RANGES), > 0 when `positive`."""
        return self._checked(key, default, lambda name, v: validate.vector(
            name, v, sizes or (length,), kind=kind, lo=0.0 if positive else None, lo_open=positive))

    def quaternion(self, key, default):
        """A unit quaternion (w, x, y, z) from the non-zero 4-vector at `key` (any scale)."""
        return self._checked(key, default, validate.quaternion)

    def choice(self, key, allowed, default=REQUIRED):
        self.used.add(key)
        if key not in self.data:
            if default is REQUIRED:
                raise SceneError(f"{self._name(key)}: missing (required)")
            return default
        v = self.data[key]
        if v not in allowed:
            raise SceneError(f"{self._name(key)} = {v!r}: allowed: {', '.join(map(str, allowed))}")
        return v

    def boolean(self, key, default):
        self.used.add(key)
        v = self.data.get(key, default)
        if not isinstance(v, bool):
            raise SceneError(f"{self._name(key)} = {v!r}: must be true or false")
        return v

    def finish(self, allowed_tables=(), documented=()):
        """Refuse a key no read used; the message lists the keys read, `allowed_tables` and `documented`
        (keys of the table that apply to other cases, e.g. another shape)."""
        extra = sorted(set(self.data) - self.used - set(allowed_tables))
        if extra:
            allowed = sorted(self.used | set(allowed_tables) | set(documented))
            raise SceneError(f"{self._name(extra[0])}: unknown key (allowed: {', '.join(allowed)})")


def _material(data) -> Material:
    t = _Table(data, "material")
    m = Material(
        density=t.number("density", Material.density, kind="density"),
        youngs_modulus=t.number("youngs_modulus", Material.youngs_modulus, kind="youngs_modulus"),
        poisson_ratio=t.number("poisson_ratio", Material.poisson_ratio, lo=0.0, hi=0.5, hi_open=True),
        friction=t.number("friction", Material.friction, kind="friction"),
        restitution=t.number("restitution", Material.restitution, lo=0.0, hi=1.0, lo_open=True),
    )
    t.finish()
    return m


def _box(data) -> Box:
    t = _Table(data, "box")
    lo = t.vector("lo", 3, kind="coordinate")
    hi = t.vector("hi", 3, kind="coordinate")
    for k in range(3):
        if not hi[k] > lo[k]:
            raise SceneError(f"box.hi = {list(hi)}: must exceed box.lo = {list(lo)} on every axis")
    walls = t.raw("walls", True)
    if walls is True:
        faces = FACES
    elif walls is False:
        faces = ()
    elif isinstance(walls, list) and all(w in FACES for w in walls) and len(set(walls)) == len(walls):
        faces = tuple(f for f in FACES if f in walls)
    else:
        raise SceneError(f"box.walls = {walls!r}: allowed: true, false or a list of distinct faces from "
                         f"{', '.join(FACES)}")
    t.finish()
    return Box(lo=lo, hi=hi, walls=faces)


def _particle(data, k) -> ParticleSpec:
    where = f"particle[{k}]"
    t = _Table(data, where)
    shape = shape_named(t.choice("shape", SHAPES)) if t.has("shape") else None
    form = (2.0, 2.0)
    if shape is None:                  # the axes say the shape (and members make a clump)
        axes = t.vector("axes", 1, sizes=(1, 3, 6), kind="length")
        members = t.number("members", 0, lo=0, hi=MAX_MEMBERS, integer=True)
        if members and len(axes) != 3:
            raise SceneError(f"{where}.members = {members}: a clump is fitted in an ellipsoid: give 3 axes "
                             f"(got {len(axes)})")
    else:
        axes = t.vector("axes", shape.axes[0], sizes=shape.axes, kind="length")
        values = shape_keys(t, shape)
        members, form = int(values.get("members", 0)), shape.form_of(values)
    q = t.quaternion("orientation", ParticleSpec.orientation)
    p = ParticleSpec(axes=axes, position=t.vector("position", 3, kind="coordinate"),
                     velocity=t.vector("velocity", 3, ParticleSpec.velocity, kind="velocity"),
                     orientation=q,
                     angular_velocity=t.vector("angular_velocity", 3, ParticleSpec.angular_velocity,
                                               kind="angular_velocity"),
                     members=members, shape=shape.name if shape else None, form=form)
    t.finish(documented=("shape", *sorted({k.name for s in SHAPE_TABLE for k in s.keys})))
    return p


def shape_keys(t: _Table, shape) -> dict:
    """The values of `shape`'s own scene keys (its Shape.keys, shapes/registry.py) read from table t; a key
    of another shape is refused naming the shapes it belongs to."""
    for key in sorted({k.name for s in SHAPE_TABLE for k in s.keys} - {k.name for k in shape.keys}):
        if t.has(key):
            owners = [s.name for s in SHAPE_TABLE if key in {k.name for k in s.keys}]
            raise SceneError(f"{t._name(key)}: only for shape {' or '.join(owners)} (this one is {shape.name!r})")
    values = {}
    for k in shape.keys:
        default = REQUIRED if k.default is None else (k.default[0] if k.size == 1 else k.default)
        if k.size == 1:
            values[k.name] = t.number(k.name, default, lo=k.lo, hi=k.hi, integer=k.integer)
        else:
            values[k.name] = t._checked(k.name, default, lambda name, v, k=k: validate.vector(
                name, v, (k.size,), lo=k.lo, hi=k.hi))
    return values


def _generate(data, box: Box | None) -> Generate:
    t = _Table(data, "generate")
    shape = shape_named(t.choice("shape", SHAPES))
    if t.has("ratios") and shape.axes != (3,):
        owners = [s.name for s in SHAPE_TABLE if s.axes == (3,)]
        raise SceneError(f"generate.ratios: only for shape {' or '.join(owners)} (this one is {shape.name!r})")
    values = shape_keys(t, shape)
    members = int(values.get("members", 0))
    if t.has("ratios"):
        a = t.vector("axes", 1, kind="length")
        ratios = t.vector("ratios", 2, positive=True)
        if not all(0 < r <= 1 for r in ratios):
            raise SceneError(f"generate.ratios = {list(ratios)}: must be b/a and c/a in (0, 1]")
        axes = (a[0], a[0] * ratios[0], a[0] * ratios[1])
    else:
        axes = t.vector("axes", shape.axes[0], sizes=shape.axes, kind="length")
    orientation = t.raw("orientation", "random")
    if isinstance(orientation, str) and orientation != "random":
        raise SceneError(f"generate.orientation = {orientation!r}: allowed: \"random\" or a non-zero quaternion "
                         "[w, x, y, z]")
    orientation = None if orientation == "random" else t.quaternion("orientation", None)
    g = Generate(
        shape=shape.name,
        count=t.number("count", REQUIRED, lo=0, hi=validate.MAX_BODIES, integer=True),
        axes=axes,
        size_spread=t.number("size_spread", 0.0, lo=0.0, hi=1.0, hi_open=True),
        speed=t.number("speed", 0.0, lo=0.0, kind="velocity"),
        spacing=t.number("spacing", 1.05, lo=1.0, hi=10.0),
        jitter=t.number("jitter", 0.25, lo=0.0, hi=0.5),
        lo=t.vector("lo", 3, kind="coordinate") if t.has("lo") else None,
        hi=t.vector("hi", 3, kind="coordinate") if t.has("hi") else None,
        orientation=orientation,
        members=members,
        form=shape.form_of(values),
        gradation=_gradation(t.raw("gradation", [])),
        sieving=t.choice("sieving", SIEVING, "linear"),
    )
    t.finish(documented=("ratios", "lo", "hi", "gradation", "sieving", *sorted({k.name for s in SHAPE_TABLE
                                                                          for k in s.keys})))
    if t.has("sieving") and not g.gradation:
        raise SceneError("generate.sieving: only with a generate.gradation (it says how sizes are drawn from it)")
    if g.gradation and g.size_spread:
        raise SceneError("generate.gradation and generate.size_spread: give one of them (both set the sizes)")
    if (g.lo is None or g.hi is None) and box is None:
        raise SceneError("generate: needs a [box] or its own generate.lo and generate.hi to place particles in")
    return g


def _gradation(raw) -> tuple:
    """((size m, fraction passing), ...) from [[size, passing], ...]: sizes and fractions increasing, the
    fractions in (0, 1] and the last 1."""
    if raw == []:
        return ()
    ok = isinstance(raw, list) and all(
        isinstance(r, list) and len(r) == 2 and all(isinstance(c, (int, float)) and not isinstance(c, bool) for c in r)
        for r in raw)
    if not ok:
        raise SceneError(f"generate.gradation = {raw!r}: must be a list of [size (m), fraction passing] pairs")
    try:
        pts = tuple((validate.number("generate.gradation size", a, kind="length"),
                     validate.number("generate.gradation fraction passing", f)) for a, f in raw)
    except InputError as exc:
        raise SceneError(str(exc)) from None
    sizes, passing = [a for a, _ in pts], [f for _, f in pts]
    if any(a <= 0 for a in sizes) or any(b <= a for a, b in zip(sizes, sizes[1:])):
        raise SceneError(f"generate.gradation sizes = {sizes}: must be positive and increasing")
    if any(not 0 < f <= 1 for f in passing) or any(b <= a for a, b in zip(passing, passing[1:])) or passing[-1] != 1:
        raise SceneError(f"generate.gradation fractions passing = {passing}: must increase in (0, 1] to 1")
    return pts


def scene_from_dict(data: dict, name: str = "scene") -> Scene:
    """Validate a scene dict (the TOML's content) and return the frozen Scene."""
    from .search import STRATEGIES   # the registry is the one list of search names
    from .shapes import RESOLVERS

    t = _Table(data, "")
    box = _box(t.raw("box")) if t.has("box") else None
    plist = t.raw("particle", [])
    if not isinstance(plist, list):
        raise SceneError(f"particle = {plist!r}: must be an array of tables ([[particle]])")
    particles = tuple(_particle(p, k) for k, p in enumerate(plist))
    generate = _generate(t.raw("generate"), box) if t.has("generate") else None
    scene = Scene(
        dt=t.number("dt", REQUIRED, kind="dt"),
        steps=t.number("steps", 0, lo=0, hi=validate.MAX_STEPS, integer=True),
        material=_material(t.raw("material", {})),
        gravity=t.vector("gravity", 3, (0.0, 0.0, -9.81), kind="gravity"),
        search=t.choice("search", tuple(STRATEGIES), "cells"),
        skin=t.number("skin", None, kind="length"),
        resolver=t.choice("resolver", tuple(RESOLVERS), None),
        paper_thresholds=t.boolean("paper_thresholds", False),
        seed=t.number("seed", 1, lo=0, integer=True),
        box=box,
        particles=particles,
        generate=generate,
        allow_unstable=t.boolean("allow_unstable", False),
        max_overlap=t.number("max_overlap", 0.05, lo=0.0, hi=1.0, lo_open=True),
        max_travel=t.number("max_travel", 0.1, lo=0.0, hi=1.0, lo_open=True),
        local_damping=t.number("local_damping", 0.0, lo=0.0, hi=1.0, hi_open=True),
        hertz_radius=t.choice("hertz_radius", HERTZ_RADIUS, "tracked"),
        name=str(name),
    )
    t.finish(allowed_tables=("box", "particle", "generate", "material"))   # first: a typo'd [generat] is named
    if not particles and (generate is None or generate.count == 0):
        raise SceneError("scene: no particles (give [[particle]] tables or a [generate] table with count > 0)")
    if box is not None:
        for k, p in enumerate(particles):
            if not all(box.lo[d] <= p.position[d] <= box.hi[d] for d in range(3)):
                raise SceneError(f"particle[{k}].position = {list(p.position)}: outside the box "
                                 f"{list(box.lo)} .. {list(box.hi)}")
        if generate is not None:
            for key, corner in (("lo", generate.lo), ("hi", generate.hi)):
                if corner is not None and not all(box.lo[d] <= corner[d] <= box.hi[d] for d in range(3)):
                    raise SceneError(f"generate.{key} = {list(corner)}: outside the box {list(box.lo)} .. "
                                     f"{list(box.hi)} (the region the lattice fills must lie inside it)")
    _check_memory(scene)
    return scene


# The engine's arrays per body (state, frames, contacts, history, search): the 20,000-body points of
# results/parallel_strong.csv peak at 264-283 MB, of which ~200 MB are the interpreter and the JIT.
BYTES_PER_BODY = 4096


def _check_memory(scene: Scene):
    """Refuse up front a scene whose arrays cannot fit in the memory free here (the estimate in the message)."""
    n = len(scene.particles) + (scene.generate.count if scene.generate is not None else 0)
    need = n * BYTES_PER_BODY * max(scene.generate.members if scene.generate is not None else 1, 1)
    try:
        validate.fits_in_memory("generate.count", n, need, f"{BYTES_PER_BODY} bytes per body")
    except InputError as exc:
        raise SceneError(str(exc)) from None


MAX_TOML_BYTES = 16 * 2 ** 20      # a scene or spec larger than this is not one (and /dev/zero never ends)


def load_toml(path) -> dict:
    """The TOML file's content; SceneError (one line) when it is missing, not a regular file (a FIFO, a
    device, a folder), unreadable, larger than MAX_TOML_BYTES, not UTF-8 or UTF-16 text (a BOM tells UTF-16), or not valid TOML."""
    path = Path(path)
    try:
        validate.regular_file("", path)
    except InputError as exc:
        raise SceneError(str(exc).strip()) from None
    try:
        with open(path, "rb") as fh:
            raw = fh.read(MAX_TOML_BYTES + 1)
    except OSError as exc:
        raise SceneError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    if len(raw) > MAX_TOML_BYTES:
        raise SceneError(f"{path}: larger than {MAX_TOML_BYTES // 2 ** 20} MiB: not a scene or spec file")
    try:
        if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
            text = raw.decode("utf-16")
        else:
            text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise SceneError(f"{path}: not a text file (allowed: TOML in UTF-8 or UTF-16)") from None
    if "\x00" in text:
        raise SceneError(f"{path}: not a text file (it holds NUL bytes; allowed: TOML in UTF-8 or UTF-16)")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{path}: not valid TOML ({exc})") from None


def scene_from_toml(path) -> Scene:
    """The Scene of a TOML file (load_toml, scene_from_dict), named after the file's stem."""
    return scene_from_dict(load_toml(path), name=Path(path).stem)
