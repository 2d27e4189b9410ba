"""``min``/``max`` of the model description, checked on an FMU's inputs and start values.

The mode is the block's ``limits`` (``auto`` = the diagram's ``simulation.fmu_limits``,
else ``warn``): ``warn`` logs one warning per element (then stops checking it), ``fail``
stops the run, ``off`` checks nothing. An Enumeration value that is none of the type's
items is always an error, whatever the mode (the FMU cannot hold it, as an Int8 cannot
hold 200).
"""
from __future__ import annotations

MODES = ("warn", "fail", "off")


def _num(text) -> float | None:
    try:
        return None if text is None else float(text)
    except (TypeError, ValueError):
        return None


def bounds(v) -> tuple[float, float, frozenset | None] | None:
    """(min, max, legal values or None) of variable ``v``: its own min/max, else its
    declared type's; for an Enumeration also its items. None when unbounded."""
    dt = getattr(v, "declaredType", None)
    lo = _num(v.min) if v.min is not None else _num(getattr(dt, "min", None))
    hi = _num(v.max) if v.max is not None else _num(getattr(dt, "max", None))
    legal = None
    if v.type == "Enumeration" and dt is not None and getattr(dt, "items", None):
        legal = frozenset(int(i.value) for i in dt.items)
        lo = min(legal) if lo is None else lo
        hi = max(legal) if hi is None else hi
    if lo is None and hi is None:
        return None
    return (-float("inf") if lo is None else lo, float("inf") if hi is None else hi, legal)


def describe(lo: float, hi: float, legal) -> str:
    if legal is not None:
        return "one of " + ", ".join(str(x) for x in sorted(legal))
    return f"{lo:g}..{hi:g}"


def inside(x: float, lo: float, hi: float, legal) -> bool:
    return lo <= x <= hi and (legal is None or round(x) in legal)


def start_problems(label: str, starts) -> list[tuple[bool, str]]:
    """(hard, message) for each start value outside its variable's range."""
    out = []
    for v, vals in starts:
        b = bounds(v)
        if b is None:
            continue
        for k, x in enumerate(vals):
            if isinstance(x, (int, float)) and not inside(float(x), *b):
                el = f"[{k}]" if len(vals) > 1 else ""
                out.append((b[2] is not None,
                            f"{label}: start.{v.name}{el} = {x!r} is outside the range the "
                            f"model description gives {v.name} ({describe(*b)})"))
    return out


def input_entries(maps, lists: dict, driven: dict, mode: str) -> tuple:
    """Per bounded, driven input element: (list, index, min, max, legal, hard, port map).

    Only these are checked per step; an FMU without min/max gives ``()``."""
    out = []
    for m in maps:
        off = 0
        for v, n in zip(m.variables, m.sizes):
            b = bounds(v)
            if b is not None and (mode != "off" or b[2] is not None):
                for k in range(off, off + n):
                    if driven[m.name][k]:
                        out.append((lists[m.name], k, *b, b[2] is not None, m))
            off += n
    return tuple(out)


def input_message(label: str, entry: tuple, t: float) -> str:
    lst, k, lo, hi, legal, hard, m = entry
    where = f"input '{m.name}'" + (f" element {k}" if m.size > 1 else "")
    var = m.variables[0].name if m.size == 1 else m.label
    return (f"{label}: {where} (FMU variable {var}) got {lst[k]!r} at t={t:.9g} s, outside "
            f"the range the model description gives it ({describe(lo, hi, legal)})")
