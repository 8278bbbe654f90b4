"""Hostile inputs and faults, tried as a user would: each case runs `dembench ...` (or `mpiexec -n k
dembench ...`) in a process of its own on files made for it, and its outcome is judged:

    clear     a non-zero exit with one line on stderr that holds the expected words, no traceback, no death
              by a signal, within the time limit, every file the case touched unchanged; for a valid
              input (valid = True): exit 0, no traceback, the files it was given unchanged
    unclear   refused, but not in one clear line (several lines, or without the expected words)
    accepted  exit status 0 on an input that must be refused (a silent wrong answer)
    refused   a valid input refused or mishandled (non-zero exit, or the expected words missing from stdout)
    crash     a traceback or a death by a signal
    hang      still running at the time limit (killed)
    lost      a file the case was given changed (bytes or permissions), or a file appeared beside them (a
              leftover temporary file, a write outside the requested place)
    untestable  not run: its read-only folder (frozen) cannot be made here (root without chattr)

A case is a `dembench` command line, or (python = "...") a snippet of the Python API run by `python -c`,
whose documented errors (ValueError and its kin: InputError, SceneError, ...) it prints as one line and
exits 2 on; any other exception is a traceback. Cases may set environment variables (env), resource limits
(limits: RLIMIT name -> soft value) and a signal sent after a delay (signal = (name, seconds)).

`python experiments/reliability.py` runs them all into results/reliability.csv; tests/test_reliability.py
asserts every case is clear.
"""
from __future__ import annotations

import hashlib
import os
import shutil
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

BOX = """[box]
lo = [0.0, 0.0, 0.0]
hi = [0.01, 0.01, 0.01]
"""
THREE = """dt = 1e-7
steps = 20
gravity = [0.0, 0.0, -9.81]
[box]
lo = [0.0, 0.0, 0.0]
hi = [0.01, 0.01, 0.01]
walls = WALLS
[[particle]]
axes = [1e-3]
position = [0.002, 0.005, 0.0011]
[[particle]]
axes = [1e-3]
position = [0.005, 0.005, 0.0011]
[[particle]]
axes = [1e-3]
position = [0.008, 0.005, 0.0011]
"""


def scene(body: str, box: bool = True) -> str:
    """A small valid scene's header (dt, steps, the box) and `body`."""
    return "dt = 1e-7\nsteps = 10\n" + (BOX if box else "") + body


SPHERE_AT = "[[particle]]\naxes = [1e-3]\nposition = [{}, {}, {}]\n"


@dataclass(frozen=True)
class Case:
    """One hostile input or fault (module docstring): the command line or Python snippet, the words its one
    line must hold, the files made for it, its limits, environment, signals and the outcome a valid one needs."""
    name: str
    args: tuple[str, ...]          # after `dembench`; "{d}" is the case's folder, "{fx}" the shared fixtures'
    expect: str                    # words the one line on stderr must hold (case-insensitive)
    files: dict = field(default_factory=dict)     # name -> str or bytes, written into the case's folder
    ranks: int = 0                 # > 0: under mpiexec -n ranks
    code: int | None = None        # the exit status required (None: any non-zero)
    limit: float = 90.0            # s
    read_only: tuple[str, ...] = ()
    python: str = ""               # a Python snippet instead of a command line ("{d}", "{fx}" substituted)
    env: dict = field(default_factory=dict)       # extra environment ("{d}" and "{fx}" substituted)
    limits: dict = field(default_factory=dict)    # resource name ("RLIMIT_FSIZE") -> soft limit
    signal: tuple = ()             # (signal name, seconds after the start) sent to the case's process group
    valid: bool = False            # a valid input: must succeed (exit 0), `expect` in its stdout
    links: dict = field(default_factory=dict)     # name -> target: symbolic links made in the case's folder
    writes: tuple[str, ...] = ()   # a valid case: given files it is asked to rewrite (its outputs)
    kill_rank: tuple = ()          # (rank, signal name, seconds): that rank's worker process killed then
    frozen: tuple[str, ...] = ()   # folders made read-only for the case, for root too (chattr +i): _freeze


def _cases() -> list[Case]:
    c = []
    add = c.append
    # ---- run: the scene file itself
    add(Case("run: no such file", ("run", "{d}/missing.toml"), "missing.toml"))
    add(Case("run: a directory", ("run", "{d}"), "directory"))
    add(Case("run: a binary file", ("run", "{d}/s.toml"), "not a text file", {"s.toml": bytes(range(256)) * 8}))
    add(Case("run: /dev/zero", ("run", "/dev/zero"), "device"))
    add(Case("run: latin-1 bytes", ("run", "{d}/s.toml"), "utf-8", {"s.toml": "dt = 1e-7 # caf\xe9\n".encode("latin-1")}))
    add(Case("run: UTF-16 with a bad field", ("run", "{d}/s.toml"), "dt = -1",
             {"s.toml": scene(SPHERE_AT.format(0.005, 0.005, 0.005)).replace("dt = 1e-7", "dt = -1").encode("utf-16")}))
    add(Case("run: not TOML", ("run", "{d}/s.toml"), "not valid toml", {"s.toml": "dt = = 1\n[[["}))
    add(Case("run: a typo'd table", ("run", "{d}/s.toml"), "generat: unknown key",
             {"s.toml": scene("[generat]\nshape = \"sphere\"\ncount = 10\naxes = [1e-3]\n")}))
    add(Case("run: dt a string", ("run", "{d}/s.toml"), "dt = 'fast'",
             {"s.toml": scene(SPHERE_AT.format(0.005, 0.005, 0.005)).replace("dt = 1e-7", 'dt = "fast"')}))
    add(Case("run: dt above critical", ("run", "{d}/s.toml"), "critical time step",
             {"s.toml": scene(SPHERE_AT.format(0.005, 0.005, 0.005)).replace("dt = 1e-7", "dt = 1e-3")}))
    add(Case("run: Poisson ratio 0.7", ("run", "{d}/s.toml"), "poisson_ratio",
             {"s.toml": scene(SPHERE_AT.format(0.005, 0.005, 0.005) + "[material]\npoisson_ratio = 0.7\n")}))
    add(Case("run: a particle outside the box", ("run", "{d}/s.toml"), "outside the box",
             {"s.toml": scene(SPHERE_AT.format(0.05, 0.005, 0.005))}))
    add(Case("run: generated region outside the box", ("run", "{d}/s.toml"), "generate.lo",
             {"s.toml": scene('[generate]\nshape = "sphere"\ncount = 5\naxes = [1e-3]\nlo = [-0.01, 0.0, 0.0]\n'
                              'hi = [0.01, 0.01, 0.01]\n')}))
    add(Case("run: a body on a box corner", ("run", "{d}/s.toml"), "placed overlapping",
             {"s.toml": scene(SPHERE_AT.format(0.0, 0.0, 0.0))}, code=3))
    add(Case("run: bodies placed overlapping", ("run", "{d}/s.toml"), "placed overlapping",
             {"s.toml": scene(SPHERE_AT.format(0.005, 0.005, 0.005) + SPHERE_AT.format(0.0055, 0.005, 0.005))}, code=3))
    add(Case("run: more bodies than lattice sites", ("run", "{d}/s.toml"), "lattice sites",
             {"s.toml": scene('[generate]\nshape = "sphere"\ncount = 5000\naxes = [1e-3]\n')}))
    add(Case("run: a count beyond memory", ("run", "{d}/s.toml"), "gib",
             {"s.toml": scene('[generate]\nshape = "sphere"\ncount = 2000000000\naxes = [1e-9]\n')}))
    add(Case("run: bodies that cross in one step", ("run", "{d}/s.toml"), "in one step",
             {"s.toml": "dt = 1e-6\nsteps = 50\ngravity = [0.0, 0.0, 0.0]\nallow_unstable = true\n"
                        + SPHERE_AT.format(0.0, 0.0, 0.0) + "velocity = [3000.0, 0.0, 0.0]\n"
                        + SPHERE_AT.format(0.003, 0.0, 0.0)}, code=3))
    add(Case("run: unknown resolver", ("run", "{d}/s.toml"), "resolver = 'newton'",
             {"s.toml": 'resolver = "newton"\n' + scene(SPHERE_AT.format(0.005, 0.005, 0.005))}))
    add(Case("run: --search unknown", ("run", "{fx}/three.toml", "--search", "quantum"), "--search"))
    add(Case("run: --steps negative", ("run", "{fx}/three.toml", "--steps", "-5"), "--steps"))
    add(Case("run: --output under a file", ("run", "{fx}/three.toml", "--output", "{d}/f.txt/run.h5"),
             "cannot be written", {"f.txt": "a file, not a folder\n"}))
    add(Case("run: --output a read-only file", ("run", "{fx}/three.toml", "--output", "{d}/run.h5"),
             "cannot be written", {"run.h5": b"keep me"}, read_only=("run.h5",)))
    # ---- run --restart
    add(Case("restart: not HDF5", ("run", "{fx}/three.toml", "--restart", "{d}/x.h5"), "not an hdf5 file",
             {"x.h5": b"\x00garbage" * 64}))
    add(Case("restart: a particle file, no state", ("run", "{fx}/three.toml", "--restart", "{fx}/bed.h5"),
             "without a run state"))
    add(Case("restart: a dataset missing", ("run", "{fx}/three.toml", "--restart", "{fx}/missing.h5"),
             "no dataset /particles/x"))
    add(Case("restart: another scene, fewer bodies", ("run", "{fx}/two.toml", "--restart", "{fx}/three.h5"),
             "body count differs"))
    add(Case("restart: another scene, more walls", ("run", "{fx}/three-walls.toml", "--restart", "{fx}/three.h5"),
             "walls differs"))
    add(Case("restart: another material", ("run", "{fx}/three-soft.toml", "--restart", "{fx}/three.h5"),
             "material differs"))
    add(Case("restart: a flipped bit", ("run", "{fx}/three.toml", "--restart", "{fx}/flipped.h5"), "checksum"))
    add(Case("restart: no such file", ("run", "{fx}/three.toml", "--restart", "{d}/none.h5"), "none.h5"))
    # ---- under MPI
    add(Case("mpi 2: dt above critical", ("run", "{d}/s.toml"), "critical time step",
             {"s.toml": scene(SPHERE_AT.format(0.002, 0.005, 0.005) + SPHERE_AT.format(0.008, 0.005, 0.005))
              .replace("dt = 1e-7", "dt = 1e-3")}, ranks=2))
    add(Case("mpi 3: bodies placed overlapping", ("run", "{d}/s.toml"), "placed overlapping",
             {"s.toml": scene(SPHERE_AT.format(0.002, 0.005, 0.005) + SPHERE_AT.format(0.0022, 0.005, 0.005)
                              + SPHERE_AT.format(0.008, 0.005, 0.005))}, ranks=3, code=3))
    add(Case("mpi 2: a resolver that cannot resolve the bodies", ("run", "{d}/s.toml"), "cannot resolve",
             {"s.toml": 'resolver = "analytic"\n' + scene("[[particle]]\naxes = [1e-3, 5e-4, 5e-4]\n"
                                                          "position = [0.002, 0.005, 0.005]\n"
                                                          + SPHERE_AT.format(0.008, 0.005, 0.005))}, ranks=2))
    add(Case("mpi 2: not TOML", ("run", "{d}/s.toml"), "not valid toml", {"s.toml": "[[["}, ranks=2))
    add(Case("mpi 2: bodies that cross in one step", ("run", "{d}/s.toml"), "in one step",
             {"s.toml": "dt = 1e-6\nsteps = 50\ngravity = [0.0, 0.0, 0.0]\nallow_unstable = true\n"
                        + SPHERE_AT.format(0.0, 0.0, 0.0) + "velocity = [3000.0, 0.0, 0.0]\n"
                        + SPHERE_AT.format(0.006, 0.0, 0.0)}, ranks=2, code=3))
    add(Case("mpi 2: restart from another scene", ("run", "{fx}/two.toml", "--restart", "{fx}/three.h5"),
             "body count differs", ranks=2))
    # ---- sweep
    add(Case("sweep: --cg 50,,150", ("sweep", "--cg", "50,,150", "--out", "{d}/x.csv"), "empty item"))
    add(Case("sweep: --cg 1e12", ("sweep", "--cg", "1e12", "--out", "{d}/x.csv"), "integers"))
    add(Case("sweep: --cg beyond memory", ("sweep", "--cg", "2000000000", "--out", "{d}/x.csv"), "gib"))
    add(Case("sweep: --shape cube", ("sweep", "--shape", "cube", "--out", "{d}/x.csv"), "allowed"))
    add(Case("sweep: --search quantum", ("sweep", "--search", "quantum", "--out", "{d}/x.csv"), "allowed"))
    add(Case("sweep: --ranks 0", ("sweep", "--ranks", "0", "--out", "{d}/x.csv"), "ranks"))
    add(Case("sweep: --timeout 0", ("sweep", "--timeout", "0", "--out", "{d}/x.csv"), "--timeout"))
    add(Case("sweep: --out not .csv", ("sweep", "--out", "{d}/x.txt"), ".csv"))
    add(Case("sweep: --out a read-only CSV", ("sweep", "--cg", "50", "--out", "{d}/x.csv"), "cannot be written",
             {"x.csv": "experiment,shape\n"}, read_only=("x.csv",)))
    add(Case("sweep: --out under a file", ("sweep", "--cg", "50", "--out", "{d}/f.txt/x.csv"), "cannot be written",
             {"f.txt": "a file\n"}))
    add(Case("sweep: a binary spec", ("sweep", "--spec", "{d}/s.toml"), "not a text file",
             {"s.toml": bytes(range(256)) * 4}))
    add(Case("sweep: a spec of wrong types", ("sweep", "--spec", "{d}/s.toml"), "cg = 'many'",
             {"s.toml": 'shapes = ["sphere"]\ncg = "many"\nout = "x.csv"\n'}))
    add(Case("sweep: a spec with an unknown key", ("sweep", "--spec", "{d}/s.toml"), "unknown key",
             {"s.toml": 'shapes = ["sphere"]\ncg = [50]\nrepeat = 3\nout = "x.csv"\n'}))
    # ---- table, figures
    add(Case("table: not a CSV", ("table", "1", "--from", "{d}/x.csv", "--out", "{d}/t"), "x.csv",
             {"x.csv": "a,b\n1,2,3,4\n\x00\x01\n"}))
    add(Case("table: a CSV that is not a sweep's", ("table", "1", "--from", "{d}/x.csv", "--out", "{d}/t"),
             "not sweep rows", {"x.csv": "a,b\n1,2\n"}))
    add(Case("table: non-numeric timings", ("table", "1", "--from", "{d}/x.csv", "--out", "{d}/t"), "non-number",
             {"x.csv": "{bad_timings}"}))
    add(Case("table: a binary file", ("table", "1", "--from", "{d}/x.csv", "--out", "{d}/t"), "x.csv",
             {"x.csv": bytes(range(256)) * 4}))
    add(Case("table: number 9", ("table", "9"), "number"))
    add(Case("figures: a garbage paper_serial.csv", ("figures", "--from", "{d}", "--out", "{d}/fig"),
             "paper_serial.csv", {"paper_serial.csv": "a,b\n1,2\n"}))
    add(Case("figures: --from missing", ("figures", "--from", "{d}/none"), "--from"))
    add(Case("figures: --out under a file", ("figures", "--from", "{fx}/results", "--out", "{d}/f.txt/fig"),
             "cannot be written", {"f.txt": "a file\n"}))
    # ---- render, advise, model
    add(Case("render: not HDF5", ("render", "{d}/x.h5", "-o", "{d}/x.png"), "not an hdf5 file",
             {"x.h5": b"\x89PNG not really"}))
    add(Case("render: a dataset missing", ("render", "{fx}/missing.h5", "-o", "{d}/x.png"), "no dataset"))
    add(Case("render: -o under a file", ("render", "{fx}/bed.h5", "-o", "{d}/f.txt/x.png"), "cannot be written",
             {"f.txt": "a file\n"}))
    add(Case("advise: a bad tolerance", ("advise", "{fx}/three.toml", "--tolerance", "force=abc", "--from",
                                         "{fx}/results"), "not a number"))
    add(Case("advise: an unknown tolerance", ("advise", "{fx}/three.toml", "--tolerance", "speed=1", "--from",
                                              "{fx}/results"), "allowed names"))
    add(Case("advise: a binary scene", ("advise", "{d}/s.toml", "--from", "{fx}/results"), "not a text file",
             {"s.toml": bytes(range(256))}))
    add(Case("advise: a table that is not CSV", ("advise", "{fx}/three.toml", "--from", "{d}"), "impact.csv",
             {"impact.csv": bytes(range(256)) * 4}))
    add(Case("model: no measured tables", ("model", "--spec", "{fx}/model.toml", "--from", "{d}", "--out",
                                           "{d}/m.csv", "--validation", "{d}/v.csv"), "paper_serial.csv"))
    add(Case("model: a spec that is not there", ("model", "--spec", "{d}/none.toml", "--from", "{d}"), "none.toml"))
    add(Case("model: a binary spec", ("model", "--spec", "{d}/s.toml", "--from", "{d}"), "not a text file",
             {"s.toml": bytes(range(256))}))
    return c + _round_two()


def _with(field: str, value: str, table: str = "") -> str:
    """The one-sphere scene with `field = value` (in [table] when given)."""
    body = SPHERE_AT.format(0.005, 0.005, 0.005)
    if table == "particle":
        return scene(body + f"{field} = {value}\n")
    if table:
        return scene(body + f"[{table}]\n{field} = {value}\n")
    return f"{field} = {value}\n" + scene(body).replace(f"{field} = ", f"# {field} = ")


GEN = 'dt = 1e-7\nsteps = {steps}\n[box]\nlo = [0.0, 0.0, 0.0]\nhi = [{side}, {side}, {side}]\n[generate]\n' \
      'shape = "sphere"\ncount = {count}\naxes = [{axes}]\n'
HEAD_ON = ("dt = {dt}\nsteps = {steps}\ngravity = [0.0, 0.0, 0.0]\nallow_unstable = {unstable}\n[material]\n"
           "restitution = 1e-6\nfriction = 0.0\n[[particle]]\naxes = [1e-3]\nposition = [0.0, 0.0, 0.0]\n"
           "velocity = [0.5, 0.0, 0.0]\n[[particle]]\naxes = [1e-3]\nposition = [0.0020001, 0.0, 0.0]\n"
           "velocity = [-0.5, 0.0, 0.0]\n")
API = "import numpy as np\nimport dembench\n"


def _round_two() -> list[Case]:
    """The second round (issue 33): outputs that are inputs, names that become paths, numbers that are not
    numbers, sizes, physics, snapshots, faults, tables and the API, valid inputs."""
    c = []
    add = c.append
    one = scene(SPHERE_AT.format(0.005, 0.005, 0.005))
    # ---- 1. an output that is also an input
    add(Case("out=in: run --output the scene", ("run", "{d}/s.toml", "--output", "{d}/s.toml"), "overwrite an input",
             {"s.toml": one}))
    add(Case("out=in: run --output a link to the scene", ("run", "{d}/s.toml", "--output", "{d}/l.h5"),
             "overwrite an input", {"s.toml": one}, links={"l.h5": "{d}/s.toml"}))
    add(Case("out=in: run --output its own XDMF index", ("run", "{fx}/three.toml", "--output", "{d}/run.xmf",
                                                         "--every", "5"), "two outputs"))
    add(Case("out=in: run --output a link to the scene, --every", ("run", "{d}/s.toml", "--output", "{d}/l.h5",
                                                                   "--every", "5"), "overwrite an input",
             {"s.toml": one}, links={"l.h5": "{d}/s.toml"}))
    add(Case("out=in: run series over the --restart", ("run", "{fx}/three.toml", "--restart",
                                                       "{d}/o-000000020.h5", "--output", "{d}/o.h5", "--every",
                                                       "5"), "series", {"o-000000020.h5": b""}))
    add(Case("out=in: render a snapshot named .png", ("render", "{d}/x.png"), "overwrite an input",
             {"x.png": b"{three}"}))
    add(Case("out=in: render -o the snapshot", ("render", "{d}/x.h5", "-o", "{d}/x.h5"), "overwrite an input",
             {"x.h5": b"{three}"}))
    add(Case("out=in: render -o a link to the snapshot", ("render", "{d}/x.h5", "-o", "{d}/l.png"),
             "overwrite an input", {"x.h5": b"{three}"}, links={"l.png": "{d}/x.h5"}))
    add(Case("out=in: model --out a measured study it reads", ("model", "--spec", "{fx}/model.toml", "--from",
                                                               "{fx}/results", "--out",
                                                               "{fx}/results/paper_serial.csv"), "overwrite an input"))
    add(Case("out=in: model --out a measured CSV", ("model", "--spec", "{fx}/model.toml", "--from", "{fx}/results",
                                                    "--out", "{d}/x.csv"), "not model predictions",
             {"x.csv": "{bad_timings}"}))
    add(Case("out=in: model --out = --validation", ("model", "--spec", "{fx}/model.toml", "--from", "{fx}/results",
                                                    "--out", "{d}/m.csv", "--validation", "{d}/m.csv"),
             "two outputs"))
    add(Case("out=in: model --validation = --loo", ("model", "--spec", "{fx}/model.toml", "--from", "{fx}/results",
                                                    "--out", "{d}/m.csv", "--validation", "{d}/v.csv", "--loo",
                                                    "{d}/v.csv"), "two outputs"))
    add(Case("out=in: model --out the spec", ("model", "--spec", "{d}/m.csv", "--from", "{fx}/results", "--out",
                                              "{d}/m.csv"), "overwrite an input",
             {"m.csv": 'ranks_per_node = 16\n'}))
    add(Case("out=in: table --out over its --from", ("table", "1", "--from", "{d}/t/table1.md", "--out", "{d}/t"),
             "overwrite an input", {"t/table1.md": "{bad_timings}"}))
    add(Case("out=in: sweep --out the spec", ("sweep", "--spec", "{d}/s.csv", "--out", "{d}/s.csv"),
             "overwrite an input", {"s.csv": 'shapes = ["sphere"]\ncg = [50]\n'}))
    # ---- 2. names that become paths
    for label, name, words in (("../../escaped", "../../escaped", "not a path"), ("a slash", "a/b", "not a path"),
                               ("a dot file", ".hidden", "not starting"), ("empty", "", "name"),
                               ("300 characters", "x" * 300, "at most 100"), ("a dash", "-rf", "not starting")):
        add(Case(f"name: --experiment {label}", ("sweep", "--experiment", name, "--cg", "50"), words))
    add(Case("name: a spec's name ../x", ("sweep", "--spec", "{d}/s.toml"), "not a path",
             {"s.toml": 'name = "../../escaped"\nshapes = ["sphere"]\ncg = [50]\n'}))
    add(Case("name: a spec's name not a string", ("sweep", "--spec", "{d}/s.toml"), "name",
             {"s.toml": 'name = 7\nshapes = ["sphere"]\ncg = [50]\n'}))
    add(Case("name: a symlink where the lock goes", (), "symbolic link", links={".x.csv.lock": "{d}/victim"},
             python='from dembench.io.store import append_rows\nappend_rows("{d}/x.csv", [{"a": 1}], ["a"])'))
    # ---- 3. numbers that are not numbers, or not physical
    numbers = [("material.density nan", "density", "nan", "material", "finite"),
               ("material.density inf", "density", "inf", "material", "finite"),
               ("material.density 1e308", "density", "1e308", "material", "kg/m^3"),
               ("material.density denormal", "density", "5e-324", "material", "kg/m^3"),
               ("material.youngs_modulus denormal", "youngs_modulus", "5e-324", "material", "Pa"),
               ("material.youngs_modulus 1e308", "youngs_modulus", "1e308", "material", "Pa"),
               ("material.youngs_modulus -inf", "youngs_modulus", "-inf", "material", "finite"),
               ("material.poisson_ratio nan", "poisson_ratio", "nan", "material", "finite"),
               ("material.friction inf", "friction", "inf", "material", "finite"),
               ("material.friction 1e308", "friction", "1e308", "material", "friction"),
               ("material.restitution nan", "restitution", "nan", "material", "finite"),
               ("material.restitution 0", "restitution", "0.0", "material", "restitution"),
               ("particle.axes nan", "axes", "[nan]", "", "finite"),
               ("particle.axes 1e308", "axes", "[1e308]", "", "(m)"),
               ("particle.axes denormal", "axes", "[5e-324]", "", "(m)"),
               ("particle.axes negative", "axes", "[-1e-3]", "", "(m)"),
               ("particle.velocity inf", "velocity", "[inf, 0.0, 0.0]", "particle", "finite"),
               ("particle.velocity 1e308", "velocity", "[1e308, 0.0, 0.0]", "particle", "m/s"),
               ("particle.angular_velocity nan", "angular_velocity", "[nan, 0.0, 0.0]", "particle", "finite"),
               ("particle.orientation nan", "orientation", "[nan, 0.0, 0.0, 0.0]", "particle", "finite"),
               ("particle.orientation zero", "orientation", "[0.0, 0.0, 0.0, 0.0]", "particle", "non-zero"),
               ("particle.orientation inf", "orientation", "[inf, 0.0, 0.0, 0.0]", "particle", "finite"),
               ("gravity 1e308", "gravity", "[0.0, 0.0, 1e308]", None, "m/s^2"),
               ("gravity nan", "gravity", "[nan, 0.0, 0.0]", None, "finite"),
               ("dt nan", "dt", "nan", None, "finite"), ("dt denormal", "dt", "5e-324", None, "(s)"),
               ("dt 1e308", "dt", "1e308", None, "(s)"), ("steps 2.5", "steps", "2.5", None, "integer"),
               ("steps -1", "steps", "-1", None, "steps"), ("skin nan", "skin", "nan", None, "finite"),
               ("seed -1", "seed", "-1", None, "seed"), ("max_overlap nan", "max_overlap", "nan", None, "finite"),
               ("local_damping inf", "local_damping", "inf", None, "finite")]
    for label, key, value, table, words in numbers:
        if table == "":          # the particle's own axes
            text = scene(SPHERE_AT.format(0.005, 0.005, 0.005).replace("axes = [1e-3]", f"axes = {value}"))
        elif table is None:
            text = _with(key, value)
        else:
            text = _with(key, value, table)
        add(Case(f"number: {label}", ("run", "{d}/s.toml"), words, {"s.toml": text}))
    add(Case("number: particle.position nan", ("run", "{d}/s.toml"), "finite",
             {"s.toml": scene(SPHERE_AT.format(0.005, 0.005, "nan"))}))
    add(Case("number: particle.position 1e308 (no box)", ("run", "{d}/s.toml"), "(m)",
             {"s.toml": "dt = 1e-7\nsteps = 10\n" + SPHERE_AT.format("1e308", 0.0, 0.0)}))
    add(Case("number: box.hi inf", ("run", "{d}/s.toml"), "finite",
             {"s.toml": scene(SPHERE_AT.format(0.005, 0.005, 0.005)).replace("hi = [0.01, 0.01, 0.01]",
                                                                             "hi = [0.01, 0.01, inf]")}))
    add(Case("number: generate.orientation nan, steps 0", ("run", "{d}/s.toml", "--output", "{d}/o.h5"), "finite",
             {"s.toml": GEN.format(steps=0, side=0.01, count=3, axes="1e-3") + "orientation = [nan, 0, 0, 0]\n"}))
    add(Case("number: generate.count 2.5", ("run", "{d}/s.toml"), "integer",
             {"s.toml": GEN.format(steps=1, side=0.01, count=2.5, axes="1e-3")}))
    add(Case("number: generate.speed 1e308", ("run", "{d}/s.toml"), "m/s",
             {"s.toml": GEN.format(steps=1, side=0.01, count=2, axes="1e-3") + "speed = 1e308\n"}))
    add(Case("number: generate.spacing nan", ("run", "{d}/s.toml"), "finite",
             {"s.toml": GEN.format(steps=1, side=0.01, count=2, axes="1e-3") + "spacing = nan\n"}))
    add(Case("number: generate.gradation nan size", ("run", "{d}/s.toml"), "finite",
             {"s.toml": GEN.format(steps=1, side=0.01, count=2, axes="1e-3") + "gradation = [[nan, 1.0]]\n"}))
    add(Case("number: sweep --timeout inf", ("sweep", "--timeout", "inf", "--cg", "50"), "timeout"))
    add(Case("number: sweep --steps 10^13", ("sweep", "--steps", "10000000000000", "--cg", "50"), "steps"))
    # ---- 4. sizes checked before allocating
    add(Case("size: a region 0.2 m of 10^12 lattice sites, 8 bodies", ("run", "{d}/s.toml"), "critical time step",
             {"s.toml": GEN.format(steps=1, side=0.2, count=8, axes="1e-5")}))
    add(Case("size: a lattice site larger than the region", ("run", "{d}/s.toml"), "does not fit",
             {"s.toml": GEN.format(steps=1, side=0.001, count=8, axes="1e-3")}))
    add(Case("size: generate.count 10^12", ("run", "{d}/s.toml"), "count",
             {"s.toml": GEN.format(steps=1, side=0.01, count=10 ** 12, axes="1e-9")}))
    add(Case("size: steps 2^63", ("run", "{d}/s.toml"), "steps",
             {"s.toml": _with("steps", str(2 ** 63 - 1))}))
    add(Case("size: --steps 2^63", ("run", "{fx}/three.toml", "--steps", str(2 ** 63 - 1)), "steps"))
    add(Case("size: beds deposit --n 10^12", ("beds", "deposit", "--shape", "sphere", "--n", str(10 ** 12)), "n = "))
    add(Case("size: sweep --ranks 100000", ("sweep", "--ranks", "100000", "--cg", "50"), "ranks"))
    add(Case("size: sweep --cg 2^40", ("sweep", "--cg", str(2 ** 40)), "cg"))
    add(Case("size: sweep --repeats 10^9", ("sweep", "--repeats", str(10 ** 9), "--cg", "50"), "repeats"))
    add(Case("size: a FIFO as the scene", ("run", "{d}/f.toml"), "fifo", {"f.toml": "{fifo}"}, limit=30))
    add(Case("size: /dev/null as the scene", ("run", "/dev/null"), "device"))
    add(Case("size: a FIFO as the spec", ("sweep", "--spec", "{d}/f.toml"), "fifo", {"f.toml": "{fifo}"}, limit=30))
    add(Case("size: a FIFO as the model spec", ("model", "--spec", "{d}/f.toml", "--from", "{fx}/results"), "fifo",
             {"f.toml": "{fifo}"}, limit=30))
    # ---- 5. physics that gains energy
    add(Case("physics: e = 1e-6 at 1/26 of the undamped limit", ("run", "{d}/s.toml"), "critical time step",
             {"s.toml": HEAD_ON.format(dt="1.6e-7", steps=99, unstable="false")}))
    add(Case("physics: e = 1e-6 past the limit, 99 steps, allow_unstable", ("run", "{d}/s.toml"), "unstable at step",
             {"s.toml": HEAD_ON.format(dt="1.6e-7", steps=99, unstable="true")}, code=3))
    # ---- 6. snapshots and beds trusted too far
    add(Case("snapshot: no physics attribute", ("run", "{fx}/three.toml", "--restart", "{fx}/nophysics.h5"),
             "no physics attribute"))
    add(Case("snapshot: a dataset's sha256 deleted", ("run", "{fx}/three.toml", "--restart", "{fx}/nosha.h5"),
             "no checksum"))
    add(Case("snapshot: float32 positions", ("run", "{fx}/three.toml", "--restart", "{fx}/f32.h5"), "float64"))
    add(Case("snapshot: duplicated ids", ("run", "{fx}/three.toml", "--restart", "{fx}/dupids.h5"), "duplicated"))
    add(Case("snapshot: time = inf", ("run", "{fx}/three.toml", "--restart", "{fx}/tinf.h5"), "time"))
    add(Case("snapshot: a history count of 10^6", ("run", "{fx}/three.toml", "--restart", "{fx}/count.h5"),
             "history/count"))
    add(Case("snapshot: a body of kind 9", ("run", "{fx}/three.toml", "--restart", "{fx}/kind9.h5"), "kind"))
    add(Case("snapshot: render NaN positions", ("render", "{fx}/nan.h5", "-o", "{d}/x.png"), "not finite"))
    add(Case("snapshot: render without checksum", ("render", "{fx}/nosha.h5", "-o", "{d}/x.png"), "no checksum"))
    add(Case("snapshot: mpi 2, no physics attribute", ("run", "{fx}/three.toml", "--restart", "{fx}/nophysics.h5"),
             "no physics attribute", ranks=2))
    # ---- 7. faults
    add(Case("fault: SIGTERM during a snapshot write", ("run", "{fx}/three.toml", "--output", "{d}/o.h5"),
             "terminated", env={"DEMBENCH_SNAPSHOT_PAUSE": "60"}, signal=("SIGTERM", 12.0)))
    add(Case("fault: NUMBA_NUM_THREADS=0", ("run", "{fx}/three.toml"), "NUMBA_NUM_THREADS",
             env={"NUMBA_NUM_THREADS": "0"}))
    add(Case("fault: NUMBA_NUM_THREADS=many", ("run", "{fx}/three.toml"), "NUMBA_NUM_THREADS",
             env={"NUMBA_NUM_THREADS": "many"}))
    add(Case("fault: DEMBENCH_CACHE a file", ("beds", "list"), "DEMBENCH_CACHE", {"c": "a file"},
             env={"DEMBENCH_CACHE": "{d}/c"}))
    add(Case("fault: a file-size limit, run --output", ("run", "{fx}/three.toml", "--output", "{d}/o.h5"),
             "file-size limit", limits={"RLIMIT_FSIZE": 4096}))
    add(Case("fault: a file-size limit, table", ("table", "1", "--from", "{d}/x.csv", "--out", "{d}/t"),
             "file-size limit", {"x.csv": "{valid_row}"}, limits={"RLIMIT_FSIZE": 0}))
    add(Case("fault: an address-space limit", ("run", "{fx}/three.toml"), "memory",
             limits={"RLIMIT_AS": 150 * 2 ** 20}))
    add(Case("fault: mpi 2, one rank killed by SIGKILL", ("run", "{d}/s.toml"), "rank 1", ranks=2,
             files={"s.toml": GEN.format(steps=2000000, side=0.02, count=200, axes="1e-3")},
             kill_rank=(1, "SIGKILL", 15.0)))
    add(Case("fault: a truncated shipped manifest.json, beds list", ("beds", "list"), "not a bed manifest",
             env={"PYTHONPATH": "{fx}/pkg", "PYTHONDONTWRITEBYTECODE": "1"}))
    add(Case("fault: a truncated shipped manifest.json, sweep", ("sweep", "--shape", "sphere", "--cg", "150",
             "--repeats", "1", "--out", "{d}/s.csv"), "not a bed manifest",
             env={"PYTHONPATH": "{fx}/pkg", "PYTHONDONTWRITEBYTECODE": "1"}))
    add(Case("fault: a read-only bed cache, beds deposit", ("beds", "deposit", "--shape", "sphere", "--n", "40",
             "--seed", "9"), "cannot be written", {"c/keep": ""}, env={"DEMBENCH_CACHE": "{d}/c"}, frozen=("c",)))
    add(Case("fault: NaN in a cached bed, sweep", ("sweep", "--shape", "sphere", "--cg", "150", "--seed", "9",
             "--repeats", "1", "--out", "{d}/s.csv"), "not finite",
             {"cache/beds/sphere-n150-seed9-p1.h5": b"{nanbed}"}, env={"DEMBENCH_CACHE": "{d}/cache"}))
    # ---- 8. tables, figures, the model and the Python API
    add(Case("table: an empty CSV", ("table", "1", "--from", "{d}/x.csv", "--out", "{d}/t"), "empty", {"x.csv": ""}))
    add(Case("table: a header only", ("table", "1", "--from", "{d}/x.csv", "--out", "{d}/t"), "empty",
             {"x.csv": "experiment,shape,search,resolver,cg,repeat,t_step\n"}))
    add(Case("table: negative times", ("table", "1", "--from", "{d}/x.csv", "--out", "{d}/t"), "finite time",
             {"x.csv": "{negative_time}"}))
    add(Case("table: infinite NSF", ("table", "1", "--from", "{d}/x.csv", "--out", "{d}/t"), "nsf",
             {"x.csv": "{inf_nsf}"}))
    add(Case("model: series = []", ("model", "--spec", "{d}/m.toml", "--from", "{fx}/results", "--out", "{d}/m.csv"),
             "series", {"m.toml": 'ranks_per_node = 16\nnodes = [1]\n'
                        'series = []\nsearches = ["cells"]\nn = [2500]\nmeasured_n = 20000\nmeasured_ranks = [1]\n'}))
    add(Case("model: ranks_per_node = 0", ("model", "--spec", "{d}/m.toml", "--from", "{fx}/results", "--out",
                                           "{d}/m.csv"), "ranks_per_node",
             {"m.toml": 'ranks_per_node = 0\nnodes = [1]\nseries = [["sphere", "analytic"]]\nsearches = '
                        '["cells"]\nn = [2500]\nmeasured_n = 20000\nmeasured_ranks = [1]\n'}))
    add(Case("model: nodes = [0]", ("model", "--spec", "{d}/m.toml", "--from", "{fx}/results", "--out",
                                    "{d}/m.csv"), "nodes",
             {"m.toml": 'ranks_per_node = 16\nnodes = [0]\nseries = [["sphere", "analytic"]]\nsearches = '
                        '["cells"]\nn = [2500]\nmeasured_n = 20000\nmeasured_ranks = [1]\n'}))
    add(Case("model: searches = [tree]", ("model", "--spec", "{d}/m.toml", "--from", "{fx}/results", "--out",
                                          "{d}/m.csv"), "searches",
             {"m.toml": 'ranks_per_node = 16\nnodes = [1]\nseries = [["sphere", "analytic"]]\nsearches = '
                        '["tree"]\nn = [2500]\nmeasured_n = 20000\nmeasured_ranks = [1]\n'}))
    two = "[1e-3], [1, 0, 0, 0], [0, 0, 0], 0, [1e-3], [1, 0, 0, 0], [0.0015, 0, 0]"
    for label, code, words in (
            ("contact() zero axes", "dembench.contact(0, [0.0], [1, 0, 0, 0], [0, 0, 0], 0, [1e-3], [1, 0, 0, 0], "
                                    "[1e-3, 0, 0])", "axes_a"),
            ("contact() a negative axis", "dembench.contact(1, [1e-3, -1e-3, 1e-3], [1, 0, 0, 0], [0, 0, 0], 1, "
                                          "[1e-3, 1e-3, 1e-3], [1, 0, 0, 0], [1.5e-3, 0, 0])", "axes_a"),
            ("contact() NaN position", "dembench.contact(0, [1e-3], [1, 0, 0, 0], [np.nan, 0, 0], 0, [1e-3], "
                                       "[1, 0, 0, 0], [1e-3, 0, 0])", "x_a"),
            ("contact() a zero quaternion", "dembench.contact(0, [1e-3], [0, 0, 0, 0], [0, 0, 0], 0, [1e-3], "
                                            "[1, 0, 0, 0], [1e-3, 0, 0])", "q_a"),
            ("table(1, df) missing columns", "import pandas as pd\ndembench.table(1, pd.DataFrame({'x': [1]}))",
             "no column"),
            ("table(1, a list)", "dembench.table(1, [1, 2])", "DataFrame"),
            ("sweep(a bad dict)", "dembench.sweep({'shapes': ['cube'], 'cg': [50]})", "shapes"),
            ("sweep(42)", "dembench.sweep(42)", "spec"),
            ("Simulation.run(-5)", "s = dembench.Simulation.from_toml('{fx}/three.toml')\ns.run(-5)", "steps"),
            ("Simulation.run(2.5)", "s = dembench.Simulation.from_toml('{fx}/three.toml')\ns.run(2.5)", "integer"),
            ("Simulation.run('10')", "s = dembench.Simulation.from_toml('{fx}/three.toml')\ns.run('10')", "integer"),
            ("scene_from_dict(not a dict)", "dembench.scene_from_dict([1, 2])", "table"),
            ("Simulation.from_dict NaN density", "dembench.Simulation.from_dict({'dt': 1e-7, 'material': {'density': "
                                                 "float('nan')}, 'particle': [{'axes': [1e-3], 'position': [0, 0, "
                                                 "0]}]})", "finite")):
        add(Case(f"api: {label}", (), words, python=API + code))
    # ---- 9. valid inputs, which must run
    add(Case("valid: a 251-character --output name", ("run", "{fx}/three.toml", "--output",
                                                      "{d}/" + "a" * 248 + ".h5"), "output", valid=True))
    add(Case("valid: orientation [1e200, 1e200, 0, 0]", ("run", "{d}/s.toml"), "scene", valid=True,
             files={"s.toml": _with("orientation", "[1e200, 1e200, 0.0, 0.0]", "particle")}))
    add(Case("valid: orientation [1e-200, 1e-200, 0, 0]", ("run", "{d}/s.toml"), "scene", valid=True,
             files={"s.toml": _with("orientation", "[1e-200, 1e-200, 0.0, 0.0]", "particle")}))
    add(Case("valid: 8 spheres in a 0.2 m box", ("run", "{d}/s.toml"), "8 particles", valid=True,
             files={"s.toml": GEN.format(steps=1, side=0.2, count=8, axes="1e-5").replace("dt = 1e-7", "dt = 1e-9")}))
    add(Case("valid: e = 1e-6 at its damped step", ("run", "{d}/s.toml"), "scene", valid=True,
             files={"s.toml": HEAD_ON.format(dt="5e-9", steps=200, unstable="false")}))
    add(Case("valid: a legacy snapshot with --legacy", ("run", "{fx}/three.toml", "--restart", "{fx}/nophysics.h5",
                                                        "--steps", "5", "--legacy"), "scene", valid=True))
    add(Case("valid: render a legacy file with --legacy", ("render", "{fx}/nosha.h5", "-o", "{d}/x.png",
                                                           "--legacy"), "x.png", valid=True))
    add(Case("valid: run --restart X --output X (a run continues its own snapshot)",
             ("run", "{fx}/three.toml", "--restart", "{d}/x.h5", "--output", "{d}/x.h5", "--steps", "5"), "output",
             {"x.h5": b"{three}"}, valid=True, writes=("x.h5",)))
    add(Case("valid: run --restart X --output Y", ("run", "{fx}/three.toml", "--restart", "{fx}/three.h5",
                                                   "--output", "{d}/next.h5", "--steps", "5"), "output", valid=True))
    add(Case("valid: api contact() axes as tuples", (), "ok", valid=True,
             python=API + "c = dembench.contact(0, (1e-3,), (1, 0, 0, 0), (0, 0, 0), 0, (1e-3,), (1, 0, 0, 0), "
                          "(1.9e-3, 0, 0))\nassert c is not None and c.depth > 0\nprint('ok')"))
    add(Case("valid: api contact() numpy scalars", (), "ok", valid=True,
             python=API + "f, i = np.float32, np.int64\nc = dembench.contact(i(1), [f(1e-3), f(5e-4), f(5e-4)], "
                          "[i(1), i(0), i(0), i(0)], [f(0), f(0), f(0)], i(1), [f(1e-3), f(5e-4), f(5e-4)], "
                          "[i(1), i(0), i(0), i(0)], [f(1.9e-3), f(0), f(0)])\nassert c is not None\nprint('ok')"))
    add(Case("valid: api Simulation.run(np.int64(3))", (), "ok", valid=True,
             python=API + "s = dembench.Simulation.from_toml('{fx}/three.toml')\ns.run(np.int64(3))\n"
                          "assert s.step_count == 3\nprint('ok')"))
    add(Case("valid: api scene axes as a tuple", (), "ok", valid=True,
             python=API + "s = dembench.Simulation.from_dict({'dt': 1e-7, 'gravity': (0.0, 0.0, -9.81), 'particle': "
                          "[{'axes': (1e-3,), 'position': (0.0, 0.0, np.float32(0.0))}]})\ns.run(2)\nprint('ok')"))
    return c


CASES = _cases()


SWEEP_HEADER = ["experiment", "shape", "search", "resolver", "n", "ranks", "cg", "repeat", "steps", "t_neighbor",
                "t_resolution", "t_force", "t_integrate", "t_comm", "t_step", "nsf", "pairs", "contacts", "status"]


def _sweep_csv(**change) -> str:
    """A one-row sweep CSV, its fields as given in `change` (the others plausible)."""
    row = dict(zip(SWEEP_HEADER, ["x", "sphere", "cells", "analytic", "50", "1", "50", "0", "20", "1e-5", "1e-5",
                                  "1e-5", "1e-5", "0", "4e-5", "0.5", "10", "10", "ok"]), **change)
    return ",".join(SWEEP_HEADER) + "\n" + ",".join(row[c] for c in SWEEP_HEADER) + "\n"


def _bad_timings() -> str:
    return _sweep_csv(t_neighbor="fast", t_step="slow")


SPECIAL_CSV = {"{bad_timings}": _bad_timings, "{negative_time}": lambda: _sweep_csv(t_force="-1e-5"),
               "{inf_nsf}": lambda: _sweep_csv(nsf="inf"), "{valid_row}": _sweep_csv}


def prepare_fixtures(root: Path):
    """The files several cases share, in `root`: scenes of three spheres (and variants), a snapshot of a
    run of it, a particle file without state, one missing a dataset, one with a flipped bit."""
    import h5py
    import numpy as np

    from ..config import scene_from_toml
    from ..io.hdf5 import write_particles
    from ..io.snapshot import write_snapshot
    from ..scene import build_particles
    from ..simulation import Simulation

    root.mkdir(parents=True, exist_ok=True)
    (root / "three.toml").write_text(THREE.replace("WALLS", '["z-"]'))
    (root / "three-walls.toml").write_text(THREE.replace("WALLS", "true"))
    (root / "three-soft.toml").write_text(THREE.replace("WALLS", '["z-"]') + "[material]\nyoungs_modulus = 1e7\n")
    (root / "two.toml").write_text(THREE.replace("WALLS", '["z-"]').rsplit("[[particle]]", 1)[0])
    sc = scene_from_toml(root / "three.toml")
    sim = Simulation(sc, build_particles(sc)).run(20)
    write_snapshot(root / "three.h5", sim, {"scene": sc.name})
    write_particles(root / "bed.h5", sim.gather(), {"scene": sc.name})
    shutil.copy(root / "three.h5", root / "missing.h5")
    with h5py.File(root / "missing.h5", "a") as h:
        del h["particles/x"]
    shutil.copy(root / "three.h5", root / "flipped.h5")
    with h5py.File(root / "three.h5", "r") as h:
        d = h["state/f"]
        offset, size = d.id.get_offset(), d.id.get_storage_size()
    data = bytearray((root / "flipped.h5").read_bytes())
    data[offset + size // 2] ^= 0x10                    # one bit in the middle of the forces
    (root / "flipped.h5").write_bytes(bytes(data))
    from ..io.hdf5 import checksum

    def edited(name: str, dataset: str | None, change, attr: str | None = None):
        """A copy of three.h5 with one dataset changed (its checksum made to match) or one attribute removed."""
        shutil.copy(root / "three.h5", root / name)
        with h5py.File(root / name, "a") as h:
            if attr is not None:
                target = h if dataset is None else h[dataset]
                del target.attrs[attr]
                return
            data = change(np.array(h[dataset][()]))
            del h[dataset]
            h.create_dataset(dataset, data=data).attrs["sha256"] = checksum(data)

    edited("nophysics.h5", None, None, attr="physics")
    edited("nosha.h5", "particles/x", None, attr="sha256")
    edited("f32.h5", "particles/x", lambda a: a.astype(np.float32))
    edited("dupids.h5", "particles/id", lambda a: np.where(np.arange(len(a)) == 1, a[0], a))
    edited("tinf.h5", "state/time", lambda a: np.float64(np.inf))
    edited("count.h5", "state/history/count", lambda a: np.where(np.arange(len(a)) == 0, 10 ** 6, a))
    edited("nan.h5", "particles/x", lambda a: np.where(np.arange(a.size).reshape(a.shape) == 0, np.nan, a))
    edited("kind9.h5", "particles/kind", lambda a: np.full_like(a, 9))
    _nan_bed(root / "nanbed.h5")
    _package_with_truncated_manifest(root / "pkg")
    (root / "results").mkdir(exist_ok=True)
    (root / "model.toml").write_text('ranks_per_node = 16\nnodes = [1]\nseries = [["sphere", "analytic"]]\n'
                                     'searches = ["cells"]\nn = [2500]\nmeasured_n = 20000\nmeasured_ranks = [1]\n')


def _nan_bed(path: Path):
    """The shipped 150-sphere bed (seed 1) with one NaN coordinate, its checksum made to match, as a cached
    bed file: only the finiteness check can refuse it."""
    import numpy as np

    from . import shipped_beds
    from ..io.hdf5 import write_particles

    scene, particles, info = shipped_beds.read(shipped_beds.SHIPPED_DIR / shipped_beds.bed_file("sphere", 150, 1, 1))
    particles.x[3, 2] = np.nan
    write_particles(path, particles, {"scene": scene, "info": info})       # as beds.py caches a bed


def _package_with_truncated_manifest(root: Path):
    """A copy of the dembench package under root (beds' data files left out) whose shipped manifest.json is
    cut in half: a damaged installation, run with PYTHONPATH=root."""
    from . import shipped_beds

    package = Path(__file__).resolve().parents[1]
    if root.exists():
        shutil.rmtree(root)
    shutil.copytree(package, root / package.name, ignore=shutil.ignore_patterns("*.h5", "__pycache__"))
    manifest = root / package.name / shipped_beds.SHIPPED_DIR.relative_to(package) / shipped_beds.MANIFEST
    text = manifest.read_bytes()
    manifest.write_bytes(text[:len(text) // 2])


def _freeze(path: Path, frozen: bool) -> bool:
    """Make a folder read-only (mode 0o555 and, as root, whom mode bits do not stop, the immutable attribute)
    or writable again; False when it cannot be made read-only here."""
    if not frozen:
        if os.geteuid() == 0 and shutil.which("chattr"):
            subprocess.run(["chattr", "-i", str(path)], capture_output=True)
        os.chmod(path, 0o755)
        return True
    os.chmod(path, 0o555)
    if os.geteuid() != 0:
        return True
    return bool(shutil.which("chattr")) and subprocess.run(["chattr", "+i", str(path)], capture_output=True).returncode == 0


def _fingerprint(folder: Path) -> dict:
    out = {}
    for p in sorted(folder.rglob("*")):
        if p.is_file():
            out[str(p.relative_to(folder))] = (hashlib.sha256(p.read_bytes()).hexdigest(), p.stat().st_mode)
    return out


PYTHON_CASE = """import sys
try:
{body}
except ValueError as exc:            # the API's documented errors: InputError, SceneError, ... (one line)
    print(f"{{type(exc).__name__}}: {{exc}}", file=sys.stderr)
    sys.exit(2)
"""


def _fill(text: str, folder: Path, fixtures: Path) -> str:
    return text.replace("{d}", str(folder)).replace("{fx}", str(fixtures))


def command(case: Case, folder: Path, fixtures: Path) -> list[str]:
    """The case's command line in `folder`: `python -c` of its snippet, or the `dembench` beside this Python
    with its args ({d}, {fx} filled in), under the MPI launcher when `ranks` is set."""
    bindir = Path(sys.executable).parent
    if case.python:
        body = "\n".join("    " + line for line in _fill(case.python, folder, fixtures).splitlines())
        return [sys.executable, "-c", PYTHON_CASE.format(body=body)]
    args = [_fill(a, folder, fixtures) for a in case.args]
    cmd = [str(bindir / "dembench"), *args]
    if case.ranks:
        from ..parallel import launcher

        cmd = launcher(case.ranks, bind=False) + cmd
    return cmd


def _rank_workers(root: int, rank: int) -> list[int]:
    """The pids of the descendants of process `root` doing rank `rank`'s work: under dembench's supervisor
    (entry.supervise), the child of the process mpiexec started for that rank."""
    parent = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                parent[int(entry.name)] = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, ValueError, IndexError):
                pass
    below, frontier = set(), {root}
    while frontier:
        frontier = {pid for pid, pp in parent.items() if pp in frontier} - below
        below |= frontier
    def rank_of(pid):
        try:
            env = Path(f"/proc/{pid}/environ").read_bytes().decode(errors="replace").split("\0")
        except OSError:
            return None
        return next((v.split("=", 1)[1] for v in env if v.startswith("PMI_RANK=")), None)

    # the worker is the supervisor's child: it inherited PMI_RANK, and so had its parent (/proc's environ is
    # the one a process was started with, so DEMBENCH_SUPERVISED, set after the fork, is not seen there)
    return [pid for pid in below if rank_of(pid) == str(rank) and rank_of(parent.get(pid)) == str(rank)]


def try_case(case: Case, folder: Path, fixtures: Path) -> dict:
    """Run one case in `folder` (made afresh); returns its row: outcome, exit status, seconds, stderr."""
    if folder.exists():
        for name in case.frozen:                       # a run killed before it could thaw them
            if (folder / name).is_dir():
                _freeze(folder / name, False)
        shutil.rmtree(folder)
    folder.mkdir(parents=True)
    for name, content in case.files.items():
        target = folder / name
        target.parent.mkdir(parents=True, exist_ok=True)
        if content == "{fifo}":
            os.mkfifo(target)
            continue
        if content in (b"{three}", b"{nanbed}"):
            content = (fixtures / content.decode().strip("{}")).with_suffix(".h5").read_bytes()
        content = SPECIAL_CSV[content]() if isinstance(content, str) and content in SPECIAL_CSV else content
        target.write_bytes(content if isinstance(content, bytes) else content.encode())
    for name in case.read_only:
        os.chmod(folder / name, 0o444)
    for name, target in case.links.items():
        os.symlink(_fill(target, folder, fixtures), folder / name)
    if not all(_freeze(folder / name, True) for name in case.frozen):
        for name in case.frozen:
            _freeze(folder / name, False)
        return {"case": case.name, "command": " ".join(["dembench", *case.args]), "outcome": "untestable",
                "exit": None, "seconds": 0.0, "stderr": "a folder cannot be made read-only here (root without "
                "chattr or CAP_LINUX_IMMUTABLE)", "changed": ""}
    before = _fingerprint(folder)
    env = dict(os.environ, CI="true", DEMBENCH_RESULTS=str(folder / "runs"),
               **{k: _fill(v, folder, fixtures) for k, v in case.env.items()})

    def limits():
        import resource

        for name, soft in case.limits.items():
            kind = getattr(resource, name)
            resource.setrlimit(kind, (soft, resource.getrlimit(kind)[1]))

    t0 = time.perf_counter()
    proc = subprocess.Popen(command(case, folder, fixtures), cwd=folder, stdin=subprocess.DEVNULL,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, errors="replace",
                            start_new_session=True, env=env, preexec_fn=limits if case.limits else None)
    try:
        if case.kill_rank:
            rank, name, delay = case.kill_rank
            try:
                out, err = proc.communicate(timeout=delay)
            except subprocess.TimeoutExpired:
                for pid in _rank_workers(proc.pid, rank):
                    os.kill(pid, getattr(signal, name))
        if case.signal:
            try:
                out, err = proc.communicate(timeout=case.signal[1])
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, getattr(signal, case.signal[0]))
        out, err = proc.communicate(timeout=case.limit)
        hung = False
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, err = proc.communicate()
        hung = True
    seconds = time.perf_counter() - t0
    lines = [ln for ln in err.splitlines() if ln.strip()]
    after = _fingerprint(folder)
    for name in case.frozen:
        _freeze(folder / name, False)
    rc = proc.returncode
    if case.valid:          # given files unchanged; the outputs it was asked for may appear
        given_changed = any(after.get(k) != v for k, v in before.items() if k not in case.writes)
        stray = [k for k in set(after) - set(before) if Path(k).name.startswith(".") and ".tmp" in k]
    if hung:
        outcome = "hang"
    elif "Traceback" in err or rc < 0 or rc >= 128:
        outcome = "crash"
    elif case.valid:
        outcome = ("lost" if given_changed or stray else
                   "clear" if rc == 0 and case.expect.lower() in out.lower() else "refused")
    elif before != after:
        outcome = "lost"
    elif rc == 0:
        outcome = "accepted"
    elif (len(lines) != 1 or case.expect.lower() not in lines[0].lower()
          or (case.code is not None and rc != case.code)):
        outcome = "unclear"
    else:
        outcome = "clear"
    shown = (f"python: {case.python}" if case.python else " ".join(["dembench", *case.args]) if not case.ranks
             else " ".join(["mpiexec", "-n", str(case.ranks), "dembench", *case.args]))
    return {"case": case.name, "command": shown, "outcome": outcome,
            "exit": rc, "seconds": round(seconds, 2), "stderr": " | ".join(lines)[-600:],
            "changed": sorted(set(before.items()) ^ set(after.items()))[:3] if before != after else ""}


def try_all(work: Path, cases=None, workers: int = 2, log=None) -> list[dict]:
    """Every case (default CASES), `workers` at a time, in folders under `work`; rows in the cases' order."""
    fixtures = work / "fixtures"
    prepare_fixtures(fixtures)
    cases = list(CASES if cases is None else cases)

    def one(k):
        row = try_case(cases[k], work / f"case{k:03d}", fixtures)
        if log:
            log(f"{row['outcome']:8s} {row['seconds']:6.1f} s  {row['case']}")
        return row

    with ThreadPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(one, range(len(cases))))


def counts(rows: list[dict]) -> dict:
    """How many rows were tried and how many had each outcome (clear ... untestable)."""
    outcomes = ("clear", "unclear", "accepted", "refused", "crash", "hang", "lost", "untestable")
    got = [r["outcome"] for r in rows]
    return {"tried": len(rows), **{o: got.count(o) for o in outcomes}}


__all__ = ["CASES", "Case", "counts", "prepare_fixtures", "try_all", "try_case"]
