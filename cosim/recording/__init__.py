"""Recording: a run written to MCAP for Foxglove, and read back.

Writing (what ``cosim run`` does)::

    channels.py        the ``record:`` spec turned into Channels (topic, buffers, fields, units)
    recorder.py        Recorder: capture(k) at every recorded step, publish(), log(), finish()
    writer_process.py  the writer in a child process (fork/spawn, pipe frames, backpressure)
    writer.py          TraceWriter: batches of rows encoded and written (in that process or inline)
    encoding.py        JSON schemas and message bodies, a batch at a time
    mcap_stream.py     McapStreamWriter: chunked, indexed MCAP for many small messages

Reading::

    reader.py          the public reader: read_signals, read_channels, read_metadata, read_log,
                       read_messages
    tools.py           ``cosim trace info | export`` (summary, CSV through the reader)
    recover.py         ``cosim trace recover``: a valid copy of a file cut short
    records.py         raw records: open a trace, scan a cut file, parse chunks
    compare.py         ``cosim compare``: largest difference per signal between two traces
"""
from .channels import Channel, channels_from_record
from .reader import (LogEntry, Signal, TraceChannel, read_channels, read_log, read_messages,
                     read_metadata, read_signals)
from .recorder import Recorder

__all__ = ["Channel", "channels_from_record", "Recorder", "Signal", "LogEntry", "TraceChannel",
           "read_signals", "read_channels", "read_metadata", "read_log", "read_messages"]
