"""The isolate: process handshake (cosim.fmu.handshake): counters in shared memory, a
bounded spin, a blocking wait on the pipe, the peer's death as EOF."""
from __future__ import annotations

import mmap
import os
import threading
import time

import pytest

from cosim.fmu.handshake import LINE, MAX_SKIP, Endpoint, PeerGone


@pytest.fixture
def pair():
    """Two endpoints over one mapping, as parent (a) and child (b)."""
    mm = mmap.mmap(-1, 2 * LINE)
    r1, w1 = os.pipe()          # a -> b
    r2, w2 = os.pipe()          # b -> a
    made = []

    def make(spin: float):
        a = Endpoint(mm, 0, LINE, r2, w1, spin)
        b = Endpoint(mm, LINE, 0, r1, w2, spin)
        made.extend((a, b))
        return a, b

    yield make, (r1, w1, r2, w2)
    for e in made:
        e.release()
    for fd in (r1, w1, r2, w2):
        try:
            os.close(fd)
        except OSError:
            pass
    mm.close()


@pytest.mark.parametrize("spin", [0.0, 5e-5])
def test_codes_arrive_in_order(pair, spin):
    make, _ = pair
    a, b = make(spin)
    for code in (ord("o"), ord("u"), ord("d")):
        a.post(code)
        assert b.wait(1.0) == code
        b.post(code + 1)
        assert a.wait(1.0) == code + 1


def test_a_sleeping_peer_is_woken_through_the_pipe(pair):
    make, _ = pair
    a, b = make(0.0)
    got = []
    th = threading.Thread(target=lambda: got.append(b.wait(10.0)))
    th.start()
    time.sleep(0.05)
    assert b.me[2] == 1                       # b sleeps with its flag set
    a.post(ord("q"))
    th.join(5.0)
    assert got == [ord("q")]
    assert b.me[2] == 0


def test_the_budget_runs_out_and_stale_bytes_do_not_count(pair):
    make, (r1, w1, r2, w2) = pair
    a, b = make(5e-5)
    os.write(w1, b"www")                      # stale wake-ups, no new counter value
    assert b.wait(0.05) is None
    a.post(7)
    assert b.wait(0.05) == 7
    assert b.wait(0.02) is None               # no second post: nothing more arrives


def test_eof_on_the_pipe_is_the_peer_gone(pair):
    make, (r1, w1, r2, w2) = pair
    a, b = make(5e-5)
    os.close(w1)
    with pytest.raises(PeerGone):
        b.wait(5.0)


def test_a_value_posted_before_exit_is_still_read(pair):
    make, (r1, w1, r2, w2) = pair
    a, b = make(0.0)
    a.post(9)
    os.close(w1)
    assert b.wait(1.0) == 9


def test_missed_spins_back_off(pair):
    make, _ = pair
    a, b = make(2e-5)
    skips = []
    for _ in range(4):                        # nothing posted: every spin misses
        assert b.wait(0.001) is None
        skips.append(b.skip)
        b.skip = 0                            # force the next wait to spin again
    assert skips == [1, 3, 7, 15]
    b.skip = 5
    assert b.wait(0.001) is None and b.skip == 4      # a skipped wait blocks, no spin
    a.post(1)
    assert b.wait(1.0) == 1


def test_no_spin_and_no_back_off_while_the_peer_sleeps(pair):
    make, _ = pair
    a, b = make(2e-5)
    a.me[2] = 1                               # a waits (asleep) for b
    assert b.wait(0.0) is None                # no spin: no miss counted
    assert b.misses == 0 and b.skip == 0
    a.me[2] = 0
    assert b.wait(0.0) is None and b.misses == 1 and b.skip == 1     # awake: spun, missed
