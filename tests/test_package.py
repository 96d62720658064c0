"""The package's declarations: data files, extras, and the one-line error of a missing extra.

The built wheel itself is installed and run by ``.ci/package-check`` (CI runs it after the
tests); these are the fast checks of the same promises from the source tree.
"""

from __future__ import annotations

import fnmatch
import subprocess
import sys
import tomllib
from pathlib import Path

from gridcover.errors import GridcoverError, MissingExtraError

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "src" / "gridcover"
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())


def test_every_data_file_of_the_package_is_declared_package_data() -> None:
    patterns = PYPROJECT["tool"]["setuptools"]["package-data"]["gridcover"]
    data = [
        f.relative_to(PKG).as_posix()
        for f in PKG.rglob("*")
        if f.is_file()
        and f.suffix not in {".py", ".pyc", ".nbi", ".nbc"}
        and "__pycache__" not in f.parts
    ]
    assert "py.typed" in data and "web/static/index.html" in data
    missing = [f for f in data if not any(fnmatch.fnmatch(f, p) for p in patterns)]
    assert missing == []
    stale = [p for p in patterns if not any(fnmatch.fnmatch(f, p) for f in data)]
    assert stale == []  # a pattern that matches nothing names a file that is gone


def test_the_extras_are_declared_and_the_test_extra_pulls_them_in() -> None:
    extras = PYPROJECT["project"]["optional-dependencies"]
    assert {"web", "ros", "dask", "gym", "test"} <= set(extras)
    pulled = [d for d in extras["test"] if d.startswith("gridcover[")]
    assert pulled and set(pulled[0][len("gridcover[") : -1].split(",")) == {
        "web",
        "ros",
        "dask",
        "gym",
    }
    core = " ".join(PYPROJECT["project"]["dependencies"])
    assert "starlette" not in core and "uvicorn" not in core  # the server is the web extra
    assert "matplotlib" in core  # the README's main command plots: it stays a dependency


def test_missing_extra_is_a_gridcover_error_naming_the_pip_command() -> None:
    e = MissingExtraError("ros", "--rosbag", "rosbags")
    assert isinstance(e, GridcoverError) and isinstance(e, ImportError)
    assert (
        str(e) == "--rosbag needs the 'ros' extra (rosbags is not installed): "
        "pip install 'gridcover[ros]'"
    )


def test_sim_without_the_web_extra_is_one_line_and_exit_2() -> None:
    # a fresh interpreter where the server's packages cannot be imported, as uninstalled
    # (in this process, re-importing gridcover.web would leave two copies of its modules)
    code = (
        "import sys\n"
        "for m in ('starlette', 'uvicorn', 'multipart', 'python_multipart'):\n"
        "    sys.modules[m] = None\n"
        "from gridcover.cli import main\n"
        "main(['sim', '--no-browser', '--port', '0'])\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    err = p.stderr.strip().splitlines()
    assert p.returncode == 2, p.stderr
    assert len(err) == 1 and "pip install 'gridcover[web]'" in err[0], err
