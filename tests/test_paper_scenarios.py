"""The paper's Figs. 2-5 reproduce cell for cell."""

from __future__ import annotations

import gridcover
from conftest import ids, run_checked, unchecked_when_reaching
from gridcover.planners.tracc import flow_path

FLOW_11 = (
    [f"C{n}" for n in range(1, 12)]
    + ["C22"]
    + [f"C{n}" for n in range(33, 22, -1)]
    + ["C34"]
    + [f"C{n}" for n in range(45, 56)]
    + ["C66"]
    + [f"C{n}" for n in range(77, 66, -1)]
    + ["C78"]
    + [f"C{n}" for n in range(89, 100)]
    + ["C110"]
    + [f"C{n}" for n in range(121, 110, -1)]
)


def scenario_run(name: str, **params):
    g = gridcover.get_scenario(name).grid()
    return g, run_checked(g, **params)


def test_flow_path_is_the_papers():
    assert ids(flow_path(11, 11)) == FLOW_11
    assert len(FLOW_11) == 71


def test_fig2_follows_the_flow_path_in_70_moves():
    _, r = scenario_run("paper-fig2")
    assert r.ids() == FLOW_11
    assert r.metrics["moves"] == 70
    assert round(r.metrics["flow_redundancy"] * 100, 2) == 45.45
    assert r.status == "complete"
    assert len(r.unsensed) == 0 and len(r.obstacles_found) == 0
    assert set(r.step_kinds[1:].tolist()) == {gridcover.trace.STEP_FLOW}


def test_fig3_detours_around_c5():
    _, r = scenario_run("paper-fig3")
    assert r.ids()[:8] == ["C1", "C2", "C3", "C4", "C15", "C16", "C17", "C6"]
    assert ids(r.obstacles_found) == ["C5"]
    # the diverted segment is marked as such, the rest of the lane is flow again
    kinds = r.step_kinds.tolist()
    assert kinds[4:8] == [gridcover.trace.STEP_DETOUR] * 4
    assert kinds[8] == gridcover.trace.STEP_FLOW
    assert r.metrics["moves"] == 72


def test_fig4_reports_c41_blocked():
    g, r = scenario_run("paper-fig4")
    assert r.ids()[:8] == ["C1", "C2", "C3", "C4", "C15", "C16", "C17", "C6"]  # first obstacle C5
    assert ids(r.obstacles_found)[0] == "C5"
    assert ids(r.unsensed) == ["C41"]
    assert ids(r.blocked) == ["C41"]
    assert (3, 7) in unchecked_when_reaching(r.path, (10, 0), g.shape)
    assert r.ids()[-1] == "C111"
    assert r.metrics["coverage"] == 1.0


def test_fig5_sweeps_c60_c62_and_discards_c121():
    g, r = scenario_run("paper-fig5")
    at_e = set(ids(unchecked_when_reaching(r.path, (10, 0), g.shape)))
    assert at_e == {"C60", "C62", "C121"}
    assert ids(r.unsensed) == ["C121"]
    assert ids(r.blocked) == ["C121"]
    path = r.ids()
    e = path.index("C111")
    # C60 and C62 are sensed after E, through C61
    assert "C61" in path[e:] and "C61" not in path[:e]
    assert all(k == gridcover.trace.STEP_SWEEP for k in r.step_kinds[e + 1 :])


def test_fig5_needs_ties_to_prefer_the_upward_route():
    # at C50 the detour to C52 could go up (C39 C40 C41) or down through C61; up is taken
    _, r = scenario_run("paper-fig5")
    path = r.ids()
    i = path.index("C50")
    assert path[i : i + 5] == ["C50", "C39", "C40", "C41", "C52"]


def test_list_sweep_order_also_reproduces_fig5():
    _, r = scenario_run("paper-fig5", sweep="list")
    assert ids(r.unsensed) == ["C121"]


def test_scenarios_are_listed():
    assert gridcover.scenario_names()[:4] == [
        "paper-fig2",
        "paper-fig3",
        "paper-fig4",
        "paper-fig5",
    ]
