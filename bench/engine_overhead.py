"""Engine overhead: a 6-block robot tracking diagram against a hand-written loop.

Diagram (1 ms step, 60 s, RK4, recording off): a reference point moving on a circle (two
sine blocks: position and velocity), the error computation (sum), a look-ahead tracking
controller, a gain, and a unicycle plant integrated with RK4, the controller re-evaluated
at every RK4 stage (Simulink's minor steps). The hand loop does the same math in plain
Python; both results are checked equal. Then the same run recording every signal to MCAP,
and a 10x longer run's peak memory against the short run's (each in a fresh process).

    python bench/engine_overhead.py [--stop-time 60] [--skip-memory]
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import cosim
from cosim import Block, Param, Port, Registry, Simulation
from cosim.block import Kernel

R, W, L, K = 2.0, 0.5, 0.2, 3.0
FAST = True  # the bench's own blocks use the contract's fast style (closures); see main()


def unicycle_output(t, p, x, z, u, y):
    """Kernel form (bench/accelerated.py compiles it): pose and look-ahead point."""
    pose, point = y
    pose[0], pose[1], pose[2] = x[0], x[1], x[2]
    point[0] = x[0] + p[0] * math.cos(x[2])
    point[1] = x[1] + p[0] * math.sin(x[2])


def unicycle_derivatives(t, p, x, z, u, dx):
    v = u[0][0]
    dx[0] = v * math.cos(x[2])
    dx[1] = v * math.sin(x[2])
    dx[2] = u[0][1]


def tracker_output(t, p, x, z, u, y):
    """Kernel form: [v, w] = J(phi)^-1 (v_ref + k e)."""
    e, vr, pose = u
    ux = vr[0] + p[0] * e[0]
    uy = vr[1] + p[0] * e[1]
    c, s = math.cos(pose[2]), math.sin(pose[2])
    y[0][0] = c * ux + s * uy
    y[0][1] = (-s * ux + c * uy) / p[1]


class Unicycle(Block):
    """Unicycle x' = v cos phi, y' = v sin phi, phi' = w; look-ahead point P at distance l.

    Inputs:
        u [2] (any): [v, w]
    Outputs:
        pose [3] (any): [x, y, phi]
        point [2] (any): look-ahead point P
    """

    inputs = (Port("u", size=2, feedthrough=False),)
    outputs = (Port("pose", size=3), Port("point", size=2))
    params = (Param("l", kind="float", default=L, doc="look-ahead distance"),
              Param("x0", kind="vector", default=[R + 0.3, -0.2, 1.2], size=3, doc="initial pose"))
    n_states = 3
    kernel = Kernel(output=unicycle_output, derivatives=unicycle_derivatives)

    def initialize(self, ctx):
        self.x[:] = self.x0
        self.use_kernel([self.l], interpreted=False)      # the accelerated mode's form
        if FAST:
            self.output, self.derivatives = self._fast()

    def _fast(self):
        """The same math as closures over the port lists (the contract's fast style)."""
        x, u, pose, point, l = self.x, self.u, self.pose, self.point, self.l
        cos, sin = math.cos, math.sin

        def output(t):
            px, py, phi = x
            pose[0] = px
            pose[1] = py
            pose[2] = phi
            point[0] = px + l * cos(phi)
            point[1] = py + l * sin(phi)

        def derivatives(t):
            v = u[0]
            phi = x[2]
            return (v * cos(phi), v * sin(phi), u[1])
        return output, derivatives

    def output(self, t):
        x, y, phi = self.x
        self.pose[0] = x
        self.pose[1] = y
        self.pose[2] = phi
        self.point[0] = x + self.l * math.cos(phi)
        self.point[1] = y + self.l * math.sin(phi)

    def derivatives(self, t):
        v, w = self.u
        phi = self.x[2]
        return (v * math.cos(phi), v * math.sin(phi), w)


class Tracker(Block):
    """Look-ahead tracking: u_P = v_ref + k e, [v, w] = J(phi)^-1 u_P.

    Inputs:
        e [2] (any): point error
        vref [2] (any): reference velocity
        pose [3] (any): plant pose
    Outputs:
        cmd [2] (any): [v, w]
    """

    inputs = (Port("e", size=2), Port("vref", size=2), Port("pose", size=3))
    outputs = (Port("cmd", size=2),)
    params = (Param("k", kind="float", default=K,
                    doc="gain"), Param("l", kind="float", default=L, doc="look-ahead"))
    kernel = Kernel(output=tracker_output)

    def initialize(self, ctx):
        self.use_kernel([self.k, self.l], interpreted=False)
        if FAST:
            self.output = self._fast()

    def _fast(self):
        e, vr, pose, cmd, k, l = self.e, self.vref, self.pose, self.cmd, self.k, self.l
        cos, sin = math.cos, math.sin

        def output(t):
            phi = pose[2]
            ux = vr[0] + k * e[0]
            uy = vr[1] + k * e[1]
            c, s = cos(phi), sin(phi)
            cmd[0] = c * ux + s * uy
            cmd[1] = (-s * ux + c * uy) / l
        return output

    def output(self, t):
        e, vr = self.e, self.vref
        phi = self.pose[2]
        ux = vr[0] + self.k * e[0]
        uy = vr[1] + self.k * e[1]
        c, s = math.cos(phi), math.sin(phi)
        self.cmd[0] = c * ux + s * uy
        self.cmd[1] = (-s * ux + c * uy) / self.l


DIAGRAM = f"""
name: engine-overhead
simulation: {{step: 0.001, stop_time: 60, solver: rk4}}
blocks:
  ref: {{type: sine, params: {{amplitude: [{R}, {R}], frequency: [{W}, {W}], phase: [1.5707963267948966, 0]}}}}
  vref: {{type: sine, params: {{amplitude: [{R * W}, {R * W}], frequency: [{W}, {W}], phase: [3.141592653589793, 1.5707963267948966]}}}}
  err: {{type: sum, params: {{signs: "+-"}}}}
  ctrl: {{type: tracker}}
  act: {{type: gain, params: {{k: 1.0}}}}
  plant: {{type: unicycle}}
connections:
  - ref.y -> err.u1
  - plant.point -> err.u2
  - err.y -> ctrl.e
  - vref.y -> ctrl.vref
  - plant.pose -> ctrl.pose
  - ctrl.cmd -> act.u
  - act.y -> plant.u
record: {{signals: all}}
"""


def registry() -> Registry:
    return cosim.default_registry().extended({"tracker": Tracker, "unicycle": Unicycle})


CLOCK = time.process_time  # CPU time of this process: less disturbed by other load than wall time


def hand_loop(n: int, h: float) -> list[float]:
    """The same math in plain Python: RK4 with the whole diagram evaluated at each stage."""
    cos, sin = math.cos, math.sin
    x, y, phi = R + 0.3, -0.2, 1.2
    ph_c = 1.5707963267948966
    ph_v = 3.141592653589793

    def control(t, x, y, phi):
        rx, ry = R * sin(W * t + ph_c), R * sin(W * t)
        vx, vy = R * W * sin(W * t + ph_v), R * W * sin(W * t + ph_c)
        c, s = cos(phi), sin(phi)
        ex, ey = rx - (x + L * c), ry - (y + L * s)
        ux, uy = vx + K * ex, vy + K * ey
        return (c * ux + s * uy) * 1.0, ((-s * ux + c * uy) / L) * 1.0

    for k in range(n):
        t = k * h
        v, w = control(t, x, y, phi)
        k1 = (v * cos(phi), v * sin(phi), w)
        hh = 0.5 * h
        x2, y2, p2 = x + hh * k1[0], y + hh * k1[1], phi + hh * k1[2]
        v, w = control(t + hh, x2, y2, p2)
        k2 = (v * cos(p2), v * sin(p2), w)
        x3, y3, p3 = x + hh * k2[0], y + hh * k2[1], phi + hh * k2[2]
        v, w = control(t + hh, x3, y3, p3)
        k3 = (v * cos(p3), v * sin(p3), w)
        x4, y4, p4 = x + h * k3[0], y + h * k3[1], phi + h * k3[2]
        v, w = control(t + h, x4, y4, p4)
        k4 = (v * cos(p4), v * sin(p4), w)
        h6 = h / 6.0
        x = x + h6 * (k1[0] + 2.0 * (k2[0] + k3[0]) + k4[0])
        y = y + h6 * (k1[1] + 2.0 * (k2[1] + k3[1]) + k4[1])
        phi = phi + h6 * (k1[2] + 2.0 * (k2[2] + k3[2]) + k4[2])
    return [x, y, phi]


def engine_run(stop: float, trace: str | None = None):
    model = cosim.check(cosim.loads(DIAGRAM, "engine-overhead.yaml",
                                    [f"simulation.stop_time={stop}"]), registry=registry())
    if trace:  # wall time: the trace writer works in a second process
        t0, c0 = time.perf_counter(), CLOCK()
        summary = cosim.run(model, trace)
        summary.main_cpu = CLOCK() - c0
        return time.perf_counter() - t0, summary, model
    sim = Simulation(model)
    t0 = CLOCK()
    sim.run()
    dt = CLOCK() - t0
    return dt, list(sim.buffer("plant", "pose")), model


def peak_rss_child(stop: float) -> float:
    code = ("import resource, sys; sys.path.insert(0, %r); import engine_overhead as e; "
            "import tempfile, os; d = tempfile.mkdtemp(); e.engine_run(%r, os.path.join(d, 't.mcap')); "
            "r = resource; print(r.getrusage(r.RUSAGE_SELF).ru_maxrss, "
            "r.getrusage(r.RUSAGE_CHILDREN).ru_maxrss)" %
            (os.path.dirname(os.path.abspath(__file__)), stop))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    main_kb, writer_kb = (float(v) for v in out.stdout.strip().splitlines()[-1].split())
    return main_kb / 1024.0, writer_kb / 1024.0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stop-time", type=float, default=60.0)
    ap.add_argument("--skip-memory", action="store_true")
    args = ap.parse_args(argv)
    h, stop = 1e-3, args.stop_time
    n = int(round(stop / h))
    blocks = 6
    t0 = CLOCK()
    hand = hand_loop(n, h)
    t_hand = CLOCK() - t0
    global FAST
    FAST = False
    t_plain, pose_plain, _ = engine_run(stop)
    FAST = True
    t_eng, pose, _ = engine_run(stop)
    diff = max(abs(a - b) for a, b in zip(hand, pose))
    diff_plain = max(abs(a - b) for a, b in zip(hand, pose_plain))
    print(f"steps: {n}, blocks: {blocks}")
    print(f"hand loop : {t_hand / n * 1e6:8.2f} us/step")
    print(f"engine    : {t_eng / n * 1e6:8.2f} us/step, "
          f"{t_eng / n / blocks * 1e6:.2f} us/block-step")
    print(f"ratio engine/hand: {t_eng / t_hand:.2f}x (target <= 2.0x); "
          f"max |pose difference| {diff:.2e}")
    print(f"  (the bench's two robot blocks written as plain methods instead of closures: "
          f"{t_plain / t_hand:.2f}x, difference {diff_plain:.2e})")
    diff = max(diff, diff_plain)
    if diff > 1e-9:
        print("RESULTS DIFFER", file=sys.stderr)
        return 1
    with tempfile.TemporaryDirectory() as d:
        t_rec, summary, _ = engine_run(stop, os.path.join(d, "bench.mcap"))
        size = os.path.getsize(os.path.join(d, "bench.mcap"))
    model = cosim.check(cosim.loads(DIAGRAM, "engine-overhead.yaml",
                                    [f"simulation.stop_time={stop}"]), registry=registry())
    sim = Simulation(model)
    t0, c0 = time.perf_counter(), CLOCK()
    sim.run()
    t_norec, c_norec = time.perf_counter() - t0, CLOCK() - c0
    print(f"recording every signal ({summary.channels} channels, {size / 1e6:.1f} MB): "
          f"{t_rec / n * 1e6:.2f} us/step, wall-time ratio to no recording {t_rec / t_norec:.2f}x "
          f"(target <= 1.3x); simulation process CPU ratio {summary.main_cpu / c_norec:.2f}x "
          f"(the writer process encodes on the other core)")
    if not args.skip_memory:
        (short, short_w), (long_, long_w) = peak_rss_child(stop / 10), peak_rss_child(stop)
        print(f"peak RSS, simulation process: {stop / 10:g} s run {short:.1f} MB, {stop:g} s run "
              f"{long_:.1f} MB, ratio {long_ / short:.3f} (target <= 1.10); trace writer: "
              f"{short_w:.1f} MB and {long_w:.1f} MB, ratio {long_w / short_w:.3f}")
    print(json.dumps({"ratio": t_eng / t_hand, "record_ratio": t_rec / t_norec}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
