"""The `plan` sub-command, result files, the plot and the comparison table."""
import argparse
import json

import numpy as np
import pytest

from wmr_study.plan_cli import register
from wmr_study.planner_compare import Case, compare, format_table
from blocks.roundabout.planner import paper_case, plan
from wmr_study.plotting import plot_plan
from cosim import InputError, ParameterError

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def run(*argv):
    parser = argparse.ArgumentParser(prog="cosim")
    register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["plan", "--cell-size", "0.1", "--quiet", *argv])
    return args.func(args)


def test_default_is_the_paper_case_written_as_csv_and_png(tmp_path):
    out, png = tmp_path / "path.csv", tmp_path / "plan.png"
    assert run("-o", str(out), "--png", str(png)) == 0
    lines = out.read_text().splitlines()
    assert lines[0] == "x,y"
    xy = np.loadtxt(out, delimiter=",", skiprows=1)
    assert xy.shape[1] == 2 and len(xy) > 100
    assert xy[0] == pytest.approx([13.0, -1.0])  # arm 0 entry lane, left-hand traffic
    assert png.read_bytes()[:8] == PNG_MAGIC


def test_json_output_with_options(tmp_path):
    out = tmp_path / "plan.json"
    assert run("--traffic", "right", "--planner", "astar", "--arms", "3", "--no-obstacles",
               "--exit-arm", "0", "-o", str(out)) == 0
    data = json.loads(out.read_text())
    assert data["stats"]["planner"] == "astar" and data["stats"]["violations"] == 0
    assert data["stats"]["traffic"] == "right" and data["violations"] == []
    assert 5.5 < data["stats"]["winding_rad"] < 6.3  # U-turn, counter-clockwise
    assert "beams" not in data


def test_start_goal_and_obstacle_flags(tmp_path, capsys):
    parser = argparse.ArgumentParser(prog="cosim")
    register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["plan", "--cell-size", "0.1", "--start=13,-1,180",
                              "--goal=1,-13", "--obstacle", "circle:4.5,-4.5,0.4"])
    assert args.func(args) == 0
    assert "LS plan" in capsys.readouterr().out


@pytest.mark.parametrize("argv, param", [
    (("--start", "1,2"), "start"),
    (("--goal", "a,b"), "goal"),
    (("--arm-angles", "0,x"), "arm_angles"),
    (("--lanes", "3", "--outer-radius", "8"), "lane_width"),
    (("--obstacle", "blob:1"), "obstacles"),
    (("-o", "plan.txt"), "output"),
])
def test_bad_arguments_raise_parameter_errors(argv, param, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ParameterError) as err:
        run(*argv)
    assert err.value.param == param


def test_map_file_must_be_a_grid(tmp_path):
    bad = tmp_path / "map.csv"
    bad.write_text("0,1\n1\n")
    with pytest.raises(ParameterError, match="not a grid") as err:
        run("--map-file", str(bad))
    assert err.value.param == "map_file"


def test_map_file_with_parametric_rules(tmp_path):
    road_map, kw = paper_case("left", 0.1)
    csv = tmp_path / "map.csv"
    road_map.save_csv(csv)
    out = tmp_path / "path.csv"
    assert run("--map-file", str(csv), "-o", str(out)) == 0
    direct = plan(road_map, **kw)
    assert np.loadtxt(out, delimiter=",", skiprows=1) == pytest.approx(np.asarray(direct.path),
                                                                 abs=1e-5)


def test_plot_with_a_driven_trajectory(tmp_path):
    road_map, kw = paper_case("right", 0.1)
    res = plan(road_map, **kw)
    driven = np.asarray(res.path) + 0.05
    png = tmp_path / "fig15.png"
    plot_plan(road_map, res, png, driven=driven)
    assert png.read_bytes()[:8] == PNG_MAGIC


def test_comparison_rows_and_table():
    rows = compare([Case("lht", "left", turns=0), Case("rht 3", "right", (0, 120, 240))], 0.1)
    assert [(r["case"], r["planner"]) for r in rows] == [
        ("lht", "ls"), ("lht", "astar"), ("rht 3", "ls"), ("rht 3", "astar")]
    assert all(r["violations"] == 0 and r["min_clearance_m"] >= r["clearance_m"] for r in rows)
    table = format_table(rows)
    assert "min clr m" in table and len(table.splitlines()) == 6


@pytest.mark.parametrize("argv, match", [
    (("--png", "no/such/folder/plan.png"), "no such folder"),
    (("--png", "plan.notapicture"), "unknown picture format"),
    (("-o", "no/such/folder/path.csv"), "no such folder"),
])
def test_unwritable_outputs_are_input_errors_before_planning(argv, match, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(InputError, match=match):
        run(*argv)
