"""Values checked at the FMU's edge: integers outside their type's range and NaN/Inf into
Integer or Boolean inputs stop the run with one line naming block, port, value and range."""
from __future__ import annotations

import math

import pytest

from cosim.errors import BlockError, ParameterError

from fmu_helpers import rewrite_fmu


@pytest.fixture(scope="module")
def typed(probe, tmp_path_factory):
    """The FMI 3.0 probe with its Int32 input n_in declared Int8 / UInt8."""
    out = tmp_path_factory.mktemp("typed")
    return {t: rewrite_fmu(probe.fmu3, out / f"{t}.fmu",
                           a=('<Int32 name="n_in"', f'<{t} name="n_in"'))
            for t in ("Int8", "UInt8")}


@pytest.mark.parametrize("vtype,value,allowed", [("Int8", 200.0, "-128..127"),
                                                 ("UInt8", -1.0, "0..255")])
def test_small_integers_do_not_wrap(make, typed, vtype, value, allowed):
    b = make(typed[vtype], {"u": [0.0], "n_in": [value], "flag_in": [0.0]}, kind="cs")
    with pytest.raises(BlockError) as e:
        b.output(0.0)
    msg = str(e.value)
    assert f"input 'n_in' (FMU variable n_in) got {value!r} at t=0 s, outside the range of " \
           f"{vtype} ({allowed})" in msg and e.value.port == "n_in"


def test_int32_and_nan_into_integer_and_boolean(make, probe):
    n, flag = [1.0], [0.0]
    b = make(probe.fmu2, {"u": [0.0], "n_in": n, "flag_in": flag}, kind="cs")
    b.output(0.0)
    for bad, port, lst, allowed in [(3e9, "n_in", n, "-2147483648..2147483647"),
                                     (math.nan, "n_in", n, "-2147483648..2147483647"),
                                     (math.inf, "flag_in", flag, "a finite number")]:
        keep = lst[0]
        lst[0] = bad
        with pytest.raises(BlockError, match=rf"input '{port}'.* got {bad!r} at t=0 s, "
                                             rf"outside the range of .*\({allowed}"):
            b.output(0.0)
        lst[0] = keep


def test_start_value_out_of_range(make, typed):
    with pytest.raises(ParameterError, match=r"start.n_in: 300 is outside the range of Int8"):
        make(typed["Int8"], start={"n_in": 300})
