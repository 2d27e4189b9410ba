"""The cost of ``cosim run --live`` and the pacing error of ``--realtime``, in one run.

1. The RAC-AFC-KF paper diagram (13 blocks, 11 recorded channels, trace written) run plain
   and with ``--live`` and one Foxglove WebSocket client subscribed to every channel
   (another process on localhost, as the Foxglove app would be), alternately, ``--repeat``
   times each; the ratios of the median and of the minimum wall times (target <= 1.3x; the
   live view is rate-limited without ``--realtime``). The client's message count and the
   machine's load average are printed too (other work on the cores makes single runs noisy).
2. ``demo.yaml`` (servo, 1 ms step) paced as ``--realtime 1`` paces it, over ``--pace-time``
   s (20 s): the pacing error is the wall time from the first step to the end of the run
   minus the simulated time (the initialisation before the first step is printed apart).

    python bench/live_overhead.py [--stop-time 10] [--repeat 5] [--pace-time 20]
"""
from __future__ import annotations

import argparse
import json
import os
import socket
import statistics
import tempfile
import subprocess
import sys
import time
from pathlib import Path

import cosim
from cosim import Simulation
from cosim.live.pacing import Pacer
from cosim.runner import run_diagram

ROOT = Path(__file__).resolve().parents[1]
DIAGRAM = ROOT / "diagrams" / "paper" / "rac_afc_kf_harmonic.yaml"
DEMO = ROOT / "diagrams" / "demo.yaml"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def client(port: int, counts: dict) -> None:
    """Connect as soon as the server listens, subscribe to every channel, count messages."""
    from websockets.exceptions import ConnectionClosed
    from websockets.sync.client import connect
    deadline = time.monotonic() + 60
    while True:
        try:
            conn = connect(f"ws://127.0.0.1:{port}", subprotocols=["foxglove.sdk.v1"],
                           max_size=None, open_timeout=5)
            break
        except OSError:
            if time.monotonic() > deadline:
                return
            time.sleep(0.01)
    with conn as ws:
        subscribed = set()
        try:
            while True:
                raw = ws.recv(timeout=60)
                if isinstance(raw, str):
                    msg = json.loads(raw)
                    if msg.get("op") == "advertise":
                        subs = [{"id": ch["id"], "channelId": ch["id"]} for ch in msg["channels"]
                                if ch["id"] not in subscribed]
                        subscribed |= {s["id"] for s in subs}
                        ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
                else:
                    counts["messages"] += 1
        except (ConnectionClosed, TimeoutError):
            pass


def timed_run(trace: Path, stop_time: float, live: bool) -> tuple[float, int]:
    counts = {"messages": 0}
    address = None
    proc = None
    if live:   # the client is another process, as the Foxglove app is, waiting for the run
        address = ("127.0.0.1", free_port())
        proc = subprocess.Popen([sys.executable, __file__, "--client", str(address[1])],
                                stdout=subprocess.PIPE, text=True)
        time.sleep(1.0)   # its start-up (imports) is over before the run begins
    model = cosim.check(DIAGRAM, [f"simulation.stop_time={stop_time!r}"])
    summary = run_diagram(model, str(trace), live=address)
    if proc is not None:
        out, _ = proc.communicate(timeout=60)
        counts["messages"] = int(out.strip() or 0)
    return summary.result.wall_time, counts["messages"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stop-time", type=float, default=10.0)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--pace-time", type=float, default=20.0)
    ap.add_argument("--client", type=int, help=argparse.SUPPRESS)   # the client process
    a = ap.parse_args()
    if a.client:
        counts = {"messages": 0}
        client(a.client, counts)
        print(counts["messages"])
        return
    with tempfile.TemporaryDirectory() as tmp:
        trace = Path(tmp) / "t.mcap"
        timed_run(trace, 1.0, False)   # warm-up: imports, caches
        plain, live, received = [], [], []
        for _ in range(a.repeat):
            plain.append(timed_run(trace, a.stop_time, False)[0])
            w, n = timed_run(trace, a.stop_time, True)
            live.append(w)
            received.append(n)
        p, l_ = statistics.median(plain), statistics.median(live)
        print(f"{DIAGRAM.name}, {a.stop_time:g} s simulated, trace written, {a.repeat} runs "
              f"each, alternating (load average {os.getloadavg()[0]:.1f} on "
              f"{os.cpu_count()} cores):")
        print(f"  plain run        median {p:7.3f} s, min {min(plain):7.3f} s   "
              f"({', '.join(f'{x:.3f}' for x in plain)})")
        print(f"  --live, 1 client median {l_:7.3f} s, min {min(live):7.3f} s   "
              f"({', '.join(f'{x:.3f}' for x in live)}); the client received "
              f"{statistics.median(received):.0f} messages a run")
        print(f"  ratio live / plain: {l_ / p:.3f}x of the medians, {min(live) / min(plain):.3f}x "
              f"of the minima (target <= 1.3x)")

        model = cosim.check(DEMO, [f"simulation.stop_time={a.pace_time!r}"])
        sim = Simulation(model)
        pacer = Pacer(model.spec.simulation.step, 1, 1.0)   # what --realtime 1 adds
        sim.add_recorder(pacer)
        result = sim.run()
        end = time.perf_counter()
        err = (end - pacer.started) - result.t_end
        print(f"--realtime 1 on {DEMO.name}, {result.t_end:g} s simulated: {end - pacer.started:.3f} s "
              f"of wall time from the first step to the end; pacing error {err * 1e3:+.1f} ms "
              f"({err / result.t_end * 100:+.3f} %); the run's wall time with its "
              f"initialisation {result.wall_time:.3f} s")

if __name__ == "__main__":
    main()
