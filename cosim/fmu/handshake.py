"""The handshake of ``isolate: process``: a sequence counter in shared memory, read in a
short bounded spin, then a blocking wait on a pipe.

Each side owns one 64-byte control line in the shared mapping: ``[seq, code, sleeping]``
(int64). To post a command or an answer a side writes ``code``, then ``seq + 1`` (x86-64
keeps stores in order, so the peer that sees the new ``seq`` also sees the data written
before it), and writes one wake-up byte to the pipe only if the peer has set its
``sleeping`` flag. To wait, a side spins on the peer's ``seq`` for at most ``spin``
seconds (yielding the core after the first microseconds); then it sets its own
``sleeping`` flag, re-reads ``seq`` and blocks in poll() on the pipe. Stale wake-up bytes
are drained and ignored (the counter decides), and the blocking wait re-reads the counter
every ``RECHECK`` s, which bounds the cost of the one race the flag leaves open (both
sides reading before the other's store is visible). EOF on the pipe is the peer's death.

A side does not spin while the peer's ``sleeping`` flag is set (the peer must be woken
first, which takes longer than a spin is worth). The spin adapts, as adaptive mutexes do:
after a spin that ran out while the peer was awake (busy, or not running on a loaded
machine) the next waits block at once, for a number of waits that doubles with each
further miss (at most ``MAX_SKIP``) and resets on a hit. A miss because the peer fell
asleep is not counted: otherwise both sides could lock each other into blocking. With
``spin = 0`` every wait blocks at once and every post finds the flag set: one wake-up
byte per command, the previous protocol.
"""
from __future__ import annotations

import os
import platform
import select
import time
from ctypes import c_int64

LINE = 64                # bytes per control line (one cache line each, no false sharing)
RECHECK = 0.005          # s: a blocking wait re-reads the counter this often
PURE = 5e-6              # s: spin without yielding the core for this long
MAX_SKIP = 256           # waits without spinning after repeated misses, at most
SPIN_OK = platform.machine().lower() in ("x86_64", "amd64", "i386", "i686")
"""The spin relies on total store order; elsewhere waits block at once (spin 0)."""


class PeerGone(Exception):
    """EOF on the pipe: the other process has exited."""


class Endpoint:
    """One side of the handshake over ``mm`` (control lines at ``mine`` and ``peer``)."""

    def __init__(self, mm, mine: int, peer: int, rfd: int, wfd: int, spin: float) -> None:
        self.me = (c_int64 * 3).from_buffer(mm, mine)
        self.peer = (c_int64 * 3).from_buffer(mm, peer)
        self.rfd, self.wfd = rfd, wfd
        self.spin = spin if SPIN_OK else 0.0
        self.sent = self.me[0]
        self.seen = self.peer[0]
        self.skip = 0            # waits left that block without spinning
        self.misses = 0          # consecutive spins that ran out
        self.poller = select.poll()
        self.poller.register(rfd, select.POLLIN | select.POLLHUP | select.POLLERR)

    def post(self, code: int) -> None:
        me = self.me
        me[1] = code
        self.sent += 1
        me[0] = self.sent
        if self.peer[2]:
            try:
                os.write(self.wfd, b"w")
            except OSError:        # the peer is gone: its EOF ends the next wait
                pass

    def wait(self, budget: float) -> int | None:
        """The peer's next code, or None after ``budget`` s; raises PeerGone."""
        want = self.seen + 1
        peer = self.peer
        if peer[0] != want:
            if peer[2] or not self.spin:
                pass                   # the peer sleeps: it must be woken first, no spin
            elif self.skip:
                self.skip -= 1
            elif not self._spin(want) and not peer[2]:
                self.misses = m = min(self.misses * 2 + 1, MAX_SKIP)
                self.skip = m          # the peer was awake all along: busy or descheduled
            if peer[0] != want and not self._block(want, budget):
                return None
        self.seen = want
        return peer[1]

    def _spin(self, want: int) -> bool:
        peer = self.peer
        clock = time.perf_counter
        start = clock()
        end, pure = start + self.spin, start + PURE
        while peer[0] != want:
            now = clock()
            if now > end:
                return False
            if now > pure:
                os.sched_yield()
        self.misses = 0
        return True

    def _block(self, want: int, budget: float) -> bool:
        me, peer = self.me, self.peer
        me[2] = 1
        try:
            deadline = time.monotonic() + budget
            while peer[0] != want:
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                if self.poller.poll(min(left, RECHECK) * 1000.0):
                    if not os.read(self.rfd, 256) and peer[0] != want:
                        raise PeerGone
            return True
        finally:
            me[2] = 0

    def release(self) -> None:
        """Drop the views of the mapping (so it can be closed)."""
        self.me = self.peer = None
