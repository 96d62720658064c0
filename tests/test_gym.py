"""gridcover.gym: the gridcover/Coverage-v0 environment and PlannerPolicy (docs/gym.md)."""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
import pytest

import gridcover
from gridcover import FREE, OBSTACLE, OUTSIDE, Grid
from gridcover.errors import GridcoverError, InvalidParameterError, MapFormatError

if os.environ.get("CI"):  # CI installs the gym extra: a missing Gymnasium is a failure
    import gymnasium
else:
    gymnasium = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env

import gridcover.gym as G
from gridcover.knowledge import UNKNOWN

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data"


def make(**kw):
    return gymnasium.make(G.ENV_ID, **kw).unwrapped


def play(env, policy, obs, info):
    """Run ``policy`` to the episode's end; the rewards, and how it ended."""
    policy.reset(obs, info)
    rewards = []
    ended = "planner done"
    while (action := policy(obs)) is not None:
        obs, reward, terminated, truncated, info = env.step(action)
        rewards.append(reward)
        if terminated or truncated:
            ended = "terminated" if terminated else "truncated"
            break
    return rewards, ended, info


def as_result(env):
    """The episode's path as a result the verifier reads."""
    return {"path": env.path, "start": env.start, "sensor": env.sensor, "motion": env.motion}


# a map with all three cell kinds and a wall that hides cells from a line-of-sight sensor
ROOM = Grid(
    np.array(
        [
            [2, 2, 0, 0, 0, 0, 0, 0, 0],
            [2, 0, 0, 1, 0, 0, 0, 1, 0],
            [0, 0, 0, 1, 0, 1, 0, 1, 0],
            [0, 1, 0, 1, 0, 1, 0, 0, 0],
            [0, 1, 0, 0, 0, 1, 1, 1, 0],
            [0, 0, 0, 1, 0, 0, 0, 1, 2],
            [1, 1, 0, 1, 1, 1, 0, 0, 2],
        ],
        np.uint8,
    ),
    name="room",
)


# -- the environment ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kw",
    [
        {"map": "gen:random:size=12", "sensor": "cross"},
        {
            "map": "gen:rooms:size=16:seeds=1,2",
            "sensor": "disc:2:los",
            "motion": 8,
            "knowledge": True,
            "render_mode": "rgb_array",
        },
        {"map": str(DATA / "arena.map"), "sensor": "square", "render_mode": "ansi"},
        {"map": ROOM, "sensor": "square:2:los", "window": 3},
    ],
    ids=["random-cross", "rooms-disc-los-8", "movingai-square", "grid-outside"],
)
def test_it_passes_gymnasiums_env_checker(kw):
    env = make(**kw)
    check_env(env)  # warnings are errors (pyproject): a complaint fails the test
    assert isinstance(env, G.CoverageEnv)


def test_the_spaces():
    env = make(map=ROOM, sensor="disc:2", motion=8, knowledge=True)
    assert env.action_space.n == 8
    assert make(map=ROOM).action_space.n == 4
    obs, info = env.reset(seed=0)
    assert set(obs) == {"window", "position", "knowledge"}
    assert obs["window"].shape == (7, 7) and obs["knowledge"].shape == ROOM.shape
    assert obs["window"].dtype == obs["knowledge"].dtype == np.uint8
    assert make(map=ROOM, sensor="square:5").window == 11  # the sensor's reach, both sides
    assert "knowledge" not in make(map=ROOM).reset(seed=0)[0]
    # the codes are the library's: the window shows the knowledge, off the grid as OUTSIDE
    assert tuple(obs["position"]) == ROOM.default_start() == (0, 2)
    win = obs["window"]
    assert (win[:3] == OUTSIDE).all()  # rows -3..-1: off the grid
    assert win[3, 3] == FREE and win[3, 1] == OUTSIDE and win[4, 4] == OBSTACLE  # (1, 3)
    assert win[4, 1] == UNKNOWN and win[3, 6] == UNKNOWN  # (1, 0), (0, 5): beyond radius 2
    np.testing.assert_array_equal(win[3:, 1:], obs["knowledge"][:4, :6])
    assert info["shape"] == ROOM.shape and info["sensor"] == "disc:2" and info["motion"] == 8
    np.testing.assert_array_equal(info["outside"], ROOM.cells == OUTSIDE)


def test_the_actions_are_the_headings_then_the_diagonals():
    assert G.ACTIONS[:4] == ((0, 1), (1, 0), (0, -1), (-1, 0))  # east, south, west, north
    assert G.ACTIONS[4:] == ((1, 1), (1, -1), (-1, -1), (-1, 1))
    for a, (dr, dc) in enumerate(G.ACTIONS):
        assert G.action_to((5, 5), (5 + dr, 5 + dc)) == a
    with pytest.raises(InvalidParameterError):
        G.action_to((5, 5), (5, 7))


def test_seeded_resets_draw_the_family_deterministically():
    env = make(map="gen:random:size=10:density=0.3")
    firsts = []
    for seed in range(6):
        obs, info = env.reset(seed=seed)
        again_obs, again = make(map="gen:random:size=10:density=0.3").reset(seed=seed)
        assert info["map"] == again["map"] and info["start"] == again["start"]
        np.testing.assert_array_equal(obs["window"], again_obs["window"])
        firsts.append((info["map"], info["start"]))
        g = env.grid
        assert g.shape == (10, 10) and g.cells[info["start"]] == FREE
        # the start is in the largest 4-connected free component
        comp = gridcover.Grid(g.cells).components()
        from scipy import ndimage

        lab, _ = ndimage.label(g.cells == FREE)
        assert np.count_nonzero(lab == lab[info["start"]]) == comp.largest
    assert len({m for m, _ in firsts}) == 6  # six seeds, six maps
    # the map is the generator's, for the seed the environment drew
    drawn = int(firsts[0][0].rsplit("-s", 1)[1])
    np.testing.assert_array_equal(
        env.reset(seed=0) and env.grid.cells,
        gridcover.generate.random_field(10, 10, drawn, density=0.3).cells,
    )
    listed = make(map="gen:maze:size=9:seeds=3-4")
    names = {listed.reset(seed=s)[1]["map"] for s in range(12)}
    assert names == {"maze-9x9-s3", "maze-9x9-s4"}


def test_start_options():
    env = make(map=ROOM)
    assert env.reset(seed=1)[1]["start"] == (0, 2)  # the map's default start
    assert env.reset(options={"start": (4, 8)})[1]["start"] == (4, 8)
    starts = {make(map=ROOM, start="random").reset(seed=s)[1]["start"] for s in range(8)}
    assert len(starts) > 1
    assert make(map=ROOM, start=(5, 0)).reset(seed=0)[1]["start"] == (5, 0)
    with pytest.raises(gridcover.InvalidStartError, match="obstacle"):
        make(map=ROOM, start=(1, 3))


def test_an_illegal_move_stays_put_with_the_penalty():
    env = make(map=ROOM, motion=8, step_cost=0.25, illegal_penalty=2.0)
    obs, _ = env.reset(seed=0)  # at (0, 2); the cross knows (0, 1), (0, 3), (1, 2)
    cases = [
        (3, "off the grid (north)"),
        (4, "a diagonal into a cell not sensed: (1, 3), an obstacle"),
        (5, "a diagonal into (1, 1), not sensed by the cross"),
    ]
    for action, why in cases:
        obs2, reward, _, _, info = env.step(action)
        assert tuple(obs2["position"]) == (0, 2), why
        assert reward == -2.25 and info["illegal"] and info["new_cells"] == 0, why
        np.testing.assert_array_equal(obs2["window"], obs["window"])
    assert env.moves == 0 and info["illegal_moves"] == 3
    # south to (1, 2): legal, senses (2, 2) and (1, 1) (and (1, 3), an obstacle)
    obs, reward, *_, info = env.step(1)
    assert tuple(obs["position"]) == (1, 2) and info["new_cells"] == 3
    assert reward == pytest.approx(3 - 0.25)
    # east into (1, 3), now known to be an obstacle: refused
    obs, reward, *_, info = env.step(0)
    assert tuple(obs["position"]) == (1, 2) and info["illegal"]
    # a diagonal into a known free cell, both cells beside it known free: allowed
    env = make(map=ROOM, sensor="square", motion=8, start=(0, 4))
    env.reset(seed=0)
    obs, reward, *_, info = env.step(4)  # south-east to (1, 5), past (0, 5) and (1, 4)
    assert tuple(obs["position"]) == (1, 5) and not info["illegal"]
    # one past an obstacle (no corner cutting) is refused, even into a known free cell
    env = make(map=ROOM, sensor="square", motion=8, start=(4, 2))
    env.reset(seed=0)
    assert env.knowledge[5, 1] == FREE and env.knowledge[4, 1] == OBSTACLE
    obs, reward, *_, info = env.step(5)  # south-west to (5, 1), past (4, 1)
    assert tuple(obs["position"]) == (4, 2) and info["illegal"]


def test_rewards_and_counts_agree_with_the_verifier_on_random_walks():
    for sensor, motion, seed in [("cross", 4, 0), ("disc:2:los", 8, 1), ("square", 4, 2)]:
        env = make(map="gen:random:size=14:density=0.25", sensor=sensor, motion=motion,
                   max_steps=150, step_cost=0.5, cell_reward=2.0)  # fmt: skip
        _, info = env.reset(seed=seed)
        env.action_space.seed(seed)
        first = info["sensed"]
        total = 0.0
        news = 0
        illegal = 0
        for _ in range(150):
            _, reward, terminated, truncated, info = env.step(env.action_space.sample())
            total += reward
            news += info["new_cells"]
            illegal += info["illegal"]
            if terminated or truncated:
                break
        assert truncated or terminated
        assert info["sensed"] == first + news
        assert total == pytest.approx(2.0 * news - 0.5 * 150 - 1.0 * illegal)
        v = gridcover.verify(env.grid, as_result(env))
        assert v.ok, str(v)
        assert (v.sensed, v.sensable) == (info["sensed"], info["sensable"])
        assert info["coverage"] == pytest.approx(v.coverage)
        assert terminated == (v.coverage == 1.0)
        # the knowledge is the simulator's: what cover()'s agent senses along the same path
        sensed = env.knowledge < OUTSIDE
        assert int(sensed.sum()) == info["sensed"]
        assert ((env.knowledge == OBSTACLE) == (sensed & (env.grid.cells == OBSTACLE))).all()


def test_an_action_outside_the_space_is_refused():
    env = make(map=ROOM)
    with pytest.raises(GridcoverError, match="reset"):
        env.step(0)
    env.reset(seed=0)
    for bad in (4, -1, 1.0, "0", [0]):
        with pytest.raises(InvalidParameterError, match=r"0\.\.3"):
            env.step(bad)
    assert env.step(np.int64(1))[4]["moves"] == 1 and env.step(np.array(3))[4]["moves"] == 2


def test_truncated_at_max_steps():
    env = make(map="gen:open:size=30", max_steps=5)
    env.reset(seed=0)
    flags = [env.step(0)[2:4] for _ in range(5)]
    assert flags == [(False, False)] * 4 + [(False, True)]


def test_terminated_when_every_sensable_cell_is_sensed():
    # a wall seals off the right part: it is not reachable, so not needed to terminate
    cells = np.zeros((3, 6), np.uint8)
    cells[:, 2] = OBSTACLE
    env = make(map=Grid(cells), start=(0, 0))
    env.reset(seed=0)
    assert env.reset()[1]["sensable"] == 9  # the left 2 columns and the wall
    # east, south, south: along column 1, which senses both columns and the wall
    ends = [env.step(a)[2] for a in (0, 1, 1)]
    assert ends == [False, False, True]


def test_render():
    env = make(map=ROOM, render_mode="rgb_array")
    env.reset(seed=0)
    env.step(1)
    img = env.render()
    s = img.shape[0] // ROOM.height
    assert img.shape == (ROOM.height * s, ROOM.width * s, 3) and img.dtype == np.uint8
    assert tuple(img[1 * s, 2 * s]) == (220, 40, 40)  # the agent at (1, 2)
    assert tuple(img[0, 2 * s]) == (140, 190, 240)  # the start: visited
    text = make(map=ROOM, render_mode="ansi")
    text.reset(seed=0)
    lines = text.render().splitlines()
    assert lines[0][:4] == "?~@." and lines[1][2] == "." and len(lines) == ROOM.height


# -- the planners as policies ------------------------------------------------------------------


@pytest.mark.parametrize(
    "planner, sensor, motion, knowledge",
    [
        ("tracc", "cross", 4, False),
        ("tracc", "disc:2:los", 8, True),
        ("tracc-plus", "square", 4, False),
        ("boustrophedon", "cross", 4, True),
        ("bsa", "disc:2:los", 4, False),
        ("spiral-stc", "cross", 4, True),  # incomplete: the planner ends first
        ("lssp", "cross", 4, False),
    ],
)
@pytest.mark.parametrize("where", ["rooms", "room"])
def test_a_planner_policy_makes_covers_moves(planner, sensor, motion, knowledge, where):
    if where == "rooms":
        env = make(map="gen:rooms:size=18", sensor=sensor, motion=motion, knowledge=knowledge)
        obs, info = env.reset(seed=4)
    else:  # outside cells, a fixed start
        env = make(map=ROOM, sensor=sensor, motion=motion, knowledge=knowledge)
        obs, info = env.reset(seed=0)
    rewards, ended, info = play(env, G.PlannerPolicy(planner), obs, info)
    r = gridcover.cover(env.grid, start=env.start, planner=planner, sensor=sensor, motion=motion)
    n = len(rewards)
    np.testing.assert_array_equal(env.path, r.path[: n + 1])  # cover()'s moves
    assert info["sensed"] == r.metrics["sensed"]  # and all it senses, by the time it ends
    if r.status == "complete":
        assert ended == "terminated" and info["coverage"] == 1.0
        # the moves cover() makes after the last sensable cell is sensed sense nothing new
        assert n <= r.metrics["moves"]
    else:
        assert ended == "planner done" and n == r.metrics["moves"] and info["coverage"] < 1
    assert info["illegal_moves"] == 0
    first = _first_sensed(env, sensor)
    assert sum(rewards) == pytest.approx((info["sensed"] - first) * 1.0 - 0.1 * n)


def _first_sensed(env, sensor):
    """How many cells inside the area the start senses."""
    g = env.grid
    return gridcover.verify(g, {"path": env.path[:1], "start": env.start, "sensor": sensor}).sensed


def test_a_policy_needs_the_cells_in_view():
    env = make(map=ROOM, sensor="disc:3", window=3)
    obs, info = env.reset(seed=0)
    policy = G.PlannerPolicy("tracc")
    policy.reset(obs, info)
    with pytest.raises(GridcoverError, match="window"):
        policy(obs)
    with pytest.raises(GridcoverError, match="reset"):
        G.PlannerPolicy("bsa")(obs)
    with pytest.raises(gridcover.UnknownPlannerError):
        G.PlannerPolicy("nope")
    with pytest.raises(InvalidParameterError, match="motion 8"):
        G.PlannerPolicy("bsa").reset(*make(map=ROOM, motion=8).reset(seed=0))


# -- bad input ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kw, error, words",
    [
        ({"map": ROOM, "sensor": "laser"}, InvalidParameterError, "sensor 'laser': expected"),
        ({"map": ROOM, "sensor": "disc:0"}, InvalidParameterError, "at least 1"),
        ({"map": "no/such/map.yaml"}, MapFormatError, "no/such/map.yaml: no such file"),
        ({"map": str(DATA)}, MapFormatError, "is a folder"),
        ({"map": np.zeros((2, 2, 2))}, MapFormatError, "2-D"),
        ({"map": None}, MapFormatError, "give a map file"),
        ({"map": "gen:nowhere:size=8"}, GridcoverError, "unknown generator 'nowhere'"),
        ({"map": "gen:random:size=8:density=3"}, InvalidParameterError, "density 3"),
        ({"map": ROOM, "motion": 6}, InvalidParameterError, "unknown motion 6"),
        ({"map": ROOM, "window": 4}, InvalidParameterError, "odd"),
        ({"map": ROOM, "max_steps": 0}, InvalidParameterError, "max_steps 0"),
        ({"map": ROOM, "start": "middle"}, InvalidParameterError, "start 'middle'"),
    ],
)
def test_bad_input_is_the_librarys_error_in_one_line(kw, error, words):
    with pytest.raises(error) as e:
        gymnasium.make(G.ENV_ID, **kw)
    assert words in str(e.value) and "\n" not in str(e.value)


def test_a_text_map_that_cannot_be_read(tmp_path):
    bad = tmp_path / "bad.txt"
    bad.write_text("this is not a map\n")
    with pytest.raises(MapFormatError, match=r"bad\.txt"):
        gymnasium.make(G.ENV_ID, map=str(bad))


# -- the docs ----------------------------------------------------------------------------------


def test_the_docs_examples_run(monkeypatch):
    monkeypatch.chdir(ROOT)
    text = (ROOT / "docs" / "gym.md").read_text(encoding="utf-8")
    blocks = re.findall(r"^```python\n(.*?)^```", text, re.S | re.M)
    assert len(blocks) >= 2
    for block in blocks:
        exec(compile(block, "docs/gym.md", "exec"), {})
