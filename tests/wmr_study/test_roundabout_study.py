"""The roundabout study diagrams: bad input before any step, a short run's trace in Foxglove
terms, Figure 15 from the trace, and the fuzzy IN inside eq 15's bounds for both robots."""
import json
import math
from pathlib import Path

import jsonschema
import numpy as np
import orjson
import pytest
from mcap.reader import make_reader

from wmr_study import signals as S
from wmr_study.figure15 import figure15
from cosim.cli import main
from cosim.diagram import load
from cosim.elaborate import elaborate

ROOT = Path(__file__).resolve().parents[2]
MAIN = ROOT / "diagrams" / "roundabout_rac_afc_kf.yaml"
VARIANTS = sorted((ROOT / "diagrams" / "roundabout").glob("*.yaml"))
REFERENCE = Path("/work/shared/reference/foxglove-jsonschema")


@pytest.mark.parametrize("overrides, param, match", [
    (["ref.start=[-4.5, 0.0, 1.6]"], "start", "inside an obstacle"),
    (["ref.start=[9.0, 9.0, 0.0]"], "start", "off the road"),
    (["ref.goal=[-4.5, 0.0]"], "goal", "inside an obstacle"),
    (["ref.goal=[-13.0, 1.0]", "ref.turns=0"], "goal", "unreachable under the road rules"),
    (["ref.obstacles=['rect:0,-5.5,1,5']"], "exit_arm", "unreachable"),   # the ring closed
    (["ref.outer_radius=7.5", "ref.lane_width=2.5"], "lane_width", "exceed the ring"),
    (["ref.map_file=RAGGED"], "map_file", "not a grid"),
])
def test_bad_input_is_one_line_naming_the_parameter(overrides, param, match, tmp_path, capsys):
    ragged = tmp_path / "ragged.csv"
    ragged.write_text("0,0,1\n0,1\n")
    sets = [a for o in overrides for a in ("--set", o.replace("RAGGED", str(ragged)))]
    assert main(["validate", str(MAIN), *sets]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert f"block 'ref': parameter '{param}'" in err[0] and match in err[0]


def test_variants_are_valid_and_keep_the_fuzzy_inertia_inside_eq_15():
    for path in [MAIN, *VARIANTS]:
        model = elaborate(load(str(path)))
        n = model.nodes
        lo, hi = n[S.AFC].block._lo, n[S.AFC].block._hi
        bounds = n[S.FUZZY].block.inertia_bounds
        assert lo < bounds[0] and bounds[-1] < hi, path.name
        plant = n[S.PLANT].block
        assert n[S.RAC].block.b == plant.b == n[S.ODOMETRY].block.b, path.name
        assert n[S.KF].block.d == n[S.WORLD_VELOCITY].block.d == plant.d, path.name
        ref = n["ref"].block
        assert plant.pose0 == pytest.approx(ref.mission.start), path.name
        assert n[S.KF].block.pose0 == n[S.ODOMETRY].block.pose0 == plant.pose0, path.name
        stop = model.spec.simulation.stop_time
        assert ref.duration < stop < ref.duration + 2.0, path.name   # the whole path, +~1 s
    assert {p.stem for p in VARIANTS} >= {"experimental_robot", "right_hand_traffic"}


@pytest.fixture(scope="module")
def trace(tmp_path_factory):
    out = tmp_path_factory.mktemp("rb") / "rb.mcap"
    assert main(["run", str(MAIN), "-o", str(out), "--stop-time", "4", "--quiet"]) == 0
    return out


def _messages(path):
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            yield schema, channel, message


def test_trace_messages_validate_against_channel_and_foxglove_schemas(trace):
    seen: dict[str, int] = {}
    validators = {}
    for schema, channel, message in _messages(trace):
        k = seen.get(channel.topic, 0)
        seen[channel.topic] = k + 1
        if k >= 5:                         # a few of each channel is enough
            continue
        msg = orjson.loads(message.data)
        if channel.topic not in validators:
            validators[channel.topic] = [jsonschema.Draft202012Validator(json.loads(schema.data))]
            ref = REFERENCE / f"{schema.name}.json"
            if schema.name.startswith("foxglove.") and ref.is_file():
                validators[channel.topic].append(
                    jsonschema.Draft202012Validator(json.loads(ref.read_text())))
        for v in validators[channel.topic]:
            v.validate(msg)
        if schema.name.startswith("cosim.signal."):
            assert all(isinstance(x, (int, float)) for key, x in msg.items() if key != "timestamp")
    names = {ch: s for s, ch in ((s.name, c.topic) for s, c, _ in _messages(trace))}
    assert names["/map"] == "foxglove.Grid"
    assert names["/plan/path"] == names["/plan/beams"] == "foxglove.SceneUpdate"
    assert names[f"{S.PLANT_TOPIC}/pose2d"] == names[f"{S.KF_TOPIC}/pose2d"] \
        == "foxglove.PoseInFrame"
    assert names[f"{S.PLANT_TOPIC}/transform2d"] == "foxglove.FrameTransform"
    for topic in ("/map", "/plan/path", "/plan/beams", "/map/obstacles"):
        assert seen[topic] == 1
    if not REFERENCE.is_dir():
        pytest.skip("Foxglove reference schemas absent (channel schemas checked)")


def test_transform_is_map_to_base_link_at_the_true_pose(trace):
    for schema, channel, message in _messages(trace):
        if channel.topic == f"{S.PLANT_TOPIC}/transform2d":
            msg = orjson.loads(message.data)
            assert (msg["parent_frame_id"], msg["child_frame_id"]) == ("map", "base_link")
            assert msg["translation"]["x"] == pytest.approx(13.0, abs=0.01)
            assert abs(msg["rotation"]["z"]) == pytest.approx(1.0, abs=1e-3)   # heading west
            break


def test_figure15_from_the_trace(trace, tmp_path):
    png = tmp_path / "fig15.png"
    numbers = figure15(trace, png)
    assert png.stat().st_size > 20_000
    assert numbers["duration_s"] == pytest.approx(4.0)
    assert 0.0 < numbers["tracking_max_norm_mm"] < 5.0
    assert numbers["tracking_rms_norm_mm"] <= numbers["tracking_max_norm_mm"]
    assert 0.0 < numbers["kf_rms_norm_mm"] < 50.0          # noisy sensors, filtered
    assert all(math.isfinite(v) for v in numbers.values())


def test_figure15_rebuilds_the_plan_from_params(trace, tmp_path):
    model = elaborate(load(str(MAIN)))
    bs = model.nodes["ref"].block
    params = {p.name: getattr(bs, p.name) for p in bs.params}
    a = figure15(trace, tmp_path / "a.png", params=params)
    b = figure15(trace, tmp_path / "b.png")
    assert a == pytest.approx(b, rel=1e-6)
    assert np.isfinite(list(a.values())).all()


def test_report_includes_the_roundabout_run(trace, tmp_path, capsys):
    from cosim.cli import main
    out = tmp_path / "rep"
    assert main(["report", "--cases", "rac_afc_none", "--stop-time", "2", "-o", str(out),
                 "--roundabout", str(trace)]) == 0
    text = (out / "report.md").read_text()
    assert "## The roundabout run (Figure 15)" in text
    row = next(ln for ln in text.splitlines() if ln.startswith(f"| `{Path(trace).stem}`"))
    max_mm = float(row.split("|")[3])
    assert 0.0 < max_mm < 50.0  # mm-level: sensor noise through the KF
    assert (out / f"fig15_{Path(trace).stem}.png").stat().st_size > 10_000
