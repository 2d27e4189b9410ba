"""Math: gain, sum, product, saturation, lookup1d."""
import pytest

from blocks.math.gain import Gain
from blocks.math.lookup1d import Lookup1D
from blocks.math.product import Product
from blocks.math.saturation import Saturation
from blocks.math.sum import Sum
from cosim.errors import BlockError, ParameterError
from cosim.testing import harness


def test_gain_scalar_on_scalar_and_vector():
    b = harness(Gain, {"k": 2.0}, inputs={"u": [3.0]})
    b.output(0.0)
    assert b.y == [6.0]
    b.u[0] = -1.5
    b.output(0.0)
    assert b.y == [-3.0]
    b = harness(Gain, {"k": -0.5}, inputs={"u": [2.0, 4.0, 6.0]})
    b.output(0.0)
    assert b.y == [-1.0, -2.0, -3.0]


def test_gain_elementwise_and_matrix():
    b = harness(Gain, {"k": [2.0, 10.0]}, inputs={"u": [1.0, 3.0]})
    b.output(0.0)
    assert b.y == [2.0, 30.0]
    b = harness(Gain, {"k": [[1, 2], [3, 4], [0, -1]]}, inputs={"u": [1.0, 10.0]})
    assert len(b.y) == 3
    b.output(0.0)
    assert b.y == [21.0, 43.0, -10.0]


def test_gain_size_errors_name_k():
    with pytest.raises(ParameterError, match="columns") as e:
        harness(Gain, {"k": [[1, 2, 3]]}, inputs={"u": [1.0, 2.0]})
    assert e.value.param == "k"
    with pytest.raises(ParameterError) as e:
        harness(Gain, {"k": [1, 2, 3]}, inputs={"u": [1.0, 2.0]})
    assert e.value.param == "k"
    with pytest.raises(ParameterError) as e:
        harness(Gain, {"k": "two"})
    assert e.value.param == "k"


def test_sum_signs_make_inputs():
    b = harness(Sum, {"signs": "+-+"},
                inputs={"u1": [1.0, 2.0], "u2": [10.0, 20.0], "u3": [100.0, 200.0]})
    assert [p.name for p in b.port_specs()[0]] == ["u1", "u2", "u3"]
    b.output(0.0)
    assert b.y == [91.0, 182.0]
    b.u2[:] = [0.0, 0.0]
    b.output(0.0)
    assert b.y == [101.0, 202.0]


def test_sum_all_plus_default():
    b = harness(Sum, inputs={"u1": [1.5], "u2": [2.0]})
    b.output(0.0)
    assert b.y == [3.5]


def test_sum_errors():
    with pytest.raises(ParameterError) as e:
        harness(Sum, {"signs": "+*"})
    assert e.value.param == "signs"
    with pytest.raises(ParameterError, match="equal sizes") as e:
        harness(Sum, {"signs": "++"}, inputs={"u1": [1.0, 2.0], "u2": [1.0]})
    assert e.value.param == "signs"


def test_product_multiplies_and_divides():
    b = harness(Product, {"ops": "**/"},
                inputs={"u1": [2.0, 3.0], "u2": [5.0, -1.0], "u3": [4.0, 2.0]})
    b.output(0.0)
    assert b.y == [2.5, -1.5]
    b = harness(Product, {"ops": "/"}, inputs={"u1": [4.0]})
    b.output(0.0)
    assert b.y == [0.25]
    b = harness(Product, inputs={"u1": [3.0], "u2": [-2.0]})
    b.output(0.0)
    assert b.y == [-6.0]


def test_product_division_by_zero_names_port():
    b = harness(Product, {"ops": "*/"}, inputs={"u1": [1.0], "u2": [0.0]})
    with pytest.raises(BlockError, match="division by zero") as e:
        b.output(0.0)
    assert e.value.port == "u2"


def test_product_bad_ops():
    with pytest.raises(ParameterError) as e:
        harness(Product, {"ops": "*+"})
    assert e.value.param == "ops"


def test_saturation_scalar_and_vector_limits():
    b = harness(Saturation, {"lower": -1.0, "upper": 2.0}, inputs={"u": [5.0]})
    b.output(0.0)
    assert b.y == [2.0]
    b.u[0] = -3.0
    b.output(0.0)
    assert b.y == [-1.0]
    b.u[0] = 0.5
    b.output(0.0)
    assert b.y == [0.5]
    b = harness(Saturation, {"lower": [0.0, -5.0], "upper": 1.0},
                inputs={"u": [-2.0, -2.0]})
    b.output(0.0)
    assert b.y == [0.0, -2.0]


def test_saturation_errors():
    with pytest.raises(ParameterError, match="exceeds") as e:
        harness(Saturation, {"lower": 2.0, "upper": 1.0})
    assert e.value.param == "lower"
    with pytest.raises(ParameterError) as e:
        harness(Saturation, {"lower": [0, 0, 0]}, inputs={"u": [1.0, 2.0]})
    assert e.value.param == "lower"


@pytest.mark.parametrize("mode, expected", [
    ("clip", [0.0, 0.0, 5.0, 15.0, 20.0, 20.0]),
    ("linear", [-10.0, 0.0, 5.0, 15.0, 20.0, 22.0]),
])
def test_lookup1d_interpolation_and_extrapolation(mode, expected):
    params = {"breakpoints": [0.0, 1.0, 3.0], "values": [0.0, 10.0, 20.0],
              "extrapolation": mode}
    xs = [-1.0, 0.0, 0.5, 2.0, 3.0, 3.4]
    b = harness(Lookup1D, params, inputs={"u": xs})
    b.output(0.0)
    assert b.y == pytest.approx(expected)
    s = harness(Lookup1D, params, inputs={"u": [0.0]})
    for x, want in zip(xs, expected):
        s.u[0] = x
        s.output(0.0)
        assert s.y[0] == pytest.approx(want)


@pytest.mark.parametrize("params, name", [
    ({"breakpoints": [0.0, 2.0, 1.0], "values": [0, 1, 2]}, "breakpoints"),
    ({"breakpoints": [0.0, 0.0], "values": [0, 1]}, "breakpoints"),
    ({"breakpoints": [0.0], "values": [0]}, "breakpoints"),
    ({"breakpoints": [0.0, 1.0], "values": [0, 1, 2]}, "values"),
    ({"breakpoints": [0.0, 1.0], "values": [0, 1], "extrapolation": "cubic"},
     "extrapolation"),
])
def test_lookup1d_errors(params, name):
    with pytest.raises(ParameterError) as e:
        harness(Lookup1D, params)
    assert e.value.param == name
