"""progress=True and progress callbacks on long calls."""

import numpy as np
import pytest

import tetflip


def test_a_callback_sees_the_insertion_advance_to_the_end():
    pts = np.random.default_rng(5).random((400_000, 3))
    seen = []
    tri = tetflip.Delaunay(pts, workers=1, progress=lambda done, total: seen.append((done, total)))
    assert len(tri.simplices) > 2 * len(pts)
    assert all(total == len(pts) for _, total in seen)
    dones = [d for d, _ in seen]
    assert dones == sorted(dones), "progress went backwards"
    assert dones[-1] == len(pts)
    assert len(dones) >= 2 and dones[-2] <= dones[-1]


def test_progress_true_draws_a_bar_on_stderr(capfd):
    pts = np.random.default_rng(6).random((300_000, 3))
    tetflip.triangulate(pts, progress=True)
    err = capfd.readouterr().err
    assert "triangulating" in err and "300,000/300,000" in err.replace("300k/300k", "300,000/300,000"), err[-300:]


def test_no_progress_by_default(capfd):
    tetflip.Delaunay(np.random.default_rng(7).random((2000, 3)))
    assert capfd.readouterr().err == ""


def test_an_exception_in_the_callback_stops_the_construction():
    class Stop(Exception):
        pass

    def stop(done, total):
        raise Stop

    with pytest.raises(Stop):
        tetflip.Delaunay(np.random.default_rng(8).random((300_000, 3)), progress=stop)
