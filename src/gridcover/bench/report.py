"""``summary.md`` and plots from a bench's ``results.csv`` (consumes results only)."""

from __future__ import annotations

import csv
import json
import statistics
from collections import defaultdict
from pathlib import Path
from typing import Any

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
        r["label"] = r["planner"] + "".join(f" {k}={v}" for k, v in sorted(params.items()))
        bound = int(r["bound_sense"])
        r["ratio"] = int(r["moves"]) / bound if bound else float("nan")
    return rows


def write_report(csv_path: Path, outdir: Path) -> None:
    """Write ``summary.md`` and the plots (``moves_vs_bound.png``, ``coverage.png``,
    ``turns.png``, ``paths.png``) beside ``results.csv``."""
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
    lines += ["", "Plots: `moves_vs_bound.png`, `coverage.png`, `turns.png`, `paths.png`.", ""]
    (outdir / "summary.md").write_text("\n".join(lines))
    _plots(rows, planners, families, outdir)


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
    _paths(rows, planners, outdir)


def _paths(rows: list[dict[str, Any]], planners: list[str], outdir: Path) -> None:
    """Each planner's path on one map, side by side: the smallest map of at least 32×32
    cells with obstacles (else the smallest), so that the paths can be told apart."""
    import matplotlib.pyplot as plt
    import numpy as np

    import gridcover
    from gridcover.bench.maps import MapSpec, load_spec

    pick = [r for r in rows if r["cells"] >= 1024 and r["free"] < r["cells"]] or rows
    first = min(pick, key=lambda r: (r["cells"], r["map"], r["start"]))
    spec = MapSpec(first["map"], first["family"], first["source"])
    grid = load_spec(spec)
    r0, c0 = (int(x) for x in first["start"].split(","))
    ncols = min(4, len(planners))
    nrows = -(-len(planners) // ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(4 * ncols, 4.5 * nrows + 0.4), squeeze=False)
    flat = list(axes.flat)
    for ax in flat[len(planners) :]:
        ax.set_visible(False)
    for ax, pl in zip(flat, planners, strict=False):
        run = next(r for r in rows if r["label"] == pl)
        res = gridcover.cover(grid, start=(r0, c0), planner=run["planner"], **run["params_dict"])
        ax.imshow(
            np.where(grid.cells == 1, 0.2, 1.0),
            cmap="gray",
            vmin=0,
            vmax=1,
            interpolation="nearest",
        )
        ax.plot(res.path[:, 1], res.path[:, 0], "-", lw=0.7, color="#1f5fd6")
        ax.set_title(
            f"{pl}: {res.metrics['moves']} moves, {res.metrics['coverage']:.1%}", fontsize=9
        )
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle(first["map"], fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.97), h_pad=2.0)
    fig.savefig(outdir / "paths.png", dpi=120)
    plt.close(fig)
