"""`cosim report` shows the drawn block diagram of each controller."""
import xml.etree.ElementTree as ET

from cosim import check
from wmr_study.cases import diagram_dir
from wmr_study.report import DRAWN_CONTROLLERS, diagram_pictures

SVG = "{http://www.w3.org/2000/svg}"


def test_the_report_embeds_one_picture_per_controller(quick_report):
    _, out = quick_report
    md = (out / "report.md").read_text()
    assert "## The controllers' block diagrams" in md
    for c in ("rac", "afc", "rac_afc", "rac_afc_kf"):
        assert f"](diagram_{c}.svg)" in md
        assert (out / f"diagram_{c}.svg").is_file()


def test_each_picture_holds_its_diagrams_blocks(tmp_path):
    lines = diagram_pictures(tmp_path)
    assert sum(l.startswith("![") for l in lines) == len(DRAWN_CONTROLLERS) == 4
    for c in DRAWN_CONTROLLERS:
        root = ET.parse(tmp_path / f"diagram_{c}.svg").getroot()
        names = {g.get("data-name") for g in root.iter(f"{SVG}g")
                 if "block" in g.get("class", "").split()}
        assert names == set(check(diagram_dir() / f"{c}_none.yaml").nodes)
