"""``cosim linearize``: A, B, C, D of diagrams with a known linear model (issue 17 item 3)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cosim.cli import main
from cosim.diagram import loads
from cosim.errors import DiagramError
from cosim.linearize import LinearModel, linearize

ROOT = Path(__file__).resolve().parents[3]
DEMO = ROOT / "diagrams" / "demo.yaml"

CHAIN = """
name: tf-chain
simulation: {step: 0.01, stop_time: 2.0, solver: rk4}
blocks:
  src: {type: step, params: {time: 0.5, before: 0.0, after: 1.0}}
  g1:  {type: transfer_fn, params: {num: [2.0], den: [1.0, 3.0]}}
  g2:  {type: transfer_fn, params: {num: [1.0, 1.0], den: [1.0, 2.0, 5.0]}}
  g3:  {type: transfer_fn, params: {num: [1.0], den: [1.0, 1.0]}}
connections: [src.y -> g1.u, g1.y -> g2.u, src.y -> g3.u]
"""

MOTOR = """
name: motor
simulation: {step: 0.001, stop_time: 1.0, solver: rk4}
blocks:
  v:     {type: constant, params: {value: [12.0, 6.0]}}
  w:     {type: constant, params: {value: [3.0, -2.0]}}
  motor: {type: dc_motor, params: {mode: voltage, kt: 0.3, ke: 0.25, R: 2.0, L: 0.05}}
connections: [v.y -> motor.command, w.y -> motor.omega]
"""

# A tolerance well above the round-off of central differences (perturbation 1e-5, values
# of order 1e2-1e3: about 1e-16 * 1e3 / 1e-5 = 1e-8) and far below any entry.
TOL = 1e-6


def _write(tmp_path, text, name="d.yaml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def _tf_ss(num, den):
    """Controllable canonical form as scipy.signal.tf2ss gives it (the block's realisation)."""
    from scipy.signal import tf2ss
    return tf2ss(num, den)


def test_transfer_function_chain_equals_the_analytic_model(tmp_path):
    lin = linearize(_write(tmp_path, CHAIN), 1.0, ["g1.u"], ["g2.y", "g1.y"])
    a1, b1, c1, d1 = _tf_ss([2.0], [1.0, 3.0])
    a2, b2, c2, d2 = _tf_ss([1.0, 1.0], [1.0, 2.0, 5.0])
    # states [g1, g2 (2), g3]; g1.y drives g2.u; g1.u perturbed, g3.u (same driver) is not
    A = np.zeros((4, 4))
    A[0:1, 0:1] = a1
    A[1:3, 1:3] = a2
    A[1:3, 0:1] = b2 @ c1
    A[3, 3] = -1.0
    B = np.vstack([b1, np.zeros((3, 1))])
    C = np.vstack([np.hstack([d2 @ c1, c2, [[0.0]]]), np.hstack([c1, np.zeros((1, 3))])])
    assert lin.states == ["g1.x[0]", "g2.x[0]", "g2.x[1]", "g3.x[0]"]
    assert lin.inputs == ["g1.u"] and lin.outputs == ["g2.y", "g1.y"]
    np.testing.assert_allclose(lin.A, A, atol=TOL)
    np.testing.assert_allclose(lin.B, B, atol=TOL)
    np.testing.assert_allclose(lin.C, C, atol=TOL)
    np.testing.assert_allclose(lin.D, np.zeros((2, 1)), atol=TOL)
    np.testing.assert_allclose(sorted(lin.eigenvalues().real), [-3, -1, -1, -1], atol=1e-6)
    # DC gains: g2(0) g1(0) = (1/5)(2/3), g1(0) = 2/3
    np.testing.assert_allclose(lin.dc_gain()[:, 0], [2 / 15, 2 / 3], rtol=1e-6)


def test_dc_motor_equals_its_armature_equations(tmp_path):
    """L di/dt = V - R i - ke omega, tau = kt i (docs/robot-model.md, blocks/robot/dc_motor.py)."""
    lin = linearize(_write(tmp_path, MOTOR), 0.5, ["motor.command", "motor.omega"],
                    ["motor.tau", "motor.current"])
    R, L, ke, kt = 2.0, 0.05, 0.25, 0.3
    I2 = np.eye(2)
    np.testing.assert_allclose(lin.A, -R / L * I2, rtol=TOL)
    np.testing.assert_allclose(lin.B, np.hstack([I2 / L, -ke / L * I2]), rtol=TOL, atol=TOL)
    np.testing.assert_allclose(lin.C, np.vstack([kt * I2, I2]), rtol=TOL, atol=TOL)
    np.testing.assert_allclose(lin.D, np.zeros((4, 4)), atol=TOL)
    assert lin.inputs == ["motor.command[0]", "motor.command[1]", "motor.omega[0]",
                          "motor.omega[1]"]
    # the operating point is the run's: i -> (V - ke w) / R after 0.5 s (tau = L/R = 25 ms)
    np.testing.assert_allclose(lin.dc_gain()[2:, :2], I2 / R, rtol=1e-6)


def test_closed_loop_poles_of_the_demo_servo():
    """PD (2s + 40)/(0.01 s + 1) around 10/(0.05 s^2 + s), saturation inactive at t = 2:
    s^3 + 120 s^2 + 42000 s + 800000 = (s + 20)(s^2 + 100 s + 40000). plant.u is read only
    by the plant's derivatives and its driver comes later in the order."""
    lin = linearize(DEMO, 2.0, ["plant.u"], ["plant.y"])
    expected = np.roots([1.0, 120.0, 42000.0, 800000.0])
    np.testing.assert_allclose(sorted(lin.eigenvalues(), key=lambda z: (z.real, z.imag)),
                               sorted(expected, key=lambda z: (z.real, z.imag)), rtol=1e-6)
    # closed loop from a disturbance at the plant input: P / (1 + K P) at s = 0 -> 1/40
    np.testing.assert_allclose(lin.dc_gain(), [[1 / 40]], rtol=1e-6)


def test_discrete_outputs_are_held(tmp_path):
    text = CHAIN + """  zoh: {type: zero_order_hold, sample_time: 0.1}
  g4:  {type: transfer_fn, params: {num: [1.0], den: [1.0, 4.0]}}
connections: [src.y -> g1.u, g1.y -> g2.u, src.y -> g3.u, g1.y -> zoh.u, zoh.y -> g4.u]
"""
    text = text.replace("connections: [src.y -> g1.u, g1.y -> g2.u, src.y -> g3.u]\n", "", 1)
    lin = linearize(_write(tmp_path, text), 1.0, ["g1.u"], ["zoh.y", "g4.y"])
    i4 = lin.states.index("g4.x[0]")
    assert np.all(lin.A[i4, :i4] == 0.0)       # g1 reaches g4 only through the held zoh
    assert np.all(lin.C[0] == 0.0) and np.all(lin.D[0] == 0.0)
    assert lin.C[1, i4] == pytest.approx(1.0, rel=TOL)


def test_save_and_python_control(tmp_path):
    lin = linearize(_write(tmp_path, MOTOR), 0.5, ["motor.command"], ["motor.current"])
    lin.save(tmp_path / "m.npz")
    z = np.load(tmp_path / "m.npz")
    np.testing.assert_array_equal(z["A"], lin.A)
    assert list(z["inputs"]) == lin.inputs and list(z["states"]) == lin.states
    assert float(z["t"]) == 0.5
    control = pytest.importorskip("control")
    sys = lin.to_control()
    assert isinstance(sys, control.StateSpace)
    assert sys.input_labels == ["motor:command[0]", "motor:command[1]"]
    np.testing.assert_allclose(control.dcgain(sys), np.eye(2) / 2.0, rtol=1e-6)


def test_a_spec_and_the_perturbation_size_are_honoured(tmp_path):
    spec = loads(MOTOR, str(tmp_path / "m.yaml"))
    lin = linearize(spec, 0.2, ["motor.command"], ["motor.tau"], rel_step=1e-3, abs_step=1e-3)
    assert isinstance(lin, LinearModel) and (lin.rel_step, lin.abs_step) == (1e-3, 1e-3)
    np.testing.assert_allclose(lin.B, np.eye(2) / 0.05, rtol=TOL)   # linear: any step


def test_cli_prints_eigenvalues_and_dc_gains_and_writes_npz(tmp_path, capsys):
    out = tmp_path / "model.npz"
    assert main(["linearize", str(DEMO), "--at", "2", "--inputs", "plant.u", "--outputs",
                 "plant.y", "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "eigenvalues of A:" in text and "-50 + 193.649j" in text and "-20" in text
    assert "perturbation: max(1e-05 |v|, 1e-05)" in text
    assert "plant.y   2.5000e-02" in text
    assert out.is_file() and np.load(out)["A"].shape == (3, 3)


@pytest.mark.parametrize("args, message", [
    (["--inputs", "plant.y", "--outputs", "plant.y"],
     "demo.yaml:14:3: error: block 'plant', port 'y': --inputs plant.y: 'y' is an output "
     "port, not an input port (hint: its inputs: u)"),
    (["--inputs", "plant.u", "--outputs", "plant.u"],
     "demo.yaml:14:3: error: block 'plant', port 'u': --outputs plant.u: 'u' is an input "
     "port, not an output port (hint: its outputs: y)"),
    (["--inputs", "plnt.u", "--outputs", "plant.y"], "no block 'plnt' (hint: blocks: ref,"),
    (["--inputs", "plant.v", "--outputs", "plant.y"], "'v' is not a port of transfer_fn"),
    (["--inputs", "plant.u", "--outputs", "plant.y", "--at", "7"],
     "demo.yaml:6:38: error: --at 7 s is outside the run [0, 5] s (hint: raise"),
    (["--inputs", "plant.u", "--outputs", "plant.y", "--rel-step", "0"],
     "cosim: error: --rel-step must be a finite number > 0, got 0.0"),
])
def test_bad_input_is_one_line_exit_2(capsys, args, message):
    argv = ["linearize", str(DEMO), *args]
    if "--at" not in args:
        argv += ["--at", "1"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and message in err, err


def test_an_input_of_a_discrete_block_is_refused(tmp_path):
    text = MOTOR + "  hold: {type: zero_order_hold, sample_time: 0.01}\n"
    text = text.replace("connections: [v.y -> motor.command, w.y -> motor.omega]\n", "")
    text += "connections: [v.y -> hold.u, hold.y -> motor.command, w.y -> motor.omega]\n"
    with pytest.raises(DiagramError, match="enters a discrete block.*hint: choose an input of "
                                           "a continuous-time block"):
        linearize(_write(tmp_path, text), 0.5, ["hold.u"], ["motor.tau"])


def test_elements_select_columns_and_rows(tmp_path):
    lin = linearize(_write(tmp_path, MOTOR), 0.5, ["motor.omega[1]", "motor.command[0]"],
                    ["motor.current[1]"])
    assert lin.inputs == ["motor.omega[1]", "motor.command[0]"]
    assert lin.outputs == ["motor.current[1]"]
    np.testing.assert_allclose(lin.B, [[0.0, 1 / 0.05], [-0.25 / 0.05, 0.0]], rtol=TOL, atol=TOL)
    np.testing.assert_allclose(lin.C, [[0.0, 1.0]], atol=TOL)
    assert lin.D.shape == (1, 2)


def test_an_element_beyond_the_port_is_refused(tmp_path):
    with pytest.raises(DiagramError, match=r"element 2 of a port of 2 element\(s\).*numbered "
                                           r"0 to 1"):
        linearize(_write(tmp_path, MOTOR), 0.5, ["motor.command[2]"], ["motor.tau"])


def test_dc_gain_of_an_integrator_is_finite_only_where_it_is_not_seen(tmp_path):
    text = CHAIN.replace("connections:", "  i: {type: integrator}\nconnections:").replace(
        "src.y -> g3.u]", "src.y -> g3.u, src.y -> i.u]")
    lin = linearize(_write(tmp_path, text), 1.0, ["g1.u", "i.u"], ["g2.y", "i.y"])
    gain = lin.dc_gain()
    np.testing.assert_allclose(gain[0, 0], 2 / 15, rtol=1e-6)   # the integrator is not seen
    assert gain[0, 1] == pytest.approx(0.0, abs=1e-9)          # i.u reaches g2 not at all
    assert np.isinf(gain[1, 1])                                 # i.y: the integrator ramps
    assert gain[1, 0] == pytest.approx(0.0, abs=1e-9)          # g1.u does not reach it
