"""``cosim linearize`` through a model-exchange FMU: the motor FMU's armature equations."""
from __future__ import annotations

import numpy as np

from cosim.linearize import linearize

DIAGRAM = """
name: motor-fmu-me
simulation: {{step: 0.001, stop_time: 0.2, solver: rk4}}
blocks:
  v: {{type: constant, params: {{value: [12.0, 6.0]}}}}
  w: {{type: constant, params: {{value: [3.0, -2.0]}}}}
  motor: {{type: fmu, params: {{path: {fmu}, kind: me,
                               start: {{mode: 1, L: 0.05, R: 2.0, ke: 0.25, kt: 0.3}}}}}}
connections: [v.y -> motor.command, w.y -> motor.omega]
"""


def test_model_exchange_fmu_equals_the_armature_equations(motor, tmp_path):
    """L di/dt = V - R i - ke omega, tau = kt i, as the Python motor's test checks."""
    d = tmp_path / "me.yaml"
    d.write_text(DIAGRAM.format(fmu=motor.fmu2))
    lin = linearize(d, 0.1, ["motor.command", "motor.omega"], ["motor.tau", "motor.current"])
    I2 = np.eye(2)
    assert lin.states == ["motor.i[1]", "motor.i[2]"]      # the FMU's state names
    np.testing.assert_allclose(lin.A, -2.0 / 0.05 * I2, rtol=1e-6)
    np.testing.assert_allclose(lin.B, np.hstack([I2 / 0.05, -0.25 / 0.05 * I2]), rtol=1e-6,
                               atol=1e-6)
    np.testing.assert_allclose(lin.C, np.vstack([0.3 * I2, I2]), atol=1e-6)
    np.testing.assert_allclose(lin.D, np.zeros((4, 4)), atol=1e-6)
