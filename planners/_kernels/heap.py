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


@njit(cache=True, nogil=True, inline="always")
def _less2(a1, a2, b1, b2):  # pragma: no cover - compiled
    return a1 < b1 or (a1 == b1 and a2 < b2)


@njit(cache=True, nogil=True)
def heap2_push(k1, k2, vals, n, key1, key2, val):  # pragma: no cover - compiled
    """Insert into a 4-ary heap ordered by (key1, key2) lexicographically; return new size."""
    i = n
    while i > 0:
        p = (i - 1) >> 2
        if not _less2(key1, key2, k1[p], k2[p]):
            break
        k1[i] = k1[p]
        k2[i] = k2[p]
        vals[i] = vals[p]
        i = p
    k1[i] = key1
    k2[i] = key2
    vals[i] = val
    return n + 1


@njit(cache=True, nogil=True)
def heap2_pop(k1, k2, vals, n):  # pragma: no cover - compiled
    """Remove the top of a (key1, key2) heap; return the new size."""
    n -= 1
    if n <= 0:
        return 0
    a1 = k1[n]
    a2 = k2[n]
    val = vals[n]
    i = 0
    while True:
        c = 4 * i + 1
        if c >= n:
            break
        m = c
        e = c + 4
        if e > n:
            e = n
        for j in range(c + 1, e):
            if _less2(k1[j], k2[j], k1[m], k2[m]):
                m = j
        if not _less2(k1[m], k2[m], a1, a2):
            break
        k1[i] = k1[m]
        k2[i] = k2[m]
        vals[i] = vals[m]
        i = m
    k1[i] = a1
    k2[i] = a2
    vals[i] = val
    return n
