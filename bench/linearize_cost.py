"""What a linearisation costs against the run it starts from, and what a CSV comparison costs
against reading the trace, measured in one run.

1. ``cosim.linear_model`` of the paper's RAC-AFC case (rac_afc_none) at T against a plain
   interpreted run of the same diagram to T (``Simulation.run_to``): the ratio is the price of
   the perturbed-input lists (Python ``__setitem__`` on every copy into them) plus the
   2 (n_states + n_inputs) evaluations of the differences.
2. ``cosim compare TRACE REFERENCE.csv`` (the trace's own export) against ``read_signals`` of
   the trace alone.

    python bench/linearize_cost.py [--at 10]
"""
from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import cosim
from cosim import Simulation
from cosim.recording import read_signals
from cosim.recording.compare_csv import compare_csv
from cosim.recording.tools import export_csv

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "diagrams" / "paper" / "rac_afc_none.yaml"


def _best(*fns, repeat: int = 5) -> list[float]:
    """The shortest of ``repeat`` timings of each function, run in turns (a shared machine's
    load then affects them alike)."""
    best = [float("inf")] * len(fns)
    for _ in range(repeat):
        for i, fn in enumerate(fns):
            t0 = time.perf_counter()
            fn()
            best[i] = min(best[i], time.perf_counter() - t0)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--at", type=float, default=10.0)
    args = ap.parse_args()
    k = int(round(args.at / 0.001))

    def plain():
        sim = Simulation(cosim.check(CASE), generated=False)
        sim.run_to(k)
        sim.terminate()

    def linear():
        cosim.linear_model(CASE, args.at, ["plant.disturbance[0]"], ["rac.error"])

    t_run, t_lin = _best(plain, linear)
    lin = cosim.linear_model(CASE, args.at, ["plant.disturbance[0]"], ["rac.error"])
    print(f"linearise rac_afc_none at {args.at:g} s ({len(lin.states)} states, 1 input, "
          f"3 outputs): {t_lin:.3f} s; interpreted run to T: {t_run:.3f} s; "
          f"ratio {t_lin / t_run:.2f}")

    with tempfile.TemporaryDirectory() as d:
        trace, ref = Path(d) / "t.mcap", Path(d) / "t.csv"
        spec = cosim.load(CASE, stop_time=args.at)
        cosim.run(spec, trace=trace)
        export_csv(trace, ref)
        t_read, t_cmp = _best(lambda: read_signals(trace), lambda: compare_csv(trace, ref))
        verdicts, _ = compare_csv(trace, ref)
        points = sum(v.points for v in verdicts)
        print(f"compare against its own CSV export: {len(verdicts)} signals, {points} points, "
              f"all pass: {all(v.passed for v in verdicts)}; {t_cmp:.3f} s; read_signals "
              f"alone {t_read:.3f} s; ratio {t_cmp / t_read:.2f}")


if __name__ == "__main__":
    main()
