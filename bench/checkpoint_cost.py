"""What checkpoints cost on the main job's diagram (roundabout RAC-AFC-KF), in one run.

Prints the checkpoint size, the time to capture and write one (``cosim.state.capture`` +
``cosim.checkpoint.write``) and to read and restore one, as the median of ``--repeat``
tries at t = ``--at``; then the cost per step of ``--checkpoint-every 10`` (one checkpoint
per simulated 10 s) against the same run without checkpoints, recording off (the strictest
ratio): the share of the run's time spent writing checkpoints (timed inside the run), and
the whole-run ratio of the best of ``--runs`` alternating pairs (noisy on a busy machine).

    python bench/checkpoint_cost.py [--stop-time 60] [--runs 3] [--at 10]
"""
from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import cosim
from cosim.checkpoint import Checkpointing, read, write
from cosim.state import capture, restore

ROOT = Path(__file__).resolve().parents[1]
DIAGRAM = ROOT / "diagrams" / "roundabout_rac_afc_kf.yaml"


def timed_run(model, folder: str | None, every: float) -> tuple[float, int, float]:
    """(wall time, steps, seconds spent writing checkpoints) of one run, recording off."""
    sim = cosim.Simulation(model)
    spent = [0.0]
    if folder:
        Checkpointing(every, folder).attach(model, sim)
        n, write_one = sim.boundary

        def timed(k: int) -> None:
            t0 = time.perf_counter()
            write_one(k)
            spent[0] += time.perf_counter() - t0
        sim.boundary = (n, timed)
    res = sim.run()
    return res.wall_time, res.steps, spent[0]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stop-time", type=float, default=60.0)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--repeat", type=int, default=20)
    ap.add_argument("--at", type=float, default=10.0)
    ap.add_argument("--every", type=float, default=10.0)
    args = ap.parse_args()
    model = cosim.check(DIAGRAM, [f"simulation.stop_time={args.stop_time}"])
    tmp = Path(tempfile.mkdtemp(prefix="cosim-ckpt-bench-"))

    sim = cosim.Simulation(model)
    k = int(round(args.at / model.spec.simulation.step))
    sim.run_to(k)                      # the state at t = k h (what a checkpoint holds)
    path = tmp / "one.ckpt"
    w, r = [], []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        size = write(path, model, capture(sim, k))
        w.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        _, st = read(path)
        restore(sim, st)
        r.append(time.perf_counter() - t0)
    sim.terminate()
    print(f"{DIAGRAM.name}: {len(model.nodes)} blocks, checkpoint at t={args.at:g} s: "
          f"{size} bytes ({len(st.arrays)} arrays)")
    print(f"  capture + write: {statistics.median(w) * 1e3:.2f} ms   read + restore: "
          f"{statistics.median(r) * 1e3:.2f} ms   (median of {args.repeat})")

    plain, ckpt, inside = [], [], []
    for i in range(args.runs):
        t, n, _ = timed_run(model, None, 0)
        plain.append(t)
        t, _, spent = timed_run(model, str(tmp / f"run{i}"), args.every)
        ckpt.append(t)
        inside.append(spent / t)
    written = len(list((tmp / "run0").glob("*.ckpt")))
    a, b = min(plain), min(ckpt)
    print(f"  run to {args.stop_time:g} s ({n} steps, recording off), best of {args.runs}: "
          f"{a / n * 1e6:.2f} us/step plain, {b / n * 1e6:.2f} us/step with a checkpoint "
          f"every {args.every:g} s ({written} written)")
    print(f"  cost of --checkpoint-every {args.every:g}: time inside the checkpoint writes / "
          f"run time {max(inside) * 100:.3f} % (worst of {args.runs}); whole-run ratio "
          f"{b / a:.4f} (noisy on a loaded machine); target below 2 %")


if __name__ == "__main__":
    main()
