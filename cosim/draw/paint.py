"""What is drawn where: a laid-out scene as a tree of simple shapes (boxes, polylines, text).

The SVG and PNG writers both render this tree, so the two pictures agree. Groups carry the
structure the SVG keeps (one group per block, per connection, the legend, the problems).

Colours: sample times as Simulink shows them (continuous black, then one colour per discrete
rate, fastest first; blue for the base step rather than Simulink's red, because red marks
problems here); algebraic loops on a yellow ground (allowed) or red (refused).
"""
from __future__ import annotations

from dataclasses import dataclass, field

from .layout import Layout, port_label
from .scene import Scene

RATE_COLOURS = ["#1f5fbf", "#2a9d3a", "#e08a00", "#8e44ad", "#00838f", "#8d6e63", "#c2185b"]
CONTINUOUS, UNKNOWN, PROBLEM = "#222222", "#888888", "#d00000"
LOOP_FILL, LOOP_EDGE = "#fff3c4", "#e08a00"
FMU_COLOUR = "#6a1b9a"
DELAY_MARK = {"delay": "z\u207b\u00b9", "hold": "ZOH", "rate": "RT"}
LINE_H = 16.0


@dataclass
class Rect:
    x: float
    y: float
    w: float
    h: float
    fill: str = "none"
    stroke: str = "#222222"
    width: float = 1.0
    rx: float = 0.0
    dash: str = ""


@dataclass
class Poly:
    points: list[tuple[float, float]]
    stroke: str = "#222222"
    width: float = 1.2
    fill: str = "none"
    closed: bool = False
    dash: str = ""


@dataclass
class Text:
    x: float
    y: float
    text: str
    size: float = 12.0
    anchor: str = "start"     # start | middle | end
    fill: str = "#222222"
    bold: bool = False
    italic: bool = False


@dataclass
class Group:
    cls: str
    attrs: dict[str, str] = field(default_factory=dict)
    title: str = ""
    children: list = field(default_factory=list)


@dataclass
class Picture:
    width: float
    height: float
    root: Group
    title: str


def rate_colours(scene: Scene) -> dict[str, str]:
    out, i = {}, 0
    for key in scene.rates:
        if key == "continuous":
            out[key] = CONTINUOUS
        elif key == "unknown":
            out[key] = UNKNOWN
        else:
            out[key] = RATE_COLOURS[i % len(RATE_COLOURS)]
            i += 1
    return out


def paint(scene: Scene, lay: Layout) -> Picture:
    colours = rate_colours(scene)
    root = Group("diagram", {"data-name": scene.name, "data-valid": str(scene.valid).lower()})
    groups: dict[str, Group] = {}
    for name, b in scene.blocks.items():   # blocks, inside their (hierarchy) group
        g = groups.get(b.group)
        if g is None:
            g = groups[b.group] = Group("group", {"data-group": b.group})
            root.children.append(g)
        g.children.append(_block(scene, name, lay, colours))
    edges = Group("edges")
    root.children.insert(0, edges)
    for i, (e, r) in enumerate(zip(scene.edges, lay.routes)):
        edges.children.append(_edge(scene, i, e, r, colours))
    y = lay.height + 8
    legend, y = _legend(scene, colours, y, lay.width)
    root.children.append(legend)
    width = max(lay.width, 420.0)
    if scene.problems:
        probs = Group("problems", title="problems found by validation")
        probs.children.append(Text(MARGIN_X, y + 14, f"{len(scene.problems)} problem(s):",
                                   13, fill=PROBLEM, bold=True))
        y += 18
        for p in scene.problems:
            probs.children.append(Text(MARGIN_X, y + 14, p, 11.5, fill=PROBLEM))
            width = max(width, MARGIN_X * 2 + len(p) * 6.4)
            y += LINE_H
        root.children.append(probs)
        y += 8
    title = f"{scene.name} ({scene.file})"
    return Picture(round(width), round(y + 12), root, title)


MARGIN_X = 24.0


def _block(scene: Scene, name: str, lay: Layout, colours) -> Group:
    b, box = scene.blocks[name], lay.boxes[name]
    loop = scene.loops[b.loop] if b.loop is not None else None
    bad = bool(b.problems)
    tip = [f"{b.name}: {b.type}", scene.rates.get(b.rate, b.rate)]
    if b.badge:
        tip.append(b.badge)
    if loop is not None:
        tip.append(f"algebraic loop ({'allowed, solved each step' if loop.allowed else 'refused'})")
    tip += [f"problem: {m}" for m in b.problems]
    attrs = {"id": f"block-{name}", "data-name": name, "data-type": b.type,
             "data-rate": b.rate}
    if b.badge:
        attrs["data-fmu"] = b.badge
    if loop is not None:
        attrs["data-loop"] = "allowed" if loop.allowed else "refused"
    if bad:
        attrs["data-problem"] = "true"
    g = Group("block" + (" problem" if bad else ""), attrs, "\n".join(tip))
    fill = "#ffecec" if bad else (LOOP_FILL if loop is not None and loop.allowed else
                                 "#ffe0e0" if loop is not None else "#ffffff")
    stroke = PROBLEM if bad else colours.get(b.rate, UNKNOWN)
    g.children.append(Rect(box.x, box.y, box.w, box.h, fill, stroke, 3.0 if bad else 2.0, 4.0))
    cx = box.x + box.w / 2
    g.children.append(Text(cx, box.y + 16, b.name, 13, "middle", bold=True))
    g.children.append(Text(cx, box.y + 30, b.type, 11, "middle", "#555555", italic=True))
    if b.badge:
        w = len(b.badge) * 6.2 + 10
        g.children.append(Rect(box.x + box.w - w, box.y - 9, w, 16, "#f3e5f5", FMU_COLOUR, 1, 3))
        g.children.append(Text(box.x + box.w - w / 2, box.y + 3, b.badge, 10, "middle",
                               FMU_COLOUR, bold=True))
    for ports, pins, side in ((b.inputs, box.ins, "in"), (b.outputs, box.outs, "out")):
        for p in ports:
            y = pins[p.name]
            colour = PROBLEM if p.problem else "#333333"
            x = box.x if side == "in" else box.x + box.w
            tri = [(x - 1, y - 4), (x + 5, y), (x - 1, y + 4)] if side == "in" else \
                [(x, y - 4), (x + 6, y), (x, y + 4)]
            g.children.append(Poly(tri, colour, 1, colour, True))
            label = port_label(p)
            tx = box.x + 8 if side == "in" else box.x + box.w - 8
            g.children.append(Text(tx, y + 4, label, 11, "start" if side == "in" else "end",
                                   colour, bold=p.problem))
    return g


def _edge(scene: Scene, i: int, e, r, colours) -> Group:
    loop = scene.loops[e.loop] if e.loop is not None else None
    colour = PROBLEM if e.problem else colours.get(scene.blocks[e.src].rate, UNKNOWN)
    width = 1.4
    if loop is not None:
        colour = colour if e.problem else (LOOP_EDGE if loop.allowed else PROBLEM)
        width = 2.6
    attrs = {"id": f"edge-{i}", "data-src": f"{e.src}.{e.src_port}",
             "data-dst": f"{e.dst}.{e.dst_port}", "data-label": e.label}
    if r.feedback:
        attrs["data-feedback"] = "true"
    if e.delay:
        attrs["data-delay"] = e.delay
    if loop is not None:
        attrs["data-loop"] = "allowed" if loop.allowed else "refused"
    if e.problem:
        attrs["data-problem"] = "true"
    tip = [f"{e.src}.{e.src_port} -> {e.dst}.{e.dst_port}" + (f": {e.label}" if e.label else "")]
    if e.delay_text:
        tip.append(e.delay_text)
    cls = "edge" + (" feedback" if r.feedback else "") + (" problem" if e.problem else "")
    g = Group(cls, attrs, "\n".join(tip))
    g.children.append(Poly(r.points, colour, width))
    (xe, ye) = r.points[-1]
    g.children.append(Poly([(xe - 7, ye - 4), (xe, ye), (xe - 7, ye + 4)], colour, 1, colour,
                           True))
    if e.label:   # above the wire, just before the input it drives
        g.children.append(Text(xe - 4, ye - 10, e.label, 10, "end", "#444444"))
    if e.delay:   # on the wire's last straight stretch
        mark = DELAY_MARK[e.delay]
        w = 8 + 6 * len(mark)
        g.children.append(Rect(xe - 8 - w, ye - 8, w, 16, "#ffffff", "#222222", 1, 2))
        g.children.append(Text(xe - 8 - w / 2, ye + 4, mark, 10, "middle", bold=True))
    return g


def _legend(scene: Scene, colours, y: float, width: float):
    g = Group("legend", title="legend")
    x = MARGIN_X
    g.children.append(Text(x, y + 14, "sample time:", 12, bold=True))
    x += 92
    for key, label in scene.rates.items():
        item = Group("legend-rate", {"data-rate": key})
        item.children.append(Rect(x, y + 4, 22, 12, "#ffffff", colours[key], 2.5, 2))
        item.children.append(Text(x + 28, y + 14, label, 11.5))
        g.children.append(item)
        x += 40 + len(label) * 6.6
    y += 20
    notes = ["feedback connections run back underneath"]
    if any(e.delay for e in scene.edges):
        notes.append("z\u207b\u00b9 one-step delay, ZOH held discrete output, RT rate change "
                     "(cosim explain)")
    if any(b.badge for b in scene.blocks.values()):
        notes.append("FMU blocks: kind (cs co-simulation, me model exchange) and FMI version")
    for k, lp in enumerate(scene.loops):
        state = "allowed (solved each step)" if lp.allowed else "REFUSED"
        notes.append(f"algebraic loop {k + 1}, {state}: {lp.text}")
    for n in notes:
        refused = "REFUSED" in n
        g.children.append(Text(MARGIN_X, y + 14, n, 11, fill=PROBLEM if refused else "#444444"))
        y += LINE_H
    return g, y + 6
