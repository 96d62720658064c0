"""Incremental point-to-point search: D* Lite, for an agent that replans to one goal as it walks.

Koenig, S. and Likhachev, M. (2002). *D\\* Lite.* AAAI 2002, 476-483.

:func:`replan_path` gives exactly the path :func:`~gridcover.planners._search.point.shortest_path`
gives — the lexicographically smallest shortest passable path — but keeps its distances to
the goal between calls with the same goal, and repairs only what the cells sensed since (the
neighbours of the cells walked) changed. Knowledge only ever removes passable cells, so the
repair is the usual D* Lite one for edge costs that rise.

Exactness for the tie-break. D* Lite stops once the start is consistent and no queued key
is below the start's; here it goes on through keys *equal* to the start's. Then every cell
whose key is at most the start's is consistent with its true distance, and every neighbour a
lexicographic walk from the start looks at along a shortest path has such a key (its key is
at most ``g(x) - 1 + h(start, x) + 1 + km`` for a cell ``x`` on a shortest path, and the
heuristic is consistent), so the walk that takes, at each step, the first neighbour in the
tie order whose distance is one less is the path the other searches give. The golden paths
and the plain-Python reference (``tests/reference_tracc.py``) check this on every change.

State (:class:`Incremental`), allocated once per run in anonymous memory maps (a
page costs nothing until a search touches it): ``g`` and ``rhs`` store distance + 1 (0: not
reached, i.e. infinite), ``pos`` the heap index + 1 of a queued cell (0: not queued), the
binary heap of keys and cells, ``touched`` the cells given a value since the goal was set
(reset when the goal changes, at the cost of what was touched; ``seen`` marks them), and
``ctl``: ``[goal, heap
size, touched count, km, last start, trace length synced, cells expanded]``.
"""

from __future__ import annotations

import mmap
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from gridcover._jit import jit_noalloc
from gridcover.motion import neighbour_rc
from gridcover.planners._search.scratch import passable

__all__ = ["Incremental", "expanded", "goal", "new_incremental", "replan_path", "seed_from_search"]

_INF = 2147483647
_GOAL, _SIZE, _TOUCHED, _KM, _LAST, _SYNCED, _EXPANDED = range(7)


class Incremental(NamedTuple):
    """D* Lite's state between searches (see the module's docstring)."""

    g: NDArray[np.int32]
    rhs: NDArray[np.int32]
    pos: NDArray[np.int32]
    heap_key: NDArray[np.int64]
    heap_cell: NDArray[np.int32]
    touched: NDArray[np.int32]
    seen: NDArray[np.uint8]  #: 1 for the cells in ``touched``
    ctl: NDArray[np.int64]


def _untouched_zeros(n: int, dtype: type) -> NDArray[Any]:
    """``n`` zeros in their own anonymous memory map: no page is touched (nor counted in the
    process's memory) until a search writes on it. ``np.zeros`` gives that only while the
    allocator hands large blocks to ``mmap``; once it reuses freed memory it clears it."""
    size = max(1, n) * np.dtype(dtype).itemsize
    return np.frombuffer(mmap.mmap(-1, size), dtype=dtype, count=n)


def new_incremental(n: int) -> Incremental:
    """The state for a grid of ``n`` cells, with no goal yet."""
    ctl = np.zeros(8, np.int64)
    ctl[_GOAL] = -1
    return Incremental(
        _untouched_zeros(n, np.int32),
        _untouched_zeros(n, np.int32),
        _untouched_zeros(n, np.int32),
        _untouched_zeros(n + 1, np.int64),
        _untouched_zeros(n + 1, np.int32),
        _untouched_zeros(n, np.int32),
        _untouched_zeros(n, np.uint8),
        ctl,
    )


@jit_noalloc
def goal(s: Incremental) -> int:
    """The goal the state is for (-1: none yet)."""
    return int(s.ctl[_GOAL])


def expanded(s: Incremental) -> int:
    """Cells expanded by all the searches so far (a counter for the run's stats)."""
    return int(s.ctl[_EXPANDED])


@jit_noalloc
def _touch(s: Incremental, i: int) -> None:
    if s.seen[i] == 0:
        s.seen[i] = 1
        s.touched[s.ctl[_TOUCHED]] = i
        s.ctl[_TOUCHED] += 1


@jit_noalloc
def _swap(s: Incremental, a: int, b: int) -> None:
    ka = s.heap_key[a]
    ca = s.heap_cell[a]
    s.heap_key[a] = s.heap_key[b]
    s.heap_cell[a] = s.heap_cell[b]
    s.heap_key[b] = ka
    s.heap_cell[b] = ca
    s.pos[s.heap_cell[a]] = a + 1
    s.pos[s.heap_cell[b]] = b + 1


@jit_noalloc
def _sift_up(s: Incremental, k: int) -> None:
    while k > 0:
        p = (k - 1) // 2
        if s.heap_key[p] <= s.heap_key[k]:
            break
        _swap(s, p, k)
        k = p


@jit_noalloc
def _sift_down(s: Incremental, k: int) -> None:
    size = s.ctl[_SIZE]
    while True:
        a = 2 * k + 1
        if a >= size:
            break
        b = a + 1
        m = b if b < size and s.heap_key[b] < s.heap_key[a] else a
        if s.heap_key[k] <= s.heap_key[m]:
            break
        _swap(s, k, m)
        k = m


@jit_noalloc
def _push_or_update(s: Incremental, i: int, key: int) -> None:
    p = s.pos[i]
    if p == 0:
        k = s.ctl[_SIZE]
        s.ctl[_SIZE] = k + 1
        s.heap_key[k] = key
        s.heap_cell[k] = i
        s.pos[i] = k + 1
        _sift_up(s, k)
    else:
        k = p - 1
        old = s.heap_key[k]
        s.heap_key[k] = key
        if key < old:
            _sift_up(s, k)
        else:
            _sift_down(s, k)


@jit_noalloc
def _remove(s: Incremental, i: int) -> None:
    p = s.pos[i]
    if p == 0:
        return
    k = p - 1
    last = s.ctl[_SIZE] - 1
    s.ctl[_SIZE] = last
    s.pos[i] = 0
    if k == last:
        return
    s.heap_key[k] = s.heap_key[last]
    s.heap_cell[k] = s.heap_cell[last]
    s.pos[s.heap_cell[k]] = k + 1
    _sift_up(s, k)
    _sift_down(s, s.pos[s.heap_cell[k]] - 1)


@jit_noalloc
def _key(s: Incremental, i: int, w: int, sr: int, sc: int) -> int:
    """``[min(g, rhs) + h(start, i) + km, min(g, rhs)]`` packed in one int64."""
    m = min(s.g[i] - 1 if s.g[i] else _INF, s.rhs[i] - 1 if s.rhs[i] else _INF)
    if m == _INF:
        return 9223372036854775807
    r = i // w
    c = i - r * w
    k1 = m + abs(r - sr) + abs(c - sc) + s.ctl[_KM]
    return int((k1 << 31) | m)


@jit_noalloc
def _update(
    s: Incremental, know: NDArray[np.uint8], h: int, w: int, i: int, sr: int, sc: int
) -> None:
    """D* Lite's UpdateVertex: recompute ``rhs(i)`` from its passable neighbours and queue
    ``i`` if it is inconsistent."""
    if i != s.ctl[_GOAL]:
        best = _INF
        if passable(know, i):
            r = i // w
            c = i - r * w
            for k in range(4):
                j = neighbour_rc(h, w, i, r, c, k)
                if j >= 0 and s.g[j] and passable(know, j) and s.g[j] < best:
                    best = s.g[j]  # g + 1 stored: the distance through j is exactly this
        _touch(s, i)
        s.rhs[i] = 0 if best == _INF else best + 1
    if s.g[i] != s.rhs[i]:
        _push_or_update(s, i, _key(s, i, w, sr, sc))
    else:
        _remove(s, i)


@jit_noalloc
def _reset(s: Incremental, goal: int, start: int) -> None:
    for q in range(s.ctl[_TOUCHED]):
        i = s.touched[q]
        s.g[i] = 0
        s.rhs[i] = 0
        s.pos[i] = 0
        s.seen[i] = 0
    s.ctl[_TOUCHED] = 0
    s.ctl[_SIZE] = 0
    s.ctl[_KM] = 0
    s.ctl[_GOAL] = goal
    s.ctl[_LAST] = start


@jit_noalloc
def _neighbours_changed(
    s: Incremental,
    know: NDArray[np.uint8],
    h: int,
    w: int,
    i: int,
    sr: int,
    sc: int,
) -> None:
    """Tell the search about the cells sensed from ``i``: each one no longer passable that it
    had a value for, and that cell's neighbours."""
    r = i // w
    c = i - r * w
    for k in range(4):
        q = neighbour_rc(h, w, i, r, c, k)
        if q < 0 or passable(know, q) or (s.g[q] == 0 and s.rhs[q] == 0 and s.pos[q] == 0):
            continue
        _update(s, know, h, w, q, sr, sc)
        qr = q // w
        qc = q - qr * w
        for kk in range(4):
            u = neighbour_rc(h, w, q, qr, qc, kk)
            if u >= 0 and (s.g[u] or s.rhs[u] or s.pos[u]):
                _update(s, know, h, w, u, sr, sc)


@jit_noalloc
def replan_path(
    know: NDArray[np.uint8],
    h: int,
    w: int,
    src: int,
    dst: int,
    path: NDArray[np.int32],
    n_path: int,
    s: Incremental,
    queue: NDArray[np.int32],
) -> int:
    """The lexicographically smallest shortest passable path from ``src`` to ``dst`` into
    ``queue[:m]``; returns ``m`` (> 0), or 0 if ``dst`` is ``src`` or not passable, or -1 if
    ``dst`` cannot be reached (the caller asks a search that collects its region).

    ``path[:n_path]`` is the agent's trace: between two calls with the same goal, the cells
    walked since the last call are where the knowledge can have changed (what they sensed).
    """
    if src == dst or not passable(know, dst):
        return 0
    sr = src // w
    sc = src - sr * w
    ctl = s.ctl
    if ctl[_GOAL] != dst:
        _reset(s, dst, src)
        _touch(s, dst)
        s.rhs[dst] = 1  # distance 0
        _push_or_update(s, dst, _key(s, dst, w, sr, sc))
    else:
        last = ctl[_LAST]
        lr = last // w
        ctl[_KM] += abs(lr - sr) + abs(last - lr * w - sc)
        for q in range(max(ctl[_SYNCED] - 1, 0), n_path):
            _neighbours_changed(s, know, h, w, path[q], sr, sc)
    ctl[_LAST] = src
    ctl[_SYNCED] = n_path
    # ComputeShortestPath, on through the keys equal to the start's
    while ctl[_SIZE] > 0:
        top = s.heap_key[0]
        if top > _key(s, src, w, sr, sc) and s.g[src] == s.rhs[src]:
            break
        u = s.heap_cell[0]
        new = _key(s, u, w, sr, sc)
        if top < new:  # an old key (km has grown since): queue it again
            _push_or_update(s, u, new)
            continue
        ctl[_EXPANDED] += 1
        if s.rhs[u] != 0 and (s.g[u] == 0 or s.g[u] > s.rhs[u]):  # overconsistent
            s.g[u] = s.rhs[u]
            _remove(s, u)
        else:  # underconsistent: forget its distance, and queue it again if need be
            s.g[u] = 0
            _update(s, know, h, w, u, sr, sc)
        ur = u // w
        uc = u - ur * w
        for k in range(4):
            j = neighbour_rc(h, w, u, ur, uc, k)
            if j >= 0 and passable(know, j):
                _update(s, know, h, w, j, sr, sc)
    if s.g[src] == 0:
        return -1
    length = int(s.g[src] - 1)
    cur = src
    for q in range(length):
        want = s.g[cur] - 1
        r = cur // w
        c = cur - r * w
        nxt = -1
        for k in range(4):
            j = neighbour_rc(h, w, cur, r, c, k)
            if j >= 0 and s.g[j] == want and (passable(know, j) or j == dst):
                nxt = j
                break
        queue[q] = nxt
        cur = nxt
    return length


@jit_noalloc
def seed_from_search(
    s: Incremental,
    h: int,
    w: int,
    dst: int,
    src: int,
    best: int,
    base: int,
    n_path: int,
    lab: NDArray[np.int32],
    queue: NDArray[np.int32],
) -> None:
    """Make the state the one D* Lite would have after searching ``dst`` from ``src``, from
    the labels of :func:`~gridcover.planners._search.point.shortest_path`'s A* that just did
    (``base``: its base; ``best``: the length it found; ``n_path``: the trace length then).

    That A* ran backwards from ``dst`` with the same heuristic and expanded exactly the
    cells with ``label + h(src, cell) <= best``: those are consistent (``g = rhs = label``);
    the other labelled cells were generated only — ``rhs = label`` (the best through an
    expanded neighbour), ``g`` infinite, queued — and so is ``src``, which the A* labels but
    does not expand. The labels are read (and spoilt) by a flood from ``dst``; the next
    search takes a fresh base anyway.
    """
    _reset(s, dst, src)
    s.ctl[_SYNCED] = n_path
    sr = src // w
    sc = src - sr * w
    queue[0] = dst
    lab[dst] = -lab[dst] - 1
    head = 0
    tail = 1
    while head < tail:
        i = queue[head]
        head += 1
        d = -lab[i] - 1 - base
        _touch(s, i)
        r = i // w
        c = i - r * w
        s.rhs[i] = d + 1
        if i != src and d + abs(r - sr) + abs(c - sc) <= best:
            s.g[i] = d + 1
        else:
            _push_or_update(s, i, _key(s, i, w, sr, sc))
        for k in range(4):
            j = neighbour_rc(h, w, i, r, c, k)
            if j >= 0 and lab[j] >= base:
                lab[j] = -lab[j] - 1
                queue[tail] = j
                tail += 1
