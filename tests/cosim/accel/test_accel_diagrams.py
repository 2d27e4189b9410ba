"""Every diagram in diagrams/: the accelerated trace equals the interpreted one (short runs).

A cold compile of a paper diagram with its algebraic loop takes tens of seconds, so the
default run takes one diagram per structure (the cases of a controller differ in
parameters and disturbance only); ``COSIM_ACCEL_ALL=1`` runs every diagram.

Every block of every shipped diagram has a kernel form (FMUs too), so a diagram that falls
back to the interpreter fails; a sub-diagram file (it has inports) does not load on its own
and is skipped. The compile cache is shared by the whole session, so diagrams of the same
structure compile once.
"""
from __future__ import annotations

import os
from pathlib import Path

import pytest

pytest.importorskip("numba")

import cosim  # noqa: E402
from cosim.recording import read_signals  # noqa: E402
from test_accel_core import assert_same  # noqa: E402

ROOT = Path(__file__).resolve().parents[3]
ALL = sorted(p for p in (ROOT / "diagrams").rglob("*.yaml")
             if not p.name.startswith("_") and "sweeps" not in p.parts)
ONE_PER_STRUCTURE = {"demo.yaml", "rac_constant.yaml", "rac_harmonic_paper_scale.yaml",
                     "afc_constant.yaml", "rac_afc_constant.yaml",
                     "rac_afc_delayed_constant.yaml", "rac_afc_kf_constant.yaml",
                     "rac_afc_measured_constant.yaml", "roundabout_rac_afc_kf.yaml",
                     "rac_afc_harmonic_motor_fmu.yaml"}
DIAGRAMS = ALL if os.environ.get("COSIM_ACCEL_ALL") else [
    p for p in ALL if p.name in ONE_PER_STRUCTURE]
STOP = 0.3   # s: short runs (quantised sensors in a feedback loop amplify 1-ulp differences
             # over long runs; docs/accelerated.md)


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("accel-cache")


@pytest.mark.parametrize("path", DIAGRAMS, ids=lambda p: str(p.relative_to(ROOT / "diagrams")))
def test_accelerated_equals_interpreted(path, tmp_path, cache, monkeypatch):
    monkeypatch.setenv("COSIM_ACCEL_CACHE", str(cache))
    sets = [f"simulation.stop_time={STOP}"]
    traces, ran, failed = {}, {}, {}
    for mode in ("interpreted", "auto"):
        trace = tmp_path / f"{mode}.mcap"
        try:
            ran[mode] = cosim.run(str(path), trace, overrides=[*sets, f"simulation.mode={mode}"],
                                  writer="inline")
        except cosim.InputError as exc:   # e.g. an FMU that is not built here
            pytest.skip(f"does not load here: {exc}")
        except cosim.RunError as exc:     # the same failure, named the same way
            failed[mode] = str(exc)
            continue
        traces[mode] = read_signals(trace, None)
    if failed:
        assert failed.get("interpreted") == failed.get("auto")
        return
    fallback = [w for w in ran["auto"].result.warnings if "running interpreted" in w]
    assert not fallback          # every block of every shipped diagram has a kernel form
    assert_same(traces["interpreted"], traces["auto"])
