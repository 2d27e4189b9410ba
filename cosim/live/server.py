"""The Foxglove WebSocket server of a live run (the official ``foxglove-sdk`` package).

One :class:`foxglove.Context` per run, so channels never leak between runs in one process.
A channel is advertised with the trace's schema bytes and metadata; a message logged while
no client subscribes is dropped by the SDK at once (a late or lost client changes nothing).
Subscriptions are reported (``subscribed``) so that once-only messages can be sent again.
"""
from __future__ import annotations

from ..errors import InputError


def _listener():
    """A ServerListener (the SDK's protocol, its other callbacks no-ops) that tells
    ``subscribed(topic)`` when a client subscribes."""
    from foxglove.websocket import ServerListener

    class Listener(ServerListener):
        def __init__(self):
            self.subscribed = lambda topic: None

        def on_subscribe(self, client, channel) -> None:
            self.subscribed(channel.topic)
    return Listener()


class LiveServer:
    """Make the channels first (:meth:`channel`), then :meth:`start`: a client that
    connects finds them all advertised. ``subscribed``: set to ``fn(topic)``, called on an
    SDK thread when a client subscribes."""

    def __init__(self, name: str):
        import foxglove
        self._fg = foxglove
        self.name = name
        self._context = foxglove.Context()
        self._listener = _listener()
        self._server = None
        self.host, self.port = "", 0

    def start(self, host: str, port: int) -> None:
        """Listen on host:port; InputError (one line) when that is not possible."""
        try:
            self._server = self._fg.start_server(name=self.name, host=host, port=port,
                                                 context=self._context,
                                                 server_listener=self._listener)
        except RuntimeError as exc:   # the SDK's FoxgloveError: bind failed
            reason = str(exc).split(": ", 1)[-1]
            raise InputError(f"--live {host}:{port}: cannot listen there: {reason} (hint: "
                             f"another program uses the port; give another, e.g. --live "
                             f"{host}:{port + 1})") from None
        self.host, self.port = host, self._server.port

    @property
    def subscribed(self):
        return self._listener.subscribed

    @subscribed.setter
    def subscribed(self, fn) -> None:
        self._listener.subscribed = fn

    def channel(self, topic: str, schema_name: str, schema: bytes, metadata: dict[str, str]):
        """A JSON channel with a JSON-schema; ``.log(payload, log_time=ns)`` sends on it."""
        fg = self._fg
        return fg.Channel(topic, message_encoding="json",
                          schema=fg.Schema(name=schema_name, encoding="jsonschema", data=schema),
                          context=self._context, metadata=dict(metadata))

    def stop(self) -> None:
        if self._server is not None:
            self._server.stop()
