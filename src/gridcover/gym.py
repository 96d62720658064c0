"""A Gymnasium environment of online coverage, and gridcover's planners as its policies.

``import gridcover.gym`` registers ``gridcover/Coverage-v0``::

    import gymnasium, gridcover.gym
    env = gymnasium.make("gridcover/Coverage-v0", map="gen:random:size=32", sensor="cross")
    obs, info = env.reset(seed=0)

**The world** is one of gridcover's maps: a file any gridcover reader reads
(:func:`gridcover.load_map`), a :class:`~gridcover.grid.Grid` or 2-D array, or a generated
family in the bench's spelling, ``gen:KIND[:size=N|HxW][:seeds=A-B|a,b,c][:key=value]``
(:mod:`gridcover.bench.maps`). With a family, each ``reset(seed=...)`` draws a map of it (a
generator seed from the environment's random generator, or one of the listed ``seeds``)
and a start (a free cell of the map's largest 4-connected free component), the same for the
same seed.

**The agent** is the simulator's own (:func:`gridcover.sim.new_agent`): every move goes
through :func:`gridcover.sim.step`, which refuses a move into an obstacle, off the grid,
into a cell not yet sensed, or (motion 8) a diagonal past a cell beside it that is not
known free, and senses with the sensor model (:mod:`gridcover.sensors`: ``cross``,
``square:R``, ``disc:R``, ``:los``) after every move it makes. So what the agent knows is
what a planner run by :func:`gridcover.cover` knows after the same moves.

**Observations** (a ``Dict``) use the knowledge codes (:mod:`gridcover.knowledge`): ``FREE``
0, ``OBSTACLE`` 1, ``OUTSIDE`` 2 (also a cell off the grid), ``UNKNOWN`` 3:

* ``window`` — ``(k, k)`` ``uint8``: the knowledge around the agent, its cell at the centre;
* ``position`` — ``(2,)`` ``int64``: the agent's ``(row, col)``;
* ``knowledge`` — ``(h, w)`` ``uint8``: all of it, with ``knowledge=True``.

**Actions**: ``Discrete(4)``, the headings of :mod:`gridcover.motion` — 0 east (+col),
1 south (+row), 2 west, 3 north; with ``motion=8``, ``Discrete(8)``, also 4 south-east,
5 south-west, 6 north-west, 7 north-east.

**Reward**: the cells inside the area a move newly senses, each ``cell_reward``, minus
``step_cost``. A move the step refuses leaves the agent where it is and gives
``-(step_cost + illegal_penalty)``. ``terminated`` when every *sensable* cell is sensed —
the cells inside the area in view of the start's 4-connected free component
(:func:`gridcover.metrics.sensable_mask`, the set the verifier and a result's ``coverage``
count); ``truncated`` after ``max_steps`` steps.

:class:`PlannerPolicy` runs a registered planner as a policy in this environment through
:class:`gridcover.Mission`, from the observations alone, and makes :func:`gridcover.cover`'s
moves (``docs/gym.md``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, SupportsFloat

import numpy as np
from numpy.typing import NDArray

from gridcover.errors import (
    GridcoverError,
    InvalidParameterError,
    MapFormatError,
    MissingExtraError,
)
from gridcover.grid import FREE, OBSTACLE, OUTSIDE, Cell, Grid, as_grid
from gridcover.knowledge import UNKNOWN
from gridcover.metrics import sensable_mask
from gridcover.motion import DC, DR, parse_motion
from gridcover.sensors import Sensor, parse_sensor
from gridcover.sim import Agent, begin, grow, new_agent, step
from gridcover.trace import RUN_FULL, STEP_FLOW

try:
    import gymnasium
    from gymnasium import spaces
except ImportError as e:  # pragma: no cover - the extra is missing
    raise MissingExtraError("gym", "gridcover.gym", e.name) from e

__all__ = ["ACTIONS", "ENV_ID", "CoverageEnv", "PlannerPolicy", "action_to"]

#: The id ``import gridcover.gym`` registers.
ENV_ID = "gridcover/Coverage-v0"

#: ``(drow, dcol)`` of each action: the four headings (east, south, west, north), then the
#: diagonals of motion 8 (south-east, south-west, north-west, north-east).
ACTIONS: tuple[tuple[int, int], ...] = (
    *zip(DR, DC, strict=True),
    (1, 1),
    (1, -1),
    (-1, -1),
    (-1, 1),
)

_RENDER_COLOURS = np.array(
    [
        (250, 250, 250),  # FREE
        (30, 30, 30),  # OBSTACLE
        (200, 215, 230),  # OUTSIDE
        (150, 150, 150),  # UNKNOWN
    ],
    np.uint8,
)
_VISITED = np.array((140, 190, 240), np.uint8)
_AGENT = np.array((220, 40, 40), np.uint8)
_TEXT = ".#~?"


def action_to(frm: Cell, to: Cell) -> int:
    """The action that moves from ``frm`` to its neighbour ``to`` (:data:`ACTIONS`).

    >>> action_to((3, 3), (3, 4)), action_to((3, 3), (2, 2))
    (0, 6)
    """
    d = (int(to[0]) - int(frm[0]), int(to[1]) - int(frm[1]))
    try:
        return ACTIONS.index(d)
    except ValueError:
        raise InvalidParameterError(f"{tuple(to)} is not a neighbour of {tuple(frm)}") from None


class _Maps:
    """Where an episode's map comes from: one grid, or a generated family."""

    def __init__(self, source: Any) -> None:
        self.grid: Grid | None = None
        self.family: str | None = None
        self.seeds: list[int] | None = None
        if isinstance(source, str) and source.startswith("gen:"):
            from gridcover.bench.maps import expand_maps, load_spec

            specs = expand_maps([source])  # the spec checked: a one-line GridcoverError
            self.family = source
            if any(p.startswith("seeds=") for p in source.split(":")[2:]):
                self.seeds = [int(s.id.rsplit("seed=", 1)[1]) for s in specs]
            self._load = load_spec
            self._expand = expand_maps
            first = self.draw(self.seeds[0] if self.seeds else 0)  # options checked too
            self.shape = first.shape
        else:
            if isinstance(source, (str, Path)):
                import warnings

                from gridcover.io import load_map

                with warnings.catch_warnings():  # a reader's advice is for the CLI
                    warnings.simplefilter("ignore")
                    self.grid = load_map(source)
            elif isinstance(source, Grid):
                self.grid = source
            elif source is None:
                raise MapFormatError(
                    "map: give a map file, a Grid or array, or a family like gen:random:size=32"
                )
            else:
                try:
                    self.grid = as_grid(source)
                except (TypeError, ValueError) as e:
                    if isinstance(e, GridcoverError):
                        raise
                    raise MapFormatError(f"map {source!r:.60}: not a map ({e})") from None
            self.shape = self.grid.shape

    def draw(self, seed: int) -> Grid:
        """The family's map for generator seed ``seed``."""
        assert self.family is not None
        base = ":".join(p for p in self.family.split(":") if not p.startswith("seeds="))
        (spec,) = self._expand([f"{base}:seeds={seed}"])
        return self._load(spec)


class CoverageEnv(gymnasium.Env[dict[str, NDArray[Any]], np.int64]):
    """Online coverage as a Gymnasium environment (``gridcover/Coverage-v0``); the module
    docstring says what it observes, does and earns.

    Parameters
    ----------
    map
        A map file, a :class:`~gridcover.grid.Grid` or 2-D array (0 free, nonzero obstacle),
        or a generated family ``gen:KIND:...`` (the module docstring). A map that cannot be
        read raises :class:`~gridcover.errors.MapFormatError` (a bad family spec, a
        :class:`~gridcover.errors.GridcoverError`).
    sensor, motion
        As :func:`gridcover.cover` takes them: ``cross`` (default), ``square:R``,
        ``disc:R``, with ``:los``; 4 or 8. Unknown ones raise
        :class:`~gridcover.errors.InvalidParameterError`.
    max_steps
        Steps (illegal moves included) before ``truncated``; default 4 × the map's cells.
    start
        ``(row, col)``; ``"random"``: a free cell of the largest 4-connected free component,
        drawn at each reset; ``None`` (default): ``"random"`` for a family, the map's default
        start (:meth:`~gridcover.grid.Grid.default_start`) otherwise. ``reset(options=
        {"start": cell})`` overrides it for one episode.
    window
        The side of the observed ``window`` (odd); default the sensor's reach on both sides,
        at least 7.
    knowledge
        Also observe the whole knowledge grid.
    step_cost, cell_reward, illegal_penalty
        The reward's terms (module docstring).
    render_mode
        ``"rgb_array"`` (the knowledge in colour: unknown grey, the visited cells blue, the
        agent red) or ``"ansi"`` (text: ``.`` free, ``#`` obstacle, ``~`` outside, ``?``
        unknown, ``@`` the agent).
    """

    # Gymnasium declares it a plain class attribute (typed as an instance variable)
    metadata = {"render_modes": ["rgb_array", "ansi"], "render_fps": 8}  # noqa: RUF012

    def __init__(
        self,
        map: Any = None,
        sensor: str | Sensor | None = "cross",
        max_steps: int | None = None,
        motion: int | str = 4,
        *,
        start: Cell | str | None = None,
        window: int | None = None,
        knowledge: bool = False,
        step_cost: float = 0.1,
        cell_reward: float = 1.0,
        illegal_penalty: float = 1.0,
        render_mode: str | None = None,
    ) -> None:
        sens = parse_sensor(sensor)  # before the map: a bad spec is the first complaint
        self.motion = parse_motion(motion)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise InvalidParameterError(
                f"render_mode {render_mode!r}: one of {', '.join(self.metadata['render_modes'])}"
            )
        self.render_mode = render_mode
        self._maps = _Maps(map)
        h, w = self._maps.shape
        self._sensor = sens.capped(h, w)
        self.reach = int(np.abs(self._sensor.offsets).max(initial=1))
        if window is None:
            window = max(7, 2 * self.reach + 1)
        if isinstance(window, bool) or not isinstance(window, (int, np.integer)) or window < 1:
            raise InvalidParameterError(f"window {window!r}: a whole number >= 1")
        if window % 2 == 0:
            raise InvalidParameterError(f"window {window}: must be odd (the agent at its centre)")
        self.window = int(window)
        if max_steps is None:
            max_steps = 4 * h * w
        if isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer)):
            raise InvalidParameterError(f"max_steps {max_steps!r}: a whole number of steps")
        if max_steps < 1:
            raise InvalidParameterError(f"max_steps {max_steps}: must be at least 1")
        self.max_steps = int(max_steps)
        for name, v in (("step_cost", step_cost), ("cell_reward", cell_reward),
                        ("illegal_penalty", illegal_penalty)):  # fmt: skip
            if not np.isfinite(v):
                raise InvalidParameterError(f"{name} {v!r}: must be a finite number")
        self.step_cost = float(step_cost)
        self.cell_reward = float(cell_reward)
        self.illegal_penalty = float(illegal_penalty)
        self._fixed_start: Cell | None = None
        self._random_start = start == "random" or (start is None and self._maps.grid is None)
        if start is not None and start != "random":
            self._fixed_start = self._cell(start)
            if self._maps.grid is not None:
                self._maps.grid.check_start(self._fixed_start)
        elif self._maps.grid is not None and not self._random_start:
            self._maps.grid.default_start()  # a grid with no free cell: say so now
        self._knowledge = bool(knowledge)
        self.action_space = spaces.Discrete(8 if self.motion == 8 else 4)
        k = self.window
        obs: dict[str, spaces.Space[Any]] = {
            "window": spaces.Box(0, UNKNOWN, (k, k), np.uint8),
            "position": spaces.Box(
                np.zeros(2, np.int64), np.array([h - 1, w - 1], np.int64), (2,), np.int64
            ),
        }
        if self._knowledge:
            obs["knowledge"] = spaces.Box(0, UNKNOWN, (h, w), np.uint8)
        self.observation_space = spaces.Dict(obs)  # type: ignore[assignment]
        self._h, self._w = h, w
        self._grid: Grid | None = None
        self._ag: Agent | None = None

    # -- the episode ---------------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, NDArray[Any]], dict[str, Any]]:
        super().reset(seed=seed)
        rng = self.np_random
        maps = self._maps
        if maps.grid is not None:
            grid = maps.grid
        else:
            gs = (
                maps.seeds[int(rng.integers(len(maps.seeds)))]
                if maps.seeds
                else int(rng.integers(0, 2**31 - 1))
            )
            grid = maps.draw(gs)
        want = (options or {}).get("start")
        if want is not None:
            start = grid.check_start(self._cell(want))
        elif self._fixed_start is not None:
            start = grid.check_start(self._fixed_start)
        elif self._random_start:
            start = self._draw_start(grid, rng)
        else:
            start = grid.default_start()
        h, w = self._h, self._w
        truth = np.ascontiguousarray(grid.cells).reshape(-1)  # read-only: the cross's sensing
        if self._sensor.kind != "cross":
            truth = truth.copy()  # writable: the footprint's, as the engine hands it
        self._truth = truth
        self._grid = grid
        self._start = start
        self._ag = new_agent(h, w, -1, 256, sensor=self._sensor, motion=self.motion)
        begin(self._ag, truth, start[0] * w + start[1])
        self._know2 = self._ag.know.reshape(h, w)
        self._sensable = sensable_mask(grid.cells, start, self._sensor)
        self._n_sensable = int(self._sensable.sum())
        inside = self._know2 < OUTSIDE  # FREE or OBSTACLE: a cell inside the area, sensed
        self._sensed = int(inside.sum())
        self._left = int((self._sensable & ~inside).sum())
        self._steps = 0
        self._illegal = 0
        self._pos = start
        info = self._info(0, False)
        outside = grid.cells == OUTSIDE
        info.update(
            start=start,
            shape=(h, w),
            sensor=self._sensor.name,
            motion=self.motion,
            outside=outside if outside.any() else None,
            map=grid.name,
        )
        return self._obs(), info

    def step(
        self, action: Any
    ) -> tuple[dict[str, NDArray[Any]], SupportsFloat, bool, bool, dict[str, Any]]:
        if self._ag is None:
            raise GridcoverError("step() before reset()")
        n_actions = 8 if self.motion == 8 else 4
        v = np.asarray(action)
        if v.shape != () or v.dtype.kind not in "iu" or not 0 <= int(v) < n_actions:
            raise InvalidParameterError(f"action {action!r}: a whole number 0..{n_actions - 1}")
        a = int(v)
        h, w = self._h, self._w
        r, c = self._pos
        dr, dc = ACTIONS[a]
        tr, tc = r + dr, c + dc
        self._steps += 1
        new = 0
        moved = False
        if 0 <= tr < h and 0 <= tc < w:
            ro = self.reach
            box = (slice(max(0, tr - ro), tr + ro + 1), slice(max(0, tc - ro), tc + ro + 1))
            before = self._know2[box] == UNKNOWN
            while True:
                got = step(self._ag, self._truth, tr * w + tc, STEP_FLOW)
                if got != -RUN_FULL:
                    break
                self._ag = grow(self._ag)
            if got >= 0:
                moved = True
                self._pos = (tr, tc)
                fresh = before & (self._know2[box] < OUTSIDE)
                new = int(fresh.sum())
                self._sensed += new
                self._left -= int((fresh & self._sensable[box]).sum())
        if moved:
            reward = self.cell_reward * new - self.step_cost
        else:
            self._illegal += 1
            reward = -(self.step_cost + self.illegal_penalty)
        terminated = self._left == 0
        truncated = self._steps >= self.max_steps and not terminated
        return self._obs(), reward, terminated, truncated, self._info(new, not moved)

    # -- what the agent sees -----------------------------------------------------------------

    def _obs(self) -> dict[str, NDArray[Any]]:
        k = self.window
        half = k // 2
        r, c = self._pos
        h, w = self._h, self._w
        win = np.full((k, k), OUTSIDE, np.uint8)
        r0, r1 = max(0, r - half), min(h, r + half + 1)
        c0, c1 = max(0, c - half), min(w, c + half + 1)
        win[r0 - (r - half) : r1 - (r - half), c0 - (c - half) : c1 - (c - half)] = self._know2[
            r0:r1, c0:c1
        ]
        out: dict[str, NDArray[Any]] = {"window": win, "position": np.array(self._pos, np.int64)}
        if self._knowledge:
            out["knowledge"] = self._know2.copy()
        return out

    def _info(self, new: int, illegal: bool) -> dict[str, Any]:
        return {
            "moves": self.moves,
            "new_cells": new,
            "illegal": illegal,
            "illegal_moves": self._illegal,
            "sensed": self._sensed,
            "sensable": self._n_sensable,
            "coverage": 1.0 - self._left / self._n_sensable if self._n_sensable else 1.0,
        }

    def render(self) -> Any:
        if self.render_mode is None or self._ag is None:
            return None
        h, w = self._h, self._w
        know = self._know2
        r, c = self._pos
        if self.render_mode == "ansi":
            rows = [[_TEXT[v] for v in row] for row in know.tolist()]
            rows[r][c] = "@"
            return "\n".join("".join(row) for row in rows) + "\n"
        img = _RENDER_COLOURS[np.minimum(know, UNKNOWN)]
        img[self._ag.visited.reshape(h, w).astype(bool)] = _VISITED
        img[r, c] = _AGENT
        s = max(1, min(8, 512 // max(h, w)))
        return np.repeat(np.repeat(img, s, axis=0), s, axis=1)

    # -- the episode's facts -------------------------------------------------------------------

    @property
    def grid(self) -> Grid:
        """The episode's map (the ground truth)."""
        if self._grid is None:
            raise GridcoverError("no episode yet: reset() first")
        return self._grid

    @property
    def start(self) -> Cell:
        """The episode's start."""
        self.grid  # noqa: B018 - the check
        return self._start

    @property
    def position(self) -> Cell:
        """The agent's ``(row, col)``."""
        self.grid  # noqa: B018
        return self._pos

    @property
    def sensor(self) -> str:
        """The sensor model's canonical spec."""
        return self._sensor.name

    @property
    def moves(self) -> int:
        """Moves made this episode (refused ones not counted)."""
        return 0 if self._ag is None else int(self._ag.ctl[0]) - 1

    @property
    def path(self) -> NDArray[np.int32]:
        """``(n, 2)``: the cells stood on this episode, the start first."""
        if self._ag is None:
            return np.zeros((0, 2), np.int32)
        n = int(self._ag.ctl[0])
        out = np.empty((n, 2), np.int32)
        np.divmod(self._ag.path[:n], self._w, out=(out[:, 0], out[:, 1]))
        return out

    @property
    def knowledge(self) -> NDArray[np.uint8]:
        """``(h, w)``: what the agent knows (a copy; the knowledge codes)."""
        self.grid  # noqa: B018
        return self._know2.copy()

    # -- helpers -----------------------------------------------------------------------------

    def _cell(self, value: Any) -> Cell:
        try:
            r, c = (int(v) for v in value)
        except (TypeError, ValueError):
            raise InvalidParameterError(
                f"start {value!r}: expected (row, col) or 'random'"
            ) from None
        return r, c

    @staticmethod
    def _draw_start(grid: Grid, rng: np.random.Generator) -> Cell:
        cells = np.argwhere(grid.largest_component())
        if len(cells) == 0:
            raise MapFormatError(f"{grid.name}: the grid has no free cell to start from")
        r, c = cells[int(rng.integers(len(cells)))]
        return int(r), int(c)


class PlannerPolicy:
    """A registered planner as a policy of :class:`CoverageEnv`: it makes the moves
    :func:`gridcover.cover` makes on the episode's map, from the same start with the same
    sensor and motion.

    It drives a :class:`gridcover.Mission` from the observations: at each call it reads the
    cells the mission asks for (:meth:`~gridcover.Mission.to_sense`) from the observed
    ``knowledge`` grid (or, without one, the ``window``; a window of the default size holds
    every cell the sensor reads), confirms the move it handed out last when the observed
    position shows it made, and hands out the next. :meth:`reset` takes the episode's
    start, sensor and motion from ``reset()``'s observation and info, and the map's cells
    outside the area (``info["outside"]``), which a mission takes in advance from a map.

    Examples
    --------
    ``docs/gym.md``::

        policy = PlannerPolicy("tracc")
        obs, info = env.reset(seed=0)
        policy.reset(obs, info)
        while (action := policy(obs)) is not None:
            obs, reward, terminated, truncated, info = env.step(action)
            if terminated or truncated:
                break
    """

    def __init__(self, planner: str = "tracc", **params: Any) -> None:
        from gridcover.planners.registry import get_planner

        spec = get_planner(planner)
        self.planner = spec.name
        self.params = spec.resolve_params(params)
        self._mission: Any = None
        self._handed: Cell | None = None

    def reset(self, obs: dict[str, Any], info: dict[str, Any]) -> None:
        """Begin an episode: ``obs`` and ``info`` as :meth:`CoverageEnv.reset` returned them."""
        from gridcover.mission import Mission

        try:
            shape, sensor, motion = info["shape"], info["sensor"], info["motion"]
        except KeyError as e:
            raise InvalidParameterError(
                f"PlannerPolicy.reset: info has no {e}; give it what CoverageEnv.reset returned"
            ) from None
        start = (int(obs["position"][0]), int(obs["position"][1]))
        self._mission = Mission(
            (int(shape[0]), int(shape[1])),
            start,
            self.planner,
            self.params,
            outside=info.get("outside"),
            sensor=sensor,
            motion=motion,
        )
        self._handed = None

    @property
    def done(self) -> bool:
        """Whether the planner is done (it hands out no more moves)."""
        return self._mission is not None and bool(self._mission.done)

    @property
    def mission(self) -> Any:
        """The :class:`gridcover.Mission` the policy drives (``None`` before :meth:`reset`)."""
        return self._mission

    def __call__(self, obs: dict[str, Any]) -> int | None:
        """The action for observation ``obs``, or ``None`` once the planner is done."""
        m = self._mission
        if m is None:
            raise GridcoverError("PlannerPolicy: reset(obs, info) before the first action")
        pos = (int(obs["position"][0]), int(obs["position"][1]))
        if self._handed is not None:
            if pos == self._handed:
                m.arrived(pos)
            elif pos != m.position:
                raise GridcoverError(
                    f"PlannerPolicy: the agent is at {pos}, neither {m.position} nor the "
                    f"move {self._handed} (an observation of another episode?)"
                )
            else:
                raise GridcoverError(
                    f"PlannerPolicy: the environment refused the planner's move to "
                    f"{self._handed} (the policy's environment differs from its mission)"
                )
            self._handed = None
        if m.done:
            return None
        readings = {}
        for cell in m.to_sense():
            code = self._code(obs, pos, cell)
            if code == FREE or code == OBSTACLE:
                readings[cell] = code == OBSTACLE
        m.observe(readings)
        nxt = m.next_move()  # raises if a reading the sensing needs is not in view
        if nxt is None:
            return None
        self._handed = (int(nxt[0]), int(nxt[1]))
        return action_to(pos, self._handed)

    @staticmethod
    def _code(obs: dict[str, Any], pos: Cell, cell: Cell) -> int:
        if "knowledge" in obs:
            return int(obs["knowledge"][cell])
        win = obs["window"]
        half = win.shape[0] // 2
        i, j = cell[0] - pos[0] + half, cell[1] - pos[1] + half
        if not (0 <= i < win.shape[0] and 0 <= j < win.shape[1]):
            raise GridcoverError(
                f"PlannerPolicy: cell {cell} is outside the observed {win.shape[0]}x"
                f"{win.shape[1]} window; make the environment with a larger window or "
                "knowledge=True"
            )
        return int(win[i, j])


def _register() -> None:
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="gridcover.gym:CoverageEnv")


_register()
