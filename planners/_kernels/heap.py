"""A 4-ary min-heap on two parallel arrays (float64 keys, int32 values), lazy deletion."""

from __future__ import annotations

from numba import njit


@njit(cache=True, nogil=True)
def heap_push(keys, vals, n, key, val):  # pragma: no cover - compiled
    """Insert (key, val) into the heap of size n; return the new size."""
    i = n
    while i > 0:
        p = (i - 1) >> 2
        pk = keys[p]
        if pk <= key:
            break
        keys[i] = pk
        vals[i] = vals[p]
        i = p
    keys[i] = key
    vals[i] = val
    return n + 1


@njit(cache=True, nogil=True)
def heap_pop(keys, vals, n):  # pragma: no cover - compiled
    """Remove the top (read keys[0], vals[0] first); return the new size."""
    n -= 1
    if n <= 0:
        return 0
    key = keys[n]
    val = vals[n]
    i = 0
    while True:
        c = 4 * i + 1
        if c >= n:
            break
        m = c
        mk = keys[c]
        e = c + 4
        if e > n:
            e = n
        for j in range(c + 1, e):
            kj = keys[j]
            if kj < mk:
                mk = kj
                m = j
        if mk >= key:
            break
        keys[i] = mk
        vals[i] = vals[m]
        i = m
    keys[i] = key
    vals[i] = val
    return n
