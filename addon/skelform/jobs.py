"""Native work on a worker thread with progress and cancel, polled from Blender's main thread
(a modal operator's timer). bpy-free: the worker never touches bpy (docs/blender.md: modal
operators and timers never run in --background, so operators keep a synchronous path too).

    job = BackgroundJob(lambda progress, cancel: work(progress=progress, cancel=cancel))
    job.start()
    ... on every timer tick: done, stage, fraction = job.poll(); job.cancel() on Esc
    job.result / job.error once done
"""

import threading


class BackgroundJob:
    def __init__(self, fn, cancel_token=None):
        """fn(progress, cancel) runs on the worker thread; progress(stage, fraction) may be
        called from it at any rate; cancel is a native CancelToken (made here when not given)."""
        if cancel_token is None:
            from . import native
            cancel_token = native.get().CancelToken()
        self._fn = fn
        self.cancel_token = cancel_token
        self._lock = threading.Lock()
        self._stage = ""
        self._fraction = 0.0
        self._done = threading.Event()
        self.result = None
        self.error = None
        self._thread = threading.Thread(target=self._run, name="skelform-job", daemon=True)

    def start(self):
        self._thread.start()
        return self

    def _progress(self, stage, fraction):
        with self._lock:  # the latest report wins; the UI shows "<words> <percent>"
            self._stage = str(stage)
            self._fraction = min(1.0, max(0.0, float(fraction)))

    def report(self, stage, fraction):
        """Set what poll() returns (from any thread), e.g. the words shown before the work's
        first report."""
        self._progress(stage, fraction)

    def _run(self):
        try:
            self.result = self._fn(self._progress, self.cancel_token)
        except BaseException as e:  # handed to the main thread, which reports it
            self.error = e
        finally:
            self._done.set()

    def cancel(self):
        self.cancel_token.cancel()

    @property
    def cancelled(self):
        return self.cancel_token.is_cancelled

    def poll(self):
        """(done, stage, fraction in [0, 1])."""
        with self._lock:
            return self._done.is_set(), self._stage, self._fraction

    def wait(self, timeout=None):
        return self._done.wait(timeout)

