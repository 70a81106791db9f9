"""Ctrl-C during a long call raises KeyboardInterrupt promptly (the engine is
cancelled), and the package stays usable afterwards."""

import _thread
import signal
import threading
import time

import numpy as np
import pytest

import tetflip

# A process started as a background job of a non-interactive shell inherits
# SIGINT ignored, and then Python installs no handler and interrupt_main() does
# nothing: give these tests the handler an interactive Ctrl-C would meet.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


def _interrupted(call, after=0.3):
    timer = threading.Timer(after, _thread.interrupt_main)
    timer.start()
    t0 = time.perf_counter()
    finished = []
    try:
        with pytest.raises(KeyboardInterrupt):
            call()
            finished.append(True)
            # The call finished first: wait for the interrupt so that it is not
            # delivered to a later test (the assertion below then fails).
            time.sleep(10)
    finally:
        timer.cancel()
    assert not finished, "the call finished before the interrupt: make the input larger"
    return time.perf_counter() - t0


@pytest.mark.parametrize(
    "algorithm,n",
    [("fast", 1_500_000), ("trsph1", 200_000), ("fast-flips", 1_000_000)],
)
def test_ctrl_c_interrupts_a_long_triangulation(algorithm, n):
    pts = np.random.default_rng(0).random((n, 3))
    took = _interrupted(lambda: tetflip.triangulate(pts, algorithm=algorithm))
    assert took < 2.0, f"{algorithm}: KeyboardInterrupt after {took:.2f} s"
    # Still usable.
    assert tetflip.Delaunay(pts[:100]).nsimplex > 0


def test_ctrl_c_interrupts_incremental_construction():
    pts = np.random.default_rng(1).random((1_500_000, 3))
    took = _interrupted(lambda: tetflip.Delaunay(pts, incremental=True))
    assert took < 2.0


def test_ctrl_c_interrupts_add_points_and_the_triangulation_stays():
    rng = np.random.default_rng(2)
    d = tetflip.Delaunay(rng.random((1000, 3)), incremental=True)
    before = d.simplices.copy()
    more = rng.random((1_500_000, 3))
    took = _interrupted(lambda: d.add_points(more))
    assert took < 2.0
    # Unchanged, and the next add_points starts over from all points.
    assert np.array_equal(d.simplices, before) and d.npoints == 1000
    d.add_points(rng.random((50, 3)))
    assert d.npoints == 1050 and d.nsimplex > 0


def test_ctrl_c_interrupts_improve():
    pts = np.random.default_rng(3).random((300_000, 3))
    t = tetflip.triangulate(pts)
    took = _interrupted(lambda: t.improve("solid-angle"))
    assert took < 2.0


def test_ctrl_c_interrupts_a_long_batch_of_queries():
    rng = np.random.default_rng(4)
    d = tetflip.Delaunay(rng.random((2000, 3)))
    d.find_simplex([0.5, 0.5, 0.5])  # the locator is built
    queries = rng.random((8_000_000, 3))
    took = _interrupted(lambda: d.find_simplex(queries), after=0.5)
    assert took < 2.5
    assert d.find_simplex([0.5, 0.5, 0.5]) >= 0
