"""``summary.md`` and plots from a bench's folder: it reads files only.

It reads ``results.csv`` and the saved paths of the pictured runs (``paths/*.npz``, see
:mod:`gridcover.bench.pictures`), and the planner registry for each planner's declared goal
and sensor; it never runs a planner, so a report can be redrawn from a copied folder.
"""

from __future__ import annotations

import csv
import json
import statistics
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

from gridcover.bench import pictures
from gridcover.grid import OBSTACLE
from gridcover.planners import PLANNERS

__all__ = ["write_report"]


def _rows(csv_path: Path) -> list[dict[str, Any]]:
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k in ("moves", "turns", "bound_sense", "bound_visit", "cells", "free"):
            r[k] = int(r[k])
        for k in ("coverage", "visit_coverage", "cpu_seconds"):
            r[k] = float(r[k])
        r["verified"] = r["verified"] == "True"
        params = json.loads(r["params"] or "{}")
        r["params_dict"] = params
        r["label"] = pictures.label(r["planner"], params)
        bound = int(r["bound_sense"])
        r["ratio"] = int(r["moves"]) / bound if bound else float("nan")
    return rows


def _complete(r: dict[str, Any]) -> bool:
    return bool(r["verified"] and r["coverage"] >= 0.999999)


def _over(moves: int, best: int) -> float:
    """``moves`` against the fewest, ``best`` — which is 0 where the start alone senses all."""
    if best:
        return moves / best
    return 1.0 if moves == 0 else float("inf")


def _choice(rows: list[dict[str, Any]]) -> list[str]:
    """The table a user picking a planner reads: on each map (and start) the fewest moves of
    the runs that sensed everything, and how each planner does against it."""
    best: dict[tuple[str, str], int] = {}
    for r in rows:
        if _complete(r):
            key = (r["map"], r["start"])
            best[key] = min(best.get(key, r["moves"]), r["moves"])
    if not best:
        return []
    out = [
        "## Which planner",
        "",
        f"Over the {len(best)} maps (map and start) where some run sensed every sensable "
        "cell. *wins*: the fewest moves of those complete runs (ties count for each); "
        "*worst × best*: the most moves against that fewest, and where; *µs/move*: the "
        "highest CPU time per move over runs of 10 000 moves or more.",
        "",
        "| planner | complete | moves ÷ bound | wins | worst × best | slowest run | "
        "µs/move (max) |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for pl in sorted({r["label"] for r in rows}):
        mine = [r for r in rows if r["label"] == pl and (r["map"], r["start"]) in best]
        if not mine:
            continue
        done = [r for r in mine if _complete(r)]
        wins = sum(r["moves"] <= best[(r["map"], r["start"])] for r in done)
        worst = max(
            ((_over(r["moves"], best[(r["map"], r["start"])]), Path(r["map"]).name) for r in done),
            default=(float("nan"), "-"),
        )
        slow = max(mine, key=lambda r: r["cpu_seconds"])
        per = [1e6 * r["cpu_seconds"] / r["moves"] for r in mine if r["moves"] >= 10_000]
        ratio = [r["ratio"] for r in done]
        out.append(
            f"| {pl} | {len(done)}/{len(mine)} | "
            f"{statistics.median(ratio) if ratio else float('nan'):.2f} | "
            f"{wins}/{len(mine)} | {worst[0]:.2f} ({worst[1]}) | "
            f"{slow['cpu_seconds']:.2f} s ({Path(slow['map']).name}) | "
            f"{max(per) if per else float('nan'):.2f} |"
        )
    return [*out, ""]


def write_report(csv_path: str | Path, outdir: str | Path) -> None:
    """Write ``summary.md`` and the plots (``moves_vs_bound.png``, ``coverage.png``,
    ``turns.png``, ``paths.png``) into ``outdir``, from ``results.csv`` and the path files
    in ``paths/`` beside it. Without path files, ``paths.png`` is not drawn (the summary says
    so)."""
    csv_path, outdir = Path(csv_path), Path(outdir)
    rows = _rows(csv_path)
    if not rows:
        (outdir / "summary.md").write_text("# Bench summary\n\nNo runs.\n")
        return
    groups: dict[tuple[str, str], list[dict[str, Any]]] = defaultdict(list)
    for r in rows:
        groups[(r["family"], r["label"])].append(r)
    planners = sorted({r["label"] for r in rows})  # a planner with parameters: one per set
    families = sorted({r["family"] for r in rows})
    lines = [
        "# Bench summary",
        "",
        f"{len(rows)} runs from `{csv_path.name}` (schema `{rows[0]['schema']}`). *moves ÷ bound*: "
        "moves over the sensing lower bound ⌈(N−5)/3⌉ (N sensable cells), median over runs; "
        "*visit bound*: moves over N_free − 1.",
        "",
        "## Over all maps",
        "",
        "| planner | goal | sensor | runs | verified | coverage mean (min) | "
        "visit coverage mean | moves ÷ bound | moves ÷ visit bound | turns ÷ moves | "
        "cpu s total |",
        "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for pl in planners:
        mine = [r for r in rows if r["label"] == pl]
        spec = PLANNERS.get(mine[0]["planner"])
        declared = f"{spec.goal} | {spec.sensor}" if spec else "? | ?"
        cov = [r["coverage"] for r in mine]
        vb = [r["moves"] / r["bound_visit"] for r in mine if r["bound_visit"]]
        tm = [r["turns"] / r["moves"] for r in mine if r["moves"]]
        lines.append(
            f"| {pl} | {declared} | {len(mine)} | {sum(r['verified'] for r in mine)}/{len(mine)} | "
            f"{statistics.mean(cov):.2%} ({min(cov):.2%}) | "
            f"{statistics.mean(r['visit_coverage'] for r in mine):.2%} | "
            f"{statistics.median(r['ratio'] for r in mine):.2f} | "
            f"{statistics.median(vb) if vb else float('nan'):.2f} | "
            f"{statistics.median(tm) if tm else float('nan'):.2f} | "
            f"{sum(r['cpu_seconds'] for r in mine):.1f} |"
        )
    lines += [
        "",
        "Medians over runs; *turns ÷ moves* is the share of moves that change heading.",
        "",
        *_choice(rows),
        "## Per map family",
        "",
        "| family | planner | runs | verified | coverage mean (min) | visit coverage mean | "
        "moves ÷ bound | moves ÷ visit bound | turns mean | cpu ms mean |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for fam in families:
        for pl in planners:
            g = groups.get((fam, pl))
            if not g:
                continue
            cov = [r["coverage"] for r in g]
            vb = [r["moves"] / r["bound_visit"] for r in g if r["bound_visit"]]
            lines.append(
                f"| {fam} | {pl} | {len(g)} | {sum(r['verified'] for r in g)}/{len(g)} | "
                f"{statistics.mean(cov):.2%} ({min(cov):.2%}) | "
                f"{statistics.mean(r['visit_coverage'] for r in g):.2%} | "
                f"{statistics.median(r['ratio'] for r in g):.2f} | "
                f"{statistics.median(vb) if vb else float('nan'):.2f} | "
                f"{statistics.mean(r['turns'] for r in g):.0f} | "
                f"{1000 * statistics.mean(r['cpu_seconds'] for r in g):.1f} |"
            )
    shown = _pictured(rows, pictures.load_paths(csv_path.parent / pictures.PATHS_DIR))
    if shown:
        first = shown[0]
        lines += [
            "",
            "Plots: `moves_vs_bound.png`, `coverage.png`, `turns.png`, `paths.png`.",
            "",
            f"`paths.png`: each planner's path on `{first.map}` from "
            f"({first.start[0]},{first.start[1]}), from the saved paths in "
            f"`{pictures.PATHS_DIR}/`.",
        ]
        missing = [pl for pl in planners if pl not in {p.label for p in shown}]
        if missing:
            lines.append(f"No saved path there for: {', '.join(missing)}.")
    else:
        lines += [
            "",
            "Plots: `moves_vs_bound.png`, `coverage.png`, `turns.png`.",
            "",
            f"`paths.png` not drawn: no saved paths in `{pictures.PATHS_DIR}/` "
            "(they are saved by `gridcover bench`).",
        ]
    lines.append("")
    (outdir / "summary.md").write_text("\n".join(lines))
    _plots(rows, planners, families, outdir)
    if shown:
        _paths(shown, outdir)


def _pictured(
    rows: list[dict[str, Any]], saved: list[pictures.SavedPath]
) -> list[pictures.SavedPath]:
    """The saved paths ``paths.png`` shows, one per planner label, in label order: those on
    the map and start :func:`pictures.choose` picks among the runs of ``results.csv`` that
    have a saved path."""
    by_key = {(r["map"], r["planner"], r["params"], r["start"]): r for r in rows}
    mine = [p for p in saved if p.key in by_key]
    chosen = pictures.choose(
        (by_key[p.key]["cells"], by_key[p.key]["free"], p.key[0], p.key[3]) for p in mine
    )
    if chosen is None:
        return []
    there = {by_key[p.key]["label"]: p for p in mine if (p.key[0], p.key[3]) == chosen}
    return [there[pl] for pl in sorted(there)]


def _plots(
    rows: list[dict[str, Any]], planners: list[str], families: list[str], outdir: Path
) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    for key, fname, label in (
        ("ratio", "moves_vs_bound.png", "moves ÷ ⌈(N−5)/3⌉"),
        ("coverage", "coverage.png", "coverage"),
        ("turns", "turns.png", "turns"),
    ):
        ncols = min(4, len(families))
        nrows = -(-len(families) // ncols)
        fig, axes = plt.subplots(
            nrows,
            ncols,
            figsize=(max(4.0, 0.45 * len(planners) + 1.6) * ncols, 3.4 * nrows),
            squeeze=False,
        )
        flat = list(axes.flat)
        for ax in flat[len(families) :]:
            ax.set_visible(False)
        for ax, fam in zip(flat, families, strict=False):
            data = [
                [r[key] for r in rows if r["family"] == fam and r["label"] == p] for p in planners
            ]
            shown = [(p, d) for p, d in zip(planners, data, strict=True) if d]
            ax.boxplot([d for _, d in shown], tick_labels=[p for p, _ in shown])
            ax.set_title(fam, fontsize=9)
            ax.tick_params(axis="x", labelrotation=45, labelsize=8)
            if key == "coverage":
                ax.set_ylim(-0.03, 1.03)
        for row in axes:
            row[0].set_ylabel(label)
        fig.tight_layout()
        fig.savefig(outdir / fname, dpi=120)
        plt.close(fig)


def _paths(shown: list[pictures.SavedPath], outdir: Path) -> None:
    """Each planner's saved path on the pictured map, side by side."""
    import matplotlib.pyplot as plt

    ncols = min(4, len(shown))
    nrows = -(-len(shown) // ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(4 * ncols, 4.5 * nrows + 0.4), squeeze=False)
    flat = list(axes.flat)
    for ax in flat[len(shown) :]:
        ax.set_visible(False)
    for ax, p in zip(flat, shown, strict=False):
        ax.imshow(
            np.where(p.cells == OBSTACLE, 0.2, 1.0),
            cmap="gray",
            vmin=0,
            vmax=1,
            interpolation="nearest",
        )
        ax.plot(p.path[:, 1], p.path[:, 0], "-", lw=0.7, color="#1f5fd6")
        ax.set_title(f"{p.label}: {p.moves} moves, {p.coverage:.1%}", fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle(shown[0].map, fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.97), h_pad=2.0)
    fig.savefig(outdir / "paths.png", dpi=120)
    plt.close(fig)
