"""The README's picture is what `cosim draw` makes of the diagram now (never stale)."""
from __future__ import annotations

from pathlib import Path

from cosim.draw import render

ROOT = Path(__file__).resolve().parents[3]
DIAGRAM = "diagrams/paper/rac_afc_kf_harmonic.yaml"
PICTURE = ROOT / "docs" / "img" / "rac_afc_kf.svg"
REGENERATE = f"cosim draw {DIAGRAM} -o docs/img/rac_afc_kf.svg --layout grandalf"


def test_the_committed_picture_equals_a_fresh_drawing(monkeypatch):
    monkeypatch.chdir(ROOT)   # the picture's title names the diagram as the command did
    svg, scene = render(DIAGRAM, ".svg", engine="grandalf")
    assert scene.valid
    assert PICTURE.read_text(encoding="utf-8") == svg, f"stale: run `{REGENERATE}`"


def test_the_readme_shows_it():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert "docs/img/rac_afc_kf.svg" in readme and REGENERATE in (
        ROOT / "docs" / "drawing.md").read_text(encoding="utf-8")
