"""Ask the kernel to signal this process when its parent dies (Linux ``PR_SET_PDEATHSIG``; a no-op elsewhere).

Used by every process this package starts that must not outlive its
starter: the launcher's node processes (``launch/child.py``, SIGTERM: they
shut down cleanly) and the base station's estimate worker
(``protocol/estimate_pool.py``: a blocked worker would wait for ever).
"""
from __future__ import annotations

import os
import signal
import sys

PR_SET_PDEATHSIG = 1


def die_with_parent(sig: int = signal.SIGTERM) -> None:
    """Have ``sig`` sent to this process when the thread that started it ends; if the parent is already
    gone, send it now.  Linux only (elsewhere nothing happens)."""
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        parent = os.getppid()
        libc.prctl(PR_SET_PDEATHSIG, int(sig), 0, 0, 0)
        if os.getppid() != parent or parent == 1:  # the parent died before prctl
            os.kill(os.getpid(), sig)
    except (OSError, AttributeError):
        pass
