"""The HTML picture opened in headless Chromium (the Debian package): no console message,
every block's element present, a screenshot taken. Skips where Chromium is absent."""
from __future__ import annotations

import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from cosim.draw import draw, render

ROOT = Path(__file__).resolve().parents[3]
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="headless Chromium is not installed")
CONSOLE = re.compile(r":CONSOLE[:(]")


def chromium(page: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--enable-logging=stderr",
         "--v=0", f"--user-data-dir={page.parent / 'profile'}", *args, page.as_uri()],
        capture_output=True, text=True, timeout=120)


def console_lines(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if CONSOLE.search(line)]


def test_the_console_check_sees_a_script_error(tmp_path):
    page = tmp_path / "bad.html"
    page.write_text("<html><body><script>nosuch();</script></body></html>")
    lines = console_lines(chromium(page, "--dump-dom").stderr)
    assert any("nosuch is not defined" in line for line in lines)


@pytest.mark.parametrize("name", ["paper/rac_afc_kf_harmonic.yaml", "demo.yaml"])
def test_html_renders_without_console_messages_with_every_block(tmp_path, name):
    page = tmp_path / "d.html"
    scene = draw(ROOT / "diagrams" / name, page, engine="grandalf")
    shot = tmp_path / "shot.png"
    r = chromium(page, "--window-size=1600,1000", f"--screenshot={shot}")
    assert r.returncode == 0, r.stderr[-2000:]
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and shot.stat().st_size > 10_000
    assert console_lines(r.stderr) == []
    dom = chromium(page, "--dump-dom")
    assert console_lines(dom.stderr) == []
    html = dom.stdout
    for block in scene.blocks:   # in the picture and in the side panel, after the script ran
        assert html.count(f'data-name="{block}"') == 1, block
        assert f'data-block="{block}"' in html
    assert len(re.findall(r'class="edge[ "]', html)) == len(scene.edges)


def test_html_embeds_the_same_svg_and_loads_nothing_external(tmp_path):
    path = ROOT / "diagrams" / "demo.yaml"
    html, _ = render(path, ".html", engine="grandalf")
    svg, _ = render(path, ".svg", engine="grandalf")
    assert svg in html
    assert not re.search(r'(src|href)="(https?:)?//', html)
    body = html[html.index("<svg"):html.index("</svg>") + 6]
    ET.fromstring(body)   # well-formed inline SVG
