"""The options of a live run, light to import (``cosim --help`` builds them): where the
server listens (``--live [HOST:PORT]``, localhost:8765 unless told) and the message rate."""
from __future__ import annotations

DEFAULT_HOST, DEFAULT_PORT = "127.0.0.1", 8765
DEFAULT = f"{DEFAULT_HOST}:{DEFAULT_PORT}"
LIVE_RATE = 30.0
"""Most messages per second per channel sent without ``--realtime`` (the trace keeps all)."""


def parse_address(text: str) -> tuple[str, int]:
    """``HOST:PORT``, ``:PORT``, ``PORT`` or ``HOST`` (``[::1]:PORT`` for IPv6); ValueError
    with the reason when it is not one of these."""
    text = text.strip()
    if text.startswith("["):                       # [v6]:port
        host, _, rest = text[1:].partition("]")
        port = rest[1:] if rest.startswith(":") else ""
    elif text.count(":") == 1:
        host, port = text.split(":")
    elif text.isdigit():
        host, port = "", text
    elif ":" in text:
        raise ValueError(f"{text!r}: write an IPv6 host in brackets, e.g. [::1]:8765")
    else:
        host, port = text, ""
    if port and not port.isdigit() or port and not 0 <= int(port) <= 65535:
        raise ValueError(f"{text!r}: the port must be a number from 0 to 65535")
    return host or DEFAULT_HOST, int(port) if port else DEFAULT_PORT
