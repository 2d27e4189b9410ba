"""A drawn diagram as one self-contained HTML page: the SVG inline, a panel of the blocks
by group (collapsing a group hides its blocks in the picture), the legend facts, the
one-step delays, the algebraic loops and the validation problems. No external resource.

Groups are the hierarchical name prefixes of :func:`cosim.draw.scene.group_of` ('' is the top
level); sub-diagrams will appear there as groups without a change here.
"""
from __future__ import annotations

from html import escape

from .scene import Scene

STYLE = """
body { font-family: DejaVu Sans, Helvetica, Arial, sans-serif; margin: 16px; color: #222; }
h1 { font-size: 18px; margin: 0 0 8px 0; }
.page { display: flex; gap: 16px; align-items: flex-start; }
.picture { overflow: auto; border: 1px solid #ccc; flex: 1; }
.side { width: 320px; font-size: 13px; }
details { margin-bottom: 8px; }
summary { cursor: pointer; font-weight: bold; }
li.problem, .problems li { color: #d00000; }
.svg-hidden { display: none; }
g.block.highlight rect { stroke-width: 4; }
"""

SCRIPT = """
(function () {
  var svg = document.querySelector('.picture svg');
  function ends(g) {
    var edges = svg.querySelectorAll('g.edge');
    for (var i = 0; i < edges.length; i++) {
      var e = edges[i];
      var s = e.getAttribute('data-src').split('.')[0];
      var d = e.getAttribute('data-dst').split('.')[0];
      var hidden = function (n) {
        var b = svg.querySelector('g.block[data-name="' + n + '"]');
        return b && b.closest('g.group').classList.contains('svg-hidden');
      };
      e.classList.toggle('svg-hidden', hidden(s) || hidden(d));
    }
  }
  document.querySelectorAll('details.group').forEach(function (d) {
    d.addEventListener('toggle', function () {
      var name = d.getAttribute('data-group');
      if (name === '') { return; }
      svg.querySelectorAll('g.group').forEach(function (g) {
        if (g.getAttribute('data-group') === name) { g.classList.toggle('svg-hidden', !d.open); }
      });
      ends();
    });
  });
  document.querySelectorAll('li[data-block]').forEach(function (li) {
    li.addEventListener('click', function () {
      svg.querySelectorAll('g.block.highlight').forEach(function (g) { g.classList.remove('highlight'); });
      var g = svg.querySelector('g.block[data-name="' + li.getAttribute('data-block') + '"]');
      if (g) { g.classList.add('highlight'); g.scrollIntoView({block: 'center', inline: 'center'}); }
    });
  });
})();
"""


def _list(title: str, items: list[str], cls: str, open_: bool = True) -> str:
    if not items:
        return ""
    lis = "".join(f"<li>{escape(i)}</li>" for i in items)
    return (f'<details class="{cls}"{" open" if open_ else ""}><summary>{escape(title)} '
            f"({len(items)})</summary><ul>{lis}</ul></details>")


def _block_item(b) -> str:
    cls = ' class="problem"' if b.problems else ""
    badge = f", {escape(b.badge)}" if b.badge else ""
    return (f'<li data-block="{escape(b.name)}"{cls}>{escape(b.name)} '
            f"<small>({escape(b.type)}{badge})</small></li>")


def to_html(scene: Scene, svg: str) -> str:
    groups: dict[str, list[str]] = {}
    for name, b in scene.blocks.items():
        groups.setdefault(b.group, []).append(name)
    panel = []
    for gname, names in groups.items():
        lis = "".join(_block_item(scene.blocks[n]) for n in names)
        label = gname or "top level"
        panel.append(f'<details class="group" data-group="{escape(gname)}" open><summary>'
                     f"{escape(label)} ({len(names)} blocks)</summary><ul>{lis}</ul></details>")
    panel.append(_list("sample times", list(scene.rates.values()), "rates"))
    panel.append(_list("algebraic loops", [
        f"{'allowed' if lp.allowed else 'REFUSED'}: {lp.text}" for lp in scene.loops], "loops"))
    panel.append(_list("one-step delays and held signals", scene.delays, "delays", False))
    panel.append(_list("problems", scene.problems, "problems"))
    status = "valid" if scene.valid else f"{len(scene.problems)} problem(s)"
    return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            f"<title>{escape(scene.name)}</title><style>{STYLE}</style></head><body>"
            f"<h1>{escape(scene.name)} <small>({escape(scene.file)}; {status})</small></h1>"
            f'<div class="page"><div class="picture">{svg}</div>'
            f'<div class="side">{"".join(panel)}</div></div>'
            f"<script>{SCRIPT}</script></body></html>\n")
