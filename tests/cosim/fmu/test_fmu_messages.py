"""Issue 14's messages: an unsupported FMU (Scheduled Execution, clocks) is refused naming
the feature, and a String input is named as such (one line, exit 2)."""
from __future__ import annotations

import subprocess
import sys

import pytest

from cosim.errors import ParameterError

from fmu_helpers import rewrite_fmu

COSIM = [sys.executable, "-c", "import sys; from cosim.cli import main; sys.exit(main())"]
ME_CS = ('<ModelExchange modelIdentifier="probe"/>\n  <CoSimulation modelIdentifier="probe" '
         'canHandleVariableCommunicationStepSize="true"/>')
LAST_VAR = '<Float64 name="stop_at"'


@pytest.mark.parametrize("old,new,expect", [
    (ME_CS, '<ScheduledExecution modelIdentifier="probe"/>',
     "offers only Scheduled Execution, which is not supported"),
    (LAST_VAR, '<Clock name="tick" valueReference="60" causality="input" intervalVariability='
               '"triggered"/>\n    ' + LAST_VAR,
     "has clocks (tick), which are not supported"),
])
def test_unsupported_fmus_name_the_feature(tmp_path, make, probe, old, new, expect):
    fmu = rewrite_fmu(probe.fmu3, tmp_path / "x.fmu", a=(old, new))
    with pytest.raises(ParameterError, match=expect.replace("(", r"\(").replace(")", r"\)")):
        make(fmu)


def test_a_string_input_is_named_as_such(tmp_path, probe):
    fmu = rewrite_fmu(probe.fmu3, tmp_path / "s.fmu", a=(
        LAST_VAR, '<String name="label" valueReference="61" causality="input"><Start value="a"/>'
                  '</String>\n    ' + LAST_VAR))
    d = tmp_path / "d.yaml"
    d.write_text(f"""name: s
simulation: {{step: 0.01, stop_time: 0.1}}
blocks:
  src: {{type: constant, params: {{value: 1.0}}}}
  p: {{type: fmu, params: {{path: '{fmu}', optional: true}}}}
connections: [src.y -> p.label]
""")
    proc = subprocess.run([*COSIM, "run", str(d), "-o", str(tmp_path / "t.mcap"), "-q"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    (line,) = proc.stderr.strip().splitlines()
    assert "d.yaml:6" in line and "'label' is a String input of the FMU: only numeric and " \
        "Boolean variables are ports (set a String input with params.start: {label: ...})" \
        in line, line
