"""Every planner's path is the golden one, cell for cell (see tests/golden.py)."""

from __future__ import annotations

import json

import pytest

from golden import GOLDEN, cases, digest, run_case

EXPECTED = json.loads(GOLDEN.read_text())
CASES = list(cases())


def test_the_golden_file_covers_every_case():
    assert sorted(EXPECTED) == sorted(c[0] for c in CASES)


@pytest.mark.parametrize(
    ("cid", "planner", "params", "grid", "start", "budget"), CASES, ids=[c[0] for c in CASES]
)
def test_golden_path(cid, planner, params, grid, start, budget):
    assert digest(run_case(planner, params, grid, start, budget)) == EXPECTED[cid]
