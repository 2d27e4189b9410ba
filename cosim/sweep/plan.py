"""Expanding a sweep into its runs, in one fixed order.

Order: the diagrams (when the sweep lists several), the grid (every combination, the last
key varying fastest), then the zipped lists, then the random samples, then the Monte Carlo
repeats (innermost). Run ``i`` is the same run
whatever the number of workers or the scheduler; random samples come from their own
generator seeded by ``samples.seed``, drawn in file order.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .spec import DIAGRAM_KEY, SEED_PATH, SweepSpec, set_item


@dataclass(frozen=True)
class Run:
    index: int
    values: dict[str, Any] = field(default_factory=dict)   # swept path -> value
    seed: int | None = None                                 # set by repeat (None: the diagram's)
    repeat: int | None = None

    def overrides(self, spec: SweepSpec) -> list[str]:
        out = [set_item(k, v) for k, v in spec.fixed.items()]
        out += [set_item(k, v) for k, v in self.values.items() if k != DIAGRAM_KEY]
        if self.seed is not None:
            out.append(set_item(SEED_PATH, self.seed))
        return out

    def diagram(self, spec: SweepSpec) -> str:
        """The path of this run's diagram."""
        return spec.diagrams[self.values[DIAGRAM_KEY]] if DIAGRAM_KEY in self.values \
            else spec.diagram

    def planned_seed(self, spec: SweepSpec, diagram_seeds: dict[str, int]) -> int | None:
        """The run's noise seed, known before it runs: the repeat's, a swept or fixed
        ``simulation.seed``, else its diagram's (``diagram_seeds`` by path)."""
        if self.seed is not None:
            return self.seed
        if SEED_PATH in self.values:
            return self.values[SEED_PATH]
        return diagram_seeds.get(self.diagram(spec))

    @property
    def id(self) -> str:
        return f"run{self.index:05d}"


def _draw(rng: np.random.Generator, kind: str, args: tuple) -> Any:
    if kind == "uniform":
        return float(rng.uniform(args[0], args[1]))
    if kind == "normal":
        return float(rng.normal(args[0], args[1]))
    if kind == "loguniform":
        return float(math.exp(rng.uniform(math.log(args[0]), math.log(args[1]))))
    return args[int(rng.integers(len(args)))]


def plan_runs(spec: SweepSpec) -> list[Run]:
    keys = ([DIAGRAM_KEY] if len(spec.diagrams) > 1 else []) + list(spec.grid)
    axes = ([list(spec.diagrams)] if len(spec.diagrams) > 1 else []) + list(spec.grid.values())
    grid = [dict(zip(keys, combo)) for combo in itertools.product(*axes)]
    zipped = [{}]
    if spec.zipped:
        zipped = [dict(zip(spec.zipped, row)) for row in zip(*spec.zipped.values())]
    samples = [{}]
    if spec.distributions:
        rng = np.random.default_rng(spec.sample_seed)
        samples = [{k: _draw(rng, d.kind, d.args) for k, d in spec.distributions.items()}
                   for _ in range(spec.samples)]
    repeats = [None] if spec.repeat is None else list(range(spec.repeat))
    runs = []
    for g, z, s, r in itertools.product(grid, zipped, samples, repeats):
        runs.append(Run(len(runs), {**g, **z, **s}, None if r is None else spec.seed + r, r))
    return runs
