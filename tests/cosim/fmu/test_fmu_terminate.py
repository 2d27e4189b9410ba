"""An FMU that ends the simulation (FMI 2.0 fmi2Discard + fmi2Terminated or
terminateSimulation; FMI 3.0 terminateSimulation) ends the run normally: exit 0, the reason
in /log and the summary, the trace up to the end."""
from __future__ import annotations

import subprocess
import sys

import pytest

from cosim.diagram import loads
from cosim.elaborate import elaborate
from cosim.recording import read_log, read_signals
from cosim.runner import run_diagram

DIAGRAM = """
name: term
simulation: {{step: 0.01, stop_time: 1.0, solver: rk4}}
blocks:
  src: {{type: constant, params: {{value: 1.0}}}}
  p: {{type: fmu, params: {{path: '{fmu}', kind: {kind}, isolate: {iso}, optional: true,
       start: {{stop_at: 0.3}}}}}}
connections: [src.y -> p.u]
"""


@pytest.mark.parametrize("iso", ["none", "process"])
@pytest.mark.parametrize("kind", ["cs", "me"])
@pytest.mark.parametrize("which", ["fmu2", "fmu3"])
def test_fmu_ends_the_run_normally(tmp_path, probe, which, kind, iso):
    text = DIAGRAM.format(fmu=getattr(probe, which), kind=kind, iso=iso)
    out = tmp_path / "t.mcap"
    summary = run_diagram(elaborate(loads(text, "t.yaml", [])), str(out), process=False)
    r = summary.result
    assert r.completed and "the FMU ended the simulation" in r.reason
    assert "the FMU ended the simulation" in summary.text()
    # CS: doStep from 0.29 reaches 0.3 and asks to stop: the outputs at 0.3 are the last row.
    # ME: the time event at 0.3 asks to stop; the outputs (held) at 0.31 are the last row.
    end = 0.3 if kind == "cs" else 0.31
    assert r.t_end == pytest.approx(end)
    (sig,) = read_signals(str(out), ["p.y"]).values()
    assert sig.t[-1] == pytest.approx(end)
    logs = [m for m in read_log(str(out)) if "stops the run" in str(m)]
    assert logs


def test_cli_exit_code_is_zero(tmp_path, probe):
    d = tmp_path / "d.yaml"
    d.write_text(DIAGRAM.format(fmu=probe.fmu2, kind="cs", iso="none"))
    proc = subprocess.run([sys.executable, "-c", "import sys; from cosim.cli import main; "
                           "sys.exit(main())", "run", str(d), "-o", str(tmp_path / "t.mcap")],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "stopped by block 'p'" in proc.stdout and "fmi2Terminated" in proc.stdout
