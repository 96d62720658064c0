"""Before and after: every planner's kernel time and path, on two source trees, alternating.

    python benchmarks/ab.py --base REV                  # REV (a commit) against the working tree
    python benchmarks/ab.py --base REV --rounds 5 --full --out benchmarks/AB.md

For a refactor that must keep every path and slow no kernel down. The base tree is a git
worktree of ``REV`` in a temporary folder (or ``--base-tree DIR``). Each case — a planner on a
field — runs in a fresh process per tree with ``PYTHONPATH`` pointing at that tree's
``src``; the two trees take turns (A B, then B A, …) so that a drift of the shared machine
hits both alike. A child warms the planner's compiled kernels up on a small field first and
reports the best of ``--repeat`` kernel times (``metrics["seconds"]``) and a SHA-256 of the
path. The table gives the median over rounds of each tree's time and their ratio, and whether
the paths are the same. Not a test: nothing here asserts a time.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MAPS = ROOT.parent / "shared" / "maps" / "movingai"

CHILD = r"""
import hashlib, json, sys, warnings
import numpy as np
import gridcover
import gridcover.generate as G
from gridcover.io import load_map

planner, source = sys.argv[1], sys.argv[2]
params, repeat = json.loads(sys.argv[3]), int(sys.argv[4])
if source.startswith("gen:"):
    _, kind, n = source.split(":")
    gen = {"open": G.open_field, "random": G.random_field, "rooms": G.rooms, "maze": G.maze}[kind]
    grid = gen(int(n), int(n)) if kind == "open" else gen(int(n), int(n), 12345)
else:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        grid = load_map(source)
gridcover.cover(G.rooms(24, 24, 1), start=(0, 0), planner=planner, **params)  # compile / load
start = grid.default_start()
best = None
for _ in range(repeat):
    r = gridcover.cover(grid, start=start, planner=planner, **params)
    s = r.metrics["seconds"]
    best = s if best is None else min(best, s)
print(json.dumps({"seconds": best, "moves": int(r.metrics["moves"]),
                  "sha": hashlib.sha256(np.ascontiguousarray(r.path).tobytes()).hexdigest()[:16]}))
"""

QUICK = ["gen:random:1000", "gen:rooms:1000"]
REAL = ["random/random512-35-0.map", "mazes/maze512-16-0.map", "sc1/Aftershock.map"]


def cases(full: bool) -> list[tuple[str, str, dict[str, object]]]:
    out: list[tuple[str, str, dict[str, object]]] = []
    real = [str(MAPS / m) for m in REAL if (MAPS / m).exists()]
    for f in ["gen:open:1000", *QUICK, "gen:maze:250", *real[:1]]:
        out.append(("tracc", f, {}))
    out.append(("tracc", "gen:random:1000", {"sweep": "list"}))
    out.append(("tracc", "gen:rooms:1000", {"skip_sensed": True}))
    if full:
        out += [("tracc", f, {}) for f in real[1:]]
    planners = ("tracc-plus", "boustrophedon", "bsa", "lsp", "lssp", "ccdstar", "spiral-stc",
                "spiral-stc-full")
    for p in planners:
        out += [(p, f, {}) for f in QUICK + (real if full else real[:1])]
    return out


def child(tree: Path, planner: str, source: str, params: dict[str, object], repeat: int) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree / "src"))
    p = subprocess.run(
        [sys.executable, "-c", CHILD, planner, source, json.dumps(params), str(repeat)],
        capture_output=True,
        text=True,
        env=env,
    )
    if p.returncode != 0:
        return {"error": (p.stderr.strip().splitlines() or ["?"])[-1]}
    return json.loads(p.stdout.strip().splitlines()[-1])


def name(planner: str, source: str, params: dict[str, object]) -> str:
    field = source.split("movingai/")[-1]
    extra = "".join(f" {k}={v}" for k, v in sorted(params.items()))
    return f"{planner}{extra} · {field}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", default="HEAD", help="the commit to compare against")
    ap.add_argument("--base-tree", help="an existing checkout to use as the base instead")
    ap.add_argument("--rounds", type=int, default=3, help="alternating rounds (median kept)")
    ap.add_argument("--repeat", type=int, default=3, help="runs per child (best kept)")
    ap.add_argument("--full", action="store_true", help="also the slow real maps")
    ap.add_argument("--only", help="only cases whose name contains this text")
    ap.add_argument("--out", help="also write the table to this file")
    a = ap.parse_args()
    tmp = None
    if a.base_tree:
        base = Path(a.base_tree)
    else:
        tmp = tempfile.mkdtemp(prefix="gridcover-ab-")
        base = Path(tmp) / "base"
        subprocess.run(
            ["git", "worktree", "add", "--detach", str(base), a.base],
            cwd=ROOT,
            check=True,
            capture_output=True,
        )
    trees = {"base": base, "new": ROOT}
    todo = [c for c in cases(a.full) if not a.only or a.only in name(*c)]
    times: dict[str, dict[str, list[float]]] = {name(*c): {"base": [], "new": []} for c in todo}
    seen: dict[str, dict[str, dict]] = {name(*c): {} for c in todo}
    try:
        for t in trees.values():  # compile both trees' kernels before timing anything
            for p in sorted({c[0] for c in todo}):
                child(t, p, "gen:rooms:32", {}, 1)
        for rnd in range(a.rounds):
            for c in todo:
                order = ["base", "new"] if rnd % 2 == 0 else ["new", "base"]
                for which in order:
                    out = child(trees[which], c[0], c[1], c[2], a.repeat)
                    seen[name(*c)][which] = out
                    if "seconds" in out:
                        times[name(*c)][which].append(out["seconds"])
                print(f"round {rnd + 1}: {name(*c)}", file=sys.stderr, flush=True)
    finally:
        if tmp:
            subprocess.run(["git", "worktree", "remove", "--force", str(base)], cwd=ROOT)
    lines = [
        "| case | moves | same path | base s | new s | new ÷ base |",
        "|---|---:|:-:|---:|---:|---:|",
    ]
    ratios = []
    for key, tt in times.items():
        b, n = seen[key].get("base", {}), seen[key].get("new", {})
        if "error" in b or "error" in n:
            lines.append(f"| {key} | | | | | error: {b.get('error') or n.get('error')} |")
            continue
        tb, tn = statistics.median(tt["base"]), statistics.median(tt["new"])
        ratio = tn / tb if tb > 0 else float("nan")
        ratios.append(ratio)
        same = "yes" if b["sha"] == n["sha"] and b["moves"] == n["moves"] else "**NO**"
        lines.append(f"| {key} | {n['moves']:,} | {same} | {tb:.4f} | {tn:.4f} | {ratio:.2f} |")
    geo = statistics.geometric_mean(ratios) if ratios else float("nan")
    text = "\n".join(lines)
    text += f"\n\nGeometric mean of new ÷ base: {geo:.3f} ({len(ratios)} cases).\n"
    print(text)
    if a.out:
        head = (
            f"# Before and after\n\n`python benchmarks/ab.py --base {a.base} --rounds {a.rounds}"
            f"{' --full' if a.full else ''}` on {datetime.date.today().isoformat()}: kernel "
            "seconds (`metrics['seconds']`, best of the child's runs, median over alternating "
            "rounds) of the base commit and of the working tree.\n\n"
        )
        Path(a.out).write_text(head + text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
