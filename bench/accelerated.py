"""Accelerated against interpreted mode on the paper's diagrams, in one run.

First the engine bench's robot loop (bench/engine_overhead.py: 6 blocks, RK4, 1 ms; its two
robot blocks in kernel form here): the engine interpreted, accelerated, and the bench's hand
loop of the same math compiled by numba (the same function the engine bench runs as plain
Python), with the accelerated/hand ratio (target <= 3x).

Then for RAC, RAC-AFC and RAC-AFC-KF and the motor-FMU RAC-AFC diagrams (co-simulation and
model exchange; 64 s, 1 ms, bs3, recording off): microseconds per step
interpreted and accelerated (the compile excluded: it is timed apart), their ratio, the
compile time cold (an empty cache directory) and cached (a second process would load the
same file; here a second build in this process, with numba's on-disk cache), and the
largest difference of the final plant pose between the modes.

Then a Monte Carlo sweep (``--runs`` repeats over the seed of RAC-AFC-KF with noisy
sensors, ``--sweep-time`` s each, 2 workers): wall time interpreted against
``cosim sweep --accelerated`` with an empty cache (compile included) and again with the
cache filled; the metrics agree to 1e-12 relative.

    python bench/accelerated.py [--stop-time 64] [--only paper/rac_afc_kf_constant] [--runs 100]
                                [--markdown docs/measured/accelerated.md]
"""
from __future__ import annotations

import argparse
import os
import tempfile
import time
import sys
from pathlib import Path

import cosim
from cosim.accel import AcceleratedSimulation

ROOT = Path(__file__).resolve().parents[1]
LINES: list[str] = []


def say(text: str) -> None:
    """Print a result line and keep it for --markdown."""
    print(text, flush=True)
    LINES.append(text)


def write_markdown(path: str, argv: list[str]) -> None:
    """The run's lines as a page docs/accelerated.md links to (regenerated, never typed)."""
    load = os.getloadavg()
    text = ["# bench/accelerated.py: the last recorded run", "",
            f"`python bench/accelerated.py {' '.join(argv)}` on a {os.cpu_count()}-core "
            f"machine, load average at the end {load[0]:.2f} / {load[1]:.2f} / {load[2]:.2f} "
            "(1 / 5 / 15 min). Ratios are within this run; absolute times vary between runs.",
            "", "```", *LINES, "```", ""]
    Path(path).write_text("\n".join(text), encoding="utf-8")
sys.path.insert(0, str(Path(__file__).resolve().parent))
CASES = ("paper/rac_constant", "paper/rac_afc_constant", "paper/rac_afc_kf_constant",
         "fmu/rac_afc_harmonic_motor_fmu", "fmu/rac_afc_harmonic_motor_fmu_me")


def robot_loop(stop: float, repeats: int = 3) -> None:
    """The engine bench's diagram: interpreted, accelerated, and its hand loop under numba.
    Per step: the marginal cost between a ``stop`` and a ``stop / 10`` run (set-up and
    compile cancel out), best of ``repeats``."""
    import numba
    import engine_overhead as eo

    h = 1e-3

    def model(t):
        return cosim.check(cosim.loads(eo.DIAGRAM, "engine-overhead.yaml",
                                       [f"simulation.stop_time={t}", "record.enabled=false"]),
                           registry=eo.registry())

    def wall(t, accelerated):
        sim = AcceleratedSimulation(model(t), announce=False) if accelerated \
            else cosim.Simulation(model(t))
        t0 = time.perf_counter()
        sim.run()
        assert not accelerated or sim.accelerated, sim.warnings
        return time.perf_counter() - t0, sim

    hand = numba.njit(eo.hand_loop)
    hand(10, h)                                   # compile
    n, n0 = int(round(stop / h)), int(round(stop / 10 / h))
    best = {"interpreted": 1e9, "accelerated": 1e9, "hand": 1e9}
    for _ in range(repeats):
        for name, acc in (("interpreted", False), ("accelerated", True)):
            long_, sim = wall(stop, acc)
            short, _ = wall(stop / 10, acc)
            best[name] = min(best[name], (long_ - short) / (n - n0))
        t0 = time.perf_counter()
        pose = hand(n, h)
        t1 = time.perf_counter()
        hand(n0, h)
        best["hand"] = min(best["hand"], ((t1 - t0) - (time.perf_counter() - t1)) / (n - n0))
        if name == "accelerated":
            diff = max(abs(a - b) for a, b in zip(pose, sim.buffer("plant", "pose")))
    ti, ta, th = (best[k] * 1e6 for k in ("interpreted", "accelerated", "hand"))
    say(f"robot loop ({n} steps, 6 blocks, rk4; marginal us/step, best of {repeats}): "
          f"interpreted {ti:.2f}, accelerated {ta:.3f}, numba hand loop {th:.3f}: "
          f"accelerated/hand {ta / th:.2f}x (target <= 3x), interpreted/accelerated "
          f"{ti / ta:.1f}x; max |pose difference| {diff:.1e}")


def timed(path: str, stop: float, accelerated: bool):
    """(wall seconds without the compile, compile seconds, final plant pose, simulation)."""
    model = cosim.check(path, [f"simulation.stop_time={stop}", "record.enabled=false"])
    sim = (AcceleratedSimulation(model, announce=False) if accelerated
           else cosim.Simulation(model))
    pose = sim.buffer("robot.plant", "pose")
    res = sim.run()
    compile_s = getattr(sim, "compile_time", 0.0)
    return res.wall_time - compile_s, compile_s, list(pose), sim, res.steps


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stop-time", type=float, default=64.0)
    ap.add_argument("--only", action="append")
    ap.add_argument("--runs", type=int, default=100, help="Monte Carlo runs (0: none)")
    ap.add_argument("--sweep-time", type=float, default=10.0)
    ap.add_argument("--markdown", help="also write the results to this Markdown file")
    args = ap.parse_args()
    os.environ["COSIM_ACCEL_CACHE"] = tempfile.mkdtemp(prefix="cosim-accel-bench-")
    robot_loop(min(args.stop_time, 60.0))
    say("per step: the marginal cost between a full and a 1/10 run (set-up cancels out); "
          "whole: the full run's wall time ratio, set-up included (compile excluded)")
    say(f"{'diagram':<36} {'interp us/step':>14} {'accel us/step':>13} {'ratio':>7} "
          f"{'whole':>6} {'compile cold s':>14} {'cached s':>9} {'max |dpose|':>11}")
    stop = args.stop_time
    for case in args.only or CASES:
        path = str(ROOT / "diagrams" / f"{case}.yaml")
        wi, _, pi, _, n = timed(path, stop, False)
        wi0, _, _, _, n0 = timed(path, stop / 10, False)
        _, cold, _, _, _ = timed(path, 0.01, True)
        wa, cached, pa, sim, _ = timed(path, stop, True)
        wa0, _, _, _, _ = timed(path, stop / 10, True)
        assert sim.accelerated, f"{case} did not compile: {sim.warnings}"
        ti, ta = (wi - wi0) / (n - n0) * 1e6, (wa - wa0) / (n - n0) * 1e6
        dmax = max(abs(a - b) for a, b in zip(pi, pa))
        say(f"{case:<36} {ti:14.2f} {ta:13.3f} {ti / ta:7.1f} {wi / wa:6.1f} {cold:14.2f} "
              f"{cached:9.2f} {dmax:11.2e}")

    drift("paper/rac_afc_kf_constant", stop)
    startup("paper/rac_afc_kf_constant")
    if args.runs:
        sweep(args.runs, args.sweep_time)
    if args.markdown:
        write_markdown(args.markdown, sys.argv[1:])


def drift(case: str, stop: float) -> None:
    """The RAC-AFC-KF poses of the two modes over a long run, with the encoder's 2000
    pulses/rev and with its quantisation all but switched off (2^30 pulses/rev): the cause
    docs/accelerated.md names for their drift (a 1e-17 difference of filterpy's BLAS
    products, turned into whole pulses by the quantisation in the loop)."""
    path = str(ROOT / "diagrams" / f"{case}.yaml")
    for pulses in (2000, 2 ** 30):
        sets = [f"simulation.stop_time={stop}", "record.enabled=false",
                f"robot.enc.pulses_per_rev={pulses}"]
        pose = {}
        for acc in (False, True):
            model = cosim.check(path, sets)
            sim = AcceleratedSimulation(model, announce=False) if acc else cosim.Simulation(model)
            buf = sim.buffer("robot.plant", "pose")
            sim.run()
            pose[acc] = list(buf)
        d = max(abs(a - b) for a, b in zip(pose[False], pose[True]))
        say(f"drift ({case}, {stop:g} s): encoder {pulses} pulses/rev: final pose differs by "
            f"{d:.2e} between the modes")


def startup(case: str, repeats: int = 3) -> None:
    """A second run's start: `cosim run` of a 10 ms run in a fresh process, interpreted and
    accelerated with the cache filled (best of ``repeats``): the difference is numba's import
    and the cached module's load."""
    import subprocess
    path = str(ROOT / "diagrams" / f"{case}.yaml")
    out = tempfile.mkdtemp(prefix="cosim-accel-start-")
    wall = {}
    for mode in ("accelerated", "interpreted", "accelerated"):   # the first fills the cache
        best = float("inf")
        for _ in range(repeats):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "cosim", "run", path, "-o", f"{out}/t.mcap",
                            "--set", "simulation.stop_time=0.01", "--set",
                            f"simulation.mode={mode}"], check=True, capture_output=True)
            best = min(best, time.perf_counter() - t0)
        wall[mode] = best
    say(f"second run's start ({case}, 10 ms run, fresh process, best of {repeats}): "
          f"interpreted {wall['interpreted']:.2f} s, accelerated (cached) "
          f"{wall['accelerated']:.2f} s: {wall['accelerated'] - wall['interpreted']:+.2f} s "
          f"(target within 1 s)")


SWEEP = """
name: bench_mc
diagram: {diagram}
set: {{simulation.stop_time: {stop}, robot.lrf.noise_std: [0.02],
       robot.cam.noise_std: [0.05, 0.05, 0.02]}}
repeat: {runs}
seed: 1
metrics:
  kf_plant_mm: 1e3 * mean(hypot(robot.plant.pose[0] - controller.kf.pose[0],
                                robot.plant.pose[1] - controller.kf.pose[1]))
"""


def sweep(runs: int, stop: float) -> None:
    """`cosim sweep` in a fresh process each time (this one has compiled the diagram for the
    table already), the compile cache empty for the first accelerated sweep."""
    import subprocess
    work = Path(tempfile.mkdtemp(prefix="cosim-accel-sweep-"))
    env = {**os.environ, "COSIM_ACCEL_CACHE": str(work / "cache")}
    spec = work / "mc.yaml"
    spec.write_text(SWEEP.format(diagram=ROOT / "diagrams/paper/rac_afc_kf_constant.yaml",
                                 stop=stop, runs=runs))
    wall, tables = {}, {}
    for name, flag in (("interpreted", []), ("cold", ["--accelerated"]),
                       ("cached", ["--accelerated"])):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "cosim", "sweep", str(spec), "-o",
                        str(work / name), "-q", "--workers", "2", *flag], env=env, check=True,
                       capture_output=True)
        wall[name] = time.perf_counter() - t0
        rows = (work / name / "results.csv").read_text().splitlines()[1:]
        tables[name] = [float(r.split(",")[2]) for r in rows]
    worst = max(abs(a - b) / abs(a) for a, b in zip(tables["interpreted"], tables["cached"]))
    say(f"Monte Carlo sweep, {runs} runs of {stop:g} s (RAC-AFC-KF, noisy sensors, 2 "
          f"workers): interpreted {wall['interpreted']:.1f} s, accelerated "
          f"{wall['cold']:.1f} s with the compile, {wall['cached']:.1f} s cached: "
          f"{wall['interpreted'] / wall['cached']:.1f}x; metrics differ by {worst:.1e} "
          f"relative at most")


if __name__ == "__main__":
    main()