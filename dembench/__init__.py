"""dembench: a 3D DEM (spheres, ellipsoids, poly-ellipsoids, clumps) with swappable neighbor searches,
and the harness that measures which search wins for which shape, granularity and process count.

The Python face (imported on first use, so `import dembench` stays cheap):

    Simulation                      a run: Simulation.from_toml(path) / from_dict(data), .run(steps)
    ParallelSimulation              one over MPI ranks: ParallelSimulation.from_dict(data, comm) on every rank
    Scene, scene_from_toml, scene_from_dict    validated scene specs (SceneError: one line)
    STRATEGIES, make_strategy       neighbor searches by name
    contact                         one pair's contact (depth, normal, point, Hertz radius)
    spec_from_dict, spec_from_toml, sweep    experiment specs and the sweep runner (rows as a DataFrame)
    table                           the paper's Tables 1-7 as Markdown from sweep rows
    settled_bed                     a settled bed (scene dict, Particles, statistics), cached
"""
from __future__ import annotations

import importlib

__version__ = "0.1.0"

_API = {"Simulation": "simulation", "ParallelSimulation": "parallel.simulation", "InstabilityError": "simulation", "Scene": "config",
        "SceneError": "config", "scene_from_toml": "config", "scene_from_dict": "config",
        "STRATEGIES": "search", "make_strategy": "search", "contact": "shapes", "Particles": "particles",
        "spec_from_dict": "bench.spec", "spec_from_toml": "bench.spec", "sweep": "bench.runner",
        "table": "report", "settled_bed": "bench.beds"}
__all__ = sorted(_API) + ["__version__"]


def __getattr__(name: str):
    if name not in _API:
        raise AttributeError(f"module 'dembench' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{_API[name]}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return __all__
