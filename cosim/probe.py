"""An in-memory recorder: keeps chosen output ports as numpy arrays (tests, reports, benches).

    sim = Simulation(model); probe = Probe(sim, ["plant.pose", "ref.pose"])
    sim.add_recorder(probe); sim.run(); probe["plant.pose"]  # (n_steps+1, 3) array
"""
from __future__ import annotations

import numpy as np


class Probe:
    def __init__(self, sim, signals: list[str]):
        self.signals = list(signals)
        self.h = sim.h
        bufs = []
        for s in self.signals:
            blk, _, port = s.rpartition(".")   # robot.plant.pose: block robot.plant
            bufs.append(sim.buffer(blk, port))
        self._sizes = [len(b) for b in bufs]
        self.rows: list[tuple] = []
        env = {"app": self.rows.append}
        env.update({f"b{i}": b for i, b in enumerate(bufs)})
        body = ", ".join(f"*b{i}" for i in range(len(bufs)))
        self.capture = eval(f"lambda k: app((k, {body}))", env)  # noqa: S307

    @property
    def time(self) -> np.ndarray:
        return np.array([r[0] for r in self.rows], dtype=float) * self.h

    def __getitem__(self, signal: str) -> np.ndarray:
        i = self.signals.index(signal)
        start = 1 + sum(self._sizes[:i])
        arr = np.array(self.rows, dtype=float)
        return arr[:, start:start + self._sizes[i]]
