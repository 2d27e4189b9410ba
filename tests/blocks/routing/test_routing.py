"""Routing: mux, demux."""
import pytest

from blocks.routing.demux import Demux
from blocks.routing.mux import Mux
from cosim.errors import ParameterError
from cosim.testing import harness


def test_mux_concatenates_in_order():
    b = harness(Mux, {"sizes": [2, 1, 3]},
                inputs={"u1": [1.0, 2.0], "u2": [3.0], "u3": [4.0, 5.0, 6.0]})
    ins, outs = b.port_specs()
    assert [(p.name, p.size) for p in ins] == [("u1", 2), ("u2", 1), ("u3", 3)]
    b.output(0.0)
    assert b.y == [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    b.u2[0] = -3.0
    b.output(0.0)
    assert b.y[2] == -3.0


def test_demux_splits_in_order():
    b = harness(Demux, {"sizes": [1, 2]}, inputs={"u": [7.0, 8.0, 9.0]})
    b.output(0.0)
    assert (b.y1, b.y2) == ([7.0], [8.0, 9.0])


def test_mux_then_demux_round_trip():
    m = harness(Mux, {"sizes": [2, 2]}, inputs={"u1": [1.0, 2.0], "u2": [3.0, 4.0]})
    m.output(0.0)
    d = harness(Demux, {"sizes": [3, 1]}, inputs={"u": m.y})
    d.output(0.0)
    assert (d.y1, d.y2) == ([1.0, 2.0, 3.0], [4.0])


@pytest.mark.parametrize("cls", [Mux, Demux])
@pytest.mark.parametrize("sizes", [[1.5, 2], [0, 1], []])
def test_bad_sizes(cls, sizes):
    with pytest.raises(ParameterError) as e:
        harness(cls, {"sizes": sizes})
    assert e.value.param == "sizes"


def test_size_mismatch_with_signals():
    with pytest.raises(ParameterError) as e:
        harness(Demux, {"sizes": [1, 2]}, inputs={"u": [1.0, 2.0]})
    assert e.value.param == "sizes"
    with pytest.raises(ParameterError) as e:
        harness(Mux, {"sizes": [1, 2]}, inputs={"u1": [1.0], "u2": [1.0]})
    assert e.value.param == "sizes"
