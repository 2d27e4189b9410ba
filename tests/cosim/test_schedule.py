"""cosim.schedule: the compile -> allocate -> bind phases on small diagrams."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cosim.errors import DiagramError
from cosim.graph import Loop
from cosim.schedule import allocate, bind_tasks, compile_plan

CHAIN = """
name: chain
simulation: {step: 0.1, stop_time: 1.0}
blocks:
  s: {type: scale, params: {k: 3.0}}
  h: {type: hold, sample_time: 0.2}
  c: {type: const, params: {value: 2.0}}
  d: {type: decay}
  a: {type: add}
connections: [s.y -> a.a, c.y -> s.u, c.y -> a.b, a.y -> h.u, h.y -> d.u, "c.y -> a.c[1]"]
"""


def test_compile_orders_producers_first_and_touches_no_block(build):
    model = build(CHAIN)
    before = {n: dict(vars(node.block)) for n, node in model.nodes.items()}
    plan = compile_plan(model)
    assert plan.order.index("c") < plan.order.index("s") < plan.order.index("a")
    assert {n: vars(node.block) for n, node in model.nodes.items()} == before


def test_compile_rates_hyperperiod_and_due_sets(build):
    model = build(CHAIN.replace("sample_time: 0.2", "sample_time: [0.3, 0.1]"))
    plan = compile_plan(model)
    assert plan.hyperperiod == 3
    assert [("h" in due) for due in plan.phases] == [False, True, False]
    assert all({"a", "c", "d", "s"} <= set(due) for due in plan.phases)
    assert plan.staged == {"d"}  # h is discrete: held during solver stages


def test_compile_rejects_sample_times_that_repeat_too_rarely(build):
    periods = [0.7, 1.1, 1.3, 1.7, 1.9]  # 7 * 11 * 13 * 17 * 19 = 323323 steps of 0.1 s
    blocks = "".join(f"  h{i}: {{type: hold, sample_time: {p}}}\n" for i, p in enumerate(periods))
    wires = ", ".join(f"c.y -> h{i}.u" for i in range(len(periods)))
    model = build(f"name: rare\nsimulation: {{step: 0.1, stop_time: 1.0}}\nblocks:\n"
                  f"  c: {{type: const}}\n{blocks}connections: [{wires}]\n")
    with pytest.raises(DiagramError, match="repeat only every 323323 steps"):
        compile_plan(model)


def test_layout_aliases_whole_wires_and_gathers_selections(build):
    plan = compile_plan(build(CHAIN))
    assert plan.inputs[("s", "u")].alias == ("c", "y")
    assert plan.inputs[("a", "c")].alias is None and plan.inputs[("a", "c")].size == 2
    assert [w.dst_idx for w in plan.inputs[("a", "c")].wires] == [[1]]
    assert plan.outputs[("a", "z")] == 2


def test_delays_name_the_held_and_late_signals(build):
    plan = compile_plan(build(CHAIN))
    assert any(d.startswith("a.y -> h.u: h (hold) reads this input only in its update")
               for d in plan.delays)
    assert any(d.startswith("h.y -> d.u: h is discrete") for d in plan.delays)


def test_allocate_binds_the_laid_out_lists(build):
    model = build(CHAIN)
    sch = allocate(model, compile_plan(model))
    blk = {n: node.block for n, node in model.nodes.items()}
    assert blk["s"].u is blk["c"].y is sch.out_buffers[("c", "y")]
    assert blk["a"].c is sch.in_buffers[("a", "c")] and blk["a"].c == [0.0, 0.0]
    assert sch.states == [(model.nodes["d"], blk["d"].x)] and blk["d"].x == [0.0]


def test_bind_takes_each_output_as_initialize_left_it(build):
    model = build(CHAIN)
    sch = allocate(model, compile_plan(model))
    calls = []
    blk = model.nodes["s"].block
    blk.output = lambda t: calls.append(t)  # what a specialising initialize does
    bind_tasks(model, sch)
    assert len(sch.outputs) == 2 and len(sch.updates) == 2
    for task in sch.outputs[0]:
        task(0.0)
    assert calls == [0.0]
    assert sch.out_buffers[("a", "y")] == [2.0]   # s wrote nothing; a = 0 + c
    assert sch.in_buffers[("a", "c")] == [0.0, 2.0]  # gathered before a ran
    assert [u.__self__.name for u in sch.updates[0]] == ["h"] and sch.updates[1] == ()
    assert len(sch.minor) == 1  # d only


LOOP = """
name: loop
simulation: {step: 0.1, stop_time: 1.0, algebraic_loops: {mode: solve}}
blocks:
  c: {type: const, params: {value: 1.0}}
  a: {type: add}
  g: {type: scale, params: {k: 0.5}}
connections: [c.y -> a.a, g.y -> a.b, a.y -> g.u]
"""


def test_an_allowed_loop_is_one_unit_solved_by_one_task(build):
    model = build(LOOP)
    plan = compile_plan(model)
    (loop,) = [u for u in plan.order if isinstance(u, Loop)]
    assert loop.blocks == ["a", "g"] and plan.order[0] == "c"
    sch = allocate(model, plan)
    bind_tasks(model, sch)
    for task in sch.outputs[0]:
        task(0.0)
    assert sch.out_buffers[("a", "y")][0] == pytest.approx(2.0, abs=1e-9)  # y = 1 + y/2
    assert len(sch.loops) == 1 and sch.loops[0].label == "a, g"


def test_a_loop_the_diagram_does_not_allow_is_a_diagram_error(build):
    with pytest.raises(DiagramError, match="algebraic loop: a.y -> g.u; g.y -> a.b"):
        build(LOOP.replace("algebraic_loops: {mode: solve}", "algebraic_loops: error"))


def _demo_with(wire: str, tmp_path):
    import cosim
    from cosim.recording.reader import read_signals
    text = (Path(__file__).parents[2] / "diagrams" / "demo.yaml").read_text()
    text = text.replace("  - sat.y -> plant.u\n", f"  - {wire}\n").replace(
        "stop_time: 5.0", "stop_time: 1.0")
    f = tmp_path / f"demo{len(wire)}.yaml"
    f.write_text(text)
    out = tmp_path / f"{f.stem}.mcap"
    cosim.run(cosim.load(f), out)
    sig = read_signals(out, ["/plant/y"])["/plant/y"]
    return np.column_stack(list(sig.fields.values()))


@pytest.mark.parametrize("wire", ["sat.y[0] -> plant.u[0]", "sat.y[0:1] -> plant.u"])
def test_an_input_read_only_by_derivatives_sees_its_driver_when_wired_by_elements(wire, tmp_path):
    """A copied (element) wire into a non-feedthrough input is filled after its driver has
    run, at the major step and at every solver stage: the same values as a whole wire."""
    whole = _demo_with("sat.y -> plant.u", tmp_path)
    picked = _demo_with(wire, tmp_path)
    assert whole[-1, 0] > 0.5  # the servo has moved: the comparison means something
    np.testing.assert_array_equal(picked, whole)
