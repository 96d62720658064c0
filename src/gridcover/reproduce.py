"""``gridcover reproduce``: the paper's claims beside what gridcover measures.

Writes a Markdown report (the repository's copy is ``docs/paper-reproduction.md``).
Everything in it is computed when it is run: the scenarios, every registered planner on
seeded generated fields, and the paper's predicted saving from the ordinal cells (TRACC and
TRACC+ with the cross and the square sensor, 4- and 8-moves; :func:`ordinal_runs`). Every
paper it names is cited from the registry (:attr:`~gridcover.planners.PlannerSpec.citation`),
so a citation is written in one place.
"""

from __future__ import annotations

import re
import statistics
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gridcover
import gridcover.generate as G
from gridcover.metrics import sensing_bound
from gridcover.planners import PLANNERS

__all__ = ["TABLE1", "OrdinalRun", "ordinal_runs", "reproduce", "short_citation"]

#: The paper's Table 1 (coverage each algorithm is said to reach), mapped to registry names:
#: ``(algorithm, planner, the paper's claim, which of the planner's citations (its index in
#: the registry's ``;``-separated list) the paper means, or None for the paper itself)``.
TABLE1: list[tuple[str, str, str, int | None]] = [
    ("Complete coverage with critical points", "boustrophedon", "100 % assured", 1),
    ("Complete Coverage D*", "ccdstar", "near 100 %", 0),
    ("Backtracking Spiral Algorithm", "bsa", "average up to 93 %", 1),
    ("Spiral-STC, basic", "spiral-stc", "assured 85 %", 0),
    ("Full Spiral-STC", "spiral-stc-full", "(not in Table 1)", 0),
    ("Linked Spiral Paths", "lsp", "up to 94.99 %", 0),
    ("Linked Smooth Spiral Paths", "lssp", "(not given)", 0),
    ("TRACC", "tracc", "100 %", None),
]

_CITE_RE = re.compile(r"^(?P<authors>.+?) \((?P<year>\d{4})\)")


def short_citation(citation: str, k: int = 0) -> str:
    """``Author et al. YEAR`` (or ``A & B YEAR``) of the ``k``-th of a registry citation's
    ``;``-separated works.

    >>> short_citation("Choi, Lee, Baek & Oh (2009), Online complete coverage ..., IROS")
    'Choi et al. 2009'
    >>> short_citation(PLANNERS["boustrophedon"].citation, 1)
    'García & González de Santos 2004'
    """
    work = citation.split("; ")[k].strip()
    m = _CITE_RE.match(work)
    if m is None:
        raise ValueError(f"not a citation of the form 'Authors (YEAR), title': {work!r}")
    authors = m["authors"]
    if "," in authors:
        authors = authors.split(",")[0] + " et al."
    return f"{authors} {m['year']}"


def _title(algorithm: str, name: str, k: int | None) -> str:
    if k is None:
        return f"{algorithm} (this paper)"
    if name not in PLANNERS:
        return algorithm
    return f"{algorithm} ({short_citation(PLANNERS[name].citation, k)})"


FIELDS: list[tuple[str, Callable[[int], gridcover.Grid]]] = [
    ("open 47×47", lambda s: G.open_field(47, 47, s)),
    ("random 10 %", lambda s: G.random_field(48, 48, s, density=0.1)),
    ("random 20 %", lambda s: G.random_field(48, 48, s)),
    ("rooms", lambda s: G.rooms(48, 48, s)),
    ("maze", lambda s: G.maze(31, 31, s)),
]
SEEDS = range(5)


def _plus_rows() -> list[str]:
    """TRACC+ beside the paper's TRACC: the paper's scenarios, then the generated fields."""
    out = [
        "## TRACC+ against the paper's TRACC",
        "",
        "Moves of `tracc` (the paper's algorithm) and `tracc-plus` (gridcover's improvement, "
        "docs/planners.md), both complete and verified, on the paper's scenarios from C1 and "
        f"on the generated fields below (median over {len(SEEDS)} seeds); the bound is "
        "⌈(N−5)/3⌉ for N sensable cells.",
        "",
        "| field | bound | `tracc` moves | `tracc-plus` moves | `tracc` ÷ `tracc-plus` |",
        "| --- | ---: | ---: | ---: | ---: |",
    ]

    def row(field: str, runs: list[tuple[int, int, int]]) -> str:
        b, t, p = (statistics.median(x[k] for x in runs) for k in range(3))
        ok = all(x[1] > 0 and x[2] > 0 for x in runs)
        return f"| {field} | {b:.0f} | {t:.0f} | {p:.0f} | {t / p if ok else float('nan'):.2f}× |"

    def run(g: gridcover.Grid, start: tuple[int, int]) -> tuple[int, int, int]:
        moves = []
        for name in ("tracc", "tracc-plus"):
            r = gridcover.cover(g, start=start, planner=name)
            ok = gridcover.verify(g, r).ok and r.metrics["coverage"] >= 1.0
            moves.append(r.metrics["moves"] if ok else -1)
        return max(1, sensing_bound(r.metrics["sensable"])), moves[0], moves[1]

    for name in ("paper-fig2", "paper-fig3", "paper-fig4", "paper-fig5"):
        out.append(row(f"`{name}`", [run(gridcover.get_scenario(name).grid(), (0, 0))]))
    for field, make in FIELDS:
        runs = []
        for sd in SEEDS:
            g = make(sd)
            runs.append(run(g, (0, 0) if g.cells[0, 0] == 0 else (1, 1)))
        out.append(row(field, runs))
    return [
        *out,
        "",
        "A run that did not verify complete would show as −1 moves and no ratio. In the open "
        "TRACC+ saves what TRACC's lanes on every other row sense twice (a lane senses three "
        "rows, so TRACC+ lays one every third row); it gains most where walls cut the lanes "
        "(rooms, mazes), which it walks once instead of detouring to every flow cell.",
        "",
    ]


#: The bench families of the ordinal-cells table (``gridcover bench gen:KIND``), one seed each
#: at :data:`ORDINAL_SIZE`; ``pockets`` is left out: its seed-0 start is walled in (1 move).
ORDINAL_FAMILIES: list[str] = ["open", "random", "rooms", "maze", "tunnels"]
ORDINAL_SIZE = 64
ORDINAL_SEED = 0
#: The planners of the ordinal-cells table: the paper's TRACC and gridcover's TRACC+.
ORDINAL_PLANNERS: list[str] = ["tracc", "tracc-plus"]
#: The sensors: the paper's cardinal cross, and the square (the ordinal cells too).
ORDINAL_SENSORS: list[str] = ["cross", "square"]


@dataclass(frozen=True)
class OrdinalRun:
    """One run of the ordinal-cells table, as :func:`ordinal_runs` measured and verified it."""

    field: str  #: the scenario's name, or the bench's map id (``gen:KIND:size=HxW:seed=S``)
    planner: str
    sensor: str
    motion: int
    moves: int
    length: float | None  #: the metrics' ``length`` where they give one
    verified: bool  #: ``gridcover.verify(grid, result, require_complete=True).ok``
    reasons: tuple[str, ...]  #: why not, when not


def ordinal_fields() -> list[tuple[str, gridcover.Grid]]:
    """The table's rows: the paper's scenarios, then one seeded field of each bench family."""
    out = [(name, gridcover.get_scenario(name).grid()) for name in gridcover.scenario_names()]
    n, s = ORDINAL_SIZE, ORDINAL_SEED
    for kind in ORDINAL_FAMILIES:
        out.append((f"gen:{kind}:size={n}x{n}:seed={s}", G.GENERATORS[kind](n, n, s)))
    return out


def ordinal_motions() -> list[int]:
    """4, and 8 once the planners take diagonal steps (``PlannerSpec.motions``)."""
    return [4, 8] if 8 in PLANNERS["tracc"].motions else [4]


def ordinal_run(
    field: str, grid: gridcover.Grid, planner: str, sensor: str, motion: int
) -> OrdinalRun:
    """Cover ``grid`` from its start, and verify the run complete."""
    kw: dict[str, Any] = {"motion": motion} if motion != 4 else {}
    r = gridcover.cover(grid, planner=planner, sensor=sensor, **kw)
    v = gridcover.verify(grid, r, require_complete=True)
    reasons = list(v.reasons)
    if getattr(r, "motion", 4) != motion:
        reasons.append(f"the result says motion {r.motion}, not {motion}")
    if r.status != "complete":
        reasons.append(f"status {r.status}")
    length = r.metrics.get("length")
    return OrdinalRun(
        field, planner, sensor, motion, int(r.metrics["moves"]),
        None if length is None else float(length), v.ok and not reasons, tuple(reasons),
    )  # fmt: skip


def ordinal_runs() -> list[OrdinalRun]:
    """Every run of the ordinal-cells table: fields × planners × motions × sensors."""
    return [
        ordinal_run(field, grid, planner, sensor, motion)
        for field, grid in ordinal_fields()
        for planner in ORDINAL_PLANNERS
        if planner in PLANNERS
        for motion in ordinal_motions()
        if motion in PLANNERS[planner].motions
        for sensor in ORDINAL_SENSORS
    ]


def _change(x: float, base: float) -> float:
    """``x`` against ``base`` in %: negative is a fall."""
    return 100.0 * (x - base) / base if base else float("nan")


def _pct(x: float) -> str:
    return f"{x:+.1f} %".replace("-", "−")


def _ordinal_rows(runs: list[OrdinalRun]) -> list[str]:
    """The section: a table a planner, then what the numbers say."""
    motions = sorted({r.motion for r in runs})
    configs = [(s, m) for m in motions for s in ORDINAL_SENSORS]
    with_length = any(r.length is not None and r.motion != 4 for r in runs)
    by = {(r.field, r.planner, r.sensor, r.motion): r for r in runs}
    fields = list(dict.fromkeys(r.field for r in runs))
    planners = list(dict.fromkeys(r.planner for r in runs))
    out = [
        "## The ordinal cells as neighbours (the paper's future work)",
        "",
        'The paper ends: *"we have not considered the ordinal cells as neighbouring cells. '
        'That will also be considered in the future … to reduce the coverage time further."* '
        "Here the ordinal (diagonal) cells are neighbours for sensing — the `square` sensor "
        "senses the 3×3 block around the agent, the `cross` (the paper's) its four cardinal "
        "neighbours — "
        + (
            "and for moving — motion 8 lets a step go to a diagonal neighbour when both cells "
            "beside it are known free. "
            if 8 in motions
            else "(diagonal moves, motion 8, are not in the planners yet: their columns appear "
            "when `PLANNERS['tracc'].motions` has 8). "
        )
        + "Moves of each run from the field's start (C1 on the paper's fields), the change "
        "against cross/4 in brackets; every run is checked by "
        "`gridcover.verify(grid, result, require_complete=True)` (*verified*: how many "
        "passed; a run that did not is marked ✗ and listed below). The paper's fields are "
        f"`gridcover scenarios`; the others one seed ({ORDINAL_SEED}) of `gridcover bench`'s "
        f"families at {ORDINAL_SIZE}×{ORDINAL_SIZE}. The `square` senses cells only "
        "diagonally next to the reachable ones too, so its runs may sense a few more cells.",
        "",
    ]
    falls: dict[tuple[str, str, int], list[float]] = {}
    failed: list[OrdinalRun] = []
    for planner in planners:
        head = ["field", *(f"{s}/{m} moves" for s, m in configs)]
        if with_length:
            head += [f"{s}/{m} length" for s, m in configs if m != 4]
        head.append("verified")
        out += [
            f"### `{planner}`" + (" (the paper's algorithm)" if planner == "tracc" else ""),
            "",
            "| " + " | ".join(head) + " |",
            "| --- |" + " ---: |" * (len(head) - 1),
        ]
        for field in fields:
            row = [f"`{field}`"]
            done = [by[k] for s, m in configs if (k := (field, planner, s, m)) in by]
            base = by.get((field, planner, "cross", 4))
            ok_base = base is not None and base.verified
            lengths = []
            for s, m in configs:
                r = by.get((field, planner, s, m))
                if r is None:
                    row.append("—")
                    continue
                cell = str(r.moves)
                if not r.verified:
                    failed.append(r)
                    cell += " ✗"
                elif (s, m) != ("cross", 4) and ok_base:
                    assert base is not None
                    ch = _change(r.moves, base.moves)
                    falls.setdefault((planner, s, m), []).append(ch)
                    cell += f" ({_pct(ch)})"
                row.append(cell)
                if r.length is not None and r.verified and ok_base and (s, m) != ("cross", 4):
                    assert base is not None
                    ch = _change(r.length, base.moves if base.length is None else base.length)
                    falls.setdefault((planner, s, -m), []).append(ch)
                    if m != 4:
                        lengths.append(f"{r.length:.1f} ({_pct(ch)})")
                elif m != 4:
                    length = "—" if r.length is None else f"{r.length:.1f}"
                    lengths.append(length + ("" if r.verified else " ✗"))
            if with_length:
                row += lengths
            row.append(f"{sum(r.verified for r in done)}/{len(done)}")
            out.append("| " + " | ".join(row) + " |")
        out.append("")
    if failed:
        out += ["Runs that did not verify complete:", ""]
        out += [
            f"- ✗ `{r.planner}` {r.sensor}/{r.motion} on `{r.field}`: "
            + "; ".join(r.reasons or ("not verified",))
            for r in failed
        ]
        out.append("")
    n_ok, n = sum(r.verified for r in runs), len(runs)
    out += [f"{n_ok} of {n} runs verified complete.", ""]
    return [*out, *_ordinal_text(falls, planners, len(fields)), ""]


def _f1(x: float) -> str:
    """``x`` to one decimal, with no ``-0.0``, and a minus sign."""
    return f"{round(x, 1) + 0.0:.1f}".replace("-", "−")


def _summary(changes: list[float], of: int) -> str:
    """The median fall of ``changes`` (a fall is a negative change) and its range, and over
    how many of the ``of`` fields when some did not verify."""
    falls = [-x for x in changes]
    over = "" if len(falls) == of else f", {len(falls)} of {of} fields"
    return f"{_f1(statistics.median(falls))} ({_f1(min(falls))} to {_f1(max(falls))}{over})"


#: How the text names each configuration against cross/4.
_CONFIG_WORDS = {
    ("square", 4): "sensing the ordinal cells",
    ("cross", 8): "moving to them",
    ("square", 8): "both",
}


def _ordinal_text(
    falls: dict[tuple[str, str, int], list[float]], planners: list[str], n_fields: int
) -> list[str]:
    """The lines under the tables, from the numbers: how much the ordinal cells save, and why."""
    lengths = any(k[2] < 0 for k in falls)
    head = ["against cross/4"]
    for planner in planners:
        head += [f"`{planner}` moves"] + ([f"`{planner}` length"] if lengths else [])
    rows = []
    for (s, m), words in _CONFIG_WORDS.items():
        row = [f"{s}/{m} ({words})"]
        for planner in planners:
            keys = [(planner, s, m)] + ([(planner, s, -m)] if lengths else [])
            row += [_summary(falls[k], n_fields) if k in falls else "—" for k in keys]
        if any(c != "—" for c in row[1:]):
            rows.append("| " + " | ".join(row) + " |")
    out = []
    if rows:
        out = [
            "The fall in % against cross/4: the median over the fields whose runs verified, "
            "and its range (a negative fall is a rise)"
            + ("; the length counts a diagonal step √2" if lengths else "")
            + ".",
            "",
            "| " + " | ".join(head) + " |",
            "| --- |" + " ---: |" * (len(head) - 1),
            *rows,
            "",
        ]
    t = falls.get(("tracc", "square", 4))
    p = falls.get(("tracc-plus", "square", 4))
    why = []
    if t and p:
        why.append(
            "The faithful TRACC walks to every flow cell whatever it has sensed (the paper's "
            "rule), and with the square (reach 1, as the cross's) its lanes stay on every other "
            "row, so a wider sensor on its own saves it only what knowing more cells changes: "
            "detours planned around obstacles seen sooner, and fewer trips of the final sweep "
            "to cells the cross had not seen "
            f"(median {_f1(-statistics.median(t))} %). TRACC+ counts what each step would "
            "sense over the sensor's footprint and does not walk to what the square has "
            f"already seen diagonally (median {_f1(-statistics.median(p))} %); its lanes stay "
            "every third row, as the square, like the cross, senses three rows."
        )
    d = [
        f"{_f1(-statistics.median(xs))} % for `{q}`"
        for q in planners
        if (xs := falls.get((q, "cross", 8)))
    ]
    if d:
        why.append(
            f"Diagonal moves alone save a median {' and '.join(d)}: they shorten the planned "
            "walks (detours, lane changes, the sweep's trips), not the straight lanes."
        )
    if why:
        out.append(" ".join(why))
    return out


def reproduce(out: str | Path, *, command: str | None = None) -> Path:
    """Run the comparison and write the Markdown report to ``out``; returns its path.

    ``command`` is what the report's header says generated it (default: ``gridcover
    reproduce --out OUT``, the command that writes the same file). The folder of ``out``
    must exist: it is checked before the runs, and a missing one raises
    :class:`~gridcover.errors.GridcoverError`.
    """
    p = Path(out)
    if p.is_dir():
        raise gridcover.GridcoverError(f"--out {out}: is a folder, not a file name")
    if not p.parent.is_dir():
        raise gridcover.GridcoverError(f"--out {out}: the folder {p.parent} does not exist")
    if command is None:
        command = f"gridcover reproduce --out {out}"
    fig2 = gridcover.get_scenario("paper-fig2").grid()
    t = gridcover.cover(fig2, planner="tracc")
    lines = [
        "# The paper's claims, reproduced",
        "",
        f"Generated by `{command}`; every number below is computed by that command "
        f"(TRACC: {short_citation(PLANNERS['tracc'].citation)}).",
        "",
        "## Redundancy and speed on the paper's 11×11 region (Fig. 2, no obstacle)",
        "",
        "| claim | paper | gridcover |",
        "| --- | --- | --- |",
        f"| TRACC's flow path | 70 moves, C1 → C111 | {t.metrics['moves']} moves, "
        f"{t.ids()[0]} → {t.ids()[-1]} |",
        f"| redundancy rate Rr | 45.45 % | {100 * t.metrics['flow_redundancy']:.2f} % |",
    ]
    if "boustrophedon" in PLANNERS:
        b = gridcover.cover(fig2, planner="boustrophedon")
        ratio = b.metrics["moves"] / t.metrics["moves"]
        lines.append(
            f'| "1.71 times faster than … critical points" | 1.71× | boustrophedon '
            f"{b.metrics['moves']} moves ÷ TRACC {t.metrics['moves']} = {ratio:.2f}× |"
        )
    lines += [
        "",
        "Rr is read as the share of cells in the sensor footprints of two or more lanes "
        "(docs/metrics.md); the 1.71× is a boustrophedon that drives over every row (120 "
        "moves) against TRACC's lanes on every other row (70 moves).",
        "",
    ]
    if "tracc-plus" in PLANNERS:
        lines += _plus_rows()
    lines += _ordinal_rows(ordinal_runs())
    lines += [
        "## Coverage (the paper's Table 1) beside gridcover's measurement",
        "",
        f"Every registered planner on {len(SEEDS)} seeds of each field "
        f"({', '.join(f for f, _ in FIELDS)}; 48×48 unless named, mazes 31×31), starting at "
        "(0, 0) or the "
        "maze's first corridor cell, under the same simulator, cardinal-cross sensor and "
        "verifier. *Coverage* is sensed ÷ sensable; *visit coverage* is visited ÷ reachable "
        "free cells.",
        "",
        "| algorithm | paper's coverage | gridcover planner | sensor | coverage mean (min) | "
        "visit coverage mean | moves ÷ ⌈(N−5)/3⌉ median | runs verified |",
        "| --- | --- | --- | --- | ---: | ---: | ---: | ---: |",
    ]
    incomplete: list[tuple[str, float]] = []
    losses: list[tuple[str, dict[str, float]]] = []
    for algorithm, name, claim, k in TABLE1:
        title = _title(algorithm, name, k)
        if name not in PLANNERS:
            lines.append(f"| {title} | {claim} | `{name}`: not implemented yet | | | | | |")
            continue
        cov, vcov, ratio, ok, n = [], [], [], 0, 0
        per_field: dict[str, list[float]] = {}
        for field, make in FIELDS:
            for s in SEEDS:
                g = make(s)
                start = (0, 0) if g.cells[0, 0] == 0 else (1, 1)
                r = gridcover.cover(g, start=start, planner=name)
                v = gridcover.verify(g, r)
                n += 1
                ok += v.ok
                cov.append(r.metrics["coverage"])
                per_field.setdefault(field, []).append(r.metrics["coverage"])
                vcov.append(r.metrics["visit_coverage"])
                bound = max(1, sensing_bound(r.metrics["sensable"]))
                ratio.append(r.metrics["moves"] / bound)
        if min(cov) < 1.0:
            incomplete.append((name, statistics.mean(cov)))
            losses.append((name, {f: statistics.mean(c) for f, c in per_field.items()}))
        lines.append(
            f"| {title} | {claim} | `{name}` | {PLANNERS[name].sensor} | "
            f"{statistics.mean(cov):.2%} ({min(cov):.2%}) | "
            f"{statistics.mean(vcov):.2%} | {statistics.median(ratio):.2f} | {ok}/{n} |"
        )
    short = [f"`{name}` ({low:.2%} mean)" for name, low in incomplete]
    lines += [
        "",
        "On binary grids with the cardinal-cross sensor, every complete planner reaches 100 % "
        "of the sensable cells; the paper's 85–99 % for the other algorithms come from their "
        "own papers' footprints and environments, not from this grid model. What differs "
        "between complete planners is the number of moves, shown against the sensing lower "
        "bound. "
        + (
            "Below 100 % here: "
            + ", ".join(short)
            + " — basic Spiral-STC enters only mega-cells whose four cells are free, so it "
            "never visits a partially occupied 2×2 block or anything beyond one, nor the "
            "left-over row and column of an odd edge; the cross still senses the cells next "
            "to its path (on the open 47×47 field all but the corner cell)."
            if short
            else "No registered planner stays below 100 %."
        ),
        "",
    ]
    if losses:
        lines += [
            "### Where coverage is lost",
            "",
            "| planner | " + " | ".join(f for f, _ in FIELDS) + " |",
            "| --- |" + " ---: |" * len(FIELDS),
        ]
        for name, by_field in losses:
            cells = " | ".join(f"{by_field[f]:.2%}" for f, _ in FIELDS)
            lines.append(f"| `{name}` | {cells} |")
        lines.append("")
    p.write_text("\n".join(lines))
    return p
