"""The DC motor FMU against its equations: co-simulation (exact with held inputs) and model
exchange (integrated by a fixed-step RK4 loop), FMI 2.0 and 3.0, ports and feedthrough."""
from __future__ import annotations

import math

import pytest

from cosim.testing import integrate

KT, KE, R, L = 0.265, 0.265, 1.0, 0.001
H = 1e-3


def coefficients(command, omega, mode, tau_i):
    """di/dt = a i + b, or None for the ideal current source."""
    if mode == 0 and tau_i == 0:
        return None
    if mode == 0:
        return -1.0 / tau_i, command / tau_i
    return -R / L, (command - KE * omega) / L


def exact_step(i, command, omega, h, mode=0, tau_i=0.0):
    ab = coefficients(command, omega, mode, tau_i)
    if ab is None:
        return command
    a, b = ab
    return i + (a * i + b) * (math.expm1(a * h) / a)


def drive(t):
    """Inputs held over [t, t+h): a command wave per wheel and a wheel-speed ramp."""
    return [2.0 * math.sin(7 * t), -1.5 + t], [3.0 * t, -2.0 * t]


@pytest.mark.parametrize("which", ["fmu2", "fmu3"])
@pytest.mark.parametrize("mode,tau_i", [(0, 0.0), (0, 0.004), (1, 0.0)])
def test_cs_equals_exact_solution_with_held_inputs(make, motor, which, mode, tau_i):
    command, omega = [0.0, 0.0], [0.0, 0.0]
    b = make(getattr(motor, which), {"command": command, "omega": omega}, kind="cs",
             start={"mode": mode, "tau_i": tau_i})
    i = [0.0, 0.0]
    worst = 0.0
    for n in range(300):
        t = n * H
        command[:], omega[:] = drive(t)
        b.output(t)
        current = command[:] if coefficients(0, 0, mode, tau_i) is None else i
        for k in range(2):
            worst = max(worst, abs(b.current[k] - current[k]), abs(b.tau[k] - KT * current[k]))
        b.update(t)
        i = [exact_step(i[k], command[k], omega[k], H, mode, tau_i) for k in range(2)]
    assert worst < 1e-12
    assert max(abs(c) for c in b.current) > 0.1      # the test drove something


def test_cs_voltage_step_matches_closed_form(make, motor):
    """V = 2 V, omega = 1 rad/s held: i(t) = (V - ke omega)/R (1 - exp(-R t / L))."""
    b = make(motor.fmu2, {"command": [2.0, 0.0], "omega": [1.0, 0.0]}, start={"mode": 1})
    for n in range(5):
        b.output(n * H)
        b.update(n * H)
    b.output(5 * H)
    expected = (2.0 - KE * 1.0) / R * (1 - math.exp(-R * 5 * H / L))
    assert b.current[0] == pytest.approx(expected, rel=1e-12)
    assert b.current[1] == 0.0
    assert b.tau[0] == pytest.approx(KT * expected, rel=1e-12)


def rk4_reference(i, command, omega, h, mode, tau_i):
    f = lambda x: coefficients(command, omega, mode, tau_i)[0] * x + \
        coefficients(command, omega, mode, tau_i)[1]
    k1 = f(i)
    k2 = f(i + 0.5 * h * k1)
    k3 = f(i + 0.5 * h * k2)
    k4 = f(i + h * k3)
    return i + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def run_me(b, h, steps, command, omega, record):
    """A small fixed-step master: output/update at major steps, RK4 stages with outputs."""
    for n in range(steps):
        t = n * h
        command[:], omega[:] = drive(t)
        b.output(t)
        record(t, b)
        b.update(t)
        x0 = list(b.x)
        ks = []
        for c, dt in ((0.0, 0.0), (0.5, 0.5), (0.5, 0.5), (1.0, 1.0)):
            b.x[:] = [a + c * h * k for a, k in zip(x0, ks[-1])] if ks else x0
            b.output(t + dt * h)
            ks.append(list(b.derivatives(t + dt * h)))
        b.x[:] = [a + h / 6 * (p + 2 * q + 2 * r + s) for a, p, q, r, s in zip(x0, *ks)]


@pytest.mark.parametrize("which", ["fmu2", "fmu3"])
@pytest.mark.parametrize("mode,tau_i", [(0, 0.004), (1, 0.0)])
def test_me_equals_python_equations_under_rk4(make, motor, which, mode, tau_i):
    command, omega = [0.0, 0.0], [0.0, 0.0]
    h = 1e-4
    b = make(getattr(motor, which), {"command": command, "omega": omega}, kind="me", step=h,
             start={"mode": mode, "tau_i": tau_i})
    assert b.sample_time == 0.0 and b.n_states == 2 and b.x == [0.0, 0.0]
    ref = [0.0, 0.0]
    exact = [0.0, 0.0]
    err = {"rk4": 0.0, "exact": 0.0}

    def record(t, blk):
        for k in range(2):
            err["rk4"] = max(err["rk4"], abs(blk.current[k] - ref[k]), abs(blk.x[k] - ref[k]))
            err["exact"] = max(err["exact"], abs(blk.current[k] - exact[k]))
            assert blk.tau[k] == pytest.approx(KT * blk.current[k], rel=1e-15, abs=1e-300)
        ref[:] = [rk4_reference(ref[k], command[k], omega[k], h, mode, tau_i) for k in range(2)]
        exact[:] = [exact_step(exact[k], command[k], omega[k], h, mode, tau_i) for k in range(2)]

    run_me(b, h, 2000, command, omega, record)
    assert err["rk4"] < 1e-11            # same equations, same integrator
    assert err["exact"] < 2e-6           # RK4 with h = tau/10 against the exact solution
    assert max(abs(x) for x in b.x) > 0.05


def test_me_derivatives_are_the_equations(make, motor):
    b = make(motor.fmu2, {"command": [1.2, -0.7], "omega": [4.0, -3.0]}, kind="me",
             start={"mode": 1, "R": 0.5, "L": 0.002})
    b.x[:] = [0.3, -0.1]
    dx = b.derivatives(0.0)
    assert dx == pytest.approx([(1.2 - 0.5 * 0.3 - KE * 4.0) / 0.002,
                                (-0.7 - 0.5 * -0.1 - KE * -3.0) / 0.002], rel=1e-14)
    b.output(0.0)
    assert b.current == [0.3, -0.1]                       # voltage mode: current = state


def test_me_ideal_current_mode_is_feedthrough_without_dynamics(make, motor):
    b = make(motor.fmu3, {"command": [1.0, 2.0], "omega": [0.0, 0.0]}, kind="me")
    integrate(b, 0.0, 0.01, 1e-3)
    b.output(0.01)
    assert b.current == [1.0, 2.0]
    assert b.tau == pytest.approx([KT, 2 * KT], rel=1e-15)
    assert b.derivatives(0.01) == [0.0, 0.0]


def test_fmi2_and_fmi3_variants_agree(make, motor):
    runs = []
    for which in ("fmu2", "fmu3"):
        command, omega = [0.0, 0.0], [0.0, 0.0]
        b = make(getattr(motor, which), {"command": command, "omega": omega},
                 start={"mode": 1, "R": 2.0}, name=f"m_{which}")
        out = []
        for n in range(50):
            command[:], omega[:] = drive(n * H)
            b.output(n * H)
            out.append(list(b.current))
            b.update(n * H)
        runs.append(out)
    assert runs[0] == runs[1]


@pytest.mark.parametrize("which", ["fmu2", "fmu3"])
def test_ports_units_and_feedthrough_from_model_description(make, motor, which):
    b = make(getattr(motor, which))
    ins, outs = b.port_specs()
    assert [(p.name, p.size, p.unit, p.feedthrough) for p in ins] == [
        ("command", 2, None, True), ("omega", 2, "rad/s", False)]
    assert [(p.name, p.size, p.unit) for p in outs] == [("tau", 2, "N m"), ("current", 2, "A")]
    assert b.sample_time == -1.0 and b.n_states == 0


def test_feedthrough_override(make, motor):
    b = make(motor.fmu2, start={"mode": 1}, feedthrough={"command": False})
    assert [p.feedthrough for p in b.port_specs()[0]] == [False, False]


def test_non_feedthrough_input_changed_after_output_is_used_by_the_step(make, motor):
    """omega is read only by doStep: a driver that writes it after output(t) still counts."""
    command, omega = [2.0, 2.0], [0.0, 0.0]
    b = make(motor.fmu2, {"command": command, "omega": omega}, start={"mode": 1})
    b.output(0.0)
    omega[:] = [5.0, 0.0]                   # computed later in the same major step
    b.update(0.0)
    b.output(H)
    i_expected = [exact_step(0.0, 2.0, w, H, mode=1) for w in (5.0, 0.0)]
    assert b.current == pytest.approx(i_expected, rel=1e-12)
