"""Accelerated against interpreted mode on the paper's diagrams, in one run.

For RAC, RAC-AFC and RAC-AFC-KF (64 s, 1 ms, bs3, recording off): microseconds per step
interpreted and accelerated (the compile excluded: it is timed apart), their ratio, the
compile time cold (an empty cache directory) and cached (a second process would load the
same file; here a second build in this process, with numba's on-disk cache), and the
largest difference of the final plant pose between the modes.

    python bench/accelerated.py [--stop-time 64] [--only rac_afc_kf_constant]
"""
from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

import cosim
from cosim.accel import AcceleratedSimulation

ROOT = Path(__file__).resolve().parents[1]
CASES = ("rac_constant", "rac_afc_constant", "rac_afc_kf_constant")


def per_step(model, accelerated: bool):
    sim = (AcceleratedSimulation(model, announce=False) if accelerated
           else cosim.Simulation(model))
    pose = sim.buffer("plant", "pose")
    res = sim.run()
    compile_s = getattr(sim, "compile_time", 0.0)
    return (res.wall_time - compile_s) / res.steps * 1e6, compile_s, list(pose), sim


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stop-time", type=float, default=64.0)
    ap.add_argument("--only", action="append")
    args = ap.parse_args()
    os.environ["COSIM_ACCEL_CACHE"] = tempfile.mkdtemp(prefix="cosim-accel-bench-")
    print(f"{'diagram':<22} {'interp us/step':>14} {'accel us/step':>13} {'ratio':>7} "
          f"{'compile cold s':>14} {'cached s':>9} {'max |dpose|':>11}")
    for case in args.only or CASES:
        sets = [f"simulation.stop_time={args.stop_time}", "record.enabled=false"]
        load = lambda: cosim.check(str(ROOT / "diagrams/paper" / f"{case}.yaml"), sets)  # noqa: E731
        ti, _, pi, _ = per_step(load(), False)
        _, cold, _, _ = per_step(cosim.check(str(ROOT / "diagrams/paper" / f"{case}.yaml"),
                                             [sets[0].replace(str(args.stop_time), "0.01"),
                                              sets[1]]), True)
        ta, cached, pa, sim = per_step(load(), True)
        assert sim.accelerated, f"{case} did not compile: {sim.warnings}"
        dmax = max(abs(a - b) for a, b in zip(pi, pa))
        print(f"{case:<22} {ti:14.2f} {ta:13.3f} {ti / ta:7.1f} {cold:14.2f} {cached:9.2f} "
              f"{dmax:11.2e}")


if __name__ == "__main__":
    main()
