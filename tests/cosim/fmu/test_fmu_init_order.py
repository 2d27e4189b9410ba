"""Initialization follows the dependencies, not the YAML order: an FMU's inputs hold its
drivers' outputs at t=0 in initialization mode (the probe with init_fail: 2 refuses u=0)."""
from __future__ import annotations

import itertools
import subprocess
import sys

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


# ---- the gear FMU: an Enumeration input (items 1, 3) and Int8 / UInt8 inputs ----------
GEAR_BLOCKS = {
    "top": "{type: constant, params: {value: %s}}",
    "hold": "{type: gain, params: {k: 1.0}}",
    "small": "{type: constant, params: {value: [-7.0, 200.0]}}",
    "g": "{type: fmu, params: {path: '%s', isolate: %s, optional: [w]}}",
}


def gear_diagram(order, fmu, iso="none", gear=3.0, small="[-7.0, 200.0]") -> str:
    lines = ["name: gear", "simulation: {step: 0.01, stop_time: 0.03}", "blocks:"]
    for name in order:
        text = GEAR_BLOCKS[name]
        text = text % gear if name == "top" else text % (fmu, iso) if name == "g" else \
            text.replace("[-7.0, 200.0]", small)
        lines.append(f"  {name}: {text}")
    lines += ["connections:", "  - top.y -> hold.u", "  - hold.y -> g.gear",
              "  - small.y[0] -> g.i8", "  - small.y[1] -> g.u8"]
    return "\n".join(lines) + "\n"


def run_gear(text):
    sim = Simulation(elaborate(loads(text, "g.yaml", [])))
    assert sim.run().completed
    g = sim.model.nodes["g"].block
    return g.gear0[0], g.y[0]


@pytest.mark.parametrize("order", list(itertools.permutations(["top", "hold", "small", "g"])))
def test_enumeration_input_is_set_from_its_driver_in_every_order(gear, order):
    # gear0 is the value the FMU saw when initialization ended; its start value is 1
    assert run_gear(gear_diagram(order, gear.fmu3)) == (3.0, 300.0 - 7.0 + 200.0)


@pytest.mark.parametrize("which,iso", [("fmu2", "none"), ("fmu2", "process"), ("fmu3", "process")])
def test_enumeration_init_fmi2_and_isolated(gear, which, iso):
    for order in (["g", "hold", "small", "top"], ["top", "small", "hold", "g"]):
        assert run_gear(gear_diagram(order, getattr(gear, which), iso)) == \
            (3.0, 300.0 - 7.0 + 200.0)


COSIM = [sys.executable, "-c", "import sys; from cosim.cli import main; sys.exit(main())"]


@pytest.mark.parametrize("which,gear_v,small,expect", [
    ("fmu3", "2.0", "[-7.0, 200.0]", "input 'gear' (FMU variable gear) got 2.0 at t=0 s, "
                                    "outside the range the model description gives it (one of 1, 3)"),
    ("fmu2", "0.0", "[-7.0, 200.0]", "input 'gear' (FMU variable gear) got 0.0 at t=0 s"),
    ("fmu3", "3.0", "[-7.0, 300.0]", "input 'u8' (FMU variable u8) got 300.0 at t=0 s, outside "
                                    "the range of UInt8 (0..255)"),
    ("fmu3", "3.0", "[-200.0, 0.0]", "input 'i8' (FMU variable i8) got -200.0 at t=0 s, outside "
                                    "the range of Int8 (-128..127)"),
])
def test_out_of_range_values_stop_the_run_with_one_line(tmp_path, gear, which, gear_v, small,
                                                         expect):
    d = tmp_path / "g.yaml"
    d.write_text(gear_diagram(["g", "hold", "small", "top"], getattr(gear, which),
                              gear=gear_v, small=small))
    proc = subprocess.run([*COSIM, "run", str(d), "-o", str(tmp_path / "t.mcap"), "-q"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1, proc.stderr
    (line,) = proc.stderr.strip().splitlines()
    assert "block 'g'" in line and expect in line, line
