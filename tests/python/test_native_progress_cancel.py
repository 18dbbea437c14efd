"""Progress callbacks, cancellation (pre-cancelled and from another thread) and GIL release."""
import threading
import time

import numpy as np
import pytest

from conftest import options


def test_cancel_token_api(native):
    tok = native.CancelToken()
    assert not tok.cancelled()
    tok.cancel()
    assert tok.cancelled() and tok.is_cancelled
    tok.reset()
    assert not tok.cancelled()


def test_pre_cancelled_token_raises_at_once(native, biped):
    v, t, _, _ = biped
    tok = native.CancelToken()
    tok.cancel()
    t0 = time.perf_counter()
    with pytest.raises(native.CancelledError):
        native.decompose(v, t, options(native, 256), cancel=tok)
    assert time.perf_counter() - t0 < 0.5
    with pytest.raises(native.CancelledError):
        native.voxelize(v, t, resolution=256, cancel=tok)
    tok.reset()  # the same token works again once reset
    native.decompose(v, t, options(native, 24), cancel=tok)


def test_cancel_from_another_thread_at_256(native, biped):
    v, t, _, _ = biped
    tok = native.CancelToken()
    started = threading.Event()
    cancelled_at = []

    def canceller():
        started.wait(30)
        time.sleep(0.05)
        cancelled_at.append(time.perf_counter())
        tok.cancel()

    th = threading.Thread(target=canceller)
    th.start()
    try:
        with pytest.raises(native.CancelledError):
            native.decompose(v, t, options(native, 256), cancel=tok, progress=lambda s, f: started.set())
        returned = time.perf_counter()
    finally:
        started.set()
        th.join()
    assert cancelled_at, "the run never reported progress"
    assert returned - cancelled_at[0] < 1.0, "cancel took %.2f s" % (returned - cancelled_at[0])


def test_cancel_without_progress_callback(native, biped):
    # The token alone must stop the run (no Python callback involved).
    v, t, _, _ = biped
    tok = native.CancelToken()
    timer = threading.Timer(0.2, tok.cancel)
    timer.start()
    t0 = time.perf_counter()
    try:
        with pytest.raises(native.CancelledError):
            # Resolution 512 (a full run takes seconds) so the cancel always lands mid-run; at 256
            # a fast, idle machine could finish before the timer fires.
            native.decompose(v, t, options(native, 512), cancel=tok)
    finally:
        timer.cancel()
    # Wall-clock bound with slack for a loaded machine; the 1 s CPU latency per stage is asserted
    # precisely by the C++ test_cancel.
    assert time.perf_counter() - t0 < 0.2 + 2.0


def test_progress_fractions_increase(native, bar):
    v, t = bar
    calls = []
    native.decompose(v, t, options(native, 48), progress=lambda stage, f: calls.append((stage, f)))
    assert calls, "progress was never called"
    # A stage may run more than once (radii inside refinement and again after it); within each
    # consecutive run of one stage the fraction never decreases.
    prev_stage, prev = None, 0.0
    for stage, f in calls:
        assert isinstance(stage, str) and stage
        assert 0.0 <= f <= 1.0
        if stage == prev_stage:
            assert f >= prev, "fraction went backwards in stage %s" % stage
        prev_stage, prev = stage, f
    assert len(set(s for s, _ in calls)) >= 2  # several stages report


def test_progress_called_on_calling_thread(native, bar):
    v, t = bar
    threads = set()
    native.decompose(v, t, options(native, 24), progress=lambda s, f: threads.add(threading.get_ident()))
    assert threading.get_ident() in threads


def test_frame_votes_on_two_threads_report_from_the_calling_thread(native, biped):
    # The six frame votes run two at once (vote_threads); only the calling thread calls Python,
    # "orient" never goes backwards, and the result is the one of the votes run one by one.
    v, t, _, _ = biped
    threads, orient = set(), []

    def progress(stage, f):
        threads.add(threading.get_ident())
        if stage == "orient":
            orient.append(f)

    o = options(native, 48)
    assert (o.vote_resolution, o.vote_threads) == (128, 2)
    two = native.decompose(v, t, o, progress=progress)
    assert threads == {threading.get_ident()}
    assert orient[0] == 0.0 and orient[-1] == 1.0 and orient == sorted(orient) and len(orient) > 3
    o.vote_threads = 1
    one = native.decompose(v, t, o)
    assert np.array_equal(one.triangle_labels, two.triangle_labels)
    assert np.array_equal(one.voxel_labels, two.voxel_labels)
    # Votes coarser than the resolution: the grid is still the requested one.
    o.vote_resolution = 24
    coarse = native.decompose(v, t, o)
    assert max(coarse.dims) == 48 + 2 * o.voxelize.border
    for bad in (8, 1000):
        o.vote_resolution = bad
        with pytest.raises(native.InvalidInputError, match="vote_resolution"):
            native.decompose(v, t, o)


def test_exception_in_progress_during_the_vote_stops_it(native, biped):
    v, t, _, _ = biped
    seen = []

    def progress(stage, f):
        seen.append(stage)
        if stage == "orient" and f > 0.2:
            raise Boom("stop the vote")

    with pytest.raises(Boom, match="stop the vote"):
        native.decompose(v, t, options(native, 64), progress=progress)
    assert seen[-1] == "orient" and "voxelize" not in seen


class Boom(Exception):
    pass


def test_exception_in_progress_propagates(native, bar):
    v, t = bar
    seen = []

    def progress(stage, f):
        seen.append(stage)
        raise Boom("stop here")

    with pytest.raises(Boom, match="stop here"):
        native.decompose(v, t, options(native, 48), progress=progress)
    assert len(seen) == 1  # the first raise cancelled the run: no further calls


def test_exception_in_progress_voxelize_and_thin(native, bar):
    v, t = bar

    def progress(stage, f):
        raise KeyError(stage)

    with pytest.raises(KeyError):
        native.voxelize(v, t, resolution=48, progress=progress)
    occ, _, _ = native.voxelize(v, t, resolution=48)
    with pytest.raises(KeyError):
        native.thin(occ, progress=progress)


def test_base_exception_in_progress_propagates(native, bar):
    v, t = bar

    def progress(stage, f):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        native.decompose(v, t, options(native, 24), progress=progress)


def test_gil_released_during_native_work(native, biped):
    v, t, _, _ = biped
    ticks = []
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.005)

    th = threading.Thread(target=ticker)
    th.start()
    t0 = time.perf_counter()
    try:
        native.decompose(v, t, options(native, 128))
    finally:
        t1 = time.perf_counter()
        stop.set()
        th.join()
    during = [x for x in ticks if t0 < x < t1]
    # a thread blocked on the GIL would tick only at the interpreter switch interval
    assert len(during) >= 0.3 * (t1 - t0) / 0.005 - 2, (len(during), t1 - t0)


def test_parallel_calls_are_independent(native, bar):
    v, t = bar
    ref = native.decompose(v, t, options(native, 32)).triangle_labels
    out = [None] * 3

    def work(i):
        out[i] = native.decompose(v, t, options(native, 32)).triangle_labels

    threads = [threading.Thread(target=work, args=(i,)) for i in range(3)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    for labels in out:
        np.testing.assert_array_equal(labels, ref)
