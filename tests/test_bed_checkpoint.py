"""An interrupted deposition loses nothing: it resumes from its checkpoint beside the bed's file and ends
with the same bits as one never interrupted (and no checkpoint left); a checkpoint of another bed or commit is started over."""
from dataclasses import fields

import numpy as np
import pytest

from dembench.bench import beds
from dembench.particles import Particles
from dembench.simulation import Simulation

SHAPE, N, SEED = "sphere", 8, 3          # 8 spheres settle in ~40,000 steps, a few seconds


def _differing(a: Particles, b: Particles) -> list[str]:
    return [f.name for f in fields(Particles) if not np.array_equal(getattr(a, f.name), getattr(b, f.name))]


@pytest.fixture(scope="module")
def uninterrupted():
    return beds.deposit(SHAPE, N, SEED)


def test_an_interrupted_deposition_resumes_to_the_same_bits(tmp_path, monkeypatch, uninterrupted):
    scene, particles, info = uninterrupted
    monkeypatch.setattr(beds, "git_commit", lambda: "abc1234")    # as on a clean tree (a dirty one never resumes)
    bed = tmp_path / beds.shipped_beds.bed_file(SHAPE, N, SEED, beds.BED_PROTOCOL)
    monkeypatch.setattr(beds, "CHECKPOINT_SECONDS", 0.0)          # a checkpoint after every chunk
    run, calls = Simulation.run, []

    def interrupted_run(self, *args, **kwargs):                   # Ctrl-C in stage 1, then again in stage 3
        calls.append(self.step_count)
        if len(calls) in (7, 40):
            raise KeyboardInterrupt
        return run(self, *args, **kwargs)

    monkeypatch.setattr(Simulation, "run", interrupted_run)
    said, stops = [], 0
    while True:
        try:
            scene2, particles2, info2 = beds._deposit_into(bed, SHAPE, N, SEED, said.append, "", tmp_path,
                                                           shipped=False)
            break
        except KeyboardInterrupt:
            stops += 1
            assert bed.with_name(bed.stem + ".partial.h5").exists()
    assert stops == 2
    resumed = [m for m in said if "resuming from" in m]
    assert len(resumed) == 2 and "stage 1 " in resumed[0] and "stage 3 " in resumed[1], said
    assert info2["stage_steps"] == info["stage_steps"] and scene2 == scene
    assert _differing(particles, particles2) == []
    assert bed.exists() and not bed.with_name(bed.stem + ".partial.h5").exists()


def test_a_checkpoint_of_another_bed_or_commit_is_started_over(tmp_path, monkeypatch, uninterrupted):
    monkeypatch.setattr(beds, "git_commit", lambda: "abc1234")
    bed = tmp_path / "sphere-n8-seed3-p1.h5"
    scene = beds.bed_scene(SHAPE, N, SEED)
    mine = beds.Checkpoint(bed, {"bed": bed.name, "protocol": beds.BED_PROTOCOL}, lambda m: None)
    mine.save(Simulation.from_dict(scene), 0, [])
    said = []
    other = beds.Checkpoint(bed, {"bed": bed.name, "protocol": beds.BED_PROTOCOL}, said.append)
    other.key["git"] = "0000000"
    assert other.resume() is None and not mine.path.exists()
    assert "starting over" in said[0] and "0000000" in said[0]
    assert mine.resume() is None                                   # nothing left to resume
    mine.key["git"] = "1234567+"                                   # uncommitted code: never resumed
    mine.save(Simulation.from_dict(scene), 0, [])
    said.clear()
    mine.log = said.append
    assert mine.resume() is None and "uncommitted code" in said[0]
