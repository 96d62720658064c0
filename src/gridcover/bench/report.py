"""``summary.md``, the plots and one picture per map, from a bench's folder: files only.

It reads ``results.csv`` and the saved paths (``paths/data/*.npz``, see
:mod:`gridcover.bench.pictures`), and the planner registry for each planner's declared goal
and sensor; it never runs a planner, so a report can be redrawn from a copied folder.

What a reader gets: the tables over all maps and the *Which planner* table; with several
starts a map, medians and inter-quartile ranges over them; per map family; and per map —
every planner's moves, ratio to the sensing bound, sensed and visited coverage, turns and
time, the best of each map in bold, each map linked to its picture ``paths/<map>.png``
(every planner's path from the map's first start, start and end marked). The plots show
every run as a point (a box only where a planner has 10 runs or more), titled by the map
set (``movingai, ros``: the maps' collections, from their folders or generator families).
"""

from __future__ import annotations

import csv
import json
import math
import statistics
from collections import defaultdict
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np

from gridcover.bench import pictures
from gridcover.planners import PLANNERS

__all__ = ["map_set", "write_report"]

BOX_MIN_RUNS = 10  #: a plot draws a planner's box (quartiles) from this many runs up
_NAN = float("nan")
_OLD_SCHEMA = "gridcover.bench/1"  # no wall_seconds; its times may include compiling


def _rows(csv_path: Path) -> list[dict[str, Any]]:
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k in ("moves", "turns", "bound_sense", "bound_visit", "cells", "free"):
            r[k] = int(r[k])
        for k in ("coverage", "visit_coverage", "cpu_seconds"):
            r[k] = float(r[k])
        r["wall_seconds"] = float(r.get("wall_seconds") or _NAN)
        r["repeats"] = int(r.get("repeats") or 1)
        r["verified"] = r["verified"] == "True"
        params = json.loads(r["params"] or "{}")
        r["params_dict"] = params
        r["label"] = pictures.label(r["planner"], params)
        r["name"] = pictures.map_name(r["map"], r["family"])
        bound = int(r["bound_sense"])
        r["ratio"] = int(r["moves"]) / bound if bound else _NAN
    return rows


def _complete(r: dict[str, Any]) -> bool:
    return bool(r["verified"] and r["coverage"] >= 0.999999)


def _over(moves: int, best: int) -> float:
    """``moves`` against the fewest, ``best`` — which is 0 where the start alone senses all."""
    if best:
        return moves / best
    return 1.0 if moves == 0 else float("inf")


def _median(xs: Iterable[float]) -> float:
    vals = [x for x in xs if not math.isnan(x)]
    return statistics.median(vals) if vals else _NAN


def _quartiles(xs: Iterable[float]) -> tuple[float, float, float]:
    """Median and the first and third quartiles (all three the value for one run)."""
    vals = sorted(x for x in xs if not math.isnan(x))
    if not vals:
        return _NAN, _NAN, _NAN
    if len(vals) == 1:
        return vals[0], vals[0], vals[0]
    q1, q2, q3 = statistics.quantiles(vals, n=4, method="inclusive")
    return q2, q1, q3


def _ms(seconds: float) -> str:
    if math.isnan(seconds):
        return "—"
    ms = 1000 * seconds
    return f"{ms:.0f}" if ms >= 100 else f"{ms:.1f}" if ms >= 10 else f"{ms:.2f}"


def collection(map_id: str, family: str) -> str:
    """The collection a map belongs to: ``movingai/dao`` (its folder's folder and its
    folder), or the generator family ``gen:random``."""
    if map_id.startswith("gen:"):
        return family
    parent = Path(map_id).parent
    return f"{parent.parent.name}/{parent.name}" if parent.parent.name else parent.name or family


def map_set(maps: Iterable[tuple[str, str]]) -> str:
    """The name of a set of ``(map id, family)``: its collections, a folder of folders by
    its name alone (``movingai/dao, ros``)."""
    groups: dict[str, set[str]] = defaultdict(set)
    gens: set[str] = set()
    for map_id, family in maps:
        c = collection(map_id, family)
        if map_id.startswith("gen:"):
            gens.add(c)
            continue
        top, _, sub = c.rpartition("/")
        groups[top or sub].add(sub if top else "")
    parts = [
        f"{top}/{next(iter(subs))}" if len(subs) == 1 and next(iter(subs)) else top
        for top, subs in sorted(groups.items())
    ]
    return ", ".join([*parts, *sorted(gens)]) or "no maps"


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
        "*worst × best*: the most moves against that fewest, and where; *slowest run*, "
        "*CPU ms*: the warmed `cover()` call; *µs/move*: the highest CPU time per move over "
        "runs of 10 000 moves or more.",
        "",
        "| planner | complete | moves ÷ bound | wins | worst × best | slowest run | "
        "CPU ms mean | CPU ms median | µs/move (max) |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for pl in sorted({r["label"] for r in rows}):
        mine = [r for r in rows if r["label"] == pl and (r["map"], r["start"]) in best]
        if not mine:
            continue
        done = [r for r in mine if _complete(r)]
        wins = sum(r["moves"] <= best[(r["map"], r["start"])] for r in done)
        worst = max(
            ((_over(r["moves"], best[(r["map"], r["start"])]), Path(r["map"]).name) for r in done),
            default=(_NAN, "-"),
        )
        slow = max(mine, key=lambda r: r["cpu_seconds"])
        per = [1e6 * r["cpu_seconds"] / r["moves"] for r in mine if r["moves"] >= 10_000]
        cpu = [r["cpu_seconds"] for r in mine]
        out.append(
            f"| {pl} | {len(done)}/{len(mine)} | "
            f"{_median(r['ratio'] for r in done):.2f} | "
            f"{wins}/{len(mine)} | {worst[0]:.2f} ({worst[1]}) | "
            f"{slow['cpu_seconds']:.2f} s ({Path(slow['map']).name}) | "
            f"{_ms(statistics.mean(cpu))} | {_ms(statistics.median(cpu))} | "
            f"{max(per) if per else _NAN:.2f} |"
        )
    return [*out, ""]


def _over_starts(rows: list[dict[str, Any]], planners: list[str]) -> list[str]:
    """With several starts a map: each planner's medians and inter-quartile ranges over its
    runs, and how much the start changes the moves on one map."""
    per_map: dict[str, set[str]] = defaultdict(set)
    for r in rows:
        per_map[r["map"]].add(r["start"])
    counts = sorted(len(s) for s in per_map.values())
    if counts[-1] < 2:
        return []
    how_many = str(counts[0]) if counts[0] == counts[-1] else f"{counts[0]}–{counts[-1]}"
    out = [
        "## Over starts",
        "",
        f"{how_many} starts a map (the map's default start, then seeded random "
        "ones). Median (Q1–Q3) over every run; *start spread*: on each map, the moves' "
        "inter-quartile range over its starts against their median, the median of that over "
        "the maps.",
        "",
        "| planner | runs | moves ÷ bound | sensed | visited | turns ÷ moves | CPU ms | "
        "start spread |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]

    def iqr(xs: list[float], fmt: Callable[[float], str]) -> str:
        m, q1, q3 = _quartiles(xs)
        return f"{fmt(m)} ({fmt(q1)}–{fmt(q3)})"

    def pct(x: float) -> str:
        return f"{x:.1%}"

    def two(x: float) -> str:
        return f"{x:.2f}"

    for pl in planners:
        mine = [r for r in rows if r["label"] == pl]
        spreads = []
        by_map: dict[str, list[int]] = defaultdict(list)
        for r in mine:
            by_map[r["map"]].append(r["moves"])
        for moves in by_map.values():
            m, q1, q3 = _quartiles([float(x) for x in moves])
            if len(moves) > 1 and m:
                spreads.append((q3 - q1) / m)
        turns = [r["turns"] / r["moves"] if r["moves"] else _NAN for r in mine]
        out.append(
            f"| {pl} | {len(mine)} | {iqr([r['ratio'] for r in mine], two)} | "
            f"{iqr([r['coverage'] for r in mine], pct)} | "
            f"{iqr([r['visit_coverage'] for r in mine], pct)} | "
            f"{iqr(turns, two)} | {iqr([r['cpu_seconds'] for r in mine], _ms)} | "
            f"{_median(spreads):.1%} |"
        )
    return [*out, ""]


def _per_map(
    rows: list[dict[str, Any]], planners: list[str], picture_of: dict[str, str]
) -> list[str]:
    """One row a map, one column a planner: moves, × bound, sensed/visited, turns, CPU time;
    the best moves, turns and time of the map's complete runs in bold."""
    multi = len({(r["map"], r["start"]) for r in rows}) > len({r["map"] for r in rows})
    out = [
        "## Per map",
        "",
        "Each cell: *moves* (× the sensing bound) · *sensed/visited* coverage · *turns* · "
        "CPU time of the warmed `cover()` call"
        + (", each the median over the map's starts" if multi else "")
        + ". **Bold**: the fewest moves, the fewest turns and the shortest time on the map "
        "among the runs that sensed every sensable cell (verified). A map's name links to its "
        "picture: every planner's path from its first start.",
        "",
        "| map | " + " | ".join(planners) + " |",
        "|---|" + "---:|" * len(planners),
    ]
    by_map: dict[str, dict[str, list[dict[str, Any]]]] = defaultdict(lambda: defaultdict(list))
    for r in rows:
        by_map[r["map"]][r["label"]].append(r)
    order = sorted(by_map, key=lambda m: (by_map[m][next(iter(by_map[m]))][0]["name"], m))
    for m in order:
        cell: dict[str, dict[str, float]] = {}
        for pl, runs in by_map[m].items():
            cell[pl] = {
                "moves": _median(float(r["moves"]) for r in runs),
                "ratio": _median(r["ratio"] for r in runs),
                "coverage": _median(r["coverage"] for r in runs),
                "visit": _median(r["visit_coverage"] for r in runs),
                "turns": _median(float(r["turns"]) for r in runs),
                "cpu": _median(r["cpu_seconds"] for r in runs),
                "complete": float(all(_complete(r) for r in runs)),
            }
        ok = [c for c in cell.values() if c["complete"]]
        best = {k: min((c[k] for c in ok), default=_NAN) for k in ("moves", "turns", "cpu")}

        def b(
            text: str,
            pl: str,
            k: str,
            cell: dict[str, dict[str, float]] = cell,
            best: dict[str, float] = best,
        ) -> str:
            c = cell[pl]
            return f"**{text}**" if c["complete"] and c[k] == best[k] else text

        first = next(iter(by_map[m].values()))[0]
        name = first["name"]
        link = f"[{name}]({pictures.PATHS_DIR}/{picture_of[m]})" if m in picture_of else name
        cells = []
        for pl in planners:
            if pl not in cell:
                cells.append("—")
                continue
            c = cell[pl]
            moves = b(f"{c['moves']:.0f}", pl, "moves")
            ratio = "" if math.isnan(c["ratio"]) else f" ×{c['ratio']:.2f}"
            turns = b(f"{c['turns']:.0f}", pl, "turns")
            cpu = b(_ms(c["cpu"]), pl, "cpu")
            cover = f"{100 * c['coverage']:.0f}/{100 * c['visit']:.0f} %"
            cells.append(f"{moves}{ratio} · {cover} · {turns} t · {cpu} ms")
        out.append(f"| {link} | " + " | ".join(cells) + " |")
    return [*out, ""]


def write_report(csv_path: str | Path, outdir: str | Path) -> None:
    """Write ``summary.md``, the plots (``moves_vs_bound.png``, ``coverage.png``,
    ``turns.png``, ``time.png``) and one picture per map (``paths/<map>.png``) into
    ``outdir``, from ``results.csv`` and the path files in ``paths/data/`` beside it. A map
    without path files gets no picture (the summary says so)."""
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
    maps = sorted({(r["map"], r["family"]) for r in rows})
    title = map_set(maps)
    starts = sorted({len({r["start"] for r in rows if r["map"] == m}) for m, _ in maps})
    repeats = sorted({r["repeats"] for r in rows})
    by_coll: dict[str, int] = defaultdict(int)
    for m, fam in maps:
        by_coll[map_set([(m, fam)]).split("/")[0]] += 1
    shown = _pictured(rows, pictures.load_paths(csv_path.parent / pictures.DATA_DIR))
    picture_of = pictures.picture_names([(m, fam) for m, fam in maps if m in shown])
    schemas = sorted({r["schema"] for r in rows})

    def span(xs: list[int]) -> str:
        return str(xs[0]) if xs[0] == xs[-1] else f"{xs[0]}–{xs[-1]}"

    lines = [
        f"# Bench summary: {title}",
        "",
        f"{len(rows)} runs from `{csv_path.name}` (schema `{', '.join(schemas)}`): "
        f"{len(maps)} maps ({', '.join(f'{k} {v}' for k, v in sorted(by_coll.items()))}), "
        f"{len(planners)} planners, {span(starts)} start{'s' if starts[-1] > 1 else ''} a map, "
        f"each run timed {span(repeats)} time{'s' if repeats[-1] > 1 else ''} "
        "(the median kept).",
        "",
        "*moves ÷ bound*: moves over the sensing lower bound ⌈(N−5)/3⌉ (N sensable cells; "
        "for another sensor or motion, ⌈(N−|F|)/m⌉ of its footprint F, docs/metrics.md); "
        "*visit bound*: N_free − 1 moves. *sensed*: the share of the sensable cells sensed "
        "(the coverage a sensing planner aims at); *visited*: the share of the start's free "
        "cells stood on (a visiting planner's aim). Times are of the `cover()` call alone, "
        "in a worker that has compiled (or loaded) every kernel the planner uses first "
        "(`gridcover.api.warmup`): *CPU* the time of its thread, *wall* the elapsed time.",
        "",
    ]
    if _OLD_SCHEMA in schemas:
        lines += [
            f"**Rows of schema `{_OLD_SCHEMA}` have no wall time, and their CPU times may "
            "include compiling**: rerun the bench into an empty folder to time them again.",
            "",
        ]
    lines += [
        "## Over all maps",
        "",
        "| planner | goal | sensor | runs | verified | sensed mean (min) | "
        "visited mean (min) | moves ÷ bound median (IQR) | moves ÷ visit bound | "
        "turns ÷ moves | CPU ms mean | CPU ms median | wall ms median | CPU s total |",
        "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for pl in planners:
        mine = [r for r in rows if r["label"] == pl]
        spec = PLANNERS.get(mine[0]["planner"])
        run_sensor = mine[0]["params_dict"].get("sensor")  # a bench --sensor sweep's
        declared = f"{spec.goal} | {run_sensor or spec.sensor}" if spec else "? | ?"
        cov = [r["coverage"] for r in mine]
        vis = [r["visit_coverage"] for r in mine]
        vb = [r["moves"] / r["bound_visit"] for r in mine if r["bound_visit"]]
        tm = [r["turns"] / r["moves"] for r in mine if r["moves"]]
        cpu = [r["cpu_seconds"] for r in mine]
        m, q1, q3 = _quartiles(r["ratio"] for r in mine)
        lines.append(
            f"| {pl} | {declared} | {len(mine)} | {sum(r['verified'] for r in mine)}/{len(mine)} | "
            f"{statistics.mean(cov):.2%} ({min(cov):.2%}) | "
            f"{statistics.mean(vis):.2%} ({min(vis):.2%}) | "
            f"{m:.2f} ({q1:.2f}–{q3:.2f}) | {_median(vb):.2f} | {_median(tm):.2f} | "
            f"{_ms(statistics.mean(cpu))} | {_ms(statistics.median(cpu))} | "
            f"{_ms(_median(r['wall_seconds'] for r in mine))} | {sum(cpu):.1f} |"
        )
    lines += [
        "",
        "*turns ÷ moves* (median) is the share of moves that change heading.",
        "",
        *_choice(rows),
        *_over_starts(rows, planners),
        "## Per map family",
        "",
        "| family | planner | runs | verified | sensed mean (min) | visited mean (min) | "
        "moves ÷ bound | moves ÷ visit bound | turns mean | CPU ms mean |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for fam in families:
        for pl in planners:
            g = groups.get((fam, pl))
            if not g:
                continue
            cov = [r["coverage"] for r in g]
            vis = [r["visit_coverage"] for r in g]
            vb = [r["moves"] / r["bound_visit"] for r in g if r["bound_visit"]]
            lines.append(
                f"| {fam} | {pl} | {len(g)} | {sum(r['verified'] for r in g)}/{len(g)} | "
                f"{statistics.mean(cov):.2%} ({min(cov):.2%}) | "
                f"{statistics.mean(vis):.2%} ({min(vis):.2%}) | "
                f"{_median(r['ratio'] for r in g):.2f} | {_median(vb):.2f} | "
                f"{statistics.mean(r['turns'] for r in g):.0f} | "
                f"{_ms(statistics.mean(r['cpu_seconds'] for r in g))} |"
            )
    lines += ["", *_per_map(rows, planners, picture_of)]
    plots = "`moves_vs_bound.png`, `coverage.png`, `turns.png`, `time.png`"
    lines += [
        f"Plots: {plots} — every run a point, the median a bar, the quartiles a box only "
        f"where a planner has {BOX_MIN_RUNS} runs or more.",
        "",
    ]
    missing = [name for m, fam in maps if m not in shown for name in [pictures.map_name(m, fam)]]
    if shown:
        lines.append(
            f"Pictures: `{pictures.PATHS_DIR}/<map>.png`, {len(shown)} maps, drawn from the "
            f"saved paths in `{pictures.DATA_DIR}/` (a path of up to "
            f"{pictures.LINE_MAX_MOVES} moves as a line, a longer one as the order in which it "
            "reached each part of the map)."
        )
    if missing:
        lines.append(
            f"No saved paths (so no picture) for {len(missing)} maps: "
            + ", ".join(missing[:10])
            + (", …" if len(missing) > 10 else "")
            + " (they are saved by `gridcover bench`)."
        )
    lacking = sorted(
        f"{pictures.map_name(m, fam)}: {', '.join(pl)}"
        for m, fam in maps
        if m in shown
        for pl in [[p for p in planners if p not in {s.label for s in shown[m]}]]
        if pl
    )
    if lacking:
        lines.append("No saved path in a picture for " + "; ".join(lacking) + ".")
    lines.append("")
    (outdir / "summary.md").write_text("\n".join(lines))
    _plots(rows, planners, title, outdir)
    bounds = {(r["map"], r["label"], r["start"]): r["bound_sense"] for r in rows}
    for m, saved in shown.items():
        _map_picture(saved, bounds, outdir / pictures.PATHS_DIR / picture_of[m])


def _pictured(
    rows: list[dict[str, Any]], saved: list[pictures.SavedPath]
) -> dict[str, list[pictures.SavedPath]]:
    """For each map with saved paths of its runs in ``results.csv``: those on one start (the
    one with the most files, ties by start), one per planner label, in label order."""
    by_key = {(r["map"], r["planner"], r["params"], r["start"]): r for r in rows}
    per: dict[str, dict[str, list[pictures.SavedPath]]] = defaultdict(lambda: defaultdict(list))
    for p in saved:
        if p.key in by_key:
            per[p.map][p.key[3]].append(p)
    out: dict[str, list[pictures.SavedPath]] = {}
    for m, by_start in per.items():
        start = min(by_start, key=lambda s: (-len(by_start[s]), s))
        there = {by_key[p.key]["label"]: p for p in by_start[start]}
        out[m] = [there[pl] for pl in sorted(there)]
    return out


def _plots(rows: list[dict[str, Any]], planners: list[str], title: str, outdir: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Rectangle

    colls = sorted({map_set([(r["map"], r["family"])]).split("/")[0] for r in rows})
    colour = {c: plt.get_cmap("tab10")(k % 10) for k, c in enumerate(colls)}
    n_maps = len({r["map"] for r in rows})
    n_runs = len(rows)
    subtitle = f"{title} — {n_maps} maps, {n_runs} runs"
    # (file, axis label, series (name, value of a row), log scale: yes, no, None = if wide)
    Series = list[tuple[str, Callable[[dict[str, Any]], float]]]
    specs: list[tuple[str, str, Series, bool | None]] = [
        ("moves_vs_bound.png", "moves ÷ ⌈(N−5)/3⌉", [("", lambda r: r["ratio"])], None),
        (
            "coverage.png",
            "coverage",
            [("sensed", lambda r: r["coverage"]), ("visited", lambda r: r["visit_coverage"])],
            False,
        ),
        (
            "turns.png",
            "turns ÷ moves",
            [("", lambda r: r["turns"] / r["moves"] if r["moves"] else _NAN)],
            False,
        ),
        ("time.png", "CPU ms of cover() (log)", [("", lambda r: 1000 * r["cpu_seconds"])], True),
    ]
    rng = np.random.default_rng(0)
    for fname, ylabel, series, want_log in specs:
        values = [v for _, f in series for r in rows for v in [f(r)] if v > 0]
        log = want_log if want_log is not None else bool(values) and max(values) > 20 * min(values)
        if log and not ylabel.endswith("(log)"):
            ylabel += " (log)"
        fig, ax = plt.subplots(figsize=(max(6.0, 0.95 * len(planners) + 3.2), 4.4))
        width = 0.76 / len(series)
        for k, (_, value) in enumerate(series):
            off = (k - (len(series) - 1) / 2) * width
            for i, pl in enumerate(planners):
                mine = [r for r in rows if r["label"] == pl]
                vals = np.array([value(r) for r in mine], float)
                keep = ~np.isnan(vals)
                if log:
                    keep &= vals > 0
                if not keep.any():
                    continue
                xs = i + off + rng.uniform(-0.32, 0.32, len(vals)) * width
                hollow = k == 1
                for c in colls:
                    sel = keep & np.array(
                        [map_set([(r["map"], r["family"])]).split("/")[0] == c for r in mine]
                    )
                    if not sel.any():
                        continue
                    ax.scatter(
                        xs[sel],
                        vals[sel],
                        s=14,
                        alpha=0.75,
                        facecolors="none" if hollow else [colour[c]],
                        edgecolors=[colour[c]],
                        linewidths=0.9,
                        zorder=3,
                    )
                v = vals[keep]
                med = float(np.median(v))
                half = 0.42 * width
                ax.hlines(med, i + off - half, i + off + half, color="black", lw=1.6, zorder=4)
                if len(v) >= BOX_MIN_RUNS:
                    q1, q3 = (float(x) for x in np.percentile(v, [25, 75]))
                    ax.add_patch(
                        Rectangle(
                            (i + off - half, q1),
                            2 * half,
                            q3 - q1,
                            fill=False,
                            edgecolor="black",
                            lw=0.8,
                            zorder=2,
                        )
                    )
        counts = [sum(r["label"] == pl for r in rows) for pl in planners]
        ax.set_xticks(range(len(planners)))
        ax.set_xticklabels(
            [f"{pl}\nn={n}" for pl, n in zip(planners, counts, strict=True)],
            rotation=35,
            ha="right",
            fontsize=8,
        )
        ax.set_xlim(-0.6, len(planners) - 0.4)
        if log:
            ax.set_yscale("log")
        if fname == "coverage.png":
            ax.set_ylim(-0.03, 1.03)
        ax.set_ylabel(ylabel)
        ax.grid(axis="y", alpha=0.3)
        ax.set_title(f"{ylabel} — {subtitle}", fontsize=9)
        handles = [
            Line2D([], [], ls="none", marker="o", color=colour[c], label=c, markersize=5)
            for c in colls
        ]
        if len(series) > 1:
            handles += [
                Line2D([], [], ls="none", marker="o", color="gray", label="sensed", markersize=5),
                Line2D(
                    [],
                    [],
                    ls="none",
                    marker="o",
                    markerfacecolor="none",
                    color="gray",
                    label="visited",
                    markersize=5,
                ),
            ]
        handles.append(Line2D([], [], color="black", lw=1.6, label="median"))
        ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.005, 1.0))
        fig.tight_layout()
        fig.savefig(outdir / fname, dpi=110)
        plt.close(fig)


def _map_picture(
    shown: list[pictures.SavedPath], bounds: dict[tuple[str, str, str], int], dest: Path
) -> None:
    """Every planner's saved path on one map, side by side: the path coloured by its order
    (dark first, yellow last), the start a green circle, the end a red square."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection
    from matplotlib.colors import Normalize
    from matplotlib.lines import Line2D

    dest.parent.mkdir(parents=True, exist_ok=True)
    h, w = shown[0].shape
    ncols = min(len(shown), math.ceil(math.sqrt(len(shown))))
    nrows = -(-len(shown) // ncols)
    side = 3.3
    aspect = min(2.0, max(0.5, h / w))
    fig, axes = plt.subplots(
        nrows,
        ncols,
        figsize=(side * ncols, (side * aspect + 0.55) * nrows + 0.7),
        squeeze=False,
    )
    for ax in list(axes.flat)[len(shown) :]:
        ax.set_visible(False)
    cmap = plt.get_cmap("viridis")
    for ax, p in zip(axes.flat, shown, strict=False):
        bh, bw = p.free.shape
        extent = (-0.5, bw * p.scale - 0.5, bh * p.scale - 0.5, -0.5)
        ax.imshow(
            0.22 + 0.78 * (p.free / 255.0),
            cmap="gray",
            vmin=0,
            vmax=1,
            interpolation="nearest",
            extent=extent,
        )
        if len(p.path) > 1:
            pts = p.path[:, ::-1].astype(float)
            segs = np.stack([pts[:-1], pts[1:]], axis=1)
            lc = LineCollection(
                list(segs),
                cmap=cmap,
                norm=Normalize(0, len(segs)),
                linewidths=1.0 if len(segs) < 3000 else 0.6,
            )
            lc.set_array(np.arange(len(segs)))
            ax.add_collection(lc)
        elif p.order.size:
            ax.imshow(
                np.ma.masked_equal(p.order, 255),
                cmap=cmap,
                vmin=0,
                vmax=254,
                interpolation="nearest",
                extent=extent,
                alpha=0.9,
            )
        for cell, marker, colour in ((p.start, "o", "#00c853"), (p.end, "s", "#e53935")):
            ax.plot(
                cell[1],
                cell[0],
                ls="none",
                marker=marker,
                ms=8,
                mfc=colour,
                mec="black",
                mew=1.2,
                clip_on=False,
                zorder=5,
            )
        ax.set_xlim(-0.5, w - 0.5)
        ax.set_ylim(h - 0.5, -0.5)
        ax.set_xticks([])
        ax.set_yticks([])
        bound = bounds.get((p.map, p.label, f"{p.start[0]},{p.start[1]}"), 0)
        ratio = f", ×{p.moves / bound:.2f} bound" if bound else ""
        ax.set_title(
            f"{p.label}: {p.moves} moves{ratio}\n"
            f"sensed {p.coverage:.1%}, visited {p.visit_coverage:.1%}",
            fontsize=8,
        )
    first = shown[0]
    fig.suptitle(
        f"{pictures.map_name(first.map, first.family)} ({h}×{w}), from "
        f"({first.start[0]},{first.start[1]}); colour: order along the path, dark first",
        fontsize=9,
    )

    def patch(colour: str, text: str) -> Line2D:
        return Line2D([], [], ls="none", marker="s", ms=8, mfc=colour, mec="#888888", label=text)

    fig.legend(
        handles=[
            Line2D([], [], ls="none", marker="o", ms=7, mfc="#00c853", mec="black", label="start"),
            Line2D([], [], ls="none", marker="s", ms=6, mfc="#e53935", mec="black", label="end"),
            patch("white", "free"),
            patch("#383838", "obstacle or outside"),
        ],
        loc="lower center",
        ncol=4,
        fontsize=8,
        frameon=False,
    )
    fig.tight_layout(rect=(0, 0.03, 1, 0.96), h_pad=1.2)
    _save_png(fig, dest, dpi=90)
    plt.close(fig)


def _save_png(fig: Any, dest: Path, dpi: int) -> None:
    """Save ``fig`` as a PNG of at most 256 colours: the same picture at about a third of the
    bytes (the bench's folder holds one a map)."""
    import io

    from PIL import Image

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    buf.seek(0)
    with Image.open(buf) as im:
        im.convert("RGB").quantize(colors=256, method=Image.Quantize.MEDIANCUT).save(
            dest, format="PNG", optimize=True
        )
