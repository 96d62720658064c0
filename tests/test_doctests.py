"""The docstrings' examples are tests: pytest collects them (``--doctest-modules`` over
``src/gridcover``, pyproject), and none is left out without a failure here."""

from __future__ import annotations

import doctest
import importlib
import pkgutil
import sys
import tomllib
from collections import Counter
from pathlib import Path

import gridcover

SRC = Path(gridcover.__file__).parent
ROOT = SRC.parent.parent


def _modules() -> list[object]:
    names = [gridcover.__name__] + [
        m.name
        for m in pkgutil.walk_packages(gridcover.__path__, "gridcover.")
        if m.name.rsplit(".", 1)[-1] != "__main__"  # pytest never imports it: running it runs
    ]
    return [importlib.import_module(n) for n in names]


def test_pytest_collects_the_package_doctests():
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["pytest"]["ini_options"]
    assert "--doctest-modules" in cfg["addopts"].split()
    assert "src/gridcover" in cfg["testpaths"] and "tests" in cfg["testpaths"]


def test_every_example_in_the_sources_is_found():
    """Each ``>>>`` line in the package is an example of a docstring the doctest finder (the
    one pytest uses) reaches: not in a comment, a nested function, ``__main__.py`` or an
    unimportable module. Functions compiled with ``gridcover._jit.jit`` are reached through
    the dispatcher's ``__wrapped__`` (their examples run against the compiled function)."""
    written: Counter[Path] = Counter()
    for f in SRC.rglob("*.py"):
        n = sum(ln.lstrip().startswith(">>>") for ln in f.read_text().splitlines())
        if n:
            written[f.resolve()] = n
    found: Counter[Path] = Counter()
    for mod in _modules():
        for t in doctest.DocTestFinder().find(mod):
            if t.examples and t.filename:
                found[Path(t.filename).resolve()] += len(t.examples)
    assert found == written
    assert sum(found.values()) >= 18


def test_a_compiled_function_s_example_is_found_and_runs(tmp_path, monkeypatch):
    (tmp_path / "jitted_doc.py").write_text(
        "from gridcover._jit import jit\n\n\n"
        "@jit\n"
        "def twice(x):\n"
        '    """Twice ``x``.\n\n'
        "    >>> twice(21)\n"
        "    42\n"
        '    """\n'
        "    return 2 * x\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    mod = importlib.import_module("jitted_doc")
    try:
        assert type(mod.twice).__name__ == "CPUDispatcher"
        (test,) = [t for t in doctest.DocTestFinder().find(mod) if t.examples]
        assert test.name == "jitted_doc.twice"
        runner = doctest.DocTestRunner()
        runner.run(test)
        assert runner.summarize(verbose=False) == doctest.TestResults(failed=0, attempted=1)
    finally:
        sys.modules.pop("jitted_doc", None)
