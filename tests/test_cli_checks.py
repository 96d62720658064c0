"""The CLI refuses what cannot work before any planning, says what a first run is doing,
and its help and reports say what they mean (issue 12)."""

from __future__ import annotations

import re
import threading
import warnings
from pathlib import Path

import pytest

import gridcover
import gridcover.api
from cli_runner import cli
from gridcover import cli as cli_module
from gridcover.io.ros import YawWarning

DATA = Path(__file__).parent / "data"
TESTMAP = DATA / "testmap.yaml"  # resolution 0.1 m


@pytest.fixture
def no_planning(monkeypatch):
    """Make any planning fail loudly: a refusal must come before it."""

    def refuse(*args, **kwargs):
        raise AssertionError("planning started")

    monkeypatch.setattr(gridcover.api, "cover", refuse)
    monkeypatch.setattr(gridcover.api, "warmup", refuse)


def one_error(err: str) -> str:
    lines = err.splitlines()
    assert lines[-1].startswith("gridcover: error: ") and "Traceback" not in err, err
    return lines[-1]


# --- 4. checks before work ------------------------------------------------------------


@pytest.mark.parametrize(
    "source",
    [[str(DATA / "arena.map")], ["--scenario", "paper-fig2"], [str(DATA / "lak105d.map")]],
)
def test_overlay_of_a_map_without_an_image_is_refused_before_planning(
    capsys, tmp_path, no_planning, source
):
    code, out, err = cli(capsys, "run", *source, "--overlay", str(tmp_path / "o.png"))
    assert code == 2 and out == ""
    assert "--overlay needs a map with an image (a ROS YAML or an image file)" in one_error(err)


def test_a_cell_size_finer_than_the_map_is_an_error_naming_its_resolution(capsys, no_planning):
    code, out, err = cli(capsys, "run", str(TESTMAP), "--cell-size", "0.01")
    assert code == 2 and out == ""
    assert one_error(err) == (
        "gridcover: error: --cell-size 0.01 m is finer than the map's resolution of 0.1 m a "
        "cell: give 0.1 m or more (a multiple of it)"
    )
    with pytest.raises(gridcover.MapFormatError, match="finer than the map's resolution"):
        gridcover.load_map(TESTMAP, cell_size=0.099)


def test_a_cell_size_between_multiples_says_what_it_uses():
    with pytest.warns(UserWarning, match=r"0.15 m is not a whole number .* 2 x 2 cells = 0.2 m"):
        g = gridcover.load_map(TESTMAP, cell_size=0.15)
    assert g.resolution == pytest.approx(0.2)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.simplefilter("ignore", YawWarning)  # testmap's origin has a yaw
        assert gridcover.load_map(TESTMAP, cell_size=0.1).resolution == pytest.approx(0.1)
        assert gridcover.load_map(TESTMAP, cell_size=0.3).resolution == pytest.approx(0.3)


def test_cell_size_on_a_map_without_resolution_is_refused_before_planning(capsys, no_planning):
    code, _, err = cli(capsys, "run", str(DATA / "testmap.png"), "--cell-size", "0.1")
    assert code == 2 and "--cell-size needs a map with a resolution" in one_error(err)


@pytest.mark.parametrize("name", ["testmap.yaml", "arena.map"])
def test_threshold_on_a_map_that_is_not_a_plain_image_is_refused(capsys, no_planning, name):
    code, _, err = cli(capsys, "run", str(DATA / name), "--threshold", "0.3")
    assert code == 2
    assert f"--threshold is for plain images only: {DATA / name} is not one" in one_error(err)
    code, _, err = cli(capsys, "info", str(DATA / name), "--threshold", "0.3")
    assert code == 2 and "plain images only" in err


@pytest.mark.parametrize(
    "option,name",
    [
        ("--json", "r.json"),
        ("--out", "r.npz"),
        ("--plot", "f.png"),
        ("--overlay", "o.png"),
        ("--waypoints", "w.csv"),
    ],
)
def test_an_output_in_a_missing_folder_is_refused_before_planning(
    capsys, tmp_path, no_planning, option, name
):
    dest = tmp_path / "missing" / name
    code, out, err = cli(capsys, "run", str(DATA / "testmap.yaml"), option, str(dest))
    assert code == 2 and out == ""
    assert one_error(err) == (
        f"gridcover: error: {option} {dest}: the folder {dest.parent} does not exist"
    )


def test_two_options_writing_one_file_are_refused(capsys, tmp_path, no_planning):
    f = str(tmp_path / "r.json")
    code, _, err = cli(capsys, "run", "--json", f, "--out", f)
    assert code == 2 and one_error(err).endswith(f"--json and --out both name {f}: give two files")


def test_a_map_with_an_origin_yaw_gives_one_warning_line_on_nav2(capsys):
    code, out, err = cli(capsys, "info", str(DATA / "testmap.yaml"))  # yaw 1.0
    assert code == 0 and "origin (x, y, yaw) (2.0, 3.0, 1.0)" in out
    lines = [ln for ln in err.splitlines() if "yaw" in ln]
    assert len(lines) == 1 and lines[0].startswith("gridcover: warning: ")
    for words in ("nav2's costmap and AMCL ignore the yaw", "navigation2 issue #1511"):
        assert words in lines[0]
    assert "57.3 degrees" in lines[0]
    code, _, err = cli(capsys, "info", str(DATA / "TenByTen.yaml"))  # yaw 0
    assert code == 0 and "yaw" not in err
    with pytest.warns(YawWarning, match=r"origin yaw -1 rad"):
        gridcover.load_map(DATA / "testmap2.yaml")


# --- 5. feedback while numba compiles -------------------------------------------------


@pytest.fixture
def slow_compile(monkeypatch):
    """A cold cache whose compilation lasts until the notice has been printed (or 30 s)."""
    said = threading.Event()
    calls: list[list[str]] = []
    real = cli_module._say_compiling

    def say() -> None:
        real()
        said.set()

    def compile_(names, **kw):
        calls.append(list(names))
        said.wait(30)
        return {n: 0.0 for n in names}

    monkeypatch.setattr(cli_module, "_needs_compiling", lambda name: True)
    monkeypatch.setattr(cli_module, "_say_compiling", say)
    monkeypatch.setattr(cli_module, "COMPILE_NOTICE_AFTER", 0.01)
    monkeypatch.setattr(gridcover.api, "warmup", compile_)
    return calls


def test_a_first_run_says_it_is_compiling(capsys, slow_compile):
    code, out, err = cli(capsys, "run", "--scenario", "paper-fig2")
    assert code == 0 and "verifier: verified" in out
    assert cli_module.COMPILE_NOTICE in err.splitlines()
    assert "first run only" in cli_module.COMPILE_NOTICE and slow_compile == [["tracc"]]


@pytest.mark.parametrize("quiet", [["-q"], ["--json", "-"]])
def test_the_compile_notice_is_quiet_with_q_and_json_to_stdout(capsys, slow_compile, quiet):
    code, _, err = cli(capsys, "run", "--scenario", "paper-fig2", *quiet)
    assert code == 0 and "compiling" not in err


def test_a_warm_cache_says_nothing(capsys, monkeypatch):
    gridcover.warmup(["tracc"])
    assert cli_module._needs_compiling("tracc") is False  # a compiled planner is in the cache
    monkeypatch.setattr(cli_module, "COMPILE_NOTICE_AFTER", 0.0)  # would print at once
    code, _, err = cli(capsys, "run", "--scenario", "paper-fig2")
    assert code == 0 and err == ""


def test_a_quick_compile_says_nothing(capsys, monkeypatch):
    monkeypatch.setattr(cli_module, "_needs_compiling", lambda name: True)
    monkeypatch.setattr(cli_module, "COMPILE_NOTICE_AFTER", 30.0)
    code, _, err = cli(capsys, "run", "--scenario", "paper-fig2")
    assert code == 0 and "compiling" not in err


def test_warmup_compiles_the_planners_named_with_a_line_each(capsys):
    code, out, _ = cli(capsys, "warmup", "--planners", "tracc,bsa")
    assert code == 0
    lines = out.splitlines()
    assert [ln.split()[0] for ln in lines[:2]] == ["tracc", "bsa"]
    assert all(
        re.fullmatch(r"\S+ +\d+\.\d s  (compiled|from the cache|ready)", ln) for ln in lines[:2]
    )
    assert re.fullmatch(r"2 planners ready in \d+\.\d s", lines[2])
    assert cli_module._needs_compiling("bsa") is False


def test_warmup_refuses_an_unknown_planner_before_compiling(capsys, no_planning):
    code, out, err = cli(capsys, "warmup", "--planners", "tracc,nope")
    assert code == 2 and out == "" and "unknown planner 'nope'" in one_error(err)


# --- 8. reports that say what they mean -----------------------------------------------


def test_no_command_summary_in_the_top_level_help_is_cut(capsys, monkeypatch):
    for columns in ("80", "50", "200"):
        monkeypatch.setenv("COLUMNS", columns)
        code, out, _ = cli(capsys, "--help")
        assert code == 0
        entries: list[str] = []
        for line in out.split("Commands:\n", 1)[1].splitlines():
            if re.match(r"^  \S", line):
                entries.append(line.strip())
            elif line.strip():
                entries[-1] += " " + line.strip()
        assert {e.split()[0] for e in entries} >= {"run", "reproduce", "warmup", "bench"}
        for e in entries:
            assert not e.endswith("...") and e.endswith("."), (columns, e)


@pytest.fixture
def quick_reproduce(monkeypatch):
    """The report with one planner on one field, one seed: the same header and layout."""
    import gridcover.reproduce as R

    monkeypatch.setattr(R, "TABLE1", [t for t in R.TABLE1 if t[1] == "tracc"])
    monkeypatch.setattr(R, "FIELDS", R.FIELDS[:1])
    monkeypatch.setattr(R, "SEEDS", range(1))
    monkeypatch.setattr(R, "_plus_rows", lambda: [])


def test_reproduce_writes_where_out_says_and_names_the_command(
    capsys, tmp_path, monkeypatch, quick_reproduce
):
    monkeypatch.chdir(tmp_path)
    code, out, _ = cli(capsys, "reproduce")
    assert code == 0 and out == "wrote paper-reproduction.md\n"
    assert not (tmp_path / "docs").exists()  # never into ./docs of wherever one stands
    head = (tmp_path / "paper-reproduction.md").read_text().splitlines()[2]
    assert head.startswith("Generated by `gridcover reproduce`;")
    (tmp_path / "sub").mkdir()
    code, out, _ = cli(capsys, "reproduce", "--out", "sub/r.md")
    assert code == 0 and out == "wrote sub/r.md\n"
    head = (tmp_path / "sub" / "r.md").read_text().splitlines()[2]
    assert head.startswith("Generated by `gridcover reproduce --out sub/r.md`;")


def test_reproduce_refuses_a_missing_folder_before_running(capsys, tmp_path, no_planning):
    dest = tmp_path / "nowhere" / "r.md"
    code, out, err = cli(capsys, "reproduce", "--out", str(dest))
    assert code == 2 and out == ""
    assert (
        one_error(err) == f"gridcover: error: --out {dest}: the folder {dest.parent} does not exist"
    )


def test_every_paper_the_reproduction_cites_is_cited_once_from_the_registry(capsys):
    from gridcover.planners import PLANNERS
    from gridcover.reproduce import TABLE1, short_citation

    registry = {
        short_citation(p.citation, k)
        for p in PLANNERS.values()
        if not p.citation.startswith("gridcover")
        for k in range(len(p.citation.split("; ")))
    }
    text = (Path(__file__).parent.parent / "docs" / "paper-reproduction.md").read_text()
    cited = set(re.findall(r"\((?:TRACC: )?([A-Z][^()]*? \d{4})\)", text))
    assert cited and cited <= registry, cited - registry
    assert "Lee et al. 2010" in cited  # the TRACC paper's reference list: ICARCV 2010
    code, out, _ = cli(capsys, "planners", "-v")
    assert code == 0
    lssp = out.split("\nlssp", 1)[1].split("\n")[1]
    assert "Lee, Baek, Oh & Choi (2010), Complete coverage algorithm based on linked smooth" in lssp
    assert [t[1] for t in TABLE1].count("lssp") == 1
