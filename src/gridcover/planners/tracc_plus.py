"""TRACC+ — TRACC's idea (lanes, detours, a sweep of what is left) made short on real maps.

After Thiayagarajan & Balaji (2012), *Traversal Algorithm for Complete Coverage* (the
``tracc`` planner); gridcover's own design, measured in ``docs/planners.md``.

Capabilities: online; every sensor model (its rules count what a step senses over the
run's footprint) and motion 4 or 8; goal = *sense* every sensable cell; complete,
deterministic.

The rules, in the order the agent tries them at every decision:

0. **The regime.** After ``hold`` decisions in a row in a corridor (a place at most two
   cells wide, counting cells known free, across rows or columns) the lanes stop; after
   ``hold`` decisions in a row in open space they start again.
1. **On a lane** (rows ≡ R mod ``spacing``, by default ``2R + 1`` for a sensor reaching R
   rows — every third row for the cross; columns when the field is taller than wide), in
   open space: step along the lane while the step senses something; else go on to the
   lane's next useful cell within ``look`` cells, past obstacles, if the detour is at most
   ``slack`` moves longer than straight; else move to the lane ``spacing`` rows down (else
   up), if that costs at most ``spacing + slack`` moves and arriving there or its first lane
   step senses something, and reverse.
2. **Next to a lane** with something to sense, in open space: join it, heading to the side
   with more unknown cells. With a sensor reaching ``R >= 2`` rows: walk straight across
   (through cells known free) to the nearer lane within ``R`` rows that has something to
   sense, one step a decision.
3. **The local rule** (``spiral``): step to the first of left, ahead, right whose step
   senses something (a spiral on the sensed region, reference side left).
4. **A frontier link**: walk to the unknown cell of smallest ``distance + enclosure × its
   unknown neighbours`` (``enclosure`` 0: the nearest), by the shortest known-free path; the
   walk ends as soon as it is sensed. A link that ends on a lane takes it up.
   A *far* link (its search queued :data:`FAR_LINK` cells and met no unknown cell; the
   cross, ``enclosure`` 0, a field of at least :data:`FAR_FIELD` cells) goes instead to the
   frontier cell nearest by Manhattan distance, by an A* over known-free cells — unless that
   way is more than 5/4 of the distance plus 4, when the exact search decides; and once two
   in three far links needed it (after :data:`FAR_TRIAL`), the run takes no more.

With a sensor reaching ``R >= 2`` rows (``disc:2``, ``disc:3``, ``square:2`` …) two more
things follow its footprint: the detour along a lane looks at least ``2R`` cells ahead and
may take at least ``2R`` extra moves (``max(look, 2R)``, ``max(slack, 2R)``), and with
``spacing`` 0 the lanes are ``2R + 1`` apart only until a lane first detours past an
obstacle; from then on they are ``2R`` apart (that lane stays one), so that neighbouring
footprints overlap by a row. Footprints that only touch leave a seam: a detour one row off
the lane leaves the far edge row unsensed next to the obstacle, and frontier links came
back for those cells one at a time (``docs/planners.md``). The cross and the square
(``R`` = 1) keep the rules above unchanged.

The run ends when no unknown cell can be reached. Every rule either senses something or
leads to a step that does, so the run ends; what it could not reach is reported as for
every planner.

Deviations and choices
----------------------
This is not the paper's algorithm (that is ``tracc``); each rule above is a change of it,
made for fewer moves and motivated by a measurement in ``docs/planners.md``:

* lanes every third row, not every other (a lane senses three rows; ``2R + 1`` for a sensor
  reaching R rows);
* no walk to a cell whose footprint is sensed (the paper walks to every flow cell);
* detours and lane changes only when short; otherwise the nearest unsensed cell (a frontier
  move) instead of the next flow cell in lane order;
* no lanes in corridors: there the local spiral rule and the links walk them once, as a
  visiting planner would;
* no final sweep in id order: frontier links pick up what is left as they go.

Ties everywhere go to the smallest paper id (up, left, right, down), as in every gridcover
planner; lanes along rows unless the field is taller than it is wide (``orientation``).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from gridcover import knowledge as K
from gridcover._jit import jit, jit_noalloc
from gridcover.motion import EAST, NORTH, SOUTH, WEST, heading_of, neighbour_rc
from gridcover.planners._search.far import (
    any_frontier,
    far_frontier_path,
    nearest_frontier_manhattan,
)
from gridcover.planners._search.point import shortest_path_within
from gridcover.planners._search.scratch import dag_walk, mark_unreachable, new_base, new_scratch
from gridcover.sim import (
    Agent,
    Kernel,
    footprint_unsensed,
    here,
    plan_walk,
    step,
    walk,
    walk_kind,
    walking,
    wide_sensor,
)
from gridcover.trace import RUN_OK, STEP_DETOUR, STEP_FLOW, STEP_SWEEP

__all__ = ["KERNEL", "PlusState"]

_FREE = K.FREE
_UNKNOWN = K.UNKNOWN
_OBSTACLE = K.OBSTACLE
_OUTSIDE = K.OUTSIDE
#: Cells a frontier link's search queues, meeting no unknown cell, before it asks whether any
#: unknown cell is left next to a known-free one (:func:`_link`)
LINK_PROOF = 1 << 16
#: Cells a frontier link's search queues, meeting no unknown cell, before it is a *far* link
#: (:func:`_far_link`; the cross sensor only)
FAR_LINK = 1 << 6
#: Far links only on fields of at least this many cells: on smaller ones the exact search
#: costs little, and their paths stay those of the nearest unknown cell by path
FAR_FIELD = 1 << 16
#: Far links a run tries before it asks whether they pay (:func:`_far_pays`)
FAR_TRIAL = 32
#: The rings (Manhattan distance) a far link looks at first; it goes on past them only where
#: at most one cell in eight of those was unknown (explored around: on orz900d and
#: dr_0_deeproads the rings beyond crossed unknown rock and made the kernel 2x slower)
FAR_RING = 64


class PlusState(NamedTuple):
    """TRACC+'s state: the search scratch, the heading, the lane geometry, the tuning."""

    lab: NDArray[np.int32]
    queue: NDArray[np.int32]
    ctr: NDArray[np.int64]
    #: [heading, -, regime, its run, length counted, offset, spacing, far links]
    ctl: NDArray[np.int64]
    vertical: bool  #: lanes run along columns (else rows)
    offset: int  #: lanes are the rows (columns) ≡ offset mod spacing
    spacing: int
    look: int  #: how far along a lane the next useful cell is looked for
    slack: int  #: extra moves a detour or a lane change may take
    enclosure: int  #: steps of extra travel a frontier link accepts per open side of its goal
    spiral: bool  #: off the lanes, the local spiral rule before a frontier link
    hold: int  #: decisions in narrow (wide) places in a row before lanes stop (start again)
    reach: int  #: the rows (columns) the sensor reaches
    tighten: bool  #: lanes ``2R + 1`` apart until one meets an obstacle, then ``2R``
    join: int  #: how far across (cells, straight) the agent walks to join a lane
    reach_look: int  #: ``look``, at least ``2R`` for a sensor reaching ``R >= 2`` rows


@jit_noalloc
def _open_unknown(know: NDArray[np.uint8], h: int, w: int, i: int) -> int:
    """How many of ``i``'s in-grid 4-neighbours are unknown (0: an enclosed hole)."""
    r = i // w
    return _open_unknown_rc(know, h, w, i, r, i - r * w)


@jit_noalloc
def _open_unknown_rc(know: NDArray[np.uint8], h: int, w: int, i: int, r: int, c: int) -> int:
    """:func:`_open_unknown` of cell ``i`` at row ``r``, column ``c`` (no division)."""
    k = 0
    if r > 0 and know[i - w] == _UNKNOWN:
        k += 1
    if c > 0 and know[i - 1] == _UNKNOWN:
        k += 1
    if c < w - 1 and know[i + 1] == _UNKNOWN:
        k += 1
    if r < h - 1 and know[i + w] == _UNKNOWN:
        k += 1
    return k


@jit_noalloc
def _fgain_rc(ag: Agent, wide: bool, i: int, r: int, c: int) -> int:
    """Unknown cells in the footprint of the run's sensor at cell ``i`` (at row ``r``,
    column ``c``: no division): ``wide``, a sensor other than the cross, whose footprint
    comes from the agent's table (line of sight as far as the knowledge shows it); else
    ``i`` itself and its in-grid 4-neighbours."""
    if not wide:
        know = ag.know
        return (1 if know[i] == _UNKNOWN else 0) + _open_unknown_rc(know, ag.h, ag.w, i, r, c)
    return footprint_unsensed(ag, r, c, False, False)


@jit_noalloc
def _step_rc(h: int, w: int, i: int, r: int, c: int, heading: int) -> tuple[int, int, int]:
    """``(cell, row, col)`` one step from ``i`` (at ``r``, ``c``) along ``heading``; cell -1
    off the grid."""
    if heading == EAST:
        return (i + 1 if c < w - 1 else -1), r, c + 1
    if heading == SOUTH:
        return (i + w if r < h - 1 else -1), r + 1, c
    if heading == WEST:
        return (i - 1 if c > 0 else -1), r, c - 1
    return (i - w if r > 0 else -1), r - 1, c


@jit_noalloc
def _lane_coord(w: int, i: int, vertical: bool) -> int:
    return i % w if vertical else i // w


@jit_noalloc
def _useful_along(
    ag: Agent, wide: bool, i: int, r: int, c: int, heading: int, look: int
) -> tuple[int, int]:
    """The first lane cell within ``look`` cells of ``i`` (at ``r``, ``c``) along
    ``heading``, past obstacles but not past the area's edge (outside cells), that is free
    or unknown and has something to sense: ``(cell, distance)``, or ``(-1, 0)``."""
    know = ag.know
    h = ag.h
    w = ag.w
    x = i
    for k in range(1, look + 1):
        x, r, c = _step_rc(h, w, x, r, c, heading)
        if x < 0 or know[x] == _OUTSIDE:
            break
        kx = know[x]
        if kx == _OBSTACLE:
            continue
        if (kx == _FREE or kx == _UNKNOWN) and _fgain_rc(ag, wide, x, r, c) > 0:
            return x, k
    return -1, 0


@jit_noalloc
def _lane_ready(ag: Agent, wide: bool, i: int, r: int, c: int, heading: int) -> bool:
    """Whether the lane step from ``i`` (at ``r``, ``c``) along ``heading`` would sense
    something."""
    know = ag.know
    nb, nr, nc = _step_rc(ag.h, ag.w, i, r, c, heading)
    return bool(
        nb >= 0
        and (know[nb] == _FREE or know[nb] == _UNKNOWN)
        and _fgain_rc(ag, wide, nb, nr, nc) > 0
    )


@jit_noalloc
def _unknown_along(ag: Agent, wide: bool, i: int, r: int, c: int, heading: int, look: int) -> int:
    """Unknown cells in the footprints of the lane cells within ``look`` of ``i`` (at ``r``,
    ``c``) along ``heading``, up to the first obstacle."""
    know = ag.know
    h = ag.h
    w = ag.w
    x = i
    total = 0
    for _ in range(look):
        x, r, c = _step_rc(h, w, x, r, c, heading)
        if x < 0 or know[x] == _OBSTACLE or know[x] == _OUTSIDE:
            break
        total += _fgain_rc(ag, wide, x, r, c)
    return total


@jit_noalloc
def _link(
    know: NDArray[np.uint8],
    h: int,
    w: int,
    src: int,
    enclosure: int,
    lab: NDArray[np.int32],
    queue: NDArray[np.int32],
    ctr: NDArray[np.int64],
    proof: int,
    limit: int,
) -> tuple[int, int]:
    """The frontier link: the unknown cell of smallest ``d + enclosure * open`` (``d`` its
    distance through known-free cells, ``open`` its unknown neighbours), ties to the smaller
    ``d``, then the smallest id; the plan (the lexicographically smallest shortest path) in
    ``queue[:m]``. An unknown cell closed in by sensed cells is taken before a slightly
    nearer one on the open frontier, which a later lane would sense anyway. Returns
    ``(goal, m)``, or ``(-1, 0)`` when no unknown cell can be reached.

    Once the search has queued ``proof`` cells and met no unknown cell, one pass over the
    grid (:func:`~gridcover.planners._search.far.any_frontier`) asks whether any unknown
    cell lies next to a known-free cell at all; if none does, no unknown cell can be reached
    and the search stops there.
    The caller passes ``proof`` beyond the grid's size unless every known-free cell is
    connected to the agent through known-free cells (the cross senses only the cells next
    to the ones stood on); the answer is the same either way. On a 1000² random field the
    run's last search labelled the whole free region: 800 k cells, 7 % of the run's time
    (the pass takes what labelling 20 k cells does).
    """
    base = new_base(lab, ctr, h * w)
    head = 0
    tail = 1
    queue[0] = src
    lab[src] = base
    best = -1
    best_v = 2147483647
    best_d = 2147483647
    top = base  # the highest label written, for the next search's base
    while head < tail:
        i = queue[head]
        head += 1
        d = lab[i] - base + 1  # the distance of i's neighbours
        if d > best_v:
            break
        top = base + d
        r = i // w
        c = i - r * w
        for k in range(4):
            j = neighbour_rc(h, w, i, r, c, k)
            if j < 0 or lab[j] >= base:
                continue
            kj = know[j]
            if kj == _FREE:
                if d == best_v:
                    continue  # its neighbours are too far to be candidates: not labelled
                lab[j] = base + d
                queue[tail] = j
                tail += 1
                if tail == proof and best < 0 and not any_frontier(know, h, w):
                    ctr[2] += tail
                    ctr[3] = max(ctr[3], base + d)
                    return -1, 0
                if tail >= limit and best < 0:  # far: the caller takes another way
                    ctr[2] += tail
                    ctr[3] = max(ctr[3], base + d)
                    return -3, 0
            elif kj == _UNKNOWN:  # a candidate; not labelled, so that no path runs through it
                v = d + enclosure * _open_unknown(know, h, w, j) if enclosure else d
                if v < best_v or (v == best_v and (d < best_d or (d == best_d and j < best))):
                    best = j
                    best_v = v
                    best_d = d
    ctr[2] += tail
    ctr[3] = max(ctr[3], top)
    if best < 0:
        return -1, 0
    dag_walk(h, w, src, best, best_d, base, lab, queue)
    return best, best_d


@jit_noalloc
def _far_pays(s: PlusState) -> bool:
    """Whether far links pay on this run: after :data:`FAR_TRIAL` of them, at most two in
    three needed the exact search after all. In a maze the nearest cell as the crow flies is
    nearly always behind a wall (1000² maze: 2,583 of 2,584), and each such link costs both
    searches; in rooms about half do (46 %), and the other half still pay for them."""
    return bool(s.ctl[7] < FAR_TRIAL or 3 * s.ctl[8] <= 2 * s.ctl[7])


@jit_noalloc
def _far_link(know: NDArray[np.uint8], h: int, w: int, cur: int, s: PlusState) -> tuple[int, int]:
    """A link whose search queued :data:`FAR_LINK` cells and met no unknown one: to the
    frontier cell nearest by Manhattan distance, by an A* over known-free cells
    (:mod:`~gridcover.planners._search.far`); the exact search (:func:`_link`) instead when
    the way there is more than 5/4 of that distance plus 4 (a wall between), or none is
    found. Only with the cross sensor, which keeps every known-free cell connected to the
    agent (so every frontier cell can be reached)."""
    t, _, looked, unknown = nearest_frontier_manhattan(know, h, w, cur, 1, FAR_RING)
    if t < 0 and 8 * unknown <= looked:  # explored around: the rings beyond cost little
        if not any_frontier(know, h, w):
            return -1, 0
        t, _, _, _ = nearest_frontier_manhattan(know, h, w, cur, FAR_RING + 1, h + w)
    if t >= 0:
        m = far_frontier_path(know, h, w, cur, t, s.lab, s.queue, s.ctr, 5, 4)
        if m > 0:
            return t, m
    s.ctl[8] += 1
    return _link(know, h, w, cur, s.enclosure, s.lab, s.queue, s.ctr, LINK_PROOF, h * w + 1)


@jit_noalloc
def _on_lane(w: int, i: int, s: PlusState) -> bool:
    return bool((_lane_coord(w, i, s.vertical) - s.ctl[5]) % s.ctl[6] == 0)


@jit_noalloc
def _narrow(know: NDArray[np.uint8], h: int, w: int, i: int, r: int, c: int) -> bool:
    """Whether ``i`` lies in a corridor at most two cells wide, across rows or columns:
    counting ``i`` and the cells known free beside it (up to two each way, stopping at the
    first that is not), fewer than 3 along the row or along the column — a lane there senses
    no more than walking the corridor does. One division, not one a neighbour looked at:
    this runs at every cell stood on (``r``, ``c``: ``i``'s row and column)."""
    across = 1  # i and the cells known free beside it, up to two each way
    if c > 0 and know[i - 1] == _FREE:
        across += 1
        if c > 1 and know[i - 2] == _FREE:
            across += 1
    if c < w - 1 and know[i + 1] == _FREE:
        across += 1
        if c < w - 2 and know[i + 2] == _FREE:
            across += 1
    if across < 3:
        return True
    down = 1
    if r > 0 and know[i - w] == _FREE:
        down += 1
        if r > 1 and know[i - 2 * w] == _FREE:
            down += 1
    if r < h - 1 and know[i + w] == _FREE:
        down += 1
        if r < h - 2 and know[i + 2 * w] == _FREE:
            down += 1
    return down < 3


@jit_noalloc
def _lane_heading(ag: Agent, wide: bool, i: int, r: int, c: int, s: PlusState, current: int) -> int:
    """The way along the lane at ``i`` (at ``r``, ``c``) with more unknown cells ahead
    (``current`` if it is along the lane and ties)."""
    pos = SOUTH if s.vertical else EAST
    neg = NORTH if s.vertical else WEST
    a = _unknown_along(ag, wide, i, r, c, pos, s.look)
    b = _unknown_along(ag, wide, i, r, c, neg, s.look)
    if a > b:
        return pos
    if b > a:
        return neg
    return current if current == pos or current == neg else pos


@jit_noalloc
def _lane_heading_n(
    ag: Agent, wide: bool, i: int, r: int, c: int, s: PlusState, current: int
) -> tuple[int, int]:
    """:func:`_lane_heading` and the unknown cells ahead that way (:func:`_unknown_along`),
    from the same two counts."""
    pos = SOUTH if s.vertical else EAST
    neg = NORTH if s.vertical else WEST
    a = _unknown_along(ag, wide, i, r, c, pos, s.look)
    b = _unknown_along(ag, wide, i, r, c, neg, s.look)
    if a > b:
        return pos, a
    if b > a:
        return neg, b
    return (current if current == pos or current == neg else pos), a


@jit
def _resume(truth: NDArray[np.uint8], ag: Agent, s: PlusState) -> tuple[int, PlusState]:
    h = ag.h
    w = ag.w
    know = ag.know
    queue = s.queue
    vertical = s.vertical
    pos = SOUTH if vertical else EAST  # along the lane, both ways
    neg = NORTH if vertical else WEST
    up = WEST if vertical else NORTH  # across the lanes
    down = EAST if vertical else SOUTH
    heading = s.ctl[0]  # the lane's way on a lane, else the last move's
    wide = wide_sensor(ag)
    status = RUN_OK
    while True:
        if walking(ag):
            status = walk(ag, truth, queue, -1)
            if status != RUN_OK:
                break
            cur = here(ag)
            n = ag.ctl[0]
            if walk_kind(ag) == STEP_SWEEP:
                if s.ctl[2] == 0 and _on_lane(w, cur, s):  # a link ended on a lane: take it up
                    cr = cur // w
                    heading = _lane_heading(ag, wide, cur, cr, cur - cr * w, s, heading)
                elif n >= 2:
                    heading = heading_of(w, ag.path[n - 2], cur)
            continue
        cur = here(ag)
        cr = cur // w  # the one division a decision needs
        cc = cur - cr * w
        # the regime, with hysteresis: corridors after `hold` narrow places in a row, open
        # space after `hold` wide ones; lanes only in open space. Counted once a cell
        # stood on (not a decision), so that a resumed run counts the same.
        if ag.ctl[0] == s.ctl[4]:
            pass
        elif _narrow(know, h, w, cur, cr, cc):
            s.ctl[3] = s.ctl[3] + 1 if s.ctl[3] > 0 else 1
            if s.ctl[3] >= s.hold:
                s.ctl[2] = 1
        else:
            s.ctl[3] = s.ctl[3] - 1 if s.ctl[3] < 0 else -1
            if -s.ctl[3] >= s.hold:
                s.ctl[2] = 0
        s.ctl[4] = ag.ctl[0]
        lanes_now = s.ctl[2] == 0
        spacing = s.ctl[6]
        if lanes_now and ((cc if vertical else cr) - s.ctl[5]) % spacing == 0:  # on a lane
            if heading != pos and heading != neg:
                heading = _lane_heading(ag, wide, cur, cr, cc, s, heading)
            nxt, nr, nc = _step_rc(h, w, cur, cr, cc, heading)
            if (
                nxt >= 0
                and know[nxt] == _FREE
                and (  # its step senses something
                    _fgain_rc(ag, wide, nxt, nr, nc) > 0
                    if wide
                    else _open_unknown_rc(know, h, w, nxt, nr, nc) > 0
                )
            ):
                r = step(ag, truth, nxt, STEP_FLOW)
                if r < 0:
                    status = -r
                    break
                continue
            # the lane's next useful cell, past obstacles, if the detour there is short
            t, k = _useful_along(ag, wide, cur, cr, cc, heading, s.reach_look)
            if t >= 0:
                lim = k + s.slack
                m = shortest_path_within(know, h, w, cur, t, s.lab, queue, s.ctr, lim)
                if m < 0:
                    mark_unreachable(know, queue, -m)
                elif 0 < m <= lim:
                    if s.tighten and spacing > 2 * s.reach:  # footprints overlap from now on
                        spacing = 2 * s.reach
                        s.ctl[6] = spacing
                        s.ctl[5] = (cc if vertical else cr) % spacing  # this lane stays one
                    plan_walk(ag, m, STEP_DETOUR, -1, True)
                    continue
            # the next lane across, if it has something to sense near here
            moved = False
            for side in (down, up):
                t = cur
                tr = cr
                tc = cc
                straight = True  # every cell on the way straight across is passable
                for q in range(spacing):
                    t, tr, tc = _step_rc(h, w, t, tr, tc, side)
                    if t < 0:
                        break
                    queue[q] = t
                    straight = straight and (know[t] == _FREE or know[t] == _UNKNOWN)
                if t < 0 or know[t] == _OBSTACLE or know[t] == _OUTSIDE:
                    continue
                back = neg if heading == pos else pos
                if _fgain_rc(ag, wide, t, tr, tc) == 0 and not _lane_ready(
                    ag, wide, t, tr, tc, back
                ):
                    continue  # arriving there would sense nothing, nor would the next step
                lim = spacing + s.slack
                if straight:  # the one shortest path (no search): the cells in queue[:spacing]
                    m = spacing
                else:
                    m = shortest_path_within(know, h, w, cur, t, s.lab, queue, s.ctr, lim)
                if m < 0:
                    mark_unreachable(know, queue, -m)
                    continue
                if 0 < m <= lim:
                    heading = back
                    plan_walk(ag, m, STEP_DETOUR, -1, True)
                    moved = True
                    break
            if moved:
                continue
        elif lanes_now and s.join > 1:  # a wide sensor: walk straight across to a lane
            joined = False
            dd = (s.ctl[5] - (cc if vertical else cr)) % spacing  # steps down to a lane
            du = spacing - dd
            for side, d in ((down, dd), (up, du)) if dd <= du else ((up, du), (down, dd)):
                if d > s.join:
                    continue
                t = cur
                tr = cr
                tc = cc
                first = -1
                for q in range(d):
                    t, tr, tc = _step_rc(h, w, t, tr, tc, side)
                    if t < 0 or know[t] != _FREE:
                        t = -1
                        break
                    if q == 0:
                        first = t
                if t < 0:
                    continue
                hd, ahead = _lane_heading_n(ag, wide, t, tr, tc, s, heading)
                if ahead == 0 and _fgain_rc(ag, wide, t, tr, tc) == 0:
                    continue
                r = step(ag, truth, first, STEP_FLOW)
                if r < 0:
                    status = -r
                    break
                heading = hd
                joined = True
                break
            if status != RUN_OK:
                break
            if joined:
                continue
        elif lanes_now:  # next to a lane with something to sense: join it
            joined = False
            for side in (down, up):
                t, tr, tc = _step_rc(h, w, cur, cr, cc, side)
                if t < 0 or know[t] != _FREE or ((tc if vertical else tr) - s.ctl[5]) % spacing:
                    continue  # not a free lane cell
                hd = _lane_heading(ag, wide, t, tr, tc, s, heading)
                if _fgain_rc(ag, wide, t, tr, tc) == 0 and (
                    _unknown_along(ag, wide, t, tr, tc, hd, s.look) == 0
                ):
                    continue
                r = step(ag, truth, t, STEP_FLOW)
                if r < 0:
                    status = -r
                    break
                heading = hd
                joined = True
                break
            if status != RUN_OK:
                break
            if joined:
                continue
        # the local rule (a spiral on the sensed region, reference side left): the first of
        # left, ahead, right whose step senses something
        moved = False
        if s.spiral:
            for turn in (3, 0, 1):
                hd = (heading + turn) % 4
                j, jr, jc = _step_rc(h, w, cur, cr, cc, hd)
                if j >= 0 and know[j] == _FREE and _fgain_rc(ag, wide, j, jr, jc) > 0:
                    r = step(ag, truth, j, STEP_FLOW)
                    if r < 0:
                        status = -r  # not moved: a resumed run decides from the same heading
                    else:
                        heading = hd
                    moved = True
                    break
        if status != RUN_OK:
            break
        if moved:
            continue
        # a frontier link: the nearest cell not yet sensed
        proof = h * w + 1 if wide else LINK_PROOF  # the cross: every free cell is reachable
        # far links where they pay: the cross, the plain nearest, a big field, and the run's
        # far links so far mostly found their way within 5/4 of the distance (far_pays)
        far = not wide and s.enclosure == 0 and h * w >= FAR_FIELD and _far_pays(s)
        limit = FAR_LINK if far else h * w + 1
        goal, m = _link(know, h, w, cur, s.enclosure, s.lab, queue, s.ctr, proof, limit)
        if goal == -3:  # far: the frontier cell nearest as the crow flies, by A*
            s.ctl[7] += 1
            goal, m = _far_link(know, h, w, cur, s)
        if goal < 0:
            break
        plan_walk(ag, m, STEP_SWEEP, goal, False)
    s.ctl[0] = heading
    return status, s


def _init(h: int, w: int, start: int, params: dict[str, Any]) -> PlusState:
    orient = params.get("orientation", "auto")
    vertical = orient == "columns" or (orient == "auto" and h > w)
    reach = int(params.get("_reach", 1))  # the rows (columns) the sensor reaches
    spacing = int(params.get("spacing", 0)) or 2 * reach + 1  # 0: the footprint's height
    lab, queue, ctr = new_scratch(h * w)
    ctl = np.zeros(9, np.int64)
    ctl[0] = SOUTH if vertical else EAST
    ctl[5] = (reach if params.get("spacing", 0) == 0 else 1) % spacing  # the lanes' offset
    ctl[6] = spacing  # and spacing: `tighten` changes them
    return PlusState(
        lab,
        queue,
        ctr,
        ctl,
        vertical,
        (reach if params.get("spacing", 0) == 0 else 1) % spacing,
        spacing,
        int(params.get("look", 1)),
        int(params.get("slack", 2)) if reach < 2 else max(int(params.get("slack", 2)), 2 * reach),
        int(params.get("enclosure", 0)),
        bool(params.get("spiral", True)),
        int(params.get("hold", 5)),
        reach,
        reach >= 2 and params.get("spacing", 0) == 0,
        reach if reach >= 2 else 1,
        int(params.get("look", 1)) if reach < 2 else max(int(params.get("look", 1)), 2 * reach),
    )


#: TRACC+.
KERNEL = Kernel(
    init=_init,
    resume=_resume,
    capacity=lambda h, w, s: h * w // 2 + 16,
    progress=lambda ag, s: ("tracc-plus: cells sensed", K.sensed_count(ag.know), ag.h * ag.w),
    stats=lambda s: {
        "searches": int(s.ctr[1]),
        "labelled": int(s.ctr[2]),
        "far_links": int(s.ctl[7]),
        "far_exact": int(s.ctl[8]),
    },
)
