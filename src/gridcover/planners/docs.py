"""The planner tables of the docs, generated from the registry, so that they cannot drift.

``python -m gridcover.planners.docs`` (from the repository's root) rewrites them:

* in ``docs/planners.md``, the table between ``<!-- planners:table -->`` and
  ``<!-- /planners:table -->``;
* in ``README.md``, the line of the documentation list that links ``docs/planners.md``.

``tests/test_docs_registry.py`` fails when either differs from what the registry says.
``gridcover planners --markdown`` prints the table.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

from gridcover.planners.registry import PLANNERS, ParamSpec, PlannerSpec

__all__ = ["BEGIN", "END", "readme_line", "table", "update"]

BEGIN = "<!-- planners:table -->"
END = "<!-- /planners:table -->"
_NUMBERS = [
    "zero",
    "one",
    "two",
    "three",
    "four",
    "five",
    "six",
    "seven",
    "eight",
    "nine",
    "ten",
    "eleven",
    "twelve",
]


def _value(v: object) -> str:
    return str(v).lower() if isinstance(v, bool) else str(v)


def _param(p: ParamSpec) -> str:
    if p.choices is not None:
        rest = [c for c in p.choices if c != p.default]
        return f"`{p.name}` = `{p.default}` (default)" + "".join(f" \\| `{c}`" for c in rest)
    if p.kind == "bool":
        return f"`{p.name}` = {_value(p.default)} (default) \\| {_value(not p.default)}"
    if p.low is not None or p.high is not None:
        lo = "−∞" if p.low is None else f"{p.low:g}"
        hi = "∞" if p.high is None else f"{p.high:g}"
        return f"`{p.name}` ∈ [{lo}, {hi}] ({_value(p.default)})"
    return f"`{p.name}` = `{p.default}` (default)"


def _row(s: PlannerSpec) -> str:
    params = "; ".join(_param(p) for p in s.params) or "—"
    return (
        f"| `{s.name}` | {'yes' if s.online else 'no'} | {s.goal} | {s.sensor} | "
        f"{'yes' if s.complete else '**no**'} | {params} |"
    )


def table() -> str:
    """The registry as a Markdown table: name, online, goal, sensor, complete, parameters."""
    head = (
        "| name | online | goal | sensor | complete | parameters |\n"
        "| --- | --- | --- | --- | --- | --- |"
    )
    return "\n".join([head, *(_row(s) for s in PLANNERS.values())])


def readme_line() -> str:
    """The README's documentation-list line for ``docs/planners.md``."""
    n = len(PLANNERS)
    count = _NUMBERS[n] if n < len(_NUMBERS) else str(n)
    names = ", ".join(f"`{name}`" for name in PLANNERS)
    return (
        f"- [docs/planners.md](docs/planners.md) — the {count} planners ({names}) with "
        "citations, every deviation and choice, and the bench harness"
    )


_README_RE = re.compile(r"^- \[docs/planners\.md\]\(docs/planners\.md\).*$", re.M)
_TABLE_RE = re.compile(re.escape(BEGIN) + r"\n.*?\n" + re.escape(END), re.S)


def update(root: Path) -> list[Path]:
    """Rewrite the generated parts of ``root``'s README.md and docs/planners.md; return the
    files that changed."""
    changed = []
    planners_md = root / "docs" / "planners.md"
    text = planners_md.read_text()
    new = _TABLE_RE.sub(lambda m: f"{BEGIN}\n{table()}\n{END}", text)
    if new != text:
        planners_md.write_text(new)
        changed.append(planners_md)
    readme = root / "README.md"
    text = readme.read_text()
    new = _README_RE.sub(lambda m: readme_line(), text)
    if new != text:
        readme.write_text(new)
        changed.append(readme)
    return changed


if __name__ == "__main__":  # pragma: no cover - a maintainer's command
    for p in update(Path.cwd()):
        print(f"rewrote {p}", file=sys.stderr)
