"""A slow, plain-Python TRACC written from the spec in docs/planners.md, for cross-checks.

It shares no code with gridcover's compiled planner: its own flow path, its own BFS, its own
tie-break. The tests compare its path with the package's cell for cell on random grids.
"""

from __future__ import annotations

from collections import deque

import numpy as np

UNKNOWN, FREE, UNSAFE = 0, 1, 2


def flow(h: int, w: int, start: tuple[int, int]) -> list[tuple[int, int]]:
    sr, sc = start
    flipv, fliph = sr > (h - 1) / 2, sc > (w - 1) / 2
    r0 = (h - 1 - sr if flipv else sr) % 2
    lanes = list(range(r0, h, 2))
    cells: list[tuple[int, int]] = []
    for i, r in enumerate(lanes):
        cols = range(w) if i % 2 == 0 else range(w - 1, -1, -1)
        cells += [(r, c) for c in cols]
        if i + 1 < len(lanes):
            cells.append((r + 1, w - 1 if i % 2 == 0 else 0))
    return [((h - 1 - r) if flipv else r, (w - 1 - c) if fliph else c) for r, c in cells]


def neighbours(cell, h, w):
    r, c = cell
    # up, left, right, down = ascending paper id
    for dr, dc in ((-1, 0), (0, -1), (0, 1), (1, 0)):
        if 0 <= r + dr < h and 0 <= c + dc < w:
            yield (r + dr, c + dc)


class Agent:
    def __init__(self, truth: np.ndarray, start):
        self.truth = truth
        self.h, self.w = truth.shape
        self.know = {}
        self.unreachable: set = set()
        self.pos = start
        self.path = [start]
        self.sense()

    def sense(self) -> bool:
        new = False
        for c in [self.pos, *neighbours(self.pos, self.h, self.w)]:
            if c not in self.know:
                self.know[c] = FREE if self.truth[c] == 0 else UNSAFE
                new = new or self.know[c] == UNSAFE
        return new

    def passable(self, c) -> bool:
        return self.know.get(c, UNKNOWN) != UNSAFE and c not in self.unreachable

    def shortest(self, dst):
        """Lexicographically smallest (by id) shortest path, or None (and mark the region)."""
        if not self.passable(dst):
            return []
        dist = {dst: 0}
        q = deque([dst])
        while q and self.pos not in dist:
            x = q.popleft()
            for y in neighbours(x, self.h, self.w):
                if y not in dist and (y == self.pos or self.passable(y)):
                    dist[y] = dist[x] + 1
                    if y != self.pos:
                        q.append(y)
        if self.pos not in dist:
            for c in dist:
                if c not in self.know:
                    self.unreachable.add(c)
            return None
        plan, cur = [], self.pos
        while cur != dst:
            cur = next(y for y in neighbours(cur, self.h, self.w) if dist.get(y) == dist[cur] - 1)
            plan.append(cur)
        return plan

    def nearest_unknown(self):
        dist = {self.pos: 0}
        q = deque([self.pos])
        best = None
        while q:
            x = q.popleft()
            if best is not None and dist[x] + 1 > best[0]:
                break
            for y in neighbours(x, self.h, self.w):
                if y in dist or y in self.unreachable:
                    continue
                k = self.know.get(y, UNKNOWN)
                if k == UNKNOWN:
                    dist[y] = dist[x] + 1
                    cand = (dist[y], y)
                    if best is None or cand < best:
                        best = cand
                elif k == FREE:
                    dist[y] = dist[x] + 1
                    q.append(y)
        return None if best is None else best[1]

    def walk(self, plan, stop=None) -> None:
        for i, c in enumerate(plan):
            assert self.know.get(c) == FREE
            self.pos = c
            self.path.append(c)
            new = self.sense()
            if stop is not None and stop in self.know:
                return
            if new and any(not self.passable(x) for x in plan[i + 1 :]):
                return


def tracc(truth: np.ndarray, start, sweep: str = "nearest") -> list[tuple[int, int]]:
    a = Agent(truth, start)
    fl = flow(a.h, a.w, start)
    k = 0
    while k < len(fl):
        t = fl[k]
        if t == a.pos or not a.passable(t):
            k += 1
            continue
        plan = a.shortest(t)
        if plan is None:
            k += 1
            continue
        a.walk(plan)
        if a.pos == t:
            k += 1
    if sweep == "list":
        for u in [(r, c) for r in range(a.h) for c in range(a.w)]:
            while u not in a.know and u not in a.unreachable:
                plan = a.shortest(u)
                if plan is None:
                    break
                a.walk(plan, stop=u)
    else:
        while (g := a.nearest_unknown()) is not None:
            a.walk(a.shortest(g), stop=g)
    return a.path
