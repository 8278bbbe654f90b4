"""The command line as a user meets it: every option says what it does, every command's help ends with
an example, and a mistyped [generate] key is answered with every key the scene docs name."""
import click
import pytest
from click.testing import CliRunner

from dembench.cli import main


def test_every_option_is_described_and_every_command_shows_an_example():
    commands = [([name], cmd) for name, cmd in main.commands.items()]
    commands += [([name, sub], c) for name, cmd in main.commands.items() if isinstance(cmd, click.Group)
                 for sub, c in cmd.commands.items()]
    assert len(commands) > len(main.commands)
    for words, cmd in commands:
        res = CliRunner().invoke(main, [*words, "--help"])
        assert res.exit_code == 0, words
        text = [ln.strip() for ln in res.output.split("Options:")[0].splitlines() if ln.strip()]
        assert text[-1].startswith(f"Example: dembench {' '.join(words)}"), (words, text[-1])
        undocumented = [p.name for p in cmd.params if isinstance(p, click.Option) and not p.help]
        assert not undocumented, (words, undocumented)


def test_an_unknown_generate_key_lists_every_key_the_scene_docs_name():
    import re
    from pathlib import Path

    import pytest

    from dembench.config import SceneError, scene_from_dict

    docs = (Path(__file__).resolve().parents[1] / "docs" / "scene.md").read_text()
    row = next(line for line in docs.splitlines() if line.startswith("| `[generate]`"))
    documented = set(re.findall(r"`(\w+)`", row)) - {"sphere", "ellipsoid", "clump", "random", "support", "yan2010"}
    scene = {"dt": 1e-7, "box": {"lo": [0, 0, 0], "hi": [0.01, 0.01, 0.01]},
             "generate": {"shape": "sphere", "count": 3, "axes": [1e-3], "speeed": 0.1}}
    with pytest.raises(SceneError, match="generate.speeed: unknown key") as info:
        scene_from_dict(scene)
    listed = set(str(info.value).split("allowed: ")[1].rstrip(")").split(", "))
    assert documented <= listed, documented - listed
    with pytest.raises(SceneError, match="generate.ratios: only for shape ellipsoid or clump"):
        scene_from_dict({**scene, "generate": {"shape": "sphere", "count": 3, "axes": [1e-3], "ratios": [0.5, 0.5]}})


def test_compile_loads_every_group_and_names_a_failing_one(monkeypatch):
    from dembench import compile as kernels

    assert kernels.compile_kernels() > 0                  # warm here: every group's kernels load
    monkeypatch.setitem(kernels.GROUPS, "missing", [])    # the child process does not know this group
    with pytest.raises(RuntimeError, match=r"compiling the 'missing' kernels failed \(exit 1\): KeyError"):
        kernels.compile_kernels()
