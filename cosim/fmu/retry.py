"""Would an FMU accept, one value reference per call, the values a multi-value fmiSet
call failed on? Asked once, at initialization, after such a failure.

The FMU that failed may not be called again in this process (after Error only free, after
Fatal nothing, for any instance), so the question goes to a fresh Python process
(``python -m cosim.fmu.retry``, JSON on stdin): it instantiates the FMU, repeats the
block's set-up with ``set_mode: per_variable`` (start values, initialization, input
start values) and then sets the failed call's values one value reference per call.
"""
from __future__ import annotations

import json
import subprocess
import sys
from types import SimpleNamespace

TIMEOUT = 120.0


def _plain(x):
    return x if isinstance(x, (bool, int, float, str)) else float(x)


def per_variable_works(spec, instance_name: str, starts: list, input_starts: list,
                       inputs: list, t0: float = 0.0) -> bool:
    """True if the set-up and ``inputs`` ([(fmiSetX name, [vr], [value])]) succeed with one
    value reference per call in a fresh process."""
    job = {"path": str(spec.path), "kind": spec.kind, "name": instance_name, "t0": t0,
           "starts": [[v.type, v.valueReference, [_plain(x) for x in vals]]
                      for v, vals in starts],
           "input_starts": [[v.type, v.valueReference, [_plain(x) for x in vals]]
                            for v, vals in input_starts],
           "inputs": [[call, list(vrs), [_plain(x) for x in vals]] for call, vrs, vals in inputs]}
    try:
        proc = subprocess.run([sys.executable, "-m", "cosim.fmu.retry"], input=json.dumps(job),
                              capture_output=True, text=True, timeout=TIMEOUT)
    except (OSError, subprocess.TimeoutExpired):
        return False
    return proc.returncode == 0 and proc.stdout.strip().endswith("ok")


def _run(job: dict) -> None:
    from pathlib import Path

    from . import unpack
    from .api import FmiInstance
    from .model import inspect_fmu

    spec = inspect_fmu(Path(job["path"]), job["kind"])
    folder = unpack.acquire(spec.path, private=True)
    fmi = FmiInstance(spec, folder, job["name"])

    def values(items):
        return [(SimpleNamespace(type=t, valueReference=vr), vals) for t, vr, vals in items]
    try:
        fmi.instantiate()
        fmi.set_values(values(job["starts"]), per_variable=True)
        fmi.enter_initialization(job["t0"])
        fmi.set_values(values(job["input_starts"]), per_variable=True)
        fmi.exit_initialization()
        suffix_type = {suffix: t for t, (_, suffix) in fmi.types.items()}
        for call, vrs, vals in job["inputs"]:
            vtype = suffix_type[call[len(fmi.p) + 3:]]
            fmi.set_values([(SimpleNamespace(type=vtype, valueReference=vr), [x])
                            for vr, x in zip(vrs, vals)], per_variable=True)
    finally:
        fmi.free()
        unpack.release(folder)


if __name__ == "__main__":
    try:
        _run(json.loads(sys.stdin.read()))
    except Exception as e:  # noqa: BLE001 - any failure means "no"
        print(f"failed: {e}")
        sys.exit(1)
    print("ok")
