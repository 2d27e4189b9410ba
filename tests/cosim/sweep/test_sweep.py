"""cosim sweep: format and validation, metrics, tables, resume, local pool and Dask."""
from __future__ import annotations

import json
import shutil
import time
from pathlib import Path

import numpy as np
import pytest

from cosim.cli import main
from cosim.errors import DiagramError
from cosim.sweep import load_sweep, plan_runs, read_rows, run_sweep, sweep_schema
from cosim.sweep.metrics import MetricError, parse_metric

DATA = Path(__file__).parent / "data"
ROOT = Path(__file__).resolve().parents[3]
BODY = "diagram: noise.yaml\n"


def _sweep(tmp_path: Path, text: str) -> Path:
    shutil.copy(DATA / "noise.yaml", tmp_path / "noise.yaml")
    p = tmp_path / "s.yaml"
    p.write_text(text, encoding="utf-8")
    return p


def _table(rows):
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in rows]


def test_grid_gives_the_expected_table(tmp_path):
    res = run_sweep(DATA / "grid.yaml", tmp_path / "out", workers=1)
    rows = read_rows(tmp_path / "out" / "results.csv")
    assert [(r["gain.k"], r["seed"], r["status"]) for r in rows] == [
        ("1.0", "5", "ok"), ("1.0", "6", "ok"), ("2.0", "5", "ok"), ("2.0", "6", "ok")]
    peak = [float(r["peak"]) for r in rows]
    assert peak[2] == pytest.approx(2 * peak[0]) and peak[3] == pytest.approx(2 * peak[1])
    # same seed, same noise; different seed, different noise
    assert rows[0]["last"] == rows[2]["last"] and rows[0]["last"] != rows[1]["last"]
    assert [g["values"]["gain.k"] for g in res.groups] == ["1.0", "2.0"]
    assert "| gain.k | runs | ok | mean |" in (tmp_path / "out" / "summary.md").read_text()


def test_one_two_workers_and_dask_give_identical_tables(tmp_path):
    a = run_sweep(DATA / "grid.yaml", tmp_path / "a", workers=1)
    b = run_sweep(DATA / "grid.yaml", tmp_path / "b", workers=2)
    assert _table(a.rows) == _table(b.rows)
    pytest.importorskip("distributed")
    c = run_sweep(DATA / "grid.yaml", tmp_path / "c", workers=2, scheduler="local", traces=True)
    assert _table(a.rows) == _table(c.rows)
    assert len(list((tmp_path / "c" / "traces").glob("*.mcap"))) == 4


def test_resume_runs_only_missing_rows(tmp_path):
    out = tmp_path / "out"
    full = run_sweep(DATA / "grid.yaml", out, workers=1)
    rows = read_rows(out / "results.csv")
    (out / "results.csv").write_text(
        (out / "results.csv").read_text().splitlines()[0] + "\n" +
        "\n".join((out / "results.csv").read_text().splitlines()[1:3]) + "\n")
    again = run_sweep(DATA / "grid.yaml", out, workers=1, resume=True)
    assert (again.skipped, again.ran) == (2, 2)
    assert _table(read_rows(out / "results.csv")) == _table(rows) == _table(full.rows)


def test_a_list_of_diagrams_is_the_outermost_axis(tmp_path, capsys):
    p = _sweep(tmp_path, "diagram: [noise.yaml, twice.yaml]\ngrid: {ref.value: [[1.0], [3.0]]}\n"
               "metrics: {peak: max(ref.y)}\n")
    (tmp_path / "twice.yaml").write_text("extends: noise.yaml\nparameters: {k: 4.0}\n")
    res = run_sweep(p, tmp_path / "out", workers=2)
    assert [(r["diagram"], r["ref.value"], r["peak"], r["seed"]) for r in res.rows] == [
        ("noise.yaml", "[1.0]", "1.0", "3"), ("noise.yaml", "[3.0]", "3.0", "3"),
        ("twice.yaml", "[1.0]", "1.0", "3"), ("twice.yaml", "[3.0]", "3.0", "3")]
    assert [g["values"]["diagram"] for g in res.groups] == ["noise.yaml"] * 2 + ["twice.yaml"] * 2
    assert main(["sweep", str(p), "--dry-run"]) == 0
    assert "run00002  " + str(tmp_path / "twice.yaml") in capsys.readouterr().out
    bad = _sweep(tmp_path, "diagram: [noise.yaml, nosuch.yaml]\nmetrics: {m: max(ref.y)}\n")
    assert main(["sweep", str(bad), "--dry-run"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "s.yaml:1:23" in err[0] and "'nosuch.yaml' not found" in err[0]


def test_failed_run_is_recorded_and_the_sweep_goes_on(tmp_path):
    with pytest.raises(DiagramError):      # the first value is checked; make it the 2nd
        run_sweep(_sweep(tmp_path, BODY + "grid: {noise.std: [[-1.0]]}\nmetrics: {m: max(gain.y)}\n"),
                  tmp_path / "x", workers=1)
    p = _sweep(tmp_path, BODY + "grid: {noise.std: [[0.1], [-1.0]]}\n"
               "metrics: {m: max(gain.y)}\n")
    res = run_sweep(p, tmp_path / "out", workers=1)
    assert [r["status"] for r in res.rows] == ["ok", "error"]
    assert "std" in res.rows[1]["error"] and res.rows[1]["m"] == "nan"


def test_a_diverged_run_row_names_no_temporary_file(tmp_path, monkeypatch):
    """A run that fails (RunError) has the same row with 1 and 2 workers, and its temporary
    trace leaves nothing behind."""
    scratch = tmp_path / "scratch"
    scratch.mkdir()
    monkeypatch.setattr("tempfile.tempdir", str(scratch))
    p = _sweep(tmp_path, BODY + "set: {ref.value: [1.0e10]}\ngrid: {gain.k: [1.0, 1.0e308]}\n"
               "metrics: {m: max(gain.y)}\n")
    a = run_sweep(p, tmp_path / "a", workers=1)
    b = run_sweep(p, tmp_path / "b", workers=2)
    assert [r["status"] for r in a.rows] == ["ok", "failed"]
    assert "Inf" in a.rows[1]["error"] and "mcap" not in a.rows[1]["error"]
    assert _table(a.rows) == _table(b.rows)
    assert list(scratch.iterdir()) == []


def test_dry_run_and_samples_are_deterministic(tmp_path, capsys):
    p = _sweep(tmp_path, BODY + "samples: {n: 3, seed: 4, params: {gain.k: {uniform: [1, 2]},"
               " parameters.k: {loguniform: [0.1, 10]}, ref.value: {choice: [[1.0], [2.0]]}}}\n"
               "zip: {simulation.stop_time: [0.5, 1.0]}\nmetrics: {m: max(gain.y)}\n")
    runs = plan_runs(load_sweep(p))
    assert len(runs) == 6 and runs == plan_runs(load_sweep(p))
    assert all(1 <= r.values["gain.k"] <= 2 for r in runs)
    assert main(["sweep", str(p), "--dry-run"]) == 0
    assert capsys.readouterr().out.count("run0000") == 6


def test_metric_language():
    m = parse_metric("d", "mean(hypot(ref.pose[0]-kf.pose[0], ref.pose[1]-kf.pose[1]))")
    assert [str(s) for s in m.signals] == ["ref.pose[0]", "kf.pose[0]", "ref.pose[1]",
                                           "kf.pose[1]"]
    for bad in ["__import__('os')", "max(plant.y).real", "plant.y", "exp(plant.y)",
                "max(plant.y if 1 else 2)", "max(x)", "max(plant.y[-1])", "'a'",
                "max(plant.y, key=1)", "lambda: 1", "max(plant.y)[0]"]:
        with pytest.raises(MetricError):
            parse_metric("m", bad)

    class S:
        def __init__(self, t, **f):
            self.t, self.fields = np.asarray(t, float), {k: np.asarray(v, float) for k, v in f.items()}

        def __getitem__(self, k):
            return self.fields[k]
    sig = {"a.y": S([0, 1, 2, 3], value=[1, -4, 2, 3]), "b.p": S([0, 1, 2, 3], x=[0, 0, 0, 0],
                                                                 y=[3, 3, 3, 3])}
    ev = lambda text, w=(0.0, None): parse_metric("m", text, w).evaluate(sig)  # noqa: E731
    assert ev("max(abs(a.y))") == 4 and ev("final(a.y)") == 3 and ev("min(a.y)") == -4
    assert ev("rms(a.y)") == pytest.approx(np.sqrt((1 + 16 + 4 + 9) / 4))
    assert ev("mean(a.y)", (1.5, 3)) == 2.5
    assert ev("mean(hypot(b.p[0] + 4, b.p.y)) * 2 - 1") == 9


BAD = [
    ("grid: {gain.kk: [1]}\n", "s.yaml:2:8", "unknown parameter"),
    ("grid: {nosuch.k: [1]}\n", "s.yaml:2:8", "no block named"),
    ("grid: {parameters.kq: [1]}\n", "s.yaml:2:8", "no shared parameter"),
    ("grid: {gain.k: []}\n", "s.yaml:2:16", "non-empty list"),
    ("samples: {n: 2, params: {gain.k: {uniform: [2, 1]}}}\n", "s.yaml:2:44", "low < high"),
    ("samples: {n: 2, params: {gain.k: {normal: [1]}}}\n", "s.yaml:2:43", "two numbers"),
    ("samples: {n: 2, params: {gain.k: {loguniform: [0, 1]}}}\n", "s.yaml:2:47", "0 < low"),
    ("samples: {n: 2, params: {gain.k: {choice: []}}}\n", "s.yaml:2:43", "non-empty list"),
    ("samples: {n: 2, params: {gain.k: {gamma: [1, 2]}}}\n", "s.yaml:2:34", "one distribution"),
    ("samples: {n: 0, params: {gain.k: {uniform: [1, 2]}}}\n", "s.yaml:2:14", "samples.n must be"),
    ("metrics: {m: max(nosuch.y)}\n", "s.yaml:2:14", "no block named"),
    ("metrics: {m: max(add.y)}\n", "s.yaml:2:14", "not recorded"),
    ("metrics: {m: maxx(gain.y)}\n", "s.yaml:2:14", "unknown function"),
    ("metrics: {m: eval(gain.y)}\n", "s.yaml:2:14", "unknown function"),
    ("grdi: {gain.k: [1]}\n", "s.yaml:2:1", "did you mean 'grid'"),
]


@pytest.mark.parametrize("text,where,message", BAD)
def test_bad_input_one_line_exit_2(tmp_path, capsys, text, where, message):
    extra = "" if text.startswith("metrics") else "metrics: {m: max(gain.y)}\n"
    p = _sweep(tmp_path, BODY + text + extra)
    assert main(["sweep", str(p), "--dry-run"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and where in err[0] and message in err[0], err


def test_unreachable_scheduler_fails_fast(capsys):
    t0 = time.monotonic()
    assert main(["sweep", str(DATA / "grid.yaml"), "--scheduler", "tcp://127.0.0.1:9",
                 "-o", "/tmp/never"]) == 2
    assert time.monotonic() - t0 < 10
    assert "cannot reach the Dask scheduler" in capsys.readouterr().err


def test_schema_is_current():
    shipped = json.loads((ROOT / "docs" / "sweep.schema.json").read_text())
    assert shipped == sweep_schema(), "regenerate: python -m cosim.sweep.spec > docs/sweep.schema.json"


def test_shipped_sweeps_validate():
    jsonschema = pytest.importorskip("jsonschema")
    import yaml
    for p in sorted((ROOT / "diagrams" / "sweeps").glob("*.yaml")):
        jsonschema.validate(yaml.safe_load(p.read_text()), sweep_schema())
        from cosim.sweep import prepare
        spec, runs, _ = prepare(p)
        assert runs and spec.metrics


def test_ctrl_c_keeps_finished_rows_and_resume_completes(tmp_path):
    import os
    import signal
    import subprocess
    import sys
    n = 120   # runs of 2000 steps: the sweep lasts seconds, well past the first table write
    p = _sweep(tmp_path, BODY + "set: {simulation.stop_time: 2.0, simulation.step: 0.001}\n"
               f"repeat: {n}\nseed: 1\nmetrics: {{m: max(gain.y), last: final(noise.y)}}\n")
    out = tmp_path / "out"
    table = out / "results.csv"
    # SIGINT back to its default in the child: a job started in the background (CI) inherits
    # it ignored, and Python then never turns it into KeyboardInterrupt
    proc = subprocess.Popen([sys.executable, "-m", "cosim", "sweep", str(p), "--workers", "2",
                             "-q", "-o", str(out)], cwd=tmp_path, start_new_session=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    seen: list[dict] = []
    deadline = time.monotonic() + 30
    while not seen and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.02)
        if table.is_file():
            seen = read_rows(table)
    assert seen and proc.poll() is None, "the sweep ended before it could be interrupted"
    os.killpg(proc.pid, signal.SIGINT)          # as Ctrl-C in a terminal: the whole group
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    assert "interrupted; the finished rows are kept" in err
    kept = read_rows(table)
    assert 0 < len(kept) < n
    by_run = {r["run"]: r for r in _table(kept)}
    assert all(by_run.get(r["run"]) == r for r in _table(seen))  # rows seen before: all kept
    assert all(r["status"] == "ok" and r["error"] == "" and float(r["wall_s"]) > 0
               and r["m"] not in ("", "nan") for r in kept)
    res = run_sweep(p, out, workers=2, resume=True)
    assert (res.skipped, res.ran) == (len(kept), n - len(kept))
    full = run_sweep(p, tmp_path / "full", workers=1)
    assert _table(read_rows(table)) == _table(full.rows)
    assert [int(r["run"]) for r in read_rows(table)] == list(range(n))


def _killer(tmp_path: Path, n: int) -> Path:
    """A sweep of the killer diagram whose run 2 SIGKILLs its worker."""
    p = tmp_path / "k.yaml"
    p.write_text(f"diagram: {DATA / 'killer.yaml'}\n"
                 f"grid: {{kill.kill: {[float(k) for k in range(1, n + 1)]}}}\n"
                 "metrics: {peak: max(gain.y)}\n", encoding="utf-8")
    return p


def test_a_worker_killed_mid_run_is_reported_and_the_sweep_finishes(tmp_path, capsys):
    p = _killer(tmp_path, 6)
    assert main(["sweep", str(p), "--workers", "2", "-q", "-o", str(tmp_path / "out")]) == 1
    rows = read_rows(tmp_path / "out" / "results.csv")
    assert [r["status"] for r in rows] == ["ok", "ok", "died", "ok", "ok", "ok"]
    assert "worker process died" in rows[2]["error"] and rows[2]["peak"] == "nan"
    assert [r["seed"] for r in rows] == ["3"] * 6          # the diagram's, known from the plan
    assert all(r["peak"] == "2.0" for i, r in enumerate(rows) if i != 2)
    assert "run 2 died" in capsys.readouterr().err


def test_dask_killed_worker_is_reported_and_the_sweep_finishes(tmp_path):
    """Dask's own path: the run SIGKILLs each worker that takes it (the nanny restarts it)
    until Dask gives up with KilledWorker; its row says died, the others complete."""
    pytest.importorskip("distributed")
    p = _killer(tmp_path, 4)
    res = run_sweep(p, tmp_path / "out", workers=2, scheduler="local")
    rows = read_rows(tmp_path / "out" / "results.csv")
    assert [r["status"] for r in rows] == ["ok", "ok", "died", "ok"] == \
        [r["status"] for r in res.rows]
    assert "worker process died" in rows[2]["error"] and rows[2]["peak"] == "nan"
    assert [r["seed"] for r in rows] == ["3"] * 4
    assert all(r["peak"] == "2.0" for i, r in enumerate(rows) if i != 2)
    local = run_sweep(p, tmp_path / "local", workers=2)
    assert _table(local.rows) == _table(rows)          # the same table as the local pool


def test_an_fmu_diagram_travels_to_dask_workers(tmp_path):
    """The FMU diagram (an FMU source folder beside it, built on the worker from the
    bundle) gives on a LocalCluster the table of the local pool."""
    pytest.importorskip("distributed")
    p = tmp_path / "f.yaml"
    p.write_text(f"diagram: {ROOT / 'diagrams' / 'fmu' / 'rac_afc_harmonic_motor_fmu.yaml'}\n"
                 "set: {simulation.stop_time: 0.1}\ngrid: {simulation.step: [0.001, 0.0005]}\n"
                 "metrics: {m: 'max(abs(ref.pose[0] - plant.pose[0]))'}\n", encoding="utf-8")
    dask = run_sweep(p, tmp_path / "d", workers=2, scheduler="local")
    local = run_sweep(p, tmp_path / "l", workers=2)
    assert [r["status"] for r in dask.rows] == ["ok", "ok"], dask.rows
    assert _table(dask.rows) == _table(local.rows)
    m = [float(r["m"]) for r in dask.rows]
    assert 0 < m[1] < m[0]                   # the error shrinks with the step
