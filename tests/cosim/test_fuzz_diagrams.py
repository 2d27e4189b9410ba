"""Fuzzing (issue 9): mutations of the shipped diagrams never give an internal error.

Each example takes a shipped diagram (extends merged in), mutates it (a value replaced by an
extreme, a key deleted, a block's type changed, the text truncated or a unicode character
inserted, the ``record:`` section replaced by a random one, random ``--set`` overrides added)
and runs ``cosim validate`` in process. Exit code 0 or 2 only; exit 2 always names
the file; every example ends within a bound. Then diagrams that validate are run for a few
steps: exit 0, 1 or 2. ``COSIM_FUZZ_EXAMPLES`` sets the number of examples (CI: 150).
"""
from __future__ import annotations

import contextlib
import io
import math
import os
import time
from collections import Counter
from pathlib import Path

import pytest
import yaml

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from cosim.cli import main  # noqa: E402
from cosim.diagram import load_merged  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
SEEDS = ["demo.yaml", "paper/rac_none.yaml", "paper/rac_afc_kf_harmonic.yaml",
         "paper/afc_constant.yaml", "paper/rac_afc_delayed_none.yaml"]
EXAMPLES = int(os.environ.get("COSIM_FUZZ_EXAMPLES", "150"))
TIME_BOUND = 20.0   # s per example: generous for a loaded CI machine, far below a hang
EXTREMES = [math.inf, -math.inf, math.nan, 0, -1, 1e308, 5e-324, 2**63, -(2**200), True,
            None, "", "ü∆😀", "$nowhere", "$$x", [], {}, [1e300] * 3, "1e3", "0x10", [[1, 2], [3]]]
TYPES = ["gain", "sum", "mux", "demux", "transfer_fn", "integrator", "fmu", "diff_drive",
         "kalman_pose", "rac", "afc", "nope", "saturation", "lookup1d", "unit_delay"]
COUNTS: Counter = Counter()


def _seed(name: str) -> dict:
    return load_merged(ROOT / "diagrams" / name)


SEED_DATA = {name: _seed(name) for name in SEEDS}


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, prefix + (i,))


def _set(data, path, value, delete=False):
    node = data
    for p in path[:-1]:
        node = node[p]
    if delete:
        del node[path[-1]]
    else:
        node[path[-1]] = value


@st.composite
def mutated(draw):
    import copy
    name = draw(st.sampled_from(SEEDS))
    data = copy.deepcopy(SEED_DATA[name])
    paths = [p for p in _paths(data) if p]
    kind = draw(st.sampled_from(["value", "value", "delete", "type", "truncate", "unicode",
                                 "record", "set"]))
    path = draw(st.sampled_from(paths))
    sets: list[str] = []
    if kind == "value":
        _set(data, path, draw(st.sampled_from(EXTREMES) | st.floats() | st.integers() | st.text(max_size=8)))
    elif kind == "delete":
        _set(data, path, None, delete=True)
    elif kind == "type":
        blocks = list(data.get("blocks", {}))
        b = draw(st.sampled_from(blocks))
        data["blocks"][b]["type"] = draw(st.sampled_from(TYPES))
    elif kind == "record":
        data["record"] = draw(_record(data))
    elif kind == "set":
        keys = [".".join(map(str, p)) for p in paths] + ["simulation.step", "nope.x", "a..b",
                                                         "record.every", "parameters.q"]
        value = st.sampled_from([repr(v) if isinstance(v, float) else str(v) for v in EXTREMES]
                                + ["[1, 2]", "{a: 1}", "$x", "'", "[", ".inf", ".nan"])
        sets = [f"{draw(st.sampled_from(keys))}={draw(value | st.text(max_size=6))}"
                for _ in range(draw(st.integers(1, 3)))]
        if draw(st.booleans()):
            sets.append(draw(st.text(max_size=10)))   # not KEY=VALUE at all
    text = yaml.safe_dump(data, allow_unicode=True, sort_keys=False)
    if kind == "truncate":
        text = text[:draw(st.integers(0, len(text)))]
    elif kind == "unicode":
        i = draw(st.integers(0, len(text)))
        text = text[:i] + draw(st.characters()) + text[i:]
    return kind, text, sets


def _record(data):
    """A random record: section over the diagram's blocks (real and made-up ports, element
    selections in and out of range, kinds, topics, every)."""
    blocks = list(data.get("blocks", {})) + ["nope"]
    ports = ["y", "pose", "u", "x", "out", "value"]
    sel = st.sampled_from(["", "[0]", "[2]", "[0:2]", "[1:]", "[5]", "[0,2]", "[999999]",
                           "[-1]", "[a]", "[]", "[2:1]"])
    endpoint = st.builds(lambda b, p, s: f"{b}.{p}{s}", st.sampled_from(blocks),
                         st.sampled_from(ports), sel)
    signal = endpoint | st.fixed_dictionaries(
        {"signal": endpoint},
        optional={"as": st.sampled_from(["signal", "pose2d", "transform2d", "bogus", 3]),
                  "topic": st.sampled_from(["/a", "/a", "", "x", None, "/ü"]),
                  "fields": st.sampled_from([["a"], ["a", "a"], ["timestamp"], "x", []])})
    return st.fixed_dictionaries(
        {"signals": st.lists(signal, max_size=5) | st.sampled_from(["all", 3, None])},
        optional={"every": st.sampled_from(EXTREMES + [0.01, 0.015, 0.001, 1e-9]),
                  "enabled": st.sampled_from([True, False, "yes"]),
                  "chunk_size": st.sampled_from([1, 0, -5, 1 << 20, 1e300, "big"])})


def _cli(*argv) -> tuple[int, str]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = main(list(argv))
        except SystemExit as exc:
            code = exc.code
    return code, err.getvalue()


@settings(max_examples=EXAMPLES, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(case=mutated())
def test_mutated_diagrams_never_give_an_internal_error(tmp_path, case):
    kind, text, sets = case
    d = tmp_path / "fuzz.yaml"
    d.write_text(text, encoding="utf-8", errors="surrogatepass")
    set_args = [a for s in sets for a in ("--set", s)]
    t0 = time.perf_counter()
    code, err = _cli("validate", str(d), *set_args)
    assert code in (0, 2), err
    assert "internal error" not in err and "Traceback" not in err, err
    if code == 2:
        first = err.splitlines()[0]
        assert first.startswith((str(d), "cosim: error", "--set ")), err   # located: file or --set
        COUNTS["validate exit 2"] += 1
    else:
        COUNTS["validate exit 0"] += 1
        code, err = _cli("run", str(d), *set_args, "--set", "simulation.stop_time=0.01",
                         "-o", str(tmp_path / "fuzz.mcap"), "--quiet")
        assert code in (0, 1, 2), err
        assert "internal error" not in err and "Traceback" not in err, err
        COUNTS[f"run exit {code}"] += 1
    assert time.perf_counter() - t0 < TIME_BOUND


def test_zz_report_counts():
    """Prints the fuzz counts by exit code (run with -s to see them)."""
    if COUNTS:
        print("fuzz counts:", dict(sorted(COUNTS.items())))
