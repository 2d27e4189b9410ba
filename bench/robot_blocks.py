"""Robot blocks: per-step cost of each block, and the whole RAC-AFC-KF diagram against a
hand-written loop of the same math, measured in one run.

The hand loop uses the same block objects (their own equations), wired by hand with plain
lists, in a hard-coded order, with the Bogacki-Shampine stages written out and the ideal
AFC loop solved by a hand-written chord-Newton update (Jacobian taken once): what one would
write without an engine. It skips what a person would know to skip (blocks whose inputs are
held during solver stages). Both runs are checked to agree.

    python bench/robot_blocks.py [--stop-time 10]
"""
from __future__ import annotations

import argparse
import sys
import time
import timeit
from pathlib import Path

import numpy as np

import cosim
from cosim import Simulation
from cosim.instance import make_context  # the hand loop seeds its blocks exactly as the engine does

ROOT = Path(__file__).resolve().parents[1]
DIAGRAM = ROOT / "diagrams" / "paper" / "rac_afc_kf_constant.yaml"
WIRES = [  # (src block, src port, dst block, dst port): the diagram's connections, by hand
    # (blocks by their name inside the robot/controller subsystem: robot.plant -> plant)
    ("ref", "pose", "rac", "pose_ref"), ("ref", "velocity", "rac", "vel_ref"),
    ("ref", "accel", "rac", "acc_ref"), ("motor", "tau", "plant", "torque"),
    ("plant", "wheel_speed", "motor", "omega"), ("dist", "torque", "plant", "disturbance"),
    ("rac", "torque", "afc", "torque_cmd"), ("afc", "current_cmd", "motor", "command"),
    ("motor", "tau", "afc", "torque_meas"), ("plant", "wheel_accel", "afc", "wheel_accel"),
    ("plant", "wheel_angle", "enc", "wheel_angle"), ("enc", "speed", "odo", "wheel_speed"),
    ("plant", "pose", "lrf", "pose"), ("plant", "pose", "cam", "pose"),
    ("lrf", "x_measured", "meas", "lrf_x"), ("odo", "pose", "meas", "odometry_pose"),
    ("cam", "pose_measured", "meas", "camera_pose"), ("odo", "body_velocity", "kf", "u"),
    ("odo", "body_velocity", "vel", "body_velocity"), ("meas", "z", "kf", "z"),
    ("kf", "pose", "rac", "pose"), ("kf", "pose", "vel", "pose"),
    ("vel", "velocity", "rac", "velocity"),
]


def short(name: str) -> str:
    return name.rsplit(".", 1)[-1]


def hand_blocks(stop: float):
    """The diagram's blocks (parameters from the YAML), bound by hand."""
    model = cosim.check(cosim.load(DIAGRAM, [f"simulation.stop_time={stop}"]))
    sim = model.spec.simulation
    B = {short(n): node.block for n, node in model.nodes.items()}
    for n, node in model.nodes.items():
        for p, size in node.out_sizes.items():
            setattr(B[short(n)], p, [0.0] * size)
        for p, port in node.inputs.items():
            setattr(B[short(n)], p, [port.default] * node.in_sizes[p])
        B[short(n)].x = [0.0] * node.n_states
    for s, sp, d, dp in WIRES:
        setattr(B[d], dp, getattr(B[s], sp))
    for n, node in model.nodes.items():   # seeded by the full name, as the engine does
        B[short(n)].initialize(make_context(sim.step, sim.step * node.period, stop, sim.seed, n))
    return B, model


def hand_loop(stop: float) -> tuple[float, list]:
    B, model = hand_blocks(stop)
    h = model.spec.simulation.step
    n = model.n_steps
    ref, dist, motor, plant, rac, afc = (B[k].output for k in ("ref", "dist", "motor", "plant",
                                                               "rac", "afc"))
    sensors = [B[k].output for k in ("enc", "odo", "lrf", "cam", "meas", "kf", "vel")]
    updates = [B[k].update for k in ("enc", "odo", "lrf", "cam", "kf")]
    deriv = B["plant"].derivatives
    x = B["plant"].x
    tear = B["afc"].current_cmd
    tol = model.spec.simulation.loops.tolerance
    jinv: list = []

    def sweep(t):
        motor(t)
        plant(t)
        afc(t)

    def loop(t):
        z = tear[:]
        sweep(t)
        g = tear[:]
        if max(abs(a - b) for a, b in zip(z, g)) <= tol * max(1.0, max(abs(v) for v in g)):
            return
        if not jinv:  # the loop is linear: one Jacobian, by central differences
            J = np.empty((2, 2))
            for j in range(2):
                eps = 1e-4 * max(1.0, abs(z[j]))
                cols = []
                for sgn in (1.0, -1.0):
                    zj = list(z)
                    zj[j] += sgn * eps
                    tear[:] = zj
                    sweep(t)
                    cols.append(np.array(tear))
                J[:, j] = (cols[0] - cols[1]) / (2 * eps)
            jinv.extend(np.linalg.inv(np.eye(2) - J).tolist())
        for _ in range(50):
            r0, r1 = g[0] - z[0], g[1] - z[1]
            z = [z[0] + jinv[0][0] * r0 + jinv[0][1] * r1, z[1] + jinv[1][0] * r0 + jinv[1][1] * r1]
            tear[:] = z
            sweep(t)
            g = tear[:]
            if max(abs(a - b) for a, b in zip(z, g)) <= tol * max(1.0, max(abs(v) for v in g)):
                return

    def stage(t):
        ref(t)
        dist(t)
        rac(t)
        loop(t)

    t0 = time.perf_counter()
    for k in range(n + 1):
        t = k * h
        ref(t)
        dist(t)
        plant(t)
        for f in sensors:
            f(t)
        rac(t)
        loop(t)
        if k == n:
            break
        for f in updates:
            f(t)
        x0 = x[:]
        k1 = deriv(t)
        x[:] = [a + h * (0.5 * p) for a, p in zip(x0, k1)]
        stage(t + 0.5 * h)
        k2 = deriv(t + 0.5 * h)
        x[:] = [a + h * (0.75 * q) for a, q in zip(x0, k2)]
        stage(t + 0.75 * h)
        k3 = deriv(t + 0.75 * h)
        x[:] = [a + h * (2 / 9 * p + 1 / 3 * q + 4 / 9 * r) for a, p, q, r in zip(x0, k1, k2, k3)]
    return time.perf_counter() - t0, list(B["plant"].pose)


def engine(stop: float, extra=()) -> tuple[float, list]:
    model = cosim.check(cosim.load(DIAGRAM, [f"simulation.stop_time={stop}", *extra]))
    sim = Simulation(model)
    t0 = time.perf_counter()
    sim.run()
    return time.perf_counter() - t0, list(sim.buffer("robot.plant", "pose"))


FADING = ["controller.kf.covariance=fading_memory"]   # today's eq 35 form before issue 12


def block_costs(extra=()) -> list[tuple[str, float]]:
    """us per call of each robot block's per-step methods, at a state reached by a short run."""
    model = cosim.check(cosim.load(DIAGRAM, ["simulation.stop_time=2", *extra]))
    sim = Simulation(model)
    sim.run()
    blk = {short(n): node.block for n, node in model.nodes.items()}
    fz = cosim.check(cosim.load(ROOT / "diagrams" / "roundabout_rac_afc_kf.yaml",
                        ["simulation.stop_time=0.01"])) \
        if (ROOT / "diagrams" / "roundabout_rac_afc_kf.yaml").exists() else None
    rows = []

    def cost(label, fn, number=20000):
        rows.append((label, min(timeit.repeat(fn, number=number, repeat=3)) / number * 1e6))
    cost("plant output", lambda: blk["plant"].output(1.0))
    cost("plant derivatives", lambda: blk["plant"].derivatives(1.0))
    cost("rac output", lambda: blk["rac"].output(1.0))
    cost("afc output", lambda: blk["afc"].output(1.0))
    cost("kf update", lambda: blk["kf"].update(1.0), 2000)
    cost("kf output", lambda: blk["kf"].output(1.0))
    fm = cosim.check(cosim.load(DIAGRAM, ["simulation.stop_time=2", *FADING]))
    Simulation(fm).run()
    kf_fm = fm.nodes["controller.kf"].block
    cost("kf update (fading_memory)", lambda: kf_fm.update(1.0), 2000)
    if fz is not None and "controller.fuzzy" in fz.nodes:
        s2 = Simulation(fz)
        s2.run()
        f = fz.nodes["controller.fuzzy"].block
        cost("fuzzy output", lambda: f.output(1.0))
    else:
        from blocks.control.fuzzy_inertia import FuzzyInertia
        from cosim.testing import harness
        f = harness(FuzzyInertia, {}, inputs={"phi": [0.01]})
        cost("fuzzy output", lambda: f.output(1.0))
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stop-time", type=float, default=10.0)
    args = ap.parse_args(argv)
    for label, us in block_costs():
        print(f"{label:<26} {us:8.2f} us/call")
    t_hand, pose_hand = hand_loop(args.stop_time)
    t_eng, pose_eng = engine(args.stop_time)
    n = int(round(args.stop_time / 1e-3))
    diff = max(abs(a - b) for a, b in zip(pose_hand, pose_eng))
    print(f"RAC-AFC-KF diagram, {n} steps: hand loop {t_hand / n * 1e6:.1f} us/step, engine "
          f"{t_eng / n * 1e6:.1f} us/step, ratio {t_eng / t_hand:.2f}x (target <= 2.0x); "
          f"final pose difference {diff:.1e} m")
    t_fm, _ = engine(args.stop_time, FADING)
    print(f"RAC-AFC-KF diagram, engine: adaptive KF {t_eng / n * 1e6:.1f} us/step, "
          f"fading_memory KF {t_fm / n * 1e6:.1f} us/step")
    return 0 if diff < 1e-9 else 1


if __name__ == "__main__":
    sys.exit(main())
