"""The accelerated mode's core: same traces as the interpreted mode, fallbacks, errors."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("numba")

import cosim  # noqa: E402
from cosim.block import Block, Port  # noqa: E402
from cosim.errors import InputError, RunError  # noqa: E402
from cosim.recording import read_signals  # noqa: E402
from cosim.registry import Registry  # noqa: E402

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(autouse=True)
def _cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("COSIM_ACCEL_CACHE", str(tmp_path_factory.getbasetemp() / "accel"))


def run_both(path_or_text: str, tmp_path, overrides=()):
    """Interpreted and accelerated traces of a diagram file or of YAML text."""
    out = {}
    for mode in ("interpreted", "accelerated"):
        trace = tmp_path / f"{mode}.mcap"
        sets = [*overrides, f"simulation.mode={mode}"]
        if path_or_text.endswith(".yaml"):
            res = cosim.run(path_or_text, trace, overrides=sets, writer="inline")
        else:
            res = cosim.run(cosim.loads(path_or_text, overrides=sets), trace, writer="inline")
        assert res.result.completed
        out[mode] = read_signals(trace, None)
    return out["interpreted"], out["accelerated"]


def assert_same(a, b, rel=1e-12):
    assert a.keys() == b.keys() and a
    for topic in a:
        np.testing.assert_array_equal(a[topic].t_ns, b[topic].t_ns)
        for f, va in a[topic].fields.items():
            vb = b[topic].fields[f]
            scale = max(1.0, float(np.nanmax(np.abs(va)))) if va.size else 1.0
            assert np.nanmax(np.abs(va - vb), initial=0.0) <= rel * scale, (topic, f)


def test_demo_matches_interpreted(tmp_path):
    a, b = run_both(str(ROOT / "diagrams/demo.yaml"), tmp_path, ["simulation.stop_time=1.0"])
    assert len(a["/plant/y"].t_ns) == 1001
    assert_same(a, b)


LOOP = """
name: loop
simulation: {step: 0.01, stop_time: 0.5, solver: rk4, algebraic_loops: solve}
blocks:
  ref: {type: step, params: {time: 0.1, after: 2.0}}
  err: {type: sum, params: {signs: "+-"}}
  k:   {type: gain, params: {k: 0.5}}
  lag: {type: transfer_fn, params: {num: [1.0], den: [0.2, 1.0]}}
connections: [ref.y -> err.u1, k.y -> err.u2, err.y -> k.u, err.y -> lag.u]
record: {every: 0.01, signals: [err.y, k.y, lag.y]}
"""


def test_algebraic_loop_matches_interpreted(tmp_path):
    a, b = run_both(LOOP, tmp_path)
    # e = r - 0.5 e: e = r / 1.5
    assert a["/err/y"]["value"][-1] == pytest.approx(2.0 / 1.5, rel=1e-9)
    assert_same(a, b)


class Opaque(Block):
    """A third-party block in the current contract (no kernel)."""

    inputs = (Port("u", size=1),)
    outputs = (Port("y", size=1),)

    def output(self, t):
        self.y[0] = 3.0 * self.u[0]


THIRD = """
name: third
simulation: {step: 0.01, stop_time: 0.2, mode: MODE}
blocks:
  ref: {type: step, params: {time: 0.05}}
  op:  {type: opaque}
connections: [ref.y -> op.u]
"""


def _third(mode):
    reg = Registry.default().extended({"opaque": Opaque})
    return cosim.check(cosim.loads(THIRD.replace("MODE", mode)), registry=reg)


def test_block_without_kernel_fails_when_required():
    with pytest.raises(InputError, match=r"block 'op' \(opaque\) has no kernel form"):
        cosim.run(_third("accelerated"))


def test_block_without_kernel_runs_interpreted_in_auto(capsys):
    summary = cosim.run(_third("auto"))
    assert summary.result.completed and summary.result.steps == 21
    assert any(w.startswith("running interpreted: <diagram>:") and "block 'op' (opaque) has no "
               "kernel form" in w for w in summary.result.warnings)


def test_nonfinite_names_block_port_time(tmp_path):
    spec = cosim.loads("""
name: nan
simulation: {step: 0.01, stop_time: 1.0, mode: accelerated}
blocks:
  ref: {type: step, params: {time: 0.3, after: 1.0e308}}
  g:   {type: gain, params: {k: 10.0}}
connections: [ref.y -> g.u]
""")
    with pytest.raises(RunError) as err:
        cosim.run(spec, tmp_path / "nan.mcap")
    msg = str(err.value)
    assert "'g'" in msg and "Inf" in msg and "0.3" in msg and "y" in msg
    got = read_signals(tmp_path / "nan.failed.mcap" if (tmp_path / "nan.failed.mcap").exists()
                       else tmp_path / "nan.mcap", None)
    assert len(got["/g/y"].t_ns) == 30   # steps before t = 0.3 were recorded


def test_paper_rac_matches_interpreted(tmp_path):
    a, b = run_both(str(ROOT / "diagrams/paper/rac_constant.yaml"), tmp_path,
                    ["simulation.stop_time=3.0"])
    assert len(a["/robot/plant/pose"].t_ns) == 301
    assert_same(a, b)


def _key(spec):
    from cosim.accel import AcceleratedSimulation
    from cosim.accel.program import build_program
    sim = AcceleratedSimulation(cosim.check(spec), announce=False)
    sim.initialize()
    return build_program(sim).key


def test_cache_reused_for_params_and_renewed_for_structure():
    base = str(ROOT / "diagrams/demo.yaml")
    k0 = _key(cosim.load(base))
    assert _key(cosim.load(base, ["parameters.kp=55.0"])) == k0           # params: same
    assert _key(cosim.load(base, ["simulation.solver=rk4"])) != k0        # structure: new
    assert _key(cosim.load(base, ["pd.den=[0.01, 1.0, 2.0]",
                                  "pd.num=[1.0, 2.0, 40.0]"])) != k0


def test_stop_request_leaves_a_finished_trace(tmp_path):
    """Ctrl-C / SIGTERM call request_stop (cosim.runner); the compiled run honours it at the
    next chunk and the trace is finished and readable."""
    from cosim.accel import AcceleratedSimulation
    from cosim.recording import Recorder, channels_from_record

    model = cosim.check(str(ROOT / "diagrams/demo.yaml"), ["simulation.stop_time=20"])
    sim = AcceleratedSimulation(model, announce=False)
    chans = channels_from_record(model, sim.schedule.out_buffers)
    rec = Recorder(tmp_path / "stopped.mcap", chans, int(model.spec.simulation.step * 1e9),
                   process=False)
    sim.add_recorder(rec)
    res = sim.run(progress=lambda n: sim.request_stop())
    rec.finish()
    assert sim.accelerated and not res.completed and res.reason == "stopped on request"
    y = read_signals(tmp_path / "stopped.mcap", ["plant.y"])["/plant/y"]
    assert len(y.t_ns) == res.steps == 2000            # one chunk, then the stop


SWEEP = """
name: acc
diagram: DIAGRAM
set: {simulation.stop_time: 1.5}
grid:
  parameters.kp: [20.0, 40.0]
metrics:
  end: final(plant.y[0])
"""


def test_sweep_accelerated_matches_interpreted(tmp_path):
    from cosim.cli import main
    sweep = tmp_path / "s.yaml"
    sweep.write_text(SWEEP.replace("DIAGRAM", str(ROOT / "diagrams/demo.yaml")))
    rows = {}
    for flag in ([], ["--accelerated"]):
        out = tmp_path / ("acc" if flag else "int")
        assert main(["sweep", str(sweep), "-o", str(out), "-q", "--workers", "1", *flag]) == 0
        lines = (out / "results.csv").read_text().splitlines()
        rows[bool(flag)] = [line.rsplit(",", 1)[0] for line in lines]   # all but wall_s
    assert rows[True] == rows[False] and rows[True][0].startswith("run,parameters.kp")
    ends = [float(r.split(",")[3]) for r in rows[True][1:]]
    assert len(set(ends)) == 2 and all(0.5 < e < 1.5 for e in ends)   # kp changes the result


NOISY = """
name: noisy
simulation: {step: 0.01, stop_time: 1.0, seed: 3}
blocks:
  truth: {type: step, params: {time: 0.5, before: [1.0, 2.0, 0.0], after: [1.5, 2.0, 0.1]}}
  lrf:   {type: laser_range_finder, params: {noise_std: 0.05}}
connections: [truth.y -> lrf.pose]
record: {every: 0.01, signals: [lrf.x_measured]}
"""


def test_seeded_noise_same_stream_and_run_length_is_no_structure(tmp_path):
    a, b = run_both(NOISY, tmp_path)
    assert_same(a, b, rel=0.0)                       # the very same samples
    x = a["/lrf/x_measured"]["value"]
    assert 0.02 < float(np.std(x[:50])) < 0.08       # noise of std 0.05 around 1.0
    k1 = _key(cosim.loads(NOISY))
    assert _key(cosim.loads(NOISY.replace("stop_time: 1.0", "stop_time: 7.0"))) == k1


GENERIC = """
name: generic
simulation: {step: 0.01, stop_time: 2.0, solver: SOLVER}
blocks:
  c:    {type: constant, params: {value: [0.5, -1.0]}}
  s:    {type: step, params: {time: 0.3, after: 2.0}}
  mx:   {type: mux, params: {sizes: [2, 1]}}
  k:    {type: gain, params: {k: [[1.0, 0.0, 2.0], [0.0, -1.0, 1.0]]}}
  int:  {type: integrator, params: {initial: [0.1, 0.2]}}
  dmx:  {type: demux, params: {sizes: [1, 1]}}
  sat:  {type: saturation, params: {lower: -0.5, upper: 0.8}}
  dly:  {type: unit_delay, sample_time: 0.05, params: {initial: 0.25}}
  zoh:  {type: zero_order_hold, sample_time: 0.03}
  lag:  {type: transfer_fn, params: {num: [1.0], den: [0.1, 1.0]}}
  add:  {type: sum, params: {signs: "+-"}}
connections:
  - c.y -> mx.u1
  - s.y -> mx.u2
  - mx.y -> k.u
  - k.y -> int.u
  - int.y -> dmx.u
  - dmx.y1 -> sat.u
  - sat.y -> dly.u
  - dmx.y2 -> zoh.u
  - zoh.y -> lag.u
  - dly.y -> add.u1
  - lag.y -> add.u2
record: {every: 0.01, signals: [int.y, sat.y, dly.y, zoh.y, lag.y, add.y, k.y]}
"""


@pytest.mark.parametrize("solver", ["euler", "rk4", "bs3"])
def test_generic_blocks_multirate_match_interpreted(tmp_path, solver):
    a, b = run_both(GENERIC.replace("SOLVER", solver), tmp_path)
    assert_same(a, b, rel=0.0)                     # bit for bit
    dly = a["/dly/y"]["value"]
    assert dly[0] == 0.25 and len(set(dly[1:5].tolist())) == 1   # held between its samples
    first = next(iter(a["/int/y"].fields.values()))
    assert np.ptp(first) > 0.1                    # the integrator moved
