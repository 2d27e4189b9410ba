"""Reading the drawn SVG in tests: groups by class, their texts."""
from __future__ import annotations

SVG = "{http://www.w3.org/2000/svg}"


def groups(root, cls: str) -> list:
    """Every ``<g>`` whose class list holds ``cls``, in document order."""
    return [g for g in root.iter(f"{SVG}g") if cls in g.get("class", "").split()]


def texts(g) -> list[str]:
    return [t.text for t in g.iter(f"{SVG}text")]
