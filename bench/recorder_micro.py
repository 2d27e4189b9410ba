"""Micro benchmark of the MCAP recorder.

    python bench/recorder_micro.py [--rows 40000] [--channels 8] [--step-us 10]

A diagram-like set of channels (3-value signals, scalars, 2-vectors, poses for Foxglove's 3D
panel) is recorded at every step of a loop whose step costs ~``--step-us`` of Python work.
Printed, as CPU time (robust when other jobs share the machine) and wall time:

- capture: us per ``rec.capture(k)`` alone (rows appended, nothing handed over);
- main process: CPU us per step added by recording with the writer process (capture, batching,
  pipe writes), and the CPU ratio recorded / not recorded;
- writer process: CPU us per message and per step (getrusage of the child, start-up excluded);
  it keeps up while its CPU per step stays below the main process's;
- inline: us per message encoded and written in the main process (``process=False``);
- wall-clock ratios, process and inline (need two idle cores to mean much).
"""
from __future__ import annotations

import argparse
import math
import os
import resource
import tempfile
import time

from cosim.recording import Channel, Recorder

STEP_NS = 1_000_000


def make_specs(n_channels: int):
    """Buffers and channel specs: a mix of the channel kinds a diagram records."""
    bufs, specs = [], []
    for i in range(n_channels):
        kind = i % 4
        if kind == 0:
            b = [0.0, 0.0, 0.0]
            specs.append(Channel(f"/b{i}/pose", [b], ["x", "y", "phi"], ["m", "m", "rad"]))
        elif kind == 1:
            b = [0.0]
            specs.append(Channel(f"/b{i}/u", [b], units="V"))
        elif kind == 2:
            b = [0.0, 0.0]
            specs.append(Channel(f"/b{i}/torque", [b], units="N m"))
        else:
            b = [0.0, 0.0, 0.0]
            specs.append(Channel(f"/b{i}/pose3d", [b], kind="pose2d"))
        bufs.append(b)
    return bufs, specs


def make_step(bufs, work: int):
    """A step that writes full-precision values into every buffer after ~``work`` float ops."""
    def step(k):
        x = k * 1e-3
        acc = x
        for _ in range(work):
            acc = math.sin(acc) * 0.999 + x
        for j, b in enumerate(bufs):
            for i in range(len(b)):
                b[i] = acc * (j + 1) + i * math.cos(x)
    return step


def calibrate(bufs, step_us: float) -> int:
    work = 1
    while True:
        step = make_step(bufs, work)
        t0 = time.process_time()
        for k in range(3000):
            step(k)
        per = (time.process_time() - t0) / 3000 * 1e6
        if per >= step_us or work > 10_000:
            return work
        work = max(work + 1, int(work * step_us / max(per, 0.1)))


def run(step, rows, rec=None) -> tuple[float, float]:
    """(CPU s, wall s) of ``rows`` steps, with captures when ``rec`` is given."""
    cap = rec.capture if rec is not None else None
    c0, w0 = time.process_time(), time.perf_counter()
    if cap is None:
        for k in range(rows):
            step(k)
    else:
        for k in range(rows):
            step(k)
            cap(k)
    return time.process_time() - c0, time.perf_counter() - w0


def child_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def best(fn, repeat: int = 3):
    """The least disturbed of a few runs (elementwise minimum of tuples)."""
    results = [fn() for _ in range(repeat)]
    return tuple(min(r[i] for r in results) for i in range(len(results[0])))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=40000)
    ap.add_argument("--channels", type=int, default=8)
    ap.add_argument("--step-us", type=float, default=10.0)
    args = ap.parse_args()
    rows = args.rows
    bufs, specs = make_specs(args.channels)
    idle = make_step(bufs, 0)
    step = make_step(bufs, calibrate(bufs, args.step_us))
    n_msg = rows * len(specs)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "t.mcap")

        def capture_only():
            n = min(rows, 5000)
            rec = Recorder(path, specs, STEP_NS, process=False, batch_rows=n + 1)
            cpu = run(idle, n, rec)[0] - run(idle, n)[0]
            rec.finish()
            return (cpu / n,)

        def inline_idle():
            rec = Recorder(path, specs, STEP_NS, process=False)
            cpu = run(idle, rows, rec)[0] - run(idle, rows)[0]
            rec.finish()
            return (cpu,)

        def recorded(process: bool):
            cpu0 = child_cpu()
            rec = Recorder(path, specs, STEP_NS, process=process)
            if process:
                time.sleep(0.3)   # let the writer process import its modules
            cpu, wall = run(step, rows, rec)
            rec.finish()
            return cpu, wall, child_cpu() - cpu0

        (capture,) = best(capture_only)
        (inline,) = best(inline_idle)
        cpu0 = child_cpu()
        Recorder(path, specs, STEP_NS, process=True).finish()
        startup = child_cpu() - cpu0
        base_cpu, base_wall = best(lambda: run(step, rows))
        proc_cpu, proc_wall, writer = best(lambda: recorded(True), 2)
        inline_cpu, inline_wall, _ = best(lambda: recorded(False), 2)
        size = os.path.getsize(path)
    writer -= startup
    us = 1e6
    print(f"{args.channels} channels, {rows} steps, {n_msg} messages ({n_msg // rows} per step), "
          f"{size / n_msg:.0f} bytes per message on disk")
    print(f"step (no recording)   {base_cpu / rows * us:7.2f} us CPU")
    print(f"capture               {capture * us:7.3f} us CPU per call")
    print(f"main process          {(proc_cpu - base_cpu) / rows * us:7.2f} us CPU per step added "
          f"(CPU ratio {proc_cpu / base_cpu:.3f})")
    print(f"writer process        {writer / n_msg * us:7.3f} us CPU per message, "
          f"{writer / rows * us:.2f} us per step (start-up {startup * 1e3:.0f} ms)")
    print(f"inline                {(inline / n_msg - capture / len(specs)) * us:7.3f} us CPU per message "
          f"(CPU ratio {inline_cpu / base_cpu:.3f})")
    print(f"wall ratio            {proc_wall / base_wall:7.3f} process, {inline_wall / base_wall:.3f} inline")


if __name__ == "__main__":
    main()
