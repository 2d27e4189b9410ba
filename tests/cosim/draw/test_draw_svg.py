"""`cosim draw`: the SVG's structure (not its pixels) for every diagram, and what it marks."""
from __future__ import annotations

import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml

from cosim.cli import main
from cosim.diagram import load
from cosim.draw import render
from cosim.elaborate import elaborate
from cosim.schedule import wire_delays
from svgdoc import groups, texts

ROOT = Path(__file__).resolve().parents[3]
NS = {"s": "http://www.w3.org/2000/svg"}


def _sub_diagram(path: Path) -> bool:
    """A diagram with inports (its own or through ``extends``) runs, and is drawn, only
    inside the diagrams that include it."""
    data = yaml.safe_load(path.read_text())
    if "inports" in data:
        return True
    parent = data.get("extends")
    return isinstance(parent, str) and _sub_diagram((path.parent / parent).resolve())


DIAGRAMS = sorted(p for p in (ROOT / "diagrams").rglob("*.yaml")
                  if not p.name.startswith("_") and "sweeps" not in p.parts
                  and not _sub_diagram(p))


def parse(svg: str):
    return ET.fromstring(svg)


@pytest.mark.parametrize("path", DIAGRAMS, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_diagram_draws_a_valid_svg_with_every_block_and_connection(path, tmp_path):
    out = tmp_path / "d.svg"
    assert main(["draw", str(path), "-o", str(out), "--layout", "grandalf"]) == 0
    root = ET.parse(out).getroot()
    model = elaborate(load(path))
    blocks = groups(root, "block")
    assert sorted(g.get("data-name") for g in blocks) == sorted(model.nodes)
    for g in blocks:
        name = g.get("data-name")
        node = model.nodes[name]
        shown = texts(g)
        assert name in shown and node.type_name in shown
        for port in list(node.inputs) + list(node.outputs):   # inputs left, outputs right
            assert any(t.split(" [")[0] == port for t in shown), (name, port)
    edges = groups(root, "edge")
    assert len(edges) == len(model.wires)
    assert {(g.get("data-src"), g.get("data-dst")) for g in edges} == \
        {(f"{w.src}.{w.src_port}", f"{w.dst}.{w.dst_port}") for w in model.wires}
    legend = groups(root, "legend")
    assert len(legend) == 1
    rates = {g.get("data-rate") for g in groups(root, "legend-rate")}
    assert rates == {g.get("data-rate") for g in blocks}


def test_ports_sit_on_the_left_for_inputs_and_the_right_for_outputs():
    svg, scene = render(ROOT / "diagrams" / "demo.yaml", engine="grandalf")
    root = parse(svg)
    err = next(g for g in groups(root, "block") if g.get("data-name") == "err")
    rect = err.find("s:rect", NS)
    x0, w = float(rect.get("x")), float(rect.get("width"))
    anchors = {t.text: (float(t.get("x")), t.get("text-anchor")) for t in err.iter(f"{{{NS['s']}}}text")}
    assert anchors["u1"][0] < x0 + w / 2 and anchors["u1"][1] == "start"
    assert anchors["y"][0] > x0 + w / 2 and anchors["y"][1] == "end"


def test_feedback_is_routed_back_underneath_every_block():
    svg, _ = render(ROOT / "diagrams" / "demo.yaml", engine="grandalf")
    root = parse(svg)
    fb = groups(root, "feedback")
    assert [(g.get("data-src"), g.get("data-dst")) for g in fb] == [("plant.y", "err.u2")]
    bottom = max(float(g.find("s:rect", NS).get("y")) + float(g.find("s:rect", NS).get("height"))
                 for g in groups(root, "block"))
    pts = [tuple(map(float, p.split(","))) for p in
           fb[0].find("s:polyline", NS).get("points").split()]
    assert max(y for _, y in pts) > bottom + 10
    # forward edges go left to right: the reference is left of the plant
    xs = {g.get("data-name"): float(g.find("s:rect", NS).get("x")) for g in groups(root, "block")}
    assert xs["ref"] < xs["err"] < xs["pd"] < xs["sat"] < xs["plant"]


def test_signal_size_and_element_selection_label_the_connections(tmp_path):
    d = tmp_path / "sel.yaml"
    d.write_text("""
simulation: {step: 0.01, stop_time: 0.1}
blocks:
  src: {type: constant, params: {value: [1.0, 2.0, 3.0]}}
  g:   {type: gain, params: {k: 2.0}}
  m:   {type: mux, params: {sizes: [1, 2]}}
connections:
  - src.y[0:2] -> g.u
  - g.y -> m.u2
  - src.y[2] -> m.u1
""")
    root = parse(render(d, engine="grandalf")[0])
    labels = {(g.get("data-src"), g.get("data-dst")): g.get("data-label") for g in groups(root, "edge")}
    assert labels[("src.y", "g.u")] == "2[0:2]"
    assert labels[("g.y", "m.u2")] == "2"
    assert labels[("src.y", "m.u1")] == "1[2]"
    for g in groups(root, "edge"):   # the label is drawn, not only an attribute
        assert g.get("data-label") in texts(g)


def test_sample_time_colours_have_a_legend_entry_per_rate(tmp_path):
    d = tmp_path / "rates.yaml"
    d.write_text("""
simulation: {step: 0.01, stop_time: 0.1}
blocks:
  src:  {type: sine, params: {amplitude: 1.0, frequency: 1.0}}
  fast: {type: unit_delay, sample_time: -1}
  slow: {type: unit_delay, sample_time: 0.05}
connections:
  - src.y -> fast.u
  - fast.y -> slow.u
""")
    root = parse(render(d, engine="grandalf")[0])
    legend = {g.get("data-rate"): texts(g)[0] for g in groups(root, "legend-rate")}
    assert legend == {"continuous": "continuous", "base": "base step 0.01 s",
                      "d5o0": "every 0.05 s"}
    stroke = {g.get("data-name"): g.find("s:rect", NS).get("stroke") for g in groups(root, "block")}
    assert len(set(stroke.values())) == 3
    swatch = {g.get("data-rate"): g.find("s:rect", NS).get("stroke")
              for g in groups(root, "legend-rate")}
    assert stroke["slow"] == swatch["d5o0"] and stroke["src"] == swatch["continuous"]


def test_allowed_algebraic_loop_and_one_step_delays_as_cosim_explain_reports():
    path = ROOT / "diagrams" / "paper" / "rac_afc_kf_harmonic.yaml"
    root = parse(render(path, engine="grandalf")[0])
    loop = {g.get("data-name") for g in groups(root, "block") if g.get("data-loop") == "allowed"}
    assert loop == {"motor", "plant", "afc"}
    model = elaborate(load(path))
    late = {(f"{w.src}.{w.src_port}", f"{w.dst}.{w.dst_port}") for w, _, _ in wire_delays(model)}
    marked = {(g.get("data-src"), g.get("data-dst")) for g in groups(root, "edge")
              if g.get("data-delay")}
    assert marked == late and len(late) >= 3
    kf_u = next(g for g in groups(root, "edge") if g.get("data-dst") == "kf.u")
    assert kf_u.get("data-delay") == "delay" and "z\u207b\u00b9" in texts(kf_u)
    assert "allowed" in " ".join(texts(groups(root, "legend")[0]))


@pytest.mark.parametrize("name, kind", [("rac_afc_harmonic_motor_fmu.yaml", "cs"),
                                        ("rac_afc_harmonic_motor_fmu_me.yaml", "me")])
def test_fmu_blocks_show_kind_and_fmi_version(name, kind):
    root = parse(render(ROOT / "diagrams" / "fmu" / name, engine="grandalf")[0])
    fmus = [g for g in groups(root, "block") if g.get("data-type") == "fmu"]
    assert fmus and all(g.get("data-fmu", "").startswith(f"FMU {kind}, FMI ") for g in fmus)
    assert all(g.get("data-fmu") in texts(g) for g in fmus)


def test_the_same_diagram_gives_the_same_bytes():
    path = ROOT / "diagrams" / "paper" / "rac_afc_none.yaml"
    assert render(path, engine="grandalf")[0] == render(path, engine="grandalf")[0]


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz dot is not installed")
def test_graphviz_layout_draws_the_same_structure_left_to_right():
    path = ROOT / "diagrams" / "demo.yaml"
    by_dot, scene = render(path, engine="dot")
    by_grandalf, _ = render(path, engine="grandalf")
    assert by_dot != by_grandalf   # really another placement
    root = parse(by_dot)
    xs = {g.get("data-name"): float(g.find("s:rect", NS).get("x")) for g in groups(root, "block")}
    assert set(xs) == set(scene.blocks)
    assert xs["ref"] < xs["err"] < xs["pd"] < xs["sat"] < xs["plant"]
    assert [g.get("data-src") for g in groups(root, "feedback")] == ["plant.y"]


def test_auto_layout_uses_dot_only_when_it_is_on_path(monkeypatch):
    from cosim.draw import layout as lay
    from cosim.draw.scene import build_scene
    scene = build_scene(ROOT / "diagrams" / "demo.yaml")
    monkeypatch.setattr(lay.shutil, "which", lambda name: None)
    assert lay.layout(scene).engine == "grandalf"


def test_blocks_are_grouped_by_the_hierarchy_hook(tmp_path):
    """Sub-diagrams name blocks ``robot.plant``; any grouping function gives one SVG
    group and one collapsible HTML section per group."""
    from cosim.draw.html import to_html
    from cosim.draw.layout import layout
    from cosim.draw.paint import paint
    from cosim.draw.scene import build_scene, group_of
    from cosim.draw.svg import to_svg
    assert group_of("robot.plant") == "robot" and group_of("plant") == ""
    assert group_of("robot.sensors.enc") == "robot.sensors"
    sensors = {"enc", "odo", "lrf", "cam", "meas"}
    scene = build_scene(ROOT / "diagrams" / "paper" / "rac_afc_kf_none.yaml",
                        group=lambda n: "sensors" if n in sensors else "")
    svg = to_svg(paint(scene, layout(scene, "grandalf")))
    root = parse(svg)
    by_group = {g.get("data-group"): {b.get("data-name") for b in groups(g, "block")}
                for g in groups(root, "group")}
    assert by_group["sensors"] == sensors and by_group[""] == set(scene.blocks) - sensors
    html = to_html(scene, svg)
    assert html.count('<details class="group"') == 2
    assert '<details class="group" data-group="sensors" open><summary>sensors (5 blocks)' in html


def test_a_hierarchical_diagram_is_drawn_with_one_group_per_subsystem():
    from cosim.draw.layout import layout
    from cosim.draw.paint import paint
    from cosim.draw.scene import build_scene
    from cosim.draw.svg import to_svg
    scene = build_scene(ROOT / "diagrams" / "paper" / "hierarchical" / "rac_afc_kf_constant.yaml")
    root = parse(to_svg(paint(scene, layout(scene, "grandalf"))))
    by_group = {g.get("data-group"): {b.get("data-name") for b in groups(g, "block")}
                for g in groups(root, "group")}
    assert set(by_group) >= {"robot", "controller"}, by_group
    assert all(name.startswith(group + ".") for group, names in by_group.items() if group
               for name in names)
