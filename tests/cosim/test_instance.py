"""cosim.instance: the one path from class + raw parameters to a bound block."""
from __future__ import annotations

import numpy as np
import pytest

from cosim.errors import ParameterError
from cosim.instance import (bind, block_rng, coerce_params, create, instantiate, make_context,
                            param_hint)


@pytest.fixture
def Scale(registry):
    return registry.get("scale")  # registered: its type_name is set


@pytest.fixture
def Decay(registry):
    return registry.get("decay")


def test_coerce_types_values_and_reports_every_problem_at_once(Scale):
    values, problems = coerce_params(Scale, {"k": 3, "lable": "x", "label": 5})
    assert values == {"k": 3.0} and isinstance(values["k"], float)
    assert [(p.param, p.unknown) for p in problems] == [("lable", True), ("label", False)]
    assert problems[0].message == "unknown parameter 'lable' for block type scale"
    assert problems[0].hint == "did you mean 'label'?"
    assert problems[1].message == "parameter 'label' expects a string, got 5"
    assert problems[1].hint == "label: str; a name"


def test_out_of_range_value_hints_the_range(Scale):
    _, (prob,) = coerce_params(Scale, {"k": 20.0})
    assert prob.param == "k" and "k: " in prob.hint and "in [-10, 10]" in prob.hint
    assert param_hint(Scale.params[0]) == prob.hint


def test_required_parameter_left_out():
    from cosim.block import Block, Param

    class Needs(Block):
        params = (Param("gain", kind="float", doc="how much"),)
    _, (prob,) = coerce_params(Needs, {})
    assert prob.message == "parameter 'gain' is required" and prob.hint == "gain: how much"
    with pytest.raises(ParameterError, match="is required") as e:
        create(Needs, "n", {})
    assert e.value.param == "gain"


def test_create_raises_the_first_bad_value_and_ignores_unknown_names(Scale):
    with pytest.raises(ParameterError, match="expects a number") as e:
        create(Scale, "s", {"k": "big"})
    assert e.value.param == "k"
    b = create(Scale, "s", {"k": 4.0, "other": 1})
    assert (b.name, b.k, b.label) == ("s", 4.0, "")


def test_instantiate_runs_check(Scale):
    class Picky(Scale):
        def check(self):
            raise ParameterError("must be even", "k")
    with pytest.raises(ParameterError, match="must be even"):
        instantiate(Picky, "p", {"k": 3.0})


def test_bind_sets_port_lists_and_a_state_list(Decay):
    b = create(Decay, "d", {})
    u, y = [0.5], [0.0]
    bind(b, {"u": u}, {"y": y}, n_states=b.state_count())
    assert b.u is u and b.y is y and b.x == [0.0]
    bind(b, {}, {})
    assert b.x == [0.0]  # without n_states the state list stays


def test_block_rng_depends_only_on_seed_and_name():
    a = block_rng(7, "noise").standard_normal(3)
    assert np.array_equal(a, block_rng(7, "noise").standard_normal(3))
    assert not np.array_equal(a, block_rng(7, "noise2").standard_normal(3))
    assert not np.array_equal(a, block_rng(8, "noise").standard_normal(3))


def test_context_carries_timing_and_the_blocks_generator():
    ctx = make_context(0.01, 0.05, 2.0, 3, "b")
    assert (ctx.step, ctx.period, ctx.stop_time) == (0.01, 0.05, 2.0)
    assert ctx.rng.random() == block_rng(3, "b").random()
