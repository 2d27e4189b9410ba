"""``cosim draw``: a diagram as a picture (SVG, PNG or self-contained HTML).

scene (what is shown, from the engine's analysis) -> layout (geometry: grandalf or Graphviz)
-> paint (shapes) -> svg / png / html (writers). :func:`draw` does all of it.
"""
from __future__ import annotations

import os
from pathlib import Path

from ..errors import InputError

FORMATS = (".svg", ".png", ".html")


def render(path: str | os.PathLike, fmt: str = ".svg", *, overrides: list[str] | None = None,
           engine: str = "auto", no_modules: bool = False):
    """The picture of the diagram ``path``: SVG or HTML text, or (``.png``) the painted
    Picture; and its Scene."""
    from .layout import layout
    from .paint import paint
    from .scene import build_scene
    from .svg import to_svg
    scene = build_scene(path, overrides, no_modules=no_modules)
    pic = paint(scene, layout(scene, engine))
    if fmt == ".png":
        return pic, scene
    svg = to_svg(pic)
    if fmt == ".html":
        from .html import to_html
        return to_html(scene, svg), scene
    return svg, scene


def draw(path: str | os.PathLike, output: str | os.PathLike, *,
         overrides: list[str] | None = None, engine: str = "auto", no_modules: bool = False):
    """Write the picture of the diagram ``path`` to ``output`` (.svg, .png or .html, by its
    extension); return the Scene (``scene.problems`` lists what validation found)."""
    out = Path(output)
    fmt = out.suffix.lower()
    if fmt not in FORMATS:
        raise InputError(f"cannot draw to {out}: unknown extension {out.suffix or '(none)'!r} "
                         f"(hint: use one of {', '.join(FORMATS)})")
    if not out.parent.is_dir():
        raise InputError(f"cannot write {out}: the folder {out.parent} does not exist "
                         "(hint: create it first)")
    if not os.access(out.parent, os.W_OK) or out.is_dir() or \
            out.exists() and not os.access(out, os.W_OK):
        raise InputError(f"cannot write {out}: not writable (hint: choose another -o path)")
    result, scene = render(path, fmt, overrides=overrides, engine=engine, no_modules=no_modules)
    try:
        if fmt == ".png":
            from .png import write_png
            write_png(result, out)
        else:
            out.write_text(result, encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot write {out}: {exc.strerror or exc} "
                         "(hint: choose another -o path)") from None
    return scene
