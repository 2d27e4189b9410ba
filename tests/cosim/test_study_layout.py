"""The Foxglove layout shipped for the study traces (issue 10): package data, what
`cosim trace layout` writes for the main job's trace, and every topic it names exists in
the trace of a short main-job run."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from cosim.cli import main
from cosim.recording.layout import (STUDY_LAYOUT_FILE, find_topic, layout, study_plots,
                                    layout_for_trace, layout_topics,
                                    shipped_study_layout, trace_topics)

ROOT = Path(__file__).resolve().parents[2]
MAIN_JOB = ROOT / "diagrams" / "roundabout_rac_afc_kf.yaml"
REGENERATE = (f"cosim run {MAIN_JOB.relative_to(ROOT)} --stop-time 1 -o /tmp/rb.mcap && "
              f"cosim trace layout /tmp/rb.mcap -o cosim/data/{STUDY_LAYOUT_FILE}")


@pytest.fixture(scope="module")
def trace(tmp_path_factory):
    path = tmp_path_factory.mktemp("study") / "rb.mcap"
    assert main(["run", str(MAIN_JOB), "-o", str(path), "-q", "--stop-time", "1"]) == 0
    return path


def _leaves(node) -> list[str]:
    if isinstance(node, str):
        return [node]
    assert set(node) >= {"first", "second", "direction"}, node
    assert node["direction"] in ("row", "column")
    return _leaves(node["first"]) + _leaves(node["second"])


def test_the_shipped_layout_is_what_trace_layout_writes_for_the_main_job(trace):
    assert shipped_study_layout() == layout_for_trace(trace), \
        f"the shipped study layout is stale; regenerate it: {REGENERATE}"


def test_the_layout_is_well_formed_and_names_only_topics_of_the_trace(trace):
    doc = shipped_study_layout()
    assert set(doc) == {"configById", "layout", "globalVariables", "userNodes",
                        "playbackConfig"}
    panels = doc["configById"]
    leaves = _leaves(doc["layout"])
    assert sorted(leaves) == sorted(panels), "every panel is placed once, and only those"
    assert all("!" in pid and pid.split("!")[0] in ("3D", "Plot", "RosOut") for pid in panels)
    topics = {t: (schema, set(fields)) for t, schema, fields in trace_topics(trace)}
    missing = layout_topics(doc) - set(topics)
    assert not missing, f"the layout names topics the main job's trace lacks: {missing}"
    for cfg in panels.values():
        for p in cfg.get("paths", ()):
            topic, field = p["value"].rsplit(".", 1)
            assert field in topics[topic][1], p["value"]
    scene = panels["3D!scene"]["topics"]
    for t in ("/map", "/map/obstacles", "/plan/path", "/plan/poses", "/robot/plant/pose/pose2d",
              "/controller/kf/pose/pose2d", "/ref/pose/pose2d",
              "/robot/plant/pose/transform2d"):
        assert scene[t]["visible"], t
    assert panels["3D!scene"]["followTf"] == "map"
    plotted = {p["value"] for c in panels.values() for p in c.get("paths", ())}
    assert {"/controller/rac/error.e_x", "/controller/rac/error.e_y",
            "/controller/rac/error.e_phi", "/robot/motor/tau.right", "/robot/motor/tau.left",
            "/controller/afc/disturbance_est.right", "/controller/afc/disturbance_est.left",
            "/dist/torque.right"} <= plotted
    log = panels["RosOut!log"]["topicToRender"]
    assert topics[log][0] == "foxglove.Log"


def test_the_layout_ships_as_package_data():
    from importlib.resources import files
    assert (files("cosim") / "data" / STUDY_LAYOUT_FILE).is_file()
    assert json.loads((ROOT / "cosim" / "data" / STUDY_LAYOUT_FILE).read_text()) == \
        shipped_study_layout()


def test_pose_units_reach_the_main_job_trace(trace):
    schema = {t: s for t, s, _ in trace_topics(trace)}
    assert schema["/robot/plant/pose"] == "cosim.signal.robot.plant.pose"
    from cosim.recording import read_channels
    chans = {c.topic: c for c in read_channels(trace)}
    assert chans["/robot/plant/pose"].metadata["units"] == "m,m,rad"
    assert chans["/controller/kf/pose"].schema["properties"]["phi"]["description"] == "unit: rad"
    assert chans["/controller/rac/error"].metadata["units"] == "m,m,rad"


SIGNAL = "cosim.signal.x"
STUDY_TAILS = [("rac/error", ["e_x", "e_y", "e_phi"]), ("motor/tau", ["right", "left"]),
               ("afc/disturbance_est", ["right", "left"]), ("dist/torque", ["right", "left"])]


@pytest.mark.parametrize("prefix", [{}, {"rac": "/controller", "afc": "/controller",
                                          "motor": "/robot"}])
def test_study_plots_find_the_study_topics_flat_or_inside_subsystems(prefix):
    topics = [(prefix.get(tail.split("/")[0], "") + "/" + tail, SIGNAL, fs)
              for tail, fs in STUDY_TAILS]
    topics.append((prefix.get("plant", "") + "/plant/pose/pose2d", "foxglove.PoseInFrame", []))
    plots = study_plots(topics)
    names = [t for t, _, _ in topics]
    assert plots[0][1] == [f"{names[0]}.e_x", f"{names[0]}.e_y", f"{names[0]}.e_phi"]
    assert plots[2][1][-1] == "/dist/torque.left"
    assert layout(topics)["configById"]["3D!scene"]["topics"][names[-1]]["color"] == "#2ca02c"
    assert study_plots(topics[1:]) is None                 # no rac/error: generic plots


def test_find_topic_matches_whole_names_and_prefers_the_shortest():
    topics = ["/controller/arm/rac/error", "/xrac/error", "/controller/rac/error"]
    assert find_topic("rac/error", topics) == "/controller/rac/error"
    assert find_topic("rac/error", ["/xrac/error"]) is None
