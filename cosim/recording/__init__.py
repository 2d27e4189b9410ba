"""Recording: the ``record:`` spec turned into channels, written to MCAP, and read back.

Public: :func:`read_signals`, :func:`read_metadata`, :func:`read_log`, :func:`read_messages`
and the :class:`Signal` / :class:`LogEntry` they return.
"""
from .reader import LogEntry, Signal, read_log, read_messages, read_metadata, read_signals

__all__ = ["Signal", "LogEntry", "read_signals", "read_metadata", "read_log", "read_messages"]
