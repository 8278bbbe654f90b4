"""Issue 34, item 5: every public function, method and class of the package has a docstring. Public: a
FunctionDef, AsyncFunctionDef or ClassDef whose name does not start with `_`, at module level or directly in a
class body (classes recursed into; functions nested in functions are not counted). The files are parsed with
`ast`, never imported, and the collector is shown able to fail on a planted source with one undocumented
public function beside a documented and a private one."""
from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "dembench"


def undocumented(sources: dict[str, str]) -> list[str]:
    """The public definitions without a docstring in `sources` ({name: source text}), as `name:Class.def`."""
    missing = []

    def visit(name: str, body, prefix: str = ""):
        for node in body:
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                if node.name.startswith("_"):
                    continue
                if not ast.get_docstring(node):
                    missing.append(f"{name}:{prefix}{node.name}")
                if isinstance(node, ast.ClassDef):
                    visit(name, node.body, f"{prefix}{node.name}.")

    for name, text in sorted(sources.items()):
        visit(name, ast.parse(text, filename=name).body)
    return missing


def package_sources() -> dict[str, str]:
    """Every dembench/**/*.py by its path relative to the repository root."""
    return {str(p.relative_to(PACKAGE.parent)): p.read_text(encoding="utf-8") for p in sorted(PACKAGE.rglob("*.py"))}


def test_every_public_definition_has_a_docstring():
    sources = package_sources()
    assert len(sources) > 50                    # the package was found
    missing = undocumented(sources)
    assert not missing, f"{len(missing)} public definitions without a docstring:\n  " + "\n  ".join(missing)


def test_the_count_fails_on_a_planted_one():
    planted = '''
def documented():
    """Has one."""


def undocumented_one(x):
    return x


def _private():
    return 1


class Holder:
    """Documented class."""

    def method(self):
        """Has one."""

        def nested():            # nested in a function: not counted
            return 0

        return nested
'''
    assert undocumented({"planted.py": planted}) == ["planted.py:undocumented_one"]
