"""Initialization follows the dependencies, not the YAML order: an FMU's inputs hold its
drivers' outputs at t=0 in initialization mode (the probe with init_fail: 2 refuses u=0)."""
from __future__ import annotations

import itertools

import pytest

from cosim.diagram import loads
from cosim.elaborate import elaborate
from cosim.errors import DiagramError
from cosim.master import Simulation

BLOCKS = {
    "src": "{type: constant, params: {value: 2.0}}",
    "gain": "{type: gain, params: {k: 0.5}}",
    "p": "{type: fmu, params: {path: '%s', kind: %s, isolate: %s, optional: true, "
         "start: {init_fail: 2}}}",
}


def diagram(order, fmu, kind, iso, connect=True) -> str:
    lines = ["name: init", "simulation: {step: 0.01, stop_time: 0.05}", "blocks:"]
    for name in order:
        text = BLOCKS[name] % (fmu, kind, iso) if name == "p" else BLOCKS[name]
        lines.append(f"  {name}: {text}")
    lines.append("connections: [src.y -> gain.u%s]" % (", gain.y -> p.u" if connect else ""))
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("order", list(itertools.permutations(["src", "gain", "p"])))
def test_every_yaml_order_initializes(probe, order):
    sim = Simulation(elaborate(loads(diagram(order, probe.fmu2, "cs", "none"), "i.yaml", [])))
    assert sim.run().completed


@pytest.mark.parametrize("kind,iso,which", [("me", "none", "fmu3"), ("cs", "process", "fmu2")])
def test_model_exchange_fmi3_and_isolated(probe, kind, iso, which):
    fmu = getattr(probe, which)
    for order in (["p", "gain", "src"], ["src", "gain", "p"]):
        sim = Simulation(elaborate(loads(diagram(order, fmu, kind, iso), "i.yaml", [])))
        assert sim.run().completed


def test_undriven_input_still_refused(probe):
    with pytest.raises(DiagramError, match="u=0 at initialization is not a legal value"):
        Simulation(elaborate(loads(diagram(["p", "gain", "src"], probe.fmu2, "cs", "none",
                                           connect=False), "i.yaml", []))).run()
