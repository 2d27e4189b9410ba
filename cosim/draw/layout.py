"""Geometry of a scene: box sizes, a layered left-to-right placement, and edge routes.

Placement is grandalf's Sugiyama layout (pure Python, always installed) or Graphviz ``dot``
(used by ``engine="auto"`` when the ``dot`` program is on PATH; never required). Feedback
connections (back edges of a depth-first walk from the source blocks, in declaration order)
do not take part in the layering: they are routed back underneath the diagram, as a control
engineer draws them. Forward connections go out of an output port to the right and into an
input port from the left, through the layout's bend points for edges that span layers.
"""
from __future__ import annotations

import shutil
import subprocess
from dataclasses import dataclass, field

from .scene import PortView, Scene

CHAR_W = 7.0        # px per character of 12 px text (a conservative sans-serif average)
PORT_PITCH = 18.0   # px between port rows
HEADER_H = 38.0     # px: name and type lines
GAP_X, GAP_Y = 70.0, 34.0   # px between layers / between boxes of a layer
MARGIN = 24.0
STUB = 12.0         # px of straight wire out of a port
STUB_IN = 30.0      # px of straight wire into a port (room for a delay mark)
LANE = 14.0         # px between feedback lanes under the diagram


@dataclass
class Box:
    x: float
    y: float
    w: float
    h: float
    ins: dict[str, float] = field(default_factory=dict)    # input port -> y of its pin
    outs: dict[str, float] = field(default_factory=dict)   # output port -> y of its pin


@dataclass
class Route:
    points: list[tuple[float, float]]
    feedback: bool = False


@dataclass
class Layout:
    boxes: dict[str, Box]
    routes: list[Route]          # one per scene edge, same order
    width: float
    height: float                # of the diagram area (the legend goes below)
    engine: str = "grandalf"


def port_label(p: PortView) -> str:
    """A port's name, with its size when it is a vector: ``pose [3]``."""
    return p.name + (f" [{p.size}]" if p.size not in (None, 1) else "")


def box_size(scene: Scene, name: str) -> tuple[float, float]:
    b = scene.blocks[name]
    longest_in = max((len(port_label(p)) for p in b.inputs), default=0)
    longest_out = max((len(port_label(p)) for p in b.outputs), default=0)
    w = max(len(b.name) * (CHAR_W + 1), len(b.type) * CHAR_W, len(b.badge) * CHAR_W * 0.9,
            (longest_in + longest_out) * CHAR_W * 0.9 + 30) + 24
    rows = max(len(b.inputs), len(b.outputs), 1)
    return round(max(w, 96.0)), HEADER_H + rows * PORT_PITCH + 6


def feedback_edges(scene: Scene) -> set[int]:
    """Indices of edges that close a cycle: back edges of a DFS started at the blocks no
    connection drives (declaration order), then at any block not yet reached."""
    succ: dict[str, list[tuple[str, int]]] = {n: [] for n in scene.blocks}
    driven = set()
    for i, e in enumerate(scene.edges):
        succ[e.src].append((e.dst, i))
        driven.add(e.dst)
    state: dict[str, int] = {}   # 1 on the stack, 2 done
    back: set[int] = set()
    starts = [n for n in scene.blocks if n not in driven] + list(scene.blocks)
    for s in starts:
        if s in state:
            continue
        stack = [(s, iter(succ[s]))]
        state[s] = 1
        while stack:
            node, it = stack[-1]
            nxt = next(it, None)
            if nxt is None:
                state[node] = 2
                stack.pop()
                continue
            dst, i = nxt
            if state.get(dst) == 1:
                back.add(i)
            elif dst not in state:
                state[dst] = 1
                stack.append((dst, iter(succ[dst])))
    return back


def layout(scene: Scene, engine: str = "auto") -> Layout:
    """Place the boxes and route the edges; ``engine``: auto | grandalf | dot."""
    if engine not in ("auto", "grandalf", "dot"):
        raise ValueError(f"unknown layout engine {engine!r}")
    sizes = {n: box_size(scene, n) for n in scene.blocks}
    back = feedback_edges(scene)
    forward = sorted({(e.src, e.dst) for i, e in enumerate(scene.edges)
                      if i not in back and e.src != e.dst})
    use_dot = engine == "dot" or engine == "auto" and shutil.which("dot") is not None
    if use_dot:
        centres, bends = _dot(scene, sizes, forward), {}
    else:
        centres, bends = _grandalf(scene, sizes, forward)
    boxes = {}
    for n, (cx, cy) in centres.items():
        w, h = sizes[n]
        boxes[n] = _pins(scene, n, Box(cx - w / 2, cy - h / 2, w, h))
    _normalise(boxes, bends)
    routes, bottom = _routes(scene, boxes, bends, back)
    width = max((b.x + b.w for b in boxes.values()), default=0) + MARGIN + LANE * len(back)
    return Layout(boxes, routes, round(width + MARGIN), round(bottom + MARGIN),
                  "dot" if use_dot else "grandalf")


def _pins(scene: Scene, name: str, box: Box) -> Box:
    b = scene.blocks[name]
    for side, ports in ((box.ins, b.inputs), (box.outs, b.outputs)):
        for j, p in enumerate(ports):
            side[p.name] = box.y + HEADER_H + (j + 0.5) * PORT_PITCH
    return box


def _grandalf(scene: Scene, sizes, forward):
    from grandalf.graphs import Edge, Graph, Vertex
    from grandalf.layouts import SugiyamaLayout

    class View:
        def __init__(self, w, h):
            self.w, self.h, self.xy = w, h, (0.0, 0.0)

    class EdgePath:
        def __init__(self):
            self.points: list = []

        def setpath(self, pts):
            self.points = list(pts)

    verts = {n: Vertex(n) for n in scene.blocks}
    for n, v in verts.items():
        w, h = sizes[n]
        v.view = View(h, w)          # laid out top-down, then turned: x <-> y
    edges = {}
    for s, d in forward:
        e = Edge(verts[s], verts[d])
        e.view = EdgePath()
        edges[(s, d)] = e
    g = Graph(list(verts.values()), list(edges.values()))
    centres: dict[str, tuple[float, float]] = {}
    bends: dict[tuple[str, str], list] = {}
    offset = 0.0
    for comp in g.C:
        sug = SugiyamaLayout(comp)
        sug.xspace, sug.yspace = GAP_Y, GAP_X
        roots = [v for v in comp.sV if not v.e_in()]
        sug.init_all(roots=roots or None, inverted_edges=[])
        sug.draw(3)
        names = [v.data for v in comp.sV]
        top = min(verts[n].view.xy[0] - verts[n].view.w / 2 for n in names)
        for n in names:
            gx, gy = verts[n].view.xy
            centres[n] = (gy, gx - top + offset)
        for key, e in edges.items():
            if key[0] in names:
                bends[key] = [(py, px - top + offset) for px, py in e.view.points[1:-1]]
        offset = max(centres[n][1] + sizes[n][1] / 2 for n in names) + GAP_Y
    return centres, bends


def _dot(scene: Scene, sizes, forward) -> dict[str, tuple[float, float]]:
    ids = {n: f"n{i}" for i, n in enumerate(scene.blocks)}
    lines = ["digraph G { rankdir=LR; nodesep=0.45; ranksep=0.9; node [shape=box, fixedsize=true];"]
    for n, (w, h) in sizes.items():
        lines.append(f'{ids[n]} [width={w / 72:.3f}, height={h / 72:.3f}];')
    lines += [f"{ids[s]} -> {ids[d]};" for s, d in forward]
    lines.append("}")
    out = subprocess.run(["dot", "-Tplain"], input="\n".join(lines), capture_output=True,
                         text=True, check=True, timeout=60).stdout
    names = {v: k for k, v in ids.items()}
    height = 0.0
    pos = {}
    for row in out.splitlines():
        f = row.split()
        if f and f[0] == "graph":
            height = float(f[3]) * 72
        elif f and f[0] == "node":
            pos[names[f[1]]] = (float(f[2]) * 72, height - float(f[3]) * 72)
    return pos


def _normalise(boxes: dict[str, Box], bends) -> None:
    if not boxes:
        return
    dx = MARGIN - min(b.x for b in boxes.values())
    dy = MARGIN - min(b.y for b in boxes.values())
    for b in boxes.values():
        b.x, b.y = b.x + dx, b.y + dy
        b.ins = {k: v + dy for k, v in b.ins.items()}
        b.outs = {k: v + dy for k, v in b.outs.items()}
    for key, pts in bends.items():
        bends[key] = [(x + dx, y + dy) for x, y in pts]


def _routes(scene: Scene, boxes, bends, back: set[int]):
    bottom = max((b.y + b.h for b in boxes.values()), default=MARGIN)
    lane = 0
    routes = []
    for i, e in enumerate(scene.edges):
        s, d = boxes[e.src], boxes[e.dst]
        x1, y1 = s.x + s.w, s.outs.get(e.src_port, s.y + s.h / 2)
        x2, y2 = d.x, d.ins.get(e.dst_port, d.y + d.h / 2)
        if i in back or e.src == e.dst:
            lane += 1
            yb = bottom + 18 + lane * LANE
            xo = x1 + STUB + lane * 4
            xi = x2 - STUB_IN - lane * 4
            routes.append(Route([(x1, y1), (xo, y1), (xo, yb), (xi, yb), (xi, y2), (x2, y2)],
                                True))
            continue
        mids = bends.get((e.src, e.dst), [])
        pts = [(x1, y1), (x1 + STUB, y1)]
        if mids:   # the layout's bend points of an edge that spans layers
            pts += mids
        else:
            xm = (x1 + STUB + x2 - STUB_IN) / 2
            pts += [(xm, y1), (xm, y2)]
        pts += [(x2 - STUB_IN, y2), (x2, y2)]
        routes.append(Route(pts))
    return routes, bottom + 18 + lane * LANE
