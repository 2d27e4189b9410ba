"""A small client of the Foxglove WebSocket protocol (public; the SDK 0.30 server speaks
it as the ``foxglove.sdk.v1`` subprotocol) on the ``websockets`` package, for the tests."""
from __future__ import annotations

import json
import socket
import struct
import subprocess
import sys
import time

from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

SUBPROTOCOL = "foxglove.sdk.v1"   # the protocol the SDK 0.30 server speaks
MESSAGE_DATA = 0x01


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_live_run(args: list[str], cwd) -> tuple[subprocess.Popen, str]:
    """``cosim run ARGS`` in a child; returns it and the ws:// URL it announces."""
    proc = subprocess.Popen([sys.executable, "-m", "cosim", "run", *args], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        line = proc.stderr.readline()
        if not line:
            break
        if "live on ws://" in line:
            return proc, line.split("live on ", 1)[1].split()[0]
    proc.kill()
    raise AssertionError(f"no live announcement: {proc.communicate()}")


class Client:
    def __init__(self, url: str):
        self._conn = connect(url, subprotocols=[SUBPROTOCOL], max_size=None, open_timeout=30)
        self.ws = self._conn.__enter__()
        self.channels: dict[int, dict] = {}     # id -> advertised channel
        self.subs: dict[int, int] = {}          # subscription id -> channel id
        self.messages: list[tuple[str, int, bytes]] = []   # (topic, log time, payload)
        self.server_info: dict | None = None

    def _handle(self, raw) -> None:
        if isinstance(raw, str):
            msg = json.loads(raw)
            if msg["op"] == "serverInfo":
                self.server_info = msg
            elif msg["op"] == "advertise":
                for ch in msg["channels"]:
                    self.channels[ch["id"]] = ch
            elif msg["op"] == "unadvertise":
                for cid in msg["channelIds"]:
                    self.channels.pop(cid, None)
            return
        if raw[0] == MESSAGE_DATA:
            sub, t = struct.unpack_from("<IQ", raw, 1)
            topic = self.channels[self.subs[sub]]["topic"]
            self.messages.append((topic, t, bytes(raw[13:])))

    def wait_for(self, topics: set[str], timeout: float = 30) -> None:
        deadline = time.monotonic() + timeout
        while not topics <= {c["topic"] for c in self.channels.values()}:
            self._handle(self.ws.recv(timeout=max(0.01, deadline - time.monotonic())))

    def subscribe(self, topics: set[str]) -> None:
        subs = []
        for cid, ch in self.channels.items():
            if ch["topic"] in topics:
                sid = len(self.subs) + 1
                self.subs[sid] = cid
                subs.append({"id": sid, "channelId": cid})
        self.ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))

    def receive(self, until: float | None = None, count: int | None = None) -> None:
        """Messages until the server closes, ``until`` (monotonic) passes or ``count``
        messages have arrived."""
        try:
            while (until is None or time.monotonic() < until) and \
                    (count is None or len(self.messages) < count):
                self._handle(self.ws.recv(timeout=30 if until is None else
                                          max(0.01, until - time.monotonic())))
        except (ConnectionClosed, TimeoutError):
            pass

    def close(self) -> None:
        self._conn.__exit__(None, None, None)


def watch_run(args: list[str], cwd, topics: set[str], *, join_after: float = 0.0,
              count: int | None = None, timeout: float = 300):
    """Start ``cosim run ARGS``, connect ``join_after`` s after its announcement, subscribe
    to ``topics`` and receive until the run ends (or ``count`` messages, then leave).
    Returns the client, the run's exit code and stderr."""
    proc, url = start_live_run(args, cwd)
    try:
        time.sleep(join_after)
        client = Client(url)
        client.url = url
        client.wait_for(topics)
        client.subscribe(topics)
        client.receive(count=count)
        client.close()
    finally:
        _, err = proc.communicate(timeout=timeout)
    return client, proc.returncode, err
