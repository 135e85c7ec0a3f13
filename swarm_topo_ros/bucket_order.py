"""A stable counting sort as one compiled loop (numba), for the kernels that group items by a small integer key:
encounter detection's grid cells (``sim/contact_kernels.py``) and the lazy witness complex's cells of witnesses
(``topology/witness_kernels.py``)."""
from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["bucket_order"]


@njit(cache=True, nogil=True)
def bucket_order(bucket: np.ndarray, n_buckets: int):
    """Items grouped by bucket, in their input order inside each.

    Args:
        bucket: (m,) int64, each item's bucket in ``[0, n_buckets)``.
        n_buckets: number of buckets.

    Returns:
        (start (n_buckets + 1,) int64, order (m,) int64): the items of bucket k are
        ``order[start[k]:start[k + 1]]``, ascending.
    """
    m = bucket.size
    start = np.zeros(n_buckets + 1, dtype=np.int64)
    for i in range(m):
        start[bucket[i] + 1] += 1
    for k in range(n_buckets):
        start[k + 1] += start[k]
    fill = start[:-1].copy()
    order = np.empty(m, dtype=np.int64)
    for i in range(m):
        order[fill[bucket[i]]] = i
        fill[bucket[i]] += 1
    return start, order
