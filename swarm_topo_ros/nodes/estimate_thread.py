"""The base station's estimate thread: barcode jobs computed one at a time, in order, off the executor.

The executor must keep taking tags from DDS while a barcode is computed, so
the base station queues each job's inputs here; :class:`EstimateThread`'s
daemon thread hands them, oldest first, to ``compute`` (which, with
``compute_in_process``, has a worker process do the estimate: in a thread the
estimate would hold the GIL).  A job that raises is logged with ``on_error``
and the thread goes on.
"""
from __future__ import annotations

import queue
import threading
import time
from collections.abc import Callable

__all__ = ["EstimateThread"]


class EstimateThread:
    """Jobs in, ``compute(*job)`` in a daemon thread, in order (see the module docstring).

    Args:
        compute: called with the items of each job tuple.
        on_error: called with the job and the exception when ``compute`` raised.
        name: the thread's name.
    """

    def __init__(self, compute: Callable[..., None], on_error: Callable[[tuple, Exception], None],
                 name: str = "base_station_estimate") -> None:
        self._compute, self._on_error = compute, on_error
        self._jobs: queue.Queue = queue.Queue()
        self._thread: threading.Thread | None = threading.Thread(target=self._work, name=name, daemon=True)
        self._thread.start()

    def put(self, job: tuple) -> None:
        """Queue ``job`` (a tuple of ``compute``'s arguments)."""
        self._jobs.put(job)

    def wait_idle(self, timeout: float = 10.0) -> bool:
        """Block until every queued job has been computed (True), or ``timeout`` wall s (False)."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if self._jobs.unfinished_tasks == 0:
                return True
            time.sleep(0.01)
        return self._jobs.unfinished_tasks == 0

    def stop(self, timeout: float = 10.0) -> None:
        """Abandon the queued jobs, let the one being computed finish (up to ``timeout`` s), end the thread."""
        if self._thread is None:
            return
        while True:
            try:
                self._jobs.get_nowait()
                self._jobs.task_done()
            except queue.Empty:
                break
        self._jobs.put(None)
        self._thread.join(timeout=timeout)
        self._thread = None

    def _work(self) -> None:
        while True:
            item = self._jobs.get()
            try:
                if item is None:
                    return
                self._compute(*item)
            except Exception as exc:  # a failed estimate must not kill the thread
                self._on_error(item, exc)
            finally:
                self._jobs.task_done()
