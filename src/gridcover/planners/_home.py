"""The battery's way home: a mission's shortest known-free way back to the start, walked.

Not a planner of its own: a :class:`~gridcover.mission.Mission` with a ``battery`` gives its
planner up for :data:`KERNEL` when the way back to the start no longer leaves room for the
planner's next move (docs/mission.md, Budgets). Unlike the way to an end point
(:mod:`gridcover.planners._dock`, which walks through cells not known unsafe and searches
again when its walk senses an obstacle), the way home goes only through cells the robot has
sensed free — a robot with its battery nearly spent cannot try its luck — so it is searched
once, up front (:func:`way_home`: the package's own search,
:func:`~gridcover.planners._search.point.shortest_path`, with its lexicographic tie-break,
over the knowledge with every cell not known free blocked), and :data:`KERNEL` walks it
through the step primitive, one :data:`~gridcover.trace.STEP_DOCK` move at a time, so its
moves are paused, handed out, journalled and replayed like every other.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from gridcover import knowledge as K
from gridcover._jit import jit
from gridcover.planners._search.point import shortest_path
from gridcover.planners._search.scratch import new_scratch
from gridcover.sim import Agent, Kernel, step
from gridcover.trace import RUN_OK, STEP_DOCK

__all__ = ["KERNEL", "Scratch", "new_home_scratch", "way_home"]

#: The search's scratch arrays (labels, queue, counters), made once a mission.
Scratch = tuple[NDArray[np.int32], NDArray[np.int32], NDArray[np.int64]]


def new_home_scratch(n: int) -> Scratch:
    """Scratch for :func:`way_home` on a grid of ``n`` cells."""
    lab, queue, ctr = new_scratch(n)
    return lab, queue, ctr


def way_home(
    know: NDArray[np.uint8], h: int, w: int, frm: int, home: int, scratch: Scratch
) -> list[int] | None:
    """The cells of the shortest way (4-neighbour steps) from flat cell ``frm`` to ``home``
    through cells ``know`` holds as known free, after ``frm`` (``[]`` when they are the
    same); ``None``: there is none."""
    if frm == home:
        return []
    lab, queue, ctr = scratch
    free = np.where(know == K.FREE, know, np.uint8(K.OBSTACLE))  # not known free: no way
    m = int(shortest_path(free, h, w, frm, home, lab, queue, ctr))
    if m <= 0:
        return None
    out: list[int] = queue[:m].tolist()
    return out


class HomeState(NamedTuple):
    plan: NDArray[np.int32]  #: the cells of the way back, after the robot's cell
    ctl: NDArray[np.int64]  #: [0]: how many of them are walked


@jit
def _resume(truth: NDArray[np.uint8], ag: Agent, s: HomeState) -> tuple[int, HomeState]:
    """Walk ``s.plan`` (known-free cells, each a 4-neighbour of the one before) through the
    step primitive."""
    while s.ctl[0] < s.plan.shape[0]:
        got = step(ag, truth, s.plan[s.ctl[0]], STEP_DOCK)
        if got < 0:
            return -got, s
        s.ctl[0] += 1
    return RUN_OK, s


def _init(h: int, w: int, start: int, params: dict[str, Any]) -> HomeState:
    return HomeState(np.asarray(params["plan"], np.int32), np.zeros(1, np.int64))


#: The way back to the start (``params["plan"]``: :func:`way_home`'s cells), as a kernel run
#: like the planner's.
KERNEL = Kernel(
    init=_init,
    resume=_resume,
    capacity=lambda h, w, s: 16,
    progress=lambda ag, s: ("back to the start", int(s.ctl[0]), int(s.plan.shape[0])),
    stats=lambda s: {},
)
