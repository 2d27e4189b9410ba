"""A painted picture as SVG text: one ``<g class="block">`` per block (``data-name``), one
``<g class="edge">`` per connection, a ``legend`` and, for an invalid diagram, ``problems``.
Every group has a ``<title>`` (the tooltip). Deterministic: same diagram, same bytes."""
from __future__ import annotations

from xml.sax.saxutils import escape, quoteattr

from .paint import Group, Picture, Poly, Rect, Text

FONT = "DejaVu Sans, Helvetica, Arial, sans-serif"


def _n(v: float) -> str:
    return f"{v:.1f}".rstrip("0").rstrip(".")


def _shape(s) -> str:
    if isinstance(s, Rect):
        dash = f' stroke-dasharray="{s.dash}"' if s.dash else ""
        return (f'<rect x="{_n(s.x)}" y="{_n(s.y)}" width="{_n(s.w)}" height="{_n(s.h)}" '
                f'rx="{_n(s.rx)}" fill="{s.fill}" stroke="{s.stroke}" '
                f'stroke-width="{_n(s.width)}"{dash}/>')
    if isinstance(s, Poly):
        pts = " ".join(f"{_n(x)},{_n(y)}" for x, y in s.points)
        tag = "polygon" if s.closed else "polyline"
        dash = f' stroke-dasharray="{s.dash}"' if s.dash else ""
        return (f'<{tag} points="{pts}" fill="{s.fill}" stroke="{s.stroke}" '
                f'stroke-width="{_n(s.width)}" stroke-linejoin="round"{dash}/>')
    if isinstance(s, Text):
        style = (' font-weight="bold"' if s.bold else "") + \
            (' font-style="italic"' if s.italic else "")
        return (f'<text x="{_n(s.x)}" y="{_n(s.y)}" font-size="{_n(s.size)}" '
                f'text-anchor="{s.anchor}" fill="{s.fill}"{style}>{escape(s.text)}</text>')
    raise TypeError(f"cannot write {type(s).__name__} as SVG")


def _group(g: Group, out: list[str], depth: int) -> None:
    pad = "  " * depth
    attrs = "".join(f" {k}={quoteattr(v)}" for k, v in g.attrs.items())
    out.append(f'{pad}<g class="{g.cls}"{attrs}>')
    if g.title:
        out.append(f"{pad}  <title>{escape(g.title)}</title>")
    for c in g.children:
        if isinstance(c, Group):
            _group(c, out, depth + 1)
        else:
            out.append(f"{pad}  {_shape(c)}")
    out.append(f"{pad}</g>")


def to_svg(pic: Picture) -> str:
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{_n(pic.width)}" '
           f'height="{_n(pic.height)}" viewBox="0 0 {_n(pic.width)} {_n(pic.height)}" '
           f'font-family="{FONT}">',
           f"  <title>{escape(pic.title)}</title>",
           f'  <rect class="background" x="0" y="0" width="{_n(pic.width)}" '
           f'height="{_n(pic.height)}" fill="#ffffff"/>']
    _group(pic.root, out, 1)
    out.append("</svg>")
    return "\n".join(out) + "\n"
