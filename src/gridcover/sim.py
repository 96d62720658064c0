"""The simulator: the agent, the one step every planner moves by, and the driver of a run.

Three layers, from the inside out:

* **The agent** (:class:`Agent`): what a run owns — the knowledge array, the visited marks,
  the trace (path and step kinds) and a small control array (path length, budget, the
  pending walk, the pause handshake). It is made by :func:`new_agent` and lives in flat
  numpy arrays, so the whole run stays in compiled code.
* **The step primitive** (:func:`step`, compiled): the only way an agent moves. It owns the
  budget, the step check (a 4-neighbour, known free), the trace, the visited mark and the
  sensing (the cardinal cross, :func:`gridcover.sensors.sense_cross`). :func:`walk` carries a
  planned sequence out through it: the *pending walk* is kept in the agent, so a walk can
  stop at any step and go on later.
* **The driver** (:func:`drive`): runs a planner's :class:`Kernel` — ``state = init(...)``,
  then ``resume(truth, agent, state)`` until it is done — and returns a
  :class:`~gridcover.trace.RawTrace`.

**Pausing.** A kernel is *resumable*: whenever a step or a walk returns a code other than
:data:`~gridcover.trace.RUN_OK`, the kernel returns at once with its state saved (in the
agent and in its own state arrays), and calling ``resume`` again carries on exactly where it
stopped, asking for the same move again. The simulator uses this for two things: to grow the
trace buffers (:data:`~gridcover.trace.RUN_FULL`: :func:`drive` grows them and resumes) and
to hand each move to the outside before it happens (:data:`~gridcover.trace.RUN_PAUSE`, when
the agent is made with ``pause=True``): the run stops before the move, :func:`wanted` tells
which cell it wants, and after :func:`grant` the next ``resume`` makes the move and senses.
That is the handshake a mission on a real robot needs (drive there, read the sensor, go on);
the tests pause every planner before every move and check the path is the same as without.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from gridcover import knowledge as K
from gridcover._jit import jit, jit_noalloc
from gridcover.motion import diagonal_sides, is_step
from gridcover.sensors import ray_blocked, sense, table_layout
from gridcover.trace import (
    RUN_BUDGET,
    RUN_FULL,
    RUN_ILLEGAL,
    RUN_OK,
    RUN_PAUSE,
    STEP_START,
    RawTrace,
)

__all__ = [
    "Agent",
    "Kernel",
    "Progress",
    "begin",
    "drive",
    "footprint_cell",
    "footprint_size",
    "footprint_unsensed",
    "grant",
    "grow",
    "here",
    "known_hidden",
    "line_of_sight",
    "moves_done",
    "new_agent",
    "plan_walk",
    "run_kernel",
    "step",
    "upcoming",
    "walk",
    "walk_kind",
    "walking",
    "wanted",
]

_FREE = K.FREE
_UNKNOWN = K.UNKNOWN


class Agent(NamedTuple):
    """The agent of a run (a named tuple, so that compiled code can carry it)."""

    h: int  #: the grid's height
    w: int  #: the grid's width
    know: NDArray[np.uint8]  #: the knowledge array (:mod:`gridcover.knowledge`)
    visited: NDArray[np.uint8]  #: 1 for every cell the agent has stood on
    path: NDArray[np.int32]  #: the trace buffer: the first ``ctl[0]`` cells are the path
    kinds: NDArray[np.uint8]  #: the step kinds, beside ``path``
    ctl: NDArray[np.int64]  #: the control slots (below)


# the control slots (``Agent.ctl``)
_N = 0  # path length: the agent stands on path[N - 1]
_BUDGET = 1  # the largest number of moves, -1: none
_PAUSE = 2  # 1: stop before every move until the outside grants it
_WANT = 3  # the move a paused run asks for
_GRANTED = 4  # 1: the move WANT may happen
_PAUSES = 5  # how many times the run has paused
_PLAN_LEN = 6  # the pending walk is plan[:PLAN_LEN] (0: none)
_PLAN_POS = 7  # how much of it is walked
_PLAN_KIND = 8  # the step kind it records
_PLAN_GOAL = 9  # it ends once this cell is sensed (-1: no such cell)
_PLAN_REPLAN = 10  # 1: it ends when a newly sensed unsafe cell lies on its rest
_SENSOR = 11  # 0: the cross (the fast path); 1: the sensor's footprint; 2: it with line of sight
_MOTION = 12  # the motion model: 4, or 8 (diagonal steps too, and walks take shortcuts)
_PLAN_CUT = 13  # motion 8: the pending walk's shortcuts are decided up to this plan index
#: Motion 8: how far along a pending walk (plan cells) a diagonal shortcut is looked for.
SHORTCUT_LOOK = 16
CTL_SIZE = 16  # the control slots; the sensor's table follows (Sensor.table)


def new_agent(
    h: int,
    w: int,
    budget: int,
    capacity: int,
    *,
    pause: bool = False,
    sensor: Any = None,
    motion: int = 4,
) -> Agent:
    """A fresh agent for an ``h`` x ``w`` grid: nothing known, an empty trace with room for
    ``capacity`` cells, at most ``budget`` moves (``-1``: none). With ``pause`` the run stops
    before every move (see the module's *Pausing*). ``sensor``: a
    :class:`~gridcover.sensors.Sensor` or its spec (``None``: the cross). ``motion``: 4 or 8
    (:func:`gridcover.motion.parse_motion`)."""
    from gridcover.motion import parse_motion
    from gridcover.sensors import parse_sensor

    n = h * w
    sens = parse_sensor(sensor)
    tab = sens.table()
    ctl = np.zeros(CTL_SIZE + len(tab), np.int64)
    ctl[_BUDGET] = budget
    ctl[_PAUSE] = 1 if pause else 0
    ctl[_SENSOR] = 0 if sens.kind == "cross" else (2 if sens.los else 1)
    ctl[_MOTION] = parse_motion(motion)
    ctl[CTL_SIZE:] = tab
    cap = max(16, capacity)
    return Agent(
        int(h),
        int(w),
        np.full(n, _UNKNOWN, np.uint8),
        np.zeros(n, np.uint8),
        np.empty(cap, np.int32),
        np.empty(cap, np.uint8),
        ctl,
    )


@jit_noalloc
def line_of_sight(ag: Agent) -> bool:
    """Whether the agent's sensor needs a line of sight (``:los``)."""
    return bool(ag.ctl[_SENSOR] == 2)


@jit_noalloc
def wide_sensor(ag: Agent) -> bool:
    """Whether the agent's sensor is other than the cross (its footprint reaches further
    than the four neighbours, or not all of them)."""
    return bool(ag.ctl[_SENSOR] != 0)


@jit_noalloc
def diagonal(ag: Agent) -> bool:
    """Whether the agent may step diagonally (motion 8)."""
    return bool(ag.ctl[_MOTION] == 8)


@jit_noalloc
def footprint_size(ag: Agent) -> int:
    """How many cells the agent's sensor footprint holds (``Sensor.table``)."""
    return table_layout(ag.ctl, CTL_SIZE)[0]


@jit_noalloc
def footprint_cell(ag: Agent, r: int, c: int, q: int) -> int:
    """The cell (flat index) at footprint offset ``q`` from ``(r, c)``, or -1 off the grid."""
    _, offs, _, _ = table_layout(ag.ctl, CTL_SIZE)
    rr = r + ag.ctl[offs + 2 * q]
    cc = c + ag.ctl[offs + 2 * q + 1]
    if rr < 0 or rr >= ag.h or cc < 0 or cc >= ag.w:
        return -1
    return int(rr * ag.w + cc)


@jit_noalloc
def known_hidden(ag: Agent, r: int, c: int, q: int) -> bool:
    """Whether the knowledge already shows an obstacle on the ray of footprint offset ``q``
    from ``(r, c)`` (always false without line of sight)."""
    return line_of_sight(ag) and ray_blocked(ag.know, ag.h, ag.w, r, c, ag.ctl, CTL_SIZE, q)


@jit_noalloc
def footprint_unsensed(ag: Agent, r: int, c: int, unreachable: bool, first: bool) -> int:
    """How many cells of the footprint at ``(r, c)`` are unknown (with ``unreachable``: or
    marked unreachable) and not known to be out of sight (:func:`known_hidden`); with
    ``first``, 1 at the first such cell (0: none)."""
    know = ag.know
    k = 0
    for q in range(footprint_size(ag)):
        j = footprint_cell(ag, r, c, q)
        if j < 0:
            continue
        kj = know[j]
        if (kj == _UNKNOWN or (unreachable and kj == K.UNREACHABLE)) and not known_hidden(
            ag, r, c, q
        ):
            k += 1
            if first:
                return k
    return k


@jit_noalloc
def _sense(ag: Agent, truth: NDArray[np.uint8], i: int) -> int:
    """Sense from cell ``i`` with the agent's sensor; how many newly sensed cells are unsafe."""
    # chosen when compiled, by the truth's type (gridcover.sensors.sense): the cross for a
    # read-only truth, the footprint table after the control slots for a writable one
    return sense(truth, ag.know, ag.h, ag.w, i, ag.ctl, CTL_SIZE, ag.ctl[_SENSOR] == 2)


@jit_noalloc
def begin(ag: Agent, truth: NDArray[np.uint8], start: int) -> None:
    """Put the agent on ``start`` (the first cell of the trace) and sense from there."""
    ag.path[0] = start
    ag.kinds[0] = STEP_START
    ag.ctl[_N] = 1
    ag.visited[start] = 1
    _sense(ag, truth, start)


@jit
def grow(ag: Agent) -> Agent:
    """The agent with bigger trace buffers (x1.5), after a step found them full
    (:data:`~gridcover.trace.RUN_FULL`)."""
    path = ag.path
    cap = path.shape[0] + path.shape[0] // 2 + 16
    p2 = np.empty(cap, np.int32)
    k2 = np.empty(cap, np.uint8)
    for q in range(ag.ctl[_N]):  # an explicit loop: a slice copy drags in slow-to-compile checks
        p2[q] = path[q]
        k2[q] = ag.kinds[q]
    return Agent(ag.h, ag.w, ag.know, ag.visited, p2, k2, ag.ctl)


@jit_noalloc
def here(ag: Agent) -> int:
    """The cell the agent stands on."""
    return int(ag.path[ag.ctl[_N] - 1])


@jit_noalloc
def step(ag: Agent, truth: NDArray[np.uint8], nxt: int, kind: int) -> int:
    """Move the agent into ``nxt``, record the step as ``kind``, mark it visited and sense.

    The one way an agent moves. In order: a spent budget stops the run
    (:data:`~gridcover.trace.RUN_BUDGET`); a move that is not to a 4-neighbour (with motion 8:
    nor to a diagonal neighbour with both cells beside the diagonal known free), or not into
    a cell known free, is refused (:data:`~gridcover.trace.RUN_ILLEGAL`); a full trace buffer
    asks for :func:`grow` (:data:`~gridcover.trace.RUN_FULL`); a pausing agent stops before a
    move not yet granted (:data:`~gridcover.trace.RUN_PAUSE`). Each of these returns
    ``-code`` and changes nothing but the pause handshake. Otherwise the move is made and
    the result is how many unsafe cells the sensing found that were not known before
    (``>= 0``), so a planner knows when to replan.
    """
    ctl = ag.ctl
    n = ctl[_N]
    budget = ctl[_BUDGET]
    if budget >= 0 and n - 1 >= budget:
        return -RUN_BUDGET
    know = ag.know
    w = ag.w
    if nxt < 0 or nxt >= know.shape[0]:
        return -RUN_ILLEGAL
    if not is_step(w, ag.path[n - 1], nxt):
        if ctl[_MOTION] != 8:
            return -RUN_ILLEGAL
        a, b = diagonal_sides(w, ag.path[n - 1], nxt)  # no corner cutting
        if a < 0 or know[a] != _FREE or know[b] != _FREE:
            return -RUN_ILLEGAL
    if know[nxt] != _FREE:
        return -RUN_ILLEGAL
    if n >= ag.path.shape[0]:
        return -RUN_FULL
    if ctl[_PAUSE] != 0:
        if ctl[_GRANTED] == 0 or ctl[_WANT] != nxt:
            ctl[_WANT] = nxt
            ctl[_GRANTED] = 0
            ctl[_PAUSES] += 1
            return -RUN_PAUSE
        ctl[_GRANTED] = 0
    ag.path[n] = nxt
    ag.kinds[n] = kind
    ctl[_N] = n + 1
    ag.visited[nxt] = 1
    return _sense(ag, truth, nxt)


@jit_noalloc
def plan_walk(ag: Agent, m: int, kind: int, goal: int, replan: bool) -> None:
    """Make ``plan[:m]`` (the array later given to :func:`walk`) the agent's pending walk,
    recorded as ``kind``. It ends at its last cell, or once ``goal`` (``>= 0``) is sensed,
    or — with ``replan`` — as soon as a newly sensed unsafe cell lies on the rest of it."""
    ctl = ag.ctl
    ctl[_PLAN_LEN] = m
    ctl[_PLAN_POS] = 0
    ctl[_PLAN_KIND] = kind
    ctl[_PLAN_GOAL] = goal
    ctl[_PLAN_REPLAN] = 1 if replan else 0
    ctl[_PLAN_CUT] = -1


@jit_noalloc
def upcoming(ag: Agent, plan: NDArray[np.int32]) -> int:
    """The cell the pending walk along ``plan`` steps into next (with motion 8, after the
    walk's shortcut from here is decided: :func:`walk`)."""
    ctl = ag.ctl
    q = ctl[_PLAN_POS]
    if ctl[_MOTION] == 8:
        q = _shortcut(ag, plan, q, ctl[_PLAN_LEN])
        ctl[_PLAN_POS] = q
    return int(plan[q])


@jit_noalloc
def _sign(d: int) -> int:
    return (d > 0) - (d < 0)


@jit_noalloc
def _route_free(know: NDArray[np.uint8], w: int, r: int, c: int, tr: int, tc: int) -> bool:
    """Whether the way from ``(r, c)`` to ``(tr, tc)`` diagonally first, then straight, is
    all known free, with both cells beside every diagonal step known free."""
    while r != tr or c != tc:
        sr = _sign(tr - r)
        sc = _sign(tc - c)
        side_a = r * w + c + sc  # no corner cutting: both cells beside a diagonal step free
        side_b = (r + sr) * w + c
        if sr != 0 and sc != 0 and (know[side_a] != _FREE or know[side_b] != _FREE):
            return False
        r += sr
        c += sc
        if know[r * w + c] != _FREE:
            return False
    return True


@jit_noalloc
def _shortcut(ag: Agent, plan: NDArray[np.int32], q: int, m: int) -> int:
    """Motion 8: shorten the pending walk ``plan[q:m]`` from where the agent stands.

    The furthest of the next :data:`SHORTCUT_LOOK` plan cells that a diagonal-first way
    through known free cells (no corner cutting) reaches in fewer steps than the plan is
    taken: the way is written over the end of the plan cells it replaces, and the walk goes
    on from its first cell (the returned index; ``q`` when there is none). Decided once per
    position (``_PLAN_CUT``), so that a run paused or resumed here takes the same way.
    """
    ctl = ag.ctl
    if q <= ctl[_PLAN_CUT] or q >= m:
        return q
    ctl[_PLAN_CUT] = q
    w = ag.w
    know = ag.know
    cur = int(ag.path[ctl[_N] - 1])
    cr = cur // w
    cc = cur - cr * w
    for j in range(min(SHORTCUT_LOOK, m - 1 - q), 0, -1):
        t = int(plan[q + j])
        tr = t // w
        tc = t - tr * w
        k = max(abs(tr - cr), abs(tc - cc))
        if k > j or not _route_free(know, w, cr, cc, tr, tc):
            continue  # the plan takes j + 1 steps there: no way shorter
        p = q + j - k + 1
        ctl[_PLAN_CUT] = q + j
        r = cr
        c = cc
        for x in range(p, q + j + 1):
            r += _sign(tr - r)
            c += _sign(tc - c)
            plan[x] = r * w + c
        return p
    return q


@jit_noalloc
def walking(ag: Agent) -> bool:
    """Whether a walk is pending (planned by :func:`plan_walk`, not yet ended)."""
    return bool(ag.ctl[_PLAN_LEN] > 0)


@jit_noalloc
def walk_kind(ag: Agent) -> int:
    """The step kind of the pending (or the last) walk."""
    return int(ag.ctl[_PLAN_KIND])


@jit_noalloc
def _plan_blocked(know: NDArray[np.uint8], plan: NDArray[np.int32], frm: int, to: int) -> bool:
    for q in range(frm, to):
        k = know[plan[q]]
        if k != _FREE and k != _UNKNOWN:
            return True
    return False


@jit_noalloc
def walk(ag: Agent, truth: NDArray[np.uint8], plan: NDArray[np.int32], steps: int) -> int:
    """Go on with the pending walk along ``plan``, step by step through :func:`step`, for at
    most ``steps`` steps (``< 0``: until it ends).

    With motion 8 the walk takes diagonal shortcuts through known free cells as it goes
    (:func:`_shortcut`): the plan's cells it skips are not entered, and it ends where the
    plan ends.

    Returns :data:`~gridcover.trace.RUN_OK` when the walk ended or took its ``steps``
    (:func:`walking` tells which), or the code a step stopped with — the walk then stays
    pending, and the next call goes on from there.
    """
    ctl = ag.ctl
    m = ctl[_PLAN_LEN]
    q = ctl[_PLAN_POS]
    kind = ctl[_PLAN_KIND]
    goal = ctl[_PLAN_GOAL]
    replan = ctl[_PLAN_REPLAN] != 0
    know = ag.know
    taken = 0
    diag = ctl[_MOTION] == 8
    while q < m:
        if taken == steps:
            ctl[_PLAN_POS] = q
            return RUN_OK
        if diag:
            q = _shortcut(ag, plan, q, m)
            if q >= m:
                break
        r = step(ag, truth, plan[q], kind)
        if r < 0:
            ctl[_PLAN_POS] = q
            return -r
        q += 1
        taken += 1
        if goal >= 0 and know[goal] != _UNKNOWN:
            break
        if replan and r > 0 and _plan_blocked(know, plan, q, m):
            break  # replan (or skip the target, if it turned out unsafe)
    ctl[_PLAN_LEN] = 0
    ctl[_PLAN_POS] = 0
    return RUN_OK


def wanted(ag: Agent) -> int:
    """The cell a paused run wants to move into next."""
    return int(ag.ctl[_WANT])


def grant(ag: Agent) -> None:
    """Let the move a paused run asked for happen at its next ``resume``."""
    ag.ctl[_GRANTED] = 1


#: ``progress(phase, done, total)``: a planner's report of how far it is (total may be None).
Progress = Callable[[str, int, "int | None"], None]


@dataclass(frozen=True)
class Kernel:
    """A planner, as the simulator runs it: the one planner interface.

    * ``init(h, w, start, params) -> state`` — the planner's own state (a named tuple of
      arrays and numbers; ``start`` a flat index, ``params`` resolved against its spec, and
      ``params["_reach"]`` (when the engine runs it): how many rows and columns the sensor
      reaches, 1 for the cross — for planners that space lanes to the footprint);
    * ``resume(truth, agent, state) -> (code, state)`` — compiled; runs until the planner is
      done (:data:`~gridcover.trace.RUN_OK`) or a step or walk it makes returns another
      code (a spent budget, an illegal move, a full trace, a pause), which it returns at
      once; resumable (see the module's *Pausing*). ``truth`` may only be handed on to
      :func:`step` and :func:`walk`. The agent belongs to the simulator: the kernel reads
      it and moves it, never replaces it;
    * ``capacity(h, w, state) -> int`` — the trace buffers' first size (they grow as needed);
    * ``progress(agent, state) -> (phase, done, total)`` — read from another thread while the
      kernel runs, for progress bars;
    * ``stats(state) -> dict`` — the planner's counters, kept in ``CoverageResult.stats``;
    * ``warm(also)`` — optional: make sure the compiled code is ready (see ``tracc``).
    """

    init: Callable[[int, int, int, dict[str, Any]], Any]
    resume: Callable[..., tuple[int, Any]]
    capacity: Callable[[int, int, Any], int]
    progress: Callable[[Agent, Any], tuple[str, int, int | None]]
    stats: Callable[[Any], dict[str, Any]]
    warm: Callable[[Callable[[], None] | None], None] | None = None


def moves_done(ag: Agent) -> int:
    """Moves made so far (for progress reports)."""
    return int(ag.ctl[_N]) - 1


def drive(
    kernel: Kernel,
    truth: NDArray[np.uint8],
    h: int,
    w: int,
    start: int,
    params: dict[str, Any],
    budget: int,
    progress: Progress | None = None,
    *,
    on_pause: Callable[[Agent], bool] | None = None,
    then: Sequence[tuple[Kernel, int]] = (),
    sensor: Any = None,
    motion: int = 4,
) -> RawTrace:
    """Run ``kernel`` from the flat cell ``start``: the simulator's side of a run.

    ``then = [(kernel2, cell), ...]``: once ``kernel`` is done, each ``kernel2`` in turn goes
    on with the same agent from where it stands, its ``init`` given ``cell`` as its start
    argument (the footprint sweep, :mod:`gridcover.planners._footsweep`; the way to an end
    point, :mod:`gridcover.planners._dock`). ``sensor``: the agent's sensor
    (:func:`gridcover.sensors.parse_sensor`; ``None``: the cross). ``motion``: 4 or 8
    (:func:`gridcover.motion.parse_motion`).

    ``truth`` (the flat ground truth) goes to the sensor only. With ``on_pause``, the agent
    pauses before every move and ``on_pause(agent)`` is called; it returns whether the move
    (:func:`wanted`) may happen — the driver then grants it and resumes — or the run stops
    there (with :data:`~gridcover.trace.RUN_PAUSE`).
    """
    state = kernel.init(h, w, start, params)
    ag = new_agent(
        h,
        w,
        budget,
        kernel.capacity(h, w, state),
        pause=on_pause is not None,
        sensor=sensor,
        motion=motion,
    )
    begin(ag, truth, start)
    first = ag  # what the progress reports read: the control slots are shared by all copies
    status, ag, state = _drive_leg(kernel, state, truth, ag, first, progress, on_pause)
    stats = dict(kernel.stats(state))
    for leg, cell in then:
        if status != RUN_OK:
            break
        leg_state = leg.init(h, w, cell, {})
        status, ag, leg_state = _drive_leg(leg, leg_state, truth, ag, first, progress, on_pause)
        stats.update(leg.stats(leg_state))
    n = int(ag.ctl[_N])
    return RawTrace(ag.path[:n], ag.kinds[:n], int(status), stats)


def _drive_leg(
    kernel: Kernel,
    state: Any,
    truth: NDArray[np.uint8],
    ag: Agent,
    first: Agent,
    progress: Progress | None,
    on_pause: Callable[[Agent], bool] | None,
) -> tuple[int, Agent, Any]:
    """Resume ``kernel`` until it is done or stopped: grow the trace when it is full, ask
    ``on_pause`` at a pause. Returns the run code, the (maybe grown) agent and the state."""
    box = [state]

    def report() -> None:
        if progress is not None:
            progress(*kernel.progress(first, box[0]))

    while True:
        status, box[0] = run_kernel(
            kernel.resume, (truth, ag, box[0]), report if progress else None
        )
        if status == RUN_FULL:  # the trace buffers are full: grow them and go on
            ag = grow(ag)
            continue
        if status == RUN_PAUSE and on_pause is not None and on_pause(ag):
            grant(ag)
            continue
        return int(status), ag, box[0]


def run_kernel(
    fn: Callable[..., Any], args: tuple[Any, ...], report: Callable[[], None] | None
) -> Any:
    """Call the compiled ``fn(*args)``; with ``report``, from a worker thread while this
    thread calls ``report()`` every 0.1 s (the kernels release the GIL)."""
    if report is None:
        return fn(*args)
    box: dict[str, Any] = {}

    def target() -> None:
        try:
            box["out"] = fn(*args)
        except BaseException as e:  # pragma: no cover - re-raised below
            box["err"] = e

    worker = threading.Thread(target=target, name="gridcover-kernel", daemon=True)
    worker.start()
    while worker.is_alive():
        worker.join(0.1)
        report()
    if "err" in box:
        raise box["err"]
    return box["out"]
