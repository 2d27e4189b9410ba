"""Sweep scaling: 40 runs of a short diagram with 1 and 2 workers, on the local process pool
and on a Dask LocalCluster; and the per-run overhead for a diagram of 1 s simulated time.

    python bench/sweep_scaling.py            # prints ratios (one run)

The short diagram is tests/cosim/sweep/data/noise.yaml at a finer step (so a run does real
work: ~0.3 s); "overhead" is the wall time of a sweep run (load, run, trace, read back, metrics,
results) minus the bare ``cosim.run`` of the same model without a trace.
"""
from __future__ import annotations

import statistics
import sys
import tempfile
import time
from pathlib import Path

import cosim
from cosim.sweep import run_sweep

ROOT = Path(__file__).resolve().parents[1]
DIAGRAM = ROOT / "tests" / "cosim" / "sweep" / "data" / "noise.yaml"
RUNS = 40
STEP = 2e-5  # 50,000 steps: a run does enough work (~0.3 s) for the pool's fixed costs to stay small
SWEEP = f"""name: bench
diagram: {DIAGRAM}
set: {{simulation.step: {STEP}, simulation.stop_time: 1.0, record.every: 0.01}}
repeat: {RUNS}
metrics: {{peak: max(abs(gain.y)), avg: mean(gain.y)}}
"""


def timed(sweep: Path, out: Path, workers: int, scheduler: str | None) -> float:
    t0 = time.perf_counter()
    res = run_sweep(sweep, out, workers=workers, scheduler=scheduler)
    wall = time.perf_counter() - t0
    assert all(r["status"] == "ok" for r in res.rows), res.rows[0]
    return wall


def main() -> int:
    tmp = Path(tempfile.mkdtemp(prefix="cosim-bench-sweep-"))
    sweep = tmp / "bench.yaml"
    sweep.write_text(SWEEP, encoding="utf-8")
    model_sets = [f"simulation.step={STEP}", "simulation.stop_time=1.0"]
    bare = []
    for _ in range(5):
        m = cosim.check(cosim.load(DIAGRAM, model_sets))
        t0 = time.perf_counter()
        cosim.run(m)
        bare.append(time.perf_counter() - t0)
    bare_s = statistics.median(bare)
    local1 = timed(sweep, tmp / "l1", 1, None)
    local2 = timed(sweep, tmp / "l2", 2, None)
    have_dask = True
    try:
        import distributed  # noqa: F401
    except ImportError:
        have_dask = False
    if have_dask:
        dask1 = timed(sweep, tmp / "d1", 1, "local")
        dask2 = timed(sweep, tmp / "d2", 2, "local")
        running = {}
        for n in (1, 2):  # an existing cluster (as `dask scheduler` + workers would be)
            from distributed import LocalCluster
            with LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                              dashboard_address=None) as cluster:
                timed(sweep, tmp / f"w{n}", n, cluster.scheduler_address)  # warm the workers
                running[n] = timed(sweep, tmp / f"e{n}", n, cluster.scheduler_address)
    per_run = local1 / RUNS
    print(f"{RUNS} runs of {DIAGRAM.name} (1 s simulated, h = {STEP * 1e3:g} ms); bare cosim.run "
          f"{bare_s * 1e3:.0f} ms")
    print(f"local pool: 1 worker {local1:.2f} s, 2 workers {local2:.2f} s -> "
          f"speed-up {local1 / local2:.2f}x")
    if have_dask:
        print(f"Dask LocalCluster (incl. cluster start): 1 worker {dask1:.2f} s, 2 workers "
              f"{dask2:.2f} s -> speed-up {dask1 / dask2:.2f}x")
        print(f"Dask / local pool: 1 worker {dask1 / local1:.2f}, 2 workers {dask2 / local2:.2f}")
        print(f"existing Dask cluster (workers already running): 1 worker {running[1]:.2f} s, "
              f"2 workers {running[2]:.2f} s -> speed-up {running[1] / running[2]:.2f}x; "
              f"/ local pool: {running[1] / local1:.2f}, {running[2] / local2:.2f}")
    else:
        print("Dask: not installed (pip install 'wmr-cosim[dask]')")
    print(f"per-run overhead (1 worker): {(per_run - bare_s) * 1e3:.0f} ms = "
          f"{(per_run - bare_s) / bare_s:.2f} of the bare run ({per_run * 1e3:.0f} ms per "
          "sweep run)")
    fmu_overhead()
    return 0


FMU_DIAGRAM = ROOT / "diagrams" / "fmu" / "rac_afc_harmonic_motor_fmu.yaml"


def fmu_overhead(n: int = 8) -> None:
    """Per-run cost of the FMU in a warm worker process: the sweep run's wall (median of n)
    with the FMU kept unpacked (as workers do), against a
    bare cosim.run of the checked model; and the FMU load (fmpy: dlopen + symbol lookup)."""
    from cosim.sweep import worker
    sets = ("simulation.stop_time=0.5",)
    task = worker.Task(0, str(FMU_DIAGRAM), sets, ())
    worker.run_task(task)                        # builds the FMU once
    kept = statistics.median(worker.run_task(task).wall for _ in range(n))
    bare = []
    for _ in range(n):
        m = cosim.check(cosim.load(FMU_DIAGRAM, list(sets)))
        t0 = time.perf_counter()
        cosim.run(m)
        bare.append(time.perf_counter() - t0)
    bare_s = statistics.median(bare)
    from cosim.fmu import unpack
    from cosim.fmu.build import ensure_built
    fmu = ensure_built(ROOT / "fmus" / "dc_motor", "2.0")
    load = []
    folder = unpack.acquire(fmu)
    try:
        from fmpy.fmi2 import FMU2Slave
        from fmpy import read_model_description
        md = read_model_description(str(fmu))
        for _ in range(n):
            t0 = time.perf_counter()
            f = FMU2Slave(guid=md.guid, modelIdentifier=md.coSimulation.modelIdentifier,
                          unzipDirectory=str(folder), instanceName="bench")
            f.instantiate()
            f.freeInstance()
            load.append(time.perf_counter() - t0)
    finally:
        unpack.release(folder)
    print(f"FMU diagram {FMU_DIAGRAM.name} (0.5 s simulated), warm worker, median of {n}: "
          f"sweep run {kept * 1e3:.0f} ms with the FMU kept unpacked; bare cosim.run {bare_s * 1e3:.0f} ms -> overhead "
          f"{(kept - bare_s) / kept:.2f} of the sweep run; FMU load+instantiate+free (dlopen) "
          f"{statistics.median(load) * 1e3:.1f} ms = {statistics.median(load) / kept:.3f} of it")


if __name__ == "__main__":
    sys.exit(main())
