"""The motor swap through the engine: `type: dc_motor` -> `type: fmu` gives the same run."""
from __future__ import annotations

import numpy as np
import pytest

from blocks.robot.dc_motor import DcMotor
from cosim.diagram import loads
from cosim.elaborate import elaborate
from cosim.master import Simulation
from cosim.probe import Probe

DIAGRAM = """
name: motor-swap
simulation: {{step: 0.001, stop_time: 0.3, solver: rk4}}
blocks:
  cmd: {{type: sine, params: {{amplitude: [2.0, 1.0], frequency: [7.0, 3.0], bias: [0.5, 0.0]}}}}
  w: {{type: constant, params: {{value: [3.0, -2.0]}}}}
  motor: {motor}
connections:
  - cmd.y -> motor.command
{omega}
"""


def run(motor: str, omega: bool = True) -> Probe:
    text = DIAGRAM.format(motor=motor, omega="  - w.y -> motor.omega" if omega else "")
    sim = Simulation(elaborate(loads(text, "swap.yaml", [])))
    probe = Probe(sim, ["motor.tau", "motor.current"])
    sim.add_recorder(probe)
    sim.run()
    return probe


def test_ports_match_the_python_block_exactly(make, motor):
    for which in ("fmu2", "fmu3"):
        b = make(getattr(motor, which), name=which)
        for mine, theirs in zip(b.port_specs()[0] + b.port_specs()[1],
                                DcMotor.inputs + DcMotor.outputs):
            assert (mine.name, mine.size, mine.unit, mine.elements, mine.optional) == \
                (theirs.name, theirs.size, theirs.unit, theirs.elements, theirs.optional)


@pytest.mark.parametrize("kind", ["cs", "me"])
def test_ideal_current_mode_swap(motor, kind):
    ref = run("{type: dc_motor}")
    fmu = run(f"{{type: fmu, params: {{path: '{motor.fmu2}', kind: {kind}}}}}")
    assert np.abs(fmu["motor.tau"] - ref["motor.tau"]).max() < 1e-14
    assert np.abs(ref["motor.current"]).max() > 1.0


def test_voltage_mode_swap_model_exchange_matches_under_the_same_solver(motor):
    ref = run("{type: dc_motor, params: {mode: voltage}}")
    fmu = run(f"{{type: fmu, params: {{path: '{motor.fmu3}', kind: me, start: {{mode: 1}}}}}}")
    assert np.abs(fmu["motor.current"] - ref["motor.current"]).max() < 1e-10
    assert np.abs(ref["motor.current"]).max() > 0.5


def test_omega_may_stay_unconnected_like_in_the_python_block(motor):
    ref = run("{type: dc_motor, params: {mode: voltage}}", omega=False)
    fmu = run(f"{{type: fmu, params: {{path: '{motor.fmu2}', kind: me, start: {{mode: 1}}}}}}",
              omega=False)
    assert np.abs(fmu["motor.current"] - ref["motor.current"]).max() < 1e-10
