"""Kernels take named records (dembench/records.py, issue 34): no call from Python code to a numba kernel passes
more than 8 arguments. The scan reads the source: every function decorated with njit is a kernel, every call
to one by name from a function that is not is checked."""
from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "dembench"
MOST = 8


def _is_kernel(node: ast.FunctionDef) -> bool:
    return any("jit" in ast.unparse(d) for d in node.decorator_list)


def wide_calls(sources: dict[str, str]) -> list[str]:
    """'file:function calls kernel with k arguments' for each call from Python to a kernel of more than MOST
    arguments (a starred argument counts as more) in the modules `sources` (name -> text)."""
    trees = {name: ast.parse(text) for name, text in sources.items()}
    kernels = {f.name for tree in trees.values() for f in ast.walk(tree)
               if isinstance(f, ast.FunctionDef) and _is_kernel(f)}
    out = []
    for name, tree in trees.items():
        for f in ast.walk(tree):
            if not isinstance(f, ast.FunctionDef) or _is_kernel(f):
                continue
            for call in ast.walk(f):
                if not isinstance(call, ast.Call):
                    continue
                callee = (call.func.id if isinstance(call.func, ast.Name) else
                          call.func.attr if isinstance(call.func, ast.Attribute) else None)
                starred = any(isinstance(a, ast.Starred) for a in call.args)
                count = len(call.args) + len(call.keywords)
                if callee in kernels and (count > MOST or (starred and count > 1)):
                    out.append(f"{name}:{f.name} calls {callee} with {count}{'+' if starred else ''} arguments")
    return out


def test_no_python_call_passes_a_kernel_more_than_eight_arguments():
    sources = {str(p.relative_to(PACKAGE)): p.read_text() for p in PACKAGE.rglob("*.py")}
    assert not wide_calls(sources)


def test_the_scan_finds_a_wide_call():
    planted = ("from numba import njit\n@njit(cache=True)\ndef k(a, b, c, d, e, f, g, h, i):\n    return a\n"
               "def driver(x):\n    return k(x, x, x, x, x, x, x, x, x)\n"
               "def splat(xs):\n    return k(xs[0], *xs)\n")
    assert wide_calls({"m.py": planted}) == ["m.py:driver calls k with 9 arguments",
                                             "m.py:splat calls k with 2+ arguments"]
