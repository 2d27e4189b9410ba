"""Model exchange done right (issue 14, item 5): state events located inside the step
(bouncing ball FMU, tests/cosim/fmu/ball/) and discrete inputs / event effects in the same
step as in co-simulation (probe FMU)."""
from __future__ import annotations

import math
import re

import numpy as np
import pytest

from cosim.diagram import loads
from cosim.elaborate import elaborate
from cosim.master import Simulation
from cosim.probe import Probe

G, E, H0 = 9.81, 0.8, 1.0
BOUNCES = 5


def closed_form(n: int = BOUNCES) -> list[float]:
    t = math.sqrt(2 * H0 / G)
    v = G * t
    out = [t]
    for _ in range(n - 1):
        v *= E
        t += 2 * v / G
        out.append(t)
    return out


def reference(n: int = BOUNCES) -> list[float]:
    """The bounce times from scipy's variable-step solver with events, same equations."""
    from scipy.integrate import solve_ivp

    def ground(t, y):
        return y[0]
    ground.terminal, ground.direction = True, -1
    times, t, y = [], 0.0, [H0, 0.0]
    while len(times) < n:
        sol = solve_ivp(lambda t, y: [y[1], -G], (t, t + 10.0), y, events=ground,
                        rtol=1e-12, atol=1e-12, method="DOP853")
        t = float(sol.t_events[0][0])
        times.append(t)
        y = [0.0, -E * float(sol.y_events[0][0][1])]
    return times


class LogRecorder:
    def __init__(self):
        self.messages: list[tuple[str, str]] = []

    def capture(self, k: int) -> None:
        pass

    def log(self, t_ns, level, block, message) -> None:
        self.messages.append((level, message))


def run_ball(fmu, solver="rk4", step=1e-3, stop=3.0, extra=""):
    text = (f"name: ball\nsimulation: {{step: {step}, stop_time: {stop}, solver: {solver}}}\n"
            f"blocks:\n  ball: {{type: fmu, params: {{path: '{fmu}', kind: me{extra}}}}}\n")
    sim = Simulation(elaborate(loads(text, "ball.yaml", [])))
    probe, logs = Probe(sim, ["ball.h", "ball.v", "ball.bounces"]), LogRecorder()
    sim.add_recorder(probe)
    sim.add_recorder(logs)
    sim.run()
    found = [float(m.group(1)) for lvl, msg in logs.messages
             if (m := re.search(r"crossed zero at t=([0-9.eE+-]+) s", msg))]
    return probe, found


def trajectory(t: np.ndarray) -> np.ndarray:
    """h(t) of the exact bouncing ball."""
    starts = [0.0] + closed_form(12)
    h = np.empty_like(t)
    for i, ti in enumerate(t):
        k = max(j for j, s in enumerate(starts) if s <= ti)
        s = ti - starts[k]
        v0 = 0.0 if k == 0 else G * math.sqrt(2 * H0 / G) * E ** k
        h0 = H0 if k == 0 else 0.0
        h[i] = h0 + v0 * s - 0.5 * G * s * s
    return h


def test_the_reference_agrees_with_the_closed_form():
    assert np.abs(np.array(reference()) - np.array(closed_form())).max() < 1e-9


@pytest.mark.parametrize("which", ["fmu2", "fmu3"])
@pytest.mark.parametrize("solver", ["rk4", "bs3"])
def test_first_five_bounces_agree_with_a_variable_step_solver(ball, which, solver):
    probe, found = run_ball(getattr(ball, which), solver)
    ref = reference()
    assert len(found) >= BOUNCES
    diff = np.abs(np.array(found[:BOUNCES]) - np.array(ref))
    assert diff.max() < 1e-6, (found[:BOUNCES], ref)
    # the trace itself follows the exact trajectory (events handled inside the step)
    t = probe.time
    keep = t < ref[-1]
    assert np.abs(probe["ball.h"][keep, 0] - trajectory(t[keep])).max() < 1e-6
    # the effect of a bounce is in the output of the step it happens in
    k = int(math.ceil(ref[0] / 1e-3))
    assert probe["ball.bounces"][k, 0] == 1.0 and probe["ball.bounces"][k - 1, 0] == 0.0
    assert probe["ball.v"][k, 0] > 0.0


def test_event_tolerance_is_a_parameter(ball):
    _, coarse = run_ball(ball.fmu2, stop=1.0, extra=", event_tolerance: 1e-4")
    ref = reference(2)
    assert 1e-9 < abs(coarse[0] - ref[0]) <= 1e-4
    _, fine = run_ball(ball.fmu2, stop=1.0)
    assert abs(fine[0] - ref[0]) < 1e-8


PROBE_DIAGRAM = """
name: probe-same-step
simulation: {{step: 0.01, stop_time: 0.3, solver: rk4}}
blocks:
  n: {{type: step, params: {{time: 0.1, before: 0, after: 5}}}}
  u: {{type: constant, params: {{value: 1.0}}}}
  p: {{type: fmu, params: {{path: '{fmu}', kind: {kind}, optional: true,
                             start: {{a: 0.0, threshold: 0.155}}}}}}
connections:
  - n.y -> p.n_in
  - u.y -> p.u
"""


@pytest.mark.parametrize("which", ["fmu2", "fmu3"])
def test_discrete_input_and_event_effects_in_the_same_step_as_cs(probe, which):
    traces = {}
    for kind in ("cs", "me"):
        text = PROBE_DIAGRAM.format(fmu=getattr(probe, which), kind=kind)
        sim = Simulation(elaborate(loads(text, "probe.yaml", [])))
        pr = Probe(sim, ["p.n_out", "p.events"])
        sim.add_recorder(pr)
        sim.run()
        traces[kind] = pr
    t = traces["me"].time
    for kind, pr in traces.items():
        n_out = pr["p.n_out"][:, 0]
        assert n_out[np.isclose(t, 0.09)][0] == 0.0, kind
        assert n_out[np.isclose(t, 0.10)][0] == 5.0, kind       # same step as the input
    # x = t crosses the threshold 0.155 inside [0.15, 0.16]: counted at 0.16 in both kinds
    ev = {kind: pr["p.events"][:, 0] for kind, pr in traces.items()}
    assert ev["me"][np.isclose(t, 0.15)][0] == 0.0 and ev["me"][np.isclose(t, 0.16)][0] == 1.0
    np.testing.assert_array_equal(ev["me"], ev["cs"])
    np.testing.assert_array_equal(traces["me"]["p.n_out"], traces["cs"]["p.n_out"])


def test_bounces_located_inside_the_step_also_in_a_child_process(ball):
    probe, found = run_ball(ball.fmu2, extra=", isolate: process")
    assert np.abs(np.array(found[:BOUNCES]) - np.array(reference())).max() < 1e-6
    assert probe["ball.bounces"][-1, 0] >= BOUNCES
