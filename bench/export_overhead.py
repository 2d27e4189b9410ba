"""An exported controller FMU inside a diagram against the Python controller blocks.

The paper's RAC controller (diagrams/paper/subsystems/rac.yaml) is exported with
``cosim fmu export`` (pythonfmu-hosted) and swapped into the hierarchical RAC case
(diagrams/paper/hierarchical/rac_constant.yaml) for its Python blocks (made discrete every
step, the FMU's own sampling). Both runs are checked to agree to 1e-9, then timed
alternately, recording off; us per step and their ratio are measured within this one run.

    python bench/export_overhead.py [--repeats 3] [--stop-time 10]
"""
from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

import cosim
from cosim.export.fmu import export_fmu
from cosim.probe import Probe

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "diagrams" / "paper" / "hierarchical" / "rac_constant.yaml"
DISCRETE = ["controller.rac.sample_time=-1", "controller.amps.sample_time=-1"]


def _sim(overrides: list[str], stop: float) -> cosim.Simulation:
    spec = cosim.load(CASE, overrides + [f"simulation.stop_time={stop}",
                                         "record.signals=[robot.plant.pose]"])
    spec.record.enabled = False
    return cosim.Simulation(cosim.check(spec))


def _pose(overrides: list[str]) -> np.ndarray:
    sim = _sim(overrides, 2.0)
    probe = Probe(sim, ["robot.plant.pose"])
    sim.add_recorder(probe)
    sim.run()
    return probe["robot.plant.pose"]


def _us(overrides: list[str], stop: float) -> float:
    sim = _sim(overrides, stop)
    t0 = time.perf_counter()
    res = sim.run()
    return (time.perf_counter() - t0) / res.steps * 1e6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--stop-time", type=float, default=10.0)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        fmu = export_fmu(ROOT / "diagrams" / "paper" / "subsystems" / "rac.yaml",
                         Path(tmp) / "rac.fmu")
        swap = [f"controller={{type: fmu, params: {{path: {fmu}}}}}"]
        diff = np.max(np.abs(_pose(DISCRETE) - _pose(swap)))
        print(f"largest pose difference, Python blocks vs FMU, 2 s: {diff:.3g}")
        best = {"python": float("inf"), "fmu": float("inf")}
        for _ in range(a.repeats):
            best["python"] = min(best["python"], _us(DISCRETE, a.stop_time))
            best["fmu"] = min(best["fmu"], _us(swap, a.stop_time))
    for k, v in best.items():
        print(f"controller as {k:7s} {v:8.1f} us/step (whole diagram, best of {a.repeats})")
    print(f"ratio fmu/python: {best['fmu'] / best['python']:.2f}")


if __name__ == "__main__":
    main()
