"""What checkpoints cost on the main job's diagram (roundabout RAC-AFC-KF), in one run.

Prints the checkpoint size, the time to capture and write one (``cosim.state.capture`` +
``cosim.checkpoint.write``) and to read and restore one, as the median of ``--repeat``
tries at t = ``--at``; then the cost per step of ``--checkpoint-every 10`` (one checkpoint
per simulated 10 s) against the same run without checkpoints, recording off (the strictest
ratio), as the best of ``--runs`` alternating pairs.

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
from cosim.runner import run_diagram
from cosim.state import capture, restore

ROOT = Path(__file__).resolve().parents[1]
DIAGRAM = ROOT / "diagrams" / "roundabout_rac_afc_kf.yaml"


def timed_run(model, folder: str | None, every: float) -> tuple[float, int]:
    ck = Checkpointing(every, folder) if folder else None
    s = run_diagram(model, None, checkpoint=ck)
    return s.result.wall_time, s.result.steps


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

    plain, ckpt = [], []
    for i in range(args.runs):
        t, n = timed_run(model, None, 0)
        plain.append(t)
        t, _ = timed_run(model, str(tmp / f"run{i}"), args.every)
        ckpt.append(t)
    written = len(list((tmp / "run0").glob("*.ckpt")))
    a, b = min(plain), min(ckpt)
    print(f"  run to {args.stop_time:g} s ({n} steps, recording off), best of {args.runs}: "
          f"{a / n * 1e6:.2f} us/step plain, {b / n * 1e6:.2f} us/step with a checkpoint "
          f"every {args.every:g} s ({written} written)")
    print(f"  cost of --checkpoint-every {args.every:g}: ratio {b / a:.4f} "
          f"({(b / a - 1) * 100:+.2f} % per step; target below 2 %)")


if __name__ == "__main__":
    main()
