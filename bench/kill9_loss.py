"""Rows lost per channel when ``cosim run`` is killed with SIGKILL (issue 9).

Runs the diagram once to the end (the reference), then ``--runs`` times killed at a random
wall time: the main process only (``main``), or the main process and the writer process
(``main+writer``). Each killed trace is read back with ``cosim trace recover``; its rows per
channel are compared with the reference's rows up to the step the killed run had captured
(the run is started through a small wrapper that writes the last captured step into a
shared file, so "the same simulated time" is exact). Prints max and median rows lost per
channel, and over all channels.

    python bench/kill9_loss.py [--diagram diagrams/paper/rac_afc_kf_harmonic.yaml] [--runs 20]
"""
from __future__ import annotations

import argparse
import os
import random
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import psutil

WRAPPER = r"""
import mmap, os, struct, sys
from cosim import runner
from cosim.cli import main
fd = os.open(sys.argv[1], os.O_RDWR)
mm = mmap.mmap(fd, 8)
pack = struct.Struct("<q").pack_into
orig = runner.open_trace

def open_trace(*a, **kw):
    rec = orig(*a, **kw)
    cap = rec.capture
    def capture(k, _cap=cap, _mm=mm, _pack=pack):
        _pack(_mm, 0, k)
        _cap(k)
    rec.capture = capture
    return rec

runner.open_trace = open_trace
sys.exit(main(sys.argv[2:]))
"""


def rows_per_channel(trace: str, until_ns: int | None = None) -> Counter:
    from cosim.recording.reader import read_messages
    n: Counter = Counter()
    for topic, _, log_time, _ in read_messages(trace):
        if until_ns is None or log_time <= until_ns:
            n[topic] += 1
    return n


def start(diagram: str, out: str, progress_file: str, extra: list[str]) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-c", WRAPPER, progress_file, "run", diagram,
                             "-o", out, "-q", *extra],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def captured(progress: Path) -> int:
    return int.from_bytes(progress.read_bytes(), "little", signed=True)


def wait_first_capture(p: subprocess.Popen, progress: Path, timeout: float = 300.0) -> float:
    """Wall time until the run captured its first steps (start-up: imports, planner)."""
    t0 = time.perf_counter()
    while captured(progress) < 1 and p.poll() is None and time.perf_counter() - t0 < timeout:
        time.sleep(0.01)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--diagram", default="diagrams/paper/rac_afc_kf_harmonic.yaml")
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--stop-time", help="passed to cosim run")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    extra = ["--stop-time", args.stop_time] if args.stop_time else []
    rng = random.Random(args.seed)
    tmp = Path(tempfile.mkdtemp(prefix="kill9_"))
    print(f"traces in {tmp}", flush=True)
    progress = tmp / "progress"
    progress.write_bytes(b"\0" * 8)

    ref = str(tmp / "ref.mcap")
    t0 = time.perf_counter()
    p = start(args.diagram, ref, str(progress), extra)
    startup = wait_first_capture(p, progress)
    p.wait()
    wall = time.perf_counter() - t0 - startup   # the stepping part, where kills land
    from cosim.recording.reader import read_metadata
    step_ns = int(round(float(read_metadata(ref)["run"]["step"]) * 1e9))
    print(f"reference: {args.diagram} {wall:.1f} s wall, exit {p.returncode}", flush=True)

    for mode in ("main", "main+writer"):
        lost: dict[str, list[int]] = {}
        i = 0
        while i < args.runs:
            out = str(tmp / f"k{i}.mcap")
            progress.write_bytes(b"\0" * 8)
            p = start(args.diagram, out, str(progress), extra)
            wait_first_capture(p, progress)
            time.sleep(rng.uniform(0.02 * wall, 0.9 * wall))
            if p.poll() is not None:   # finished before the kill: not a sample, again
                os.remove(out)
                continue
            children = psutil.Process(p.pid).children()
            p.send_signal(signal.SIGKILL)
            if mode == "main+writer":
                for c in children:
                    c.send_signal(signal.SIGKILL)
            p.wait()
            for c in children:   # an orphaned writer finishes the file on end of input
                try:
                    c.wait(timeout=60)
                except psutil.NoSuchProcess:
                    pass
            k = captured(progress)
            fixed = str(tmp / f"k{i}.recovered.mcap")
            r = subprocess.run([sys.executable, "-m", "cosim.cli", "trace", "recover", out,
                                "-o", fixed], capture_output=True, text=True)
            if r.returncode:
                print(f"  run {i}: killed at step {k}, recover failed: {r.stderr.strip()}")
                i += 1
                continue
            want = rows_per_channel(ref, k * step_ns)
            got = rows_per_channel(fixed)
            for topic, n in want.items():
                lost.setdefault(topic, []).append(max(0, n - got.get(topic, 0)))
            os.remove(out)
            os.remove(fixed)
            print(f"  run {i}: killed at step {k}", flush=True)
            i += 1
        print(f"\nkill -9 of {mode} ({args.runs} runs): rows lost per channel (max / median)")
        for topic in sorted(lost):
            v = lost[topic]
            print(f"  {topic:<32} {max(v):6d} / {statistics.median(v):6.0f}")
        every = [x for v in lost.values() for x in v]
        print(f"  {'all channels':<32} {max(every):6d} / {statistics.median(every):6.0f}")


if __name__ == "__main__":
    main()
