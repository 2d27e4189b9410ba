"""The Foxglove layout shipped for the study traces (issue 10): package data, what
`cosim trace layout` writes for the main job's trace, and every topic it names exists in
the trace of a short main-job run."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from cosim.cli import main
from cosim.recording.layout import (STUDY_LAYOUT_FILE, layout_for_trace, layout_topics,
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
    for t in ("/map", "/map/obstacles", "/plan/path", "/plan/poses", "/plant/pose/pose2d",
              "/kf/pose/pose2d", "/ref/pose/pose2d", "/plant/pose/transform2d"):
        assert scene[t]["visible"], t
    assert panels["3D!scene"]["followTf"] == "map"
    plotted = {p["value"] for c in panels.values() for p in c.get("paths", ())}
    assert {"/rac/error.e_x", "/rac/error.e_y", "/rac/error.e_phi", "/motor/tau.right",
            "/motor/tau.left", "/afc/disturbance_est.right",
            "/afc/disturbance_est.left"} <= plotted
    log = panels["RosOut!log"]["topicToRender"]
    assert topics[log][0] == "foxglove.Log"


def test_the_layout_ships_as_package_data():
    from importlib.resources import files
    assert (files("cosim") / "data" / STUDY_LAYOUT_FILE).is_file()
    assert json.loads((ROOT / "cosim" / "data" / STUDY_LAYOUT_FILE).read_text()) == \
        shipped_study_layout()


def test_pose_units_reach_the_main_job_trace(trace):
    schema = {t: s for t, s, _ in trace_topics(trace)}
    assert schema["/plant/pose"] == "cosim.signal.plant.pose"
    from cosim.recording import read_channels
    chans = {c.topic: c for c in read_channels(trace)}
    assert chans["/plant/pose"].metadata["units"] == "m,m,rad"
    assert chans["/kf/pose"].schema["properties"]["phi"]["description"] == "unit: rad"
    assert chans["/rac/error"].metadata["units"] == "m,m,rad"
