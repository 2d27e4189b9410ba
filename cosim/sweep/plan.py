"""Expanding a sweep into its runs, in one fixed order.

Order: the grid (every combination, the last key varying fastest), then the zipped lists,
then the random samples, then the Monte Carlo repeats (innermost). Run ``i`` is the same run
whatever the number of workers or the scheduler; random samples come from their own
generator seeded by ``samples.seed``, drawn in file order.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .spec import SEED_PATH, SweepSpec, set_item


@dataclass(frozen=True)
class Run:
    index: int
    values: dict[str, Any] = field(default_factory=dict)   # swept path -> value
    seed: int | None = None                                 # set by repeat (None: the diagram's)
    repeat: int | None = None

    def overrides(self, spec: SweepSpec) -> list[str]:
        out = [set_item(k, v) for k, v in spec.fixed.items()]
        out += [set_item(k, v) for k, v in self.values.items()]
        if self.seed is not None:
            out.append(set_item(SEED_PATH, self.seed))
        return out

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
    grid = [dict(zip(spec.grid, combo)) for combo in itertools.product(*spec.grid.values())]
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
