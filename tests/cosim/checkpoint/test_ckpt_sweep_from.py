"""A sweep's ``from:`` (and ``cosim sweep --from``): a Monte Carlo study shares a warm-up."""
from __future__ import annotations

import pytest

from cosim.cli import main
from cosim.errors import DiagramError, InputError
from cosim.sweep import load_sweep, run_sweep

from test_ckpt_from import NOISY


@pytest.fixture
def warm(tmp_path):
    d = tmp_path / "noisy.yaml"
    d.write_text(NOISY)
    assert main(["run", str(d), "-o", str(tmp_path / "warm.mcap"), "--checkpoint-every", "1",
                 "-q"]) == 0
    return d, tmp_path / "warm.checkpoints" / "t1s.ckpt"


SWEEP = """
name: mc
diagram: noisy.yaml
from: warm.checkpoints/t1s.ckpt
repeat: 3
seed: 1
metrics:
  i_end: final(i.y[0])
  n_mean: mean(n.y[0])
"""


def test_monte_carlo_from_a_shared_warm_up(tmp_path, warm, messages):
    (tmp_path / "mc.yaml").write_text(SWEEP)
    res = run_sweep(tmp_path / "mc.yaml", tmp_path / "out", workers=1, traces=True)
    assert [r["status"] for r in res.rows] == ["ok"] * 3
    i_end = [float(r["i_end"]) for r in res.rows]
    assert len(set(i_end)) == 3                      # three noise streams after the warm-up
    traces = sorted((tmp_path / "out" / "traces").glob("*.mcap"))
    starts = {min(t for rows in messages(p).values() for t, _ in rows) for p in traces}
    assert starts == {10**9}                         # every run starts at the checkpoint
    first = {messages(p)["/i/y"][0] for p in traces}
    assert len(first) == 1                           # from the same warm state
    warm_row = messages(tmp_path / "warm.mcap", 10**9)["/i/y"][0]
    assert first == {warm_row}                       # repeat 1 has the warm-up's seed


def test_sweep_from_errors(tmp_path, warm, capsys):
    (tmp_path / "bad.yaml").write_text(SWEEP.replace("warm.checkpoints/t1s.ckpt", "nope.ckpt"))
    with pytest.raises(DiagramError) as e:
        load_sweep(tmp_path / "bad.yaml")
    assert "bad.yaml:4" in str(e.value) and "nope.ckpt" in str(e.value)
    (tmp_path / "other.yaml").write_text(NOISY.replace("i.u", "i.u\n  - n.y -> x.u").replace(
        "  i: {type: integrator}", "  i: {type: integrator}\n  x: {type: integrator}"))
    (tmp_path / "mc2.yaml").write_text(SWEEP.replace("noisy.yaml", "other.yaml"))
    with pytest.raises(InputError, match="a checkpoint of diagram 'noisy'"):
        run_sweep(tmp_path / "mc2.yaml", tmp_path / "out2", workers=1)
    assert main(["sweep", str(tmp_path / "mc2.yaml"), "-o", str(tmp_path / "out3"), "-q",
                 "--from", str(warm[1])]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "another structure" in err[0]
