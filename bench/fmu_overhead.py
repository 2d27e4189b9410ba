"""Overhead of the ``fmu`` block against driving the same FMU straight through fmpy.

The DC motor FMU (co-simulation, FMI 2.0), 60 s at 1 ms (60 000 steps), inputs changing
every step. Loop A: the block's output(t) + update(t) per step (as the master calls them).
Loop B, in the same run: fmi2SetReal / fmi2GetReal / fmi2DoStep straight on the fmpy
object's raw ctypes functions (``fmu._functions``, prototyped by fmpy) with preallocated
buffers. Prints us per step and the ratio (target <= 1.3x). Loop C, for reference: the same
calls through unprototyped pointers with pre-built ctypes arguments, the technique the block
uses per step (fmpy's argtype conversion costs more than these small C functions), i.e. the
floor for any Python driver. Loop D: the block with ``isolate: process`` (the FMU in a
child process, shared-memory counters with a bounded spin, cosim.fmu.handshake): us per
step and the added cost against loop A (target <= 10 us added); loop E the same with
``spin: 0`` (every command wakes the peer through the pipe, the previous protocol).
Last, the per-run cost of a short diagram with the motor FMU as a sweep worker runs it, with
and without instance reuse (``cosim.fmu.api.reusing``: the library loaded and the
component instantiated once, fmiReset between runs). ``--load N`` repeats D and E with N busy processes running (a loaded machine). Prints the
load average. Builds fmus/dc_motor/build/dc_motor.fmu if needed.

    .venv/bin/python bench/fmu_overhead.py [--steps N] [--repeat R] [--load N]
"""
from __future__ import annotations

import argparse
import ctypes
import math
import os
import shutil
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run_block(fmu: Path, steps: int, h: float, isolate: str = "none",
              spin: float | None = None) -> float:
    from cosim.fmu.block import FmuBlock
    from cosim.testing import harness

    command, omega = [0.0, 0.0], [0.0, 0.0]
    b = harness(FmuBlock, {"path": str(fmu), "kind": "cs", "start": {"tau_i": 0.01},
                           "isolate": isolate, **({} if spin is None else {"spin": spin})},
                inputs={"command": command, "omega": omega}, step=h, stop_time=steps * h)
    out, upd = b.output, b.update
    t0 = time.perf_counter()
    for n in range(steps):
        t = n * h
        command[0] = command[1] = math.sin(t)
        omega[0] = omega[1] = 0.5 * t
        out(t)
        upd(t)
    dt = time.perf_counter() - t0
    b.terminate()
    return dt


def run_direct(fmu: Path, steps: int, h: float, prototyped: bool = True) -> float:
    import fmpy
    from fmpy.fmi2 import FMU2Slave

    md = fmpy.read_model_description(str(fmu))
    unzip = Path(tempfile.mkdtemp(prefix="bench-fmu-"))
    fmpy.extract(str(fmu), str(unzip))
    try:
        s = FMU2Slave(guid=md.guid, unzipDirectory=str(unzip),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="direct")
        s.instantiate()
        s.setReal([md.modelVariables[[v.name for v in md.modelVariables].index("tau_i")]
                   .valueReference], [0.01])
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        vr = {v.name: v.valueReference for v in md.modelVariables}
        vin = (ctypes.c_uint * 4)(*[vr[n] for n in ("command[1]", "command[2]", "omega[1]", "omega[2]")])
        vout = (ctypes.c_uint * 4)(*[vr[n] for n in ("tau[1]", "tau[2]", "current[1]", "current[2]")])
        bin_, bout = (ctypes.c_double * 4)(), (ctypes.c_double * 4)()
        tau, current = [0.0, 0.0], [0.0, 0.0]
        if prototyped:
            f = s._functions
            set_real, get_real, do_step, c = f["fmi2SetReal"], f["fmi2GetReal"], f["fmi2DoStep"], s.component
            four, hh, yes = 4, h, 1
        else:
            set_real, get_real, do_step = (s.dll[n] for n in ("fmi2SetReal", "fmi2GetReal", "fmi2DoStep"))
            c, four, hh, yes = ctypes.c_void_p(s.component), ctypes.c_size_t(4), ctypes.c_double(h), ctypes.c_int(1)
            tv = ctypes.c_double()
        t0 = time.perf_counter()
        for n in range(steps):
            t = n * h
            u = math.sin(t)
            w = 0.5 * t
            bin_[:] = (u, u, w, w)
            if set_real(c, vin, four, bin_) > 1:
                raise RuntimeError("fmi2SetReal")
            if get_real(c, vout, four, bout) > 1:
                raise RuntimeError("fmi2GetReal")
            tau[:] = bout[0:2]
            current[:] = bout[2:4]
            if prototyped:
                st = do_step(c, t, hh, yes)
            else:
                tv.value = t
                st = do_step(c, tv, hh, yes)
            if st > 1:
                raise RuntimeError("fmi2DoStep")
        dt = time.perf_counter() - t0
        s.terminate()
        s.freeInstance()
        return dt
    finally:
        shutil.rmtree(unzip, ignore_errors=True)


MOTOR_ALONE = """
name: motor-fmu-alone
simulation: {step: 0.001, stop_time: %(stop)r, solver: rk4}
blocks:
  cmd: {type: sine, params: {amplitude: [1.0, 1.0]}}
  speed: {type: ramp, params: {slope: [0.5, 0.5]}}
  motor: {type: fmu, params: {path: %(fmu)r, kind: cs, start: {tau_i: 0.01}, isolate: %(iso)s}}
connections: [cmd.y -> motor.command, speed.y -> motor.omega]
"""


def run_master(fmu: Path, steps: int, h: float, iso: str = "none") -> float:
    """The motor FMU alone in a diagram run by the master (sources included)."""
    import cosim
    sim = cosim.Simulation(cosim.check(cosim.loads(MOTOR_ALONE % {"stop": steps * h,
                                                                   "fmu": str(fmu), "iso": iso},
                                                   "motor.yaml")))
    t0 = time.perf_counter()
    sim.run()
    return time.perf_counter() - t0


def run_study(motor: str, stop: float) -> float:
    """The full RAC-AFC-KF diagram with the Python motor or the motor FMU."""
    import cosim
    path = (ROOT / "diagrams" / "fmu" / "rac_afc_kf_constant_motor_fmu.yaml" if motor == "fmu"
            else ROOT / "diagrams" / "paper" / "rac_afc_kf_constant.yaml")
    sim = cosim.Simulation(cosim.check(cosim.load(path, [f"simulation.stop_time={stop}"])))
    t0 = time.perf_counter()
    sim.run()
    return time.perf_counter() - t0


def _busy() -> None:
    while True:
        pass


def loaded(fmu: Path, args, h: float, us_b: float) -> None:
    """Loops D and E again with ``args.load`` busy processes competing for the cores."""
    import multiprocessing

    procs = [multiprocessing.Process(target=_busy, daemon=True) for _ in range(args.load)]
    for p in procs:
        p.start()
    try:
        time.sleep(0.5)
        d = min(run_block(fmu, args.steps, h, "process") for _ in range(args.repeat))
        e = min(run_block(fmu, args.steps, h, "process", spin=0.0) for _ in range(args.repeat))
    finally:
        for p in procs:
            p.kill()
            p.join()
    us_d, us_e = (x / args.steps * 1e6 for x in (d, e))
    print(f"  with {args.load} busy processes: isolate: process {us_d:7.2f} us/step "
          f"({us_d - us_b:+.2f} us against the idle in-process loop), spin 0 {us_e:7.2f} us/step")


def run_repeated(fmu: Path, runs: int, stop: float, reuse: bool) -> float:
    """Seconds per run of MOTOR_ALONE through cosim.run (trace written), as a worker does."""
    import contextlib

    import cosim
    from cosim.fmu import api

    api.free_parked()
    spec = cosim.check(cosim.loads(MOTOR_ALONE % {"stop": stop, "fmu": str(fmu), "iso": "none"},
                                   "motor.yaml"))
    out = Path(tempfile.mkdtemp(prefix="bench-reuse-"))
    try:
        t0 = time.perf_counter()
        for k in range(runs):
            with api.reusing() if reuse else contextlib.nullcontext():
                cosim.run(spec, trace=str(out / f"{k}.mcap"), writer="inline")
        dt = (time.perf_counter() - t0) / runs
    finally:
        api.free_parked()
        shutil.rmtree(out, ignore_errors=True)
    return dt


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=60_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--load", type=int, default=0, help="busy processes for the loaded figures")
    args = ap.parse_args()
    from cosim.fmu.build import ensure_built

    fmu = ensure_built(ROOT / "fmus" / "dc_motor")
    h = 1e-3
    print(f"load average before: {os.getloadavg()[0]:.2f} ({os.cpu_count()} cores)")
    best_b = best_d = best_f = best_i = best_p = math.inf
    for _ in range(args.repeat):              # interleaved, best of R
        best_b = min(best_b, run_block(fmu, args.steps, h))
        best_i = min(best_i, run_block(fmu, args.steps, h, "process"))
        best_p = min(best_p, run_block(fmu, args.steps, h, "process", spin=0.0))
        best_d = min(best_d, run_direct(fmu, args.steps, h))
        best_f = min(best_f, run_direct(fmu, args.steps, h, prototyped=False))
    us_b, us_d, us_f, us_i = (x / args.steps * 1e6 for x in (best_b, best_d, best_f, best_i))
    print(f"dc_motor FMU, {args.steps} steps of {h * 1e3:g} ms (best of {args.repeat})")
    print(f"  fmu block (output+update):            {us_b:7.2f} us/step")
    print(f"  fmpy direct (fmpy's raw functions):   {us_d:7.2f} us/step")
    print(f"  floor (unprototyped, pre-built args): {us_f:7.2f} us/step")
    print(f"  ratio block/direct: {us_b / us_d:.2f}x (target <= 1.3x); block/floor: {us_b / us_f:.2f}x")
    print(f"  fmu block, isolate: process:          {us_i:7.2f} us/step, {us_i - us_b:+.2f} us "
          f"added ({us_i / us_b:.2f}x in-process; target <= 10 us added)")
    us_p = best_p / args.steps * 1e6
    print(f"  fmu block, isolate: process, spin 0:  {us_p:7.2f} us/step, {us_p - us_b:+.2f} us "
          f"added (pipe wake-up per command; spin gains {us_p / us_i:.1f}x)")
    if args.load:
        loaded(fmu, args, h, us_b)
    best_m = min(run_master(fmu, args.steps, h) for _ in range(args.repeat))
    us_m = best_m / args.steps * 1e6
    print(f"  diagram run by the master (2 sources + the FMU): {us_m:7.2f} us/step, "
          f"ratio to fmpy direct {us_m / us_d:.2f}x (target <= 1.3x)")
    def per_step(iso: str) -> float:        # start-up (the child process) subtracted
        short = 100
        return min(run_master(fmu, args.steps, h, iso) - run_master(fmu, short, h, iso)
                   for _ in range(args.repeat)) / (args.steps - short) * 1e6
    us_mn, us_mi = per_step("none"), per_step("process")
    print(f"  the same diagram, start-up subtracted: in-process {us_mn:7.2f} us/step, "
          f"isolate: process {us_mi:7.2f} us/step, {us_mi - us_mn:+.2f} us added")
    from cosim.fmu import unpack
    keep = unpack.acquire(fmu)                 # unpacked once, as the worker keeps it
    try:
        for stop in (0.01, 1.0):
            runs = 40 if stop < 0.1 else 8
            fresh = min(run_repeated(fmu, runs, stop, False) for _ in range(args.repeat))
            reused = min(run_repeated(fmu, runs, stop, True) for _ in range(args.repeat))
            print(f"sweep-worker runs of the motor diagram, {stop:g} s simulated ({runs} runs, "
                  f"best of {args.repeat}): fresh load {fresh * 1e3:.2f} ms/run, reused "
                  f"instance {reused * 1e3:.2f} ms/run, saving {(fresh - reused) * 1e3:.2f} ms "
                  f"per run ({fresh / reused:.2f}x)")
    finally:
        unpack.release(keep)
    stop = 5.0
    py, fm = run_study("python", stop), run_study("fmu", stop)
    print(f"RAC-AFC-KF diagram, {stop:g} s: Python motor {py / stop * 1e3:.1f} ms per simulated s, "
          f"motor FMU (model exchange) {fm / stop * 1e3:.1f} ms per simulated s, ratio {fm / py:.2f}x")


if __name__ == "__main__":
    main()
