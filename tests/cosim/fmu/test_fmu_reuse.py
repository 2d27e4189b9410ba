"""A sweep worker loads an FMU once and resets it between runs (issue 11): two runs in one
worker give identical traces, the library is loaded once, and an instance that failed is
not reused."""
from __future__ import annotations

import numpy as np
import pytest

from cosim.fmu import api
from cosim.recording import read_signals
from cosim.sweep.worker import Task, run_task

DIAGRAM = """\
name: reuse
simulation: {{step: 0.01, stop_time: 1.0, solver: rk4}}
blocks:
  src: {{type: sine, params: {{amplitude: 1.0, frequency: 1.0}}}}
  p: {{type: fmu, params: {{path: '{fmu}', kind: {kind}, optional: true,
       start: {{k: 3.0, threshold: 0.2, reset: -0.1{extra}}}}}}}
connections: [src.y -> p.u]
"""


def traces(tmp_path, fmu, kind, n=2, extra=""):
    d = tmp_path / f"d_{kind}.yaml"
    d.write_text(DIAGRAM.format(fmu=fmu, kind=kind, extra=extra))
    api.free_parked()                       # none left by earlier tests
    before = dict(api.counts)
    outs = []
    for k in range(n):
        trace = tmp_path / f"{kind}{k}.mcap"
        out = run_task(Task(k, str(d), (), (), trace=str(trace)))
        outs.append((out, read_signals(str(trace), ["p.y", "p.events", "p.n_out"])))
    return outs, {k: api.counts[k] - before[k] for k in before}


@pytest.mark.parametrize("kind,which", [("cs", "fmu2"), ("me", "fmu2"), ("cs", "fmu3"),
                                        ("me", "fmu3")])
def test_two_runs_in_one_worker_are_identical_and_load_once(tmp_path, probe, kind, which):
    outs, delta = traces(tmp_path, getattr(probe, which), kind, n=3)
    assert [o.status for o, _ in outs] == ["ok"] * 3, [o.error for o, _ in outs]
    assert delta == {"loads": 1, "reuses": 2}
    first = outs[0][1]
    ev = next(s for s in first.values() if s.port == "events")
    assert max(max(c) for c in ev.fields.values()) >= 1       # the state events happened
    for _, sigs in outs[1:]:                # reset restored the start values and state
        for name, s in first.items():
            assert np.array_equal(s.t_ns, sigs[name].t_ns)
            for f, col in s.fields.items():
                assert np.array_equal(col, sigs[name].fields[f]), (name, f)


def test_a_failed_instance_is_not_reused(tmp_path, probe):
    outs, delta = traces(tmp_path, probe.fmu2, "cs", n=2,
                         extra=", fail_at: 0.5, fail_status: 3")
    assert [o.status for o, _ in outs] == ["failed", "failed"]
    assert outs[0][0].error == outs[1][0].error and "fmi2DoStep returned fmi2Error" in \
        outs[0][0].error
    assert delta == {"loads": 2, "reuses": 0}


def test_outside_a_worker_nothing_is_parked(probe, make):
    before = dict(api.counts)
    for _ in range(2):
        b = make(probe.fmu2, {"u": [1.0]}, name="solo")
        b.output(0.0)
        b.terminate()
    assert api.counts["loads"] - before["loads"] == 2 and api.counts["reuses"] == before["reuses"]
