"""Measured-AFC errors per case (public API only): python -m wmr_study.measured_table SETS DIAGRAM...

SETS is a comma-separated list of --set overrides ("" for none). Output: max and RMS of
e_x, e_y in mm, the recorded end time, wall time and any run error."""
from __future__ import annotations

import sys
import tempfile
import time

import numpy as np

import cosim
from concurrent.futures import ProcessPoolExecutor

from cosim.recording import read_signals

from .signals import PLANT_TOPIC, REF_TOPIC


def arr(sig):
    f = sig.fields
    return np.column_stack([np.asarray(f[k], float) for k in list(f)[:3]])


def one(a):
    d, sets = a
    t0 = time.perf_counter()
    tr = f"{tempfile.gettempdir()}/measured_{abs(hash((d, tuple(sets))))}.mcap"
    err = ""
    try:
        cosim.run(cosim.check(cosim.load(d, sets)), tr)
    except cosim.CosimError as e:
        err = " ".join(str(e).split())[:150]
    s = read_signals(tr)
    r, p = arr(s[REF_TOPIC]), arr(s[PLANT_TOPIC])
    n = min(len(r), len(p))
    e = (r[:n, :2] - p[:n, :2]) * 1000
    ok = np.all(np.isfinite(e), axis=1)
    mx = np.abs(e[ok]).max(axis=0) if ok.any() else [np.nan] * 2
    rms = np.sqrt(np.mean(e[ok] ** 2, axis=0)) if ok.any() else [np.nan] * 2
    return f"{d.split('/')[-1]:<42} {','.join(sets):<40} max {mx[0]:9.3g} {mx[1]:9.3g} rms {rms[0]:9.3g} {rms[1]:9.3g} mm  t_end {n*0.01:.1f} {time.perf_counter()-t0:.0f}s {err}"


def main() -> None:
    sets = [x for x in sys.argv[1].split(",") if x]
    with ProcessPoolExecutor(2) as ex:
        for line in ex.map(one, [(d, sets) for d in sys.argv[2:]]):
            print(line, flush=True)


if __name__ == "__main__":
    main()
