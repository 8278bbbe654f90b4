"""The command line stays thin (issue 34): cli.py under MAX_LINES, each of its functions at most
MAX_COMMAND_LINES from its `def` to its end, and no loop in any of them (the work, its loops over points,
steps or beds, lives in the modules the commands call)."""
import ast
from pathlib import Path

import dembench

CLI = Path(dembench.__file__).with_name("cli.py")
MAX_LINES = 400
MAX_COMMAND_LINES = 25


def command_functions(tree: ast.Module) -> list[ast.FunctionDef]:
    """Every top-level function of cli.py: the commands and the few helpers they share."""
    return [n for n in tree.body if isinstance(n, ast.FunctionDef)]


def offences(source: str) -> list[str]:
    tree = ast.parse(source)
    found = []
    if len(source.splitlines()) >= MAX_LINES:
        found.append(f"cli.py: {len(source.splitlines())} lines (must stay under {MAX_LINES})")
    commands = command_functions(tree)
    assert len(commands) >= 15, [c.name for c in commands]
    for f in commands:
        length = f.end_lineno - f.lineno + 1
        if length > MAX_COMMAND_LINES:
            found.append(f"{f.name}: {length} lines (at most {MAX_COMMAND_LINES})")
        loops = [n for n in ast.walk(f) if isinstance(n, (ast.For, ast.While, ast.AsyncFor))]
        if loops:
            found.append(f"{f.name}: a loop at line {loops[0].lineno}")
    return found


def test_the_command_line_only_parses_and_calls():
    assert not offences(CLI.read_text())


def test_a_loop_or_a_long_command_is_found():
    source = CLI.read_text()
    looped = source.replace("    from .bench.bed_catalogue import listing\n",
                            "    from .bench.bed_catalogue import listing\n    for _ in range(3):\n        pass\n")
    assert looped != source and any("beds_list: a loop" in o for o in offences(looped))
    padded = source.replace("    from .bench.bed_catalogue import listing\n",
                            "    from .bench.bed_catalogue import listing\n" + "    pass\n" * 30)
    assert any("beds_list: " in o and "lines" in o for o in offences(padded))
