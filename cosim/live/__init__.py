"""``cosim run --live``: a run served over the Foxglove WebSocket protocol while it runs.

:mod:`.options` parses ``HOST:PORT`` and holds the rate; :mod:`.server` owns the foxglove-sdk server and its
channels; :mod:`.stream` is the recorder-like object the master feeds (the trace's encoders,
so the live bytes are the trace's bytes); :mod:`.pacing` paces a run to wall time
(``--realtime``). Nothing here is loaded, and nothing runs per step, without those flags.
"""
