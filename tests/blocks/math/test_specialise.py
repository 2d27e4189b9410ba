"""The per-instance specialised ``output`` of the generic blocks against their one definition.

Each block installs a generated ``output`` in ``initialize``; the class method is the
reference: for gain, sum, saturation, sine, ramp, step, constant, mux and demux it evaluates the block's
per-element function as plain calls (``ElementMath.evaluate``), and the fast path is derived
from that same function, so these tests check the derivation over random inputs. Both must give the same floats (signed zeros and NaN included), the same errors,
for scalar/vector/matrix parameters and 1..10 elements (unrolled up to 8, a loop beyond).
"""
import math
import random

import pytest

from blocks.math.gain import Gain
from blocks.math.lookup1d import Lookup1D
from blocks.math.product import Product
from blocks.math.saturation import Saturation
from blocks.math.specialise import compile_function, literal
from blocks.math.sum import Sum
from blocks.routing.demux import Demux
from blocks.routing.mux import Mux
from blocks.sources.constant import Constant
from blocks.sources.ramp import Ramp
from blocks.sources.sine import Sine
from blocks.sources.step import Step
from cosim.errors import BlockError
from cosim.instance import bind, create, make_context
from cosim.testing import harness

INF, NAN = math.inf, math.nan
POOL = [0.0, -0.0, 1.0, -1.0, 2.5, -3.75, 0.5, 1.5, 1e300, -1e-300, INF, -INF, NAN]
TIMES = [0.0, -0.0, 0.3, 1.0, 1.7, 2.0, -1.5, 1e6, NAN, INF]
SIZES = range(1, 11)


def same(a, b) -> bool:
    """Equal floats with equal signs (so 0.0 differs from -0.0), or both NaN."""
    if isinstance(a, list):
        return len(a) == len(b) and all(map(same, a, b))
    if isinstance(a, float) and isinstance(b, float):
        if a != a or b != b:
            return a != a and b != b
        return a == b and math.copysign(1.0, a) == math.copysign(1.0, b)
    return a == b


def outcome(fn, block, t):
    """(outputs after fn(t), error), outputs prefilled with a sentinel to catch unwritten ones."""
    outs = [getattr(block, p.name) for p in block.port_specs()[1]]
    for y in outs:
        y[:] = [777.0] * len(y)
    try:
        fn(t)
        err = None
    except Exception as exc:  # noqa: BLE001 - the same exception from both is the point
        err = (type(exc), str(exc), getattr(exc, "port", None))
    return [list(y) for y in outs], err


def assert_matches_reference(block, times=(0.0,), sets=15, seed=0):
    assert "output" in vars(block), "no specialised output installed"
    reference = type(block).output.__get__(block)
    ins = [getattr(block, p.name) for p in block.port_specs()[0]]
    rng = random.Random(seed)
    fills = [[NAN] * 99, [0.0] * 99, [-0.0] * 99] + [None] * sets
    for fill in fills:
        for u in ins:  # write the inputs in place: the generated code reads the live lists
            u[:] = fill[:len(u)] if fill else [rng.choice(POOL) for _ in u]
        for t in times:
            fast, ref = outcome(block.output, block, t), outcome(reference, block, t)
            assert same(fast[0], ref[0]) and fast[1] == ref[1], \
                (t, [list(u) for u in ins], fast, ref)


def vec(n, seed=1, pool=(1.0, -1.0, 0.0, 2.5, -0.5, 3.0, -0.0)):
    rng = random.Random(seed + n)
    return [rng.choice(pool) for _ in range(n)]


# --- sources ---------------------------------------------------------------------------

@pytest.mark.parametrize("n", SIZES)
def test_sine_matches_reference(n):
    for amp, freq, phase, bias in [(1.0, 1.0, 0.0, 0.0), (vec(n), 2.0, 0.0, -0.0),
                                   (2.0, vec(n, 2), vec(n, 3), vec(n, 4)),
                                   (-1.0, [0.5] * n, -0.0, 1.0), (3.0, -1.0, math.pi, -0.0)]:
        b = harness(Sine, {"amplitude": amp, "frequency": freq, "phase": phase, "bias": bias})
        assert_matches_reference(b, TIMES, sets=0)


@pytest.mark.parametrize("n", SIZES)
def test_step_ramp_constant_match_reference(n):
    for time in (1.0, 0.0, -1e300):   # parameters are finite (Param refuses inf and NaN)
        b = harness(Step, {"time": time, "before": vec(n), "after": [1e300] + [2.0] * (n - 1)})
        assert_matches_reference(b, TIMES, sets=0)
    for start in (0.0, -0.0, 0.5):
        b = harness(Ramp, {"slope": vec(n), "start_time": start, "initial": 1.0 if n % 2 else 0.0})
        assert_matches_reference(b, TIMES, sets=0)
    value = vec(n, 5) if n > 1 else 4.0
    b = harness(Constant, {"value": value})
    assert "output" in vars(b)
    b.output(3.0)
    assert same(b.y, [float(v) for v in (value if n > 1 else [value])])
    reference = list(b.y)
    type(b).output(b, 3.0)
    assert same(b.y, reference)


# --- math ------------------------------------------------------------------------------

@pytest.mark.parametrize("n", SIZES)
def test_gain_scalar_and_elementwise_match_reference(n):
    for k in (1.0, -1.0, 0.0, 2.5, -0.0, vec(n), [1.0] * n):
        assert_matches_reference(harness(Gain, {"k": k}, inputs={"u": [0.0] * n}))


@pytest.mark.parametrize("rows,cols", [(1, 1), (2, 3), (3, 3), (1, 10), (10, 2), (8, 8), (9, 9)])
def test_gain_matrix_matches_reference(rows, cols):
    rng = random.Random(rows * 31 + cols)
    K = [[rng.choice([0.0, 1.0, -1.0, 2.0, -0.25, 0.0]) for _ in range(cols)]
         for _ in range(rows)]
    K[0] = [0.0] * cols  # an all-zero row gives 0.0
    for M in (K, [[1.5 + i + j for j in range(cols)] for i in range(rows)]):  # dense too
        assert_matches_reference(harness(Gain, {"k": M}, inputs={"u": [0.0] * cols}))


def test_matrix_gain_reads_all_of_u_before_writing_y():
    """y may be u itself (a loop through K): rows are computed before any is stored."""
    K = [[0.0, 1.0, 2.0], [1.0, 0.0, -1.0], [3.0, 1.0, 0.0]]
    results = []
    for specialised in (True, False):
        b = create(Gain, "g", {"k": K})
        buf = [1.0, 2.0, 3.0]
        bind(b, {"u": buf}, {"y": buf})
        b.initialize(make_context(1e-3, 1e-3, 1.0, 0, "g"))
        (b.output if specialised else type(b).output.__get__(b))(0.0)
        results.append(list(buf))
    assert results[0] == results[1] == [8.0, -2.0, 5.0]


@pytest.mark.parametrize("n", SIZES)
def test_sum_matches_reference(n):
    for signs in ("+", "-", "++", "+-", "-+-", "+++-"):
        ins = {f"u{i}": [0.0] * n for i in range(1, len(signs) + 1)}
        assert_matches_reference(harness(Sum, {"signs": signs}, inputs=ins))


def test_product_division_by_zero_names_the_port_and_keeps_earlier_elements():
    b = harness(Product, {"ops": "*//"}, inputs={"u1": [6.0, 1.0, 1.0], "u2": [2.0, 0.0, 1.0],
                                                 "u3": [1.0, 5.0, 0.0]})
    with pytest.raises(BlockError, match="division by zero") as e:
        b.output(0.0)
    assert e.value.port == "u2"
    assert b.y[0] == 3.0


@pytest.mark.parametrize("n", SIZES)
def test_saturation_matches_reference(n):
    for lo, hi in ((-1.0, 1.0), (0.0, 0.0), (-INF, 2.0), (-0.0, INF),
                   ([-1.0 - i for i in range(n)], [0.5 * i for i in range(n)])):
        assert_matches_reference(harness(Saturation, {"lower": lo, "upper": hi},
                                         inputs={"u": [0.0] * n}))


def test_product_and_lookup_run_their_kernel_and_no_generated_copy():
    """Not element-wise one-expression math: the interpreted output is the kernel itself."""
    for cls, params, ins in ((Product, {"ops": "*/"}, {"u1": [1.0], "u2": [2.0]}),
                             (Lookup1D, {"breakpoints": [0, 1], "values": [0, 1]}, {"u": [0.5]})):
        b = harness(cls, params, inputs=ins)
        assert b.kernel_data() is not None and not hasattr(b.output, "source")
        b.output(0.0)
        assert b.y == [0.5]


def test_constant_is_written_once_and_copies_become_slices():
    b = harness(Constant, {"value": [1.0, 2.0]})
    assert b.output.source.count("=") == 0 and b.y == [1.0, 2.0]
    b = harness(Mux, {"sizes": [9, 1]}, inputs={"u1": [0.0] * 9, "u2": [0.0]})
    assert "[0:9] = s1[0:9]" in b.output.source and "s0[9] = s2[0]" in b.output.source


def test_nan_propagates_through_the_specialised_math():
    cases = [(Gain, {"k": 2.0}), (Gain, {"k": [1.0, -1.0]}), (Gain, {"k": [[1.0, 2.0]] * 2}),
             (Saturation, {}), (Lookup1D, {"breakpoints": [0, 1], "values": [0, 1]}),
             (Lookup1D, {"breakpoints": [0, 1], "values": [0, 1], "extrapolation": "linear"})]
    for cls, params in cases:
        b = harness(cls, params, inputs={"u": [NAN, NAN]})
        b.output(0.0)
        assert all(v != v for v in b.y), (cls, params, b.y)
    for cls, params in ((Sum, {"signs": "+-"}), (Product, {"ops": "*/"})):
        b = harness(cls, params, inputs={"u1": [1.0, NAN], "u2": [NAN, 2.0]})
        b.output(0.0)
        assert all(v != v for v in b.y), (cls, b.y)


# --- routing ---------------------------------------------------------------------------

@pytest.mark.parametrize("sizes", [[1], [1, 1], [3, 2], [2, 1, 3], [9, 1], [1, 10], [8, 9]])
def test_mux_and_demux_match_reference(sizes):
    ins = {f"u{i}": [0.0] * n for i, n in enumerate(sizes, 1)}
    assert_matches_reference(harness(Mux, {"sizes": sizes}, inputs=ins))
    assert_matches_reference(harness(Demux, {"sizes": sizes}, inputs={"u": [0.0] * sum(sizes)}))


# --- the code generation helper --------------------------------------------------------

def test_literal_is_exact_and_names_non_finite_values():
    env = {}
    for v in (0.1, -0.0, 1e-310, -2.5e300, 1 / 3):
        text = literal(v, env)
        assert same(eval(text), v)
    names = [literal(v, env) for v in (INF, -INF, NAN)]
    assert env[names[0]] == INF and env[names[1]] == -INF and env[names[2]] != env[names[2]]


def test_compiled_function_closes_over_env_and_keeps_the_owner_in_its_frame():
    y, owner = [0.0], object()
    fn = compile_function("f", "t", ["y[0] = k * t"], {"y": y, "k": 3.0}, owner=owner)
    fn(2.0)
    assert y == [6.0] and "y[0] = k * t" in fn.source
    bad = compile_function("g", "t", ["y[0] = t + 1"], {"y": y}, owner=owner)
    with pytest.raises(TypeError) as e:
        bad("not a number")
    frames = []
    tb = e.value.__traceback__
    while tb is not None:
        frames.append(tb.tb_frame)
        tb = tb.tb_next
    assert frames[-1].f_locals.get("self") is owner  # the engine names the failing block so
