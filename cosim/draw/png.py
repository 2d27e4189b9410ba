"""A painted picture as PNG, rendered with matplotlib's Agg backend (no display needed)."""
from __future__ import annotations

from pathlib import Path

from .paint import Group, Picture, Poly, Rect, Text

DPI = 100
PT_PER_PX = 72.0 / DPI


def write_png(pic: Picture, path: str | Path, scale: float = 1.5) -> None:
    import matplotlib
    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure
    from matplotlib.patches import FancyBboxPatch, Polygon
    from matplotlib.lines import Line2D

    fig = Figure(figsize=(pic.width / DPI, pic.height / DPI), dpi=DPI)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, pic.width)
    ax.set_ylim(pic.height, 0)
    ax.axis("off")

    def draw(node) -> None:
        if isinstance(node, Group):
            for c in node.children:
                draw(c)
        elif isinstance(node, Rect):
            ax.add_patch(FancyBboxPatch(
                (node.x, node.y), node.w, node.h,
                boxstyle=f"round,pad=0,rounding_size={node.rx}" if node.rx else "square,pad=0",
                facecolor=node.fill, edgecolor=node.stroke, linewidth=node.width * PT_PER_PX,
                linestyle="--" if node.dash else "-"))
        elif isinstance(node, Poly):
            if node.closed:
                ax.add_patch(Polygon(node.points, closed=True, facecolor=node.fill,
                                     edgecolor=node.stroke, linewidth=node.width * PT_PER_PX))
            else:
                xs, ys = zip(*node.points)
                ax.add_line(Line2D(xs, ys, color=node.stroke, linewidth=node.width * PT_PER_PX,
                                   linestyle="--" if node.dash else "-"))
        elif isinstance(node, Text):
            ax.text(node.x, node.y, node.text, fontsize=node.size * PT_PER_PX,
                    ha={"start": "left", "middle": "center", "end": "right"}[node.anchor],
                    va="baseline", color=node.fill, fontweight="bold" if node.bold else "normal",
                    fontstyle="italic" if node.italic else "normal")

    draw(pic.root)
    fig.savefig(path, dpi=DPI * scale, facecolor="white")
