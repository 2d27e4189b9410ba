"""Sub-diagram overhead: a flattened subsystem against the same diagram written flat.

diagrams/demo.yaml (the servo loop written flat) and diagrams/examples/demo_subsystem.yaml
(the loop as a subsystem) are checked to give the same outputs bit for bit, then run
alternately, recording off, several times each; the ratio of the best step times is
measured within this one run. Flattening happens once, at load: the ratio should be 1.

    python bench/subsystem_overhead.py [--repeats 5] [--stop-time 20]
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import cosim
from cosim.probe import Probe

ROOT = Path(__file__).resolve().parents[1]
FLAT = ROOT / "diagrams" / "demo.yaml"
SUB = ROOT / "diagrams" / "examples" / "demo_subsystem.yaml"


def _spec(path: Path, stop: float):
    spec = cosim.load(path)
    spec.simulation.stop_time = stop
    spec.record.enabled = False
    return spec


def _step_us(path: Path, stop: float) -> float:
    model = cosim.check(_spec(path, stop))
    sim = cosim.Simulation(model)
    t0 = time.perf_counter()
    res = sim.run()
    return (time.perf_counter() - t0) / res.steps * 1e6


def _probe(path: Path, signals: list[str]) -> list[np.ndarray]:
    sim = cosim.Simulation(cosim.check(_spec(path, 2.0)))
    probe = Probe(sim, signals)
    sim.add_recorder(probe)
    sim.run()
    return [probe[s] for s in signals]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--stop-time", type=float, default=20.0)
    a = ap.parse_args()
    flat = _probe(FLAT, ["plant.y", "err.y", "sat.y"])
    sub = _probe(SUB, ["servo.plant.y", "servo.err.y", "servo.sat.y"])
    same = all(np.array_equal(x, y) for x, y in zip(flat, sub))
    print(f"outputs identical bit for bit: {same}")
    best = {"flat": float("inf"), "subsystem": float("inf")}
    _step_us(FLAT, 1.0), _step_us(SUB, 1.0)   # warm-up: imports and first-call costs
    for _ in range(a.repeats):
        best["flat"] = min(best["flat"], _step_us(FLAT, a.stop_time))
        best["subsystem"] = min(best["subsystem"], _step_us(SUB, a.stop_time))
    for k, v in best.items():
        print(f"{k:10s} {v:8.2f} us/step (best of {a.repeats})")
    print(f"ratio subsystem/flat: {best['subsystem'] / best['flat']:.3f}")


if __name__ == "__main__":
    main()
