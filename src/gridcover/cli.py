"""The ``gridcover`` command: thin commands over library calls.

Every error gridcover raises on purpose is printed as one line,
``gridcover: error: <message>``, with exit status 2; never a traceback.
"""

from __future__ import annotations

import sys
import warnings
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import click

from gridcover.errors import GridcoverError, InvalidParameterError
from gridcover.grid import Grid, parse_cell

__all__ = ["main"]

DEFAULT_SCENARIO = "paper-fig4"
PROGRESS_MIN_CELLS = 250_000  # fields from this size up show a progress bar


@contextmanager
def _progress_bar(enabled: bool) -> Iterator[Any]:
    """A rich progress bar on standard error, as a ``progress(phase, done, total)`` callback."""
    if not enabled:
        yield None
        return
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        SpinnerColumn,
        TextColumn,
        TimeElapsedColumn,
    )

    console = Console(stderr=True)
    with Progress(
        SpinnerColumn(),
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=console,
        transient=True,
    ) as bar:
        tasks: dict[str, Any] = {}

        def update(phase: str, done: int, total: int | None) -> None:
            if phase not in tasks:
                for t in tasks.values():
                    bar.update(t, completed=bar.tasks[t].total or bar.tasks[t].completed)
                tasks[phase] = bar.add_task(phase, total=total)
            bar.update(tasks[phase], completed=done, total=total)

        yield update


def _load(map_path: str | None, scenario: str | None, **options: Any) -> tuple[Grid, str]:
    from gridcover.io import load_map
    from gridcover.scenarios import get_scenario

    if map_path and scenario:
        raise click.UsageError("give a MAP or --scenario, not both")
    if map_path:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            grid = load_map(map_path, **{k: v for k, v in options.items() if v is not None})
        for w in caught:
            click.echo(f"gridcover: warning: {w.message}", err=True)
        return grid, str(map_path)
    if any(v is not None for v in options.values()):
        raise click.UsageError("map options (--cell-size, --cell-pixels, --threshold) need a MAP")
    name = scenario or DEFAULT_SCENARIO
    return get_scenario(name).grid(), f"scenario {name}"


def _params(items: tuple[str, ...]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for item in items:
        if "=" not in item:
            raise InvalidParameterError(f"--param {item!r}: expected NAME=VALUE")
        k, v = item.split("=", 1)
        out[k.strip()] = v.strip()
    return out


def _one_of(suffixes: Sequence[str]) -> str:
    """``.a, .b or .c``: the file name endings an option accepts, for its error message."""
    if len(suffixes) == 1:
        return suffixes[0]
    return ", ".join(suffixes[:-1]) + " or " + suffixes[-1]


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="gridcover")
def cli() -> None:
    """gridcover: complete-coverage path planning on grids whose obstacles are found on the way.

    Start with `gridcover run`: TRACC on the paper's 11x11 Fig. 4 region.
    """


@cli.command()
@click.argument("map_path", metavar="[MAP]", required=False)
@click.option(
    "--scenario", "-s", metavar="NAME", help="A built-in field (see `gridcover scenarios`)."
)
@click.option(
    "--planner",
    "-p",
    default="tracc",
    show_default=True,
    help="Planner (see `gridcover planners`).",
)
@click.option(
    "--start", metavar="R,C|Cn", help="Start cell, as ROW,COL (0-based) or a paper id like C1."
)
@click.option(
    "--param",
    "params",
    multiple=True,
    metavar="NAME=VALUE",
    help="A planner parameter; repeatable.",
)
@click.option("--budget", type=click.IntRange(min=0), help="Stop after this many moves.")
@click.option(
    "--cell-size",
    type=float,
    metavar="METRES",
    help="Coarsen the map to the robot's cell size (needs a map resolution).",
)
@click.option("--cell-pixels", type=int, metavar="K", help="Coarsen the map into K x K blocks.")
@click.option(
    "--threshold",
    type=float,
    metavar="T",
    help="Plain images: occupancy at or above T is an obstacle (default 0.5).",
)
@click.option(
    "--waypoints",
    "waypoints_out",
    metavar="FILE",
    help="Write the path in the map's world frame: .csv, .json, .geojson or .yaml.",
)
@click.option(
    "--json",
    "json_out",
    metavar="FILE|-",
    help="Write the result as JSON (gridcover.result/1); - for stdout.",
)
@click.option(
    "--out",
    "out_file",
    metavar="FILE.json|FILE.npz",
    help="Write the result: streamed JSON, or the compact binary .npz (docs/formats.md).",
)
@click.option(
    "--plot", "plot_out", metavar="FILE.png", help="Draw the result like the paper's figures."
)
@click.option(
    "--overlay",
    "overlay_out",
    metavar="FILE.png",
    help="Draw the waypoints over the map's original image, in metres (ROS maps, images).",
)
@click.option(
    "--ids",
    type=click.Choice(["paper", "rc"]),
    default="paper",
    show_default=True,
    help="Print cells as paper ids Cn or as (row,col).",
)
@click.option("--quiet", "-q", is_flag=True, help="Print only the summary line.")
def run(
    map_path: str | None,
    scenario: str | None,
    planner: str,
    start: str | None,
    params: tuple[str, ...],
    budget: int | None,
    cell_size: float | None,
    cell_pixels: int | None,
    threshold: float | None,
    waypoints_out: str | None,
    json_out: str | None,
    out_file: str | None,
    plot_out: str | None,
    overlay_out: str | None,
    ids: str,
    quiet: bool,
) -> None:
    """Cover MAP or a --scenario with a planner.

    MAP is a text map (.txt), a MovingAI map (.map), a ROS map_server YAML with its
    image (.yaml), or an image (.png, .pgm, ...); see docs/formats.md.

    With neither, runs the paper's Fig. 4 scenario. Prints the traversal (as Cn ids when the
    grid has at most 400 cells), the obstacles found, the cells not scanned, and the metrics;
    then checks the run with the independent verifier.
    """
    from gridcover.api import cover
    from gridcover.io.waypoints import WAYPOINT_SUFFIXES
    from gridcover.planners import get_planner
    from gridcover.result import RESULT_SUFFIXES
    from gridcover.summary import choose_start, run_report
    from gridcover.verify import verify
    from gridcover.viz.figure import FIGURE_SUFFIXES

    # check every option before the run, so no work is lost to a typo
    if out_file and not out_file.endswith(RESULT_SUFFIXES):
        raise GridcoverError(
            f"--out {out_file}: the file name must end in {_one_of(RESULT_SUFFIXES)}"
        )
    if plot_out and not plot_out.lower().endswith(FIGURE_SUFFIXES):
        raise GridcoverError(
            f"--plot {plot_out}: the file name must end in {_one_of(FIGURE_SUFFIXES)}"
        )
    if waypoints_out and not waypoints_out.lower().endswith(WAYPOINT_SUFFIXES):
        named = [s for s in WAYPOINT_SUFFIXES if s != ".yml"]  # .yaml's other spelling: unsaid
        raise GridcoverError(f"--waypoints {waypoints_out}: the name must end in {_one_of(named)}")
    grid, source = _load(
        map_path, scenario, cell_size=cell_size, cell_pixels=cell_pixels, threshold=threshold
    )
    spec = get_planner(planner)
    given = _params(params)
    spec.resolve_params(given)  # fail on a bad parameter before the run
    s, how = choose_start(grid, None if start is None else parse_cell(start, grid.shape))
    with _progress_bar(grid.size >= PROGRESS_MIN_CELLS and not quiet) as progress:
        result = cover(grid, start=s, planner=planner, budget=budget, progress=progress, **given)
        if progress:
            progress("verifying", 0, None)
        verdict = verify(grid, result)
    to_stdout = json_out == "-"

    def echo(message: str) -> None:
        click.echo(message, err=to_stdout)

    for line in run_report(
        result, verdict, source=source, how=how, ids="rc" if ids == "rc" else "paper", quiet=quiet
    ):
        echo(line)
    if json_out:
        if to_stdout:
            result.write_json(sys.stdout)
        else:
            result.write_json(json_out)
            echo(f"wrote {json_out}")
    if out_file:
        if out_file.endswith(".npz"):
            result.write_npz(out_file)
        elif out_file.endswith(".json"):
            result.write_json(out_file)
        echo(f"wrote {out_file}")
    if waypoints_out:
        from gridcover.io.waypoints import write_waypoints

        write_waypoints(waypoints_out, result)
        echo(f"wrote {waypoints_out}")
    if overlay_out:
        from gridcover.viz.overlay import plot_overlay

        plot_overlay(result, overlay_out)
        echo(f"wrote {overlay_out}")
    if plot_out:
        from gridcover.viz.figure import plot_result

        plot_result(result, plot_out)
        echo(f"wrote {plot_out}")
    if not verdict.ok:
        sys.exit(1)


@cli.command(name="verify")
@click.argument("map_path", metavar="MAP")
@click.argument("result_path", metavar="RESULT")
def verify_cmd(map_path: str, result_path: str) -> None:
    """Check a saved RESULT (.json or .npz) against MAP with the independent verifier.

    Exits 0 if verified, 1 if not (the reasons are printed), 2 on unreadable input.
    """
    from gridcover.result import read_result
    from gridcover.verify import verify

    grid, _ = _load(map_path, None)
    verdict = verify(grid, read_result(result_path))
    click.echo(f"verifier: {verdict}")
    if not verdict.ok:
        sys.exit(1)


@cli.command()
@click.argument("src", metavar="IN")
@click.argument("dst", metavar="OUT")
@click.option("--cell-size", type=float, metavar="METRES", help="Coarsen to this cell size.")
@click.option("--cell-pixels", type=int, metavar="K", help="Coarsen into K x K blocks.")
@click.option("--threshold", type=float, metavar="T", help="Plain images: obstacle threshold.")
def convert(
    src: str, dst: str, cell_size: float | None, cell_pixels: int | None, threshold: float | None
) -> None:
    """Convert map IN to OUT; formats by extension (.txt, .map, .yaml+.pgm to write)."""
    from gridcover.io import save_map

    grid, _ = _load(src, None, cell_size=cell_size, cell_pixels=cell_pixels, threshold=threshold)
    save_map(grid, dst)
    click.echo(f"wrote {dst} ({grid.height}x{grid.width})")


@cli.command()
@click.argument("map_path", metavar="MAP")
@click.option("--cell-size", type=float, metavar="METRES", help="Coarsen to this cell size.")
@click.option("--cell-pixels", type=int, metavar="K", help="Coarsen into K x K blocks.")
@click.option("--threshold", type=float, metavar="T", help="Plain images: obstacle threshold.")
def info(
    map_path: str, cell_size: float | None, cell_pixels: int | None, threshold: float | None
) -> None:
    """Describe MAP: size, resolution, cell counts, reachable components, the largest one."""
    from gridcover.summary import map_report

    grid, source = _load(
        map_path, None, cell_size=cell_size, cell_pixels=cell_pixels, threshold=threshold
    )
    for line in map_report(grid, source):
        click.echo(line)


@cli.command(name="bench")
@click.argument("maps", nargs=-1, required=True, metavar="MAPS...")
@click.option(
    "--planners",
    default="tracc",
    show_default=True,
    help="Comma-separated planner names (see `gridcover planners`), or `all`.",
)
@click.option(
    "--starts",
    type=click.IntRange(min=1),
    default=1,
    show_default=True,
    help="Starts per map: the default start, then seeded random ones.",
)
@click.option(
    "--param",
    "params",
    multiple=True,
    metavar="NAME=V1,V2",
    help="Sweep a planner parameter over values; repeatable.",
)
@click.option("--out", "out_dir", required=True, metavar="DIR", help="Folder for the results.")
@click.option("--jobs", type=click.IntRange(min=1), help="Worker processes (default: the cores).")
@click.option("--scheduler", metavar="ADDRESS", help="Run on a Dask distributed scheduler.")
def bench_cmd(
    maps: tuple[str, ...],
    planners: str,
    starts: int,
    params: tuple[str, ...],
    out_dir: str,
    jobs: int | None,
    scheduler: str | None,
) -> None:
    """Compare planners: MAPS (files, folders, or gen:KIND[:size=N][:seeds=A-B][:key=v]
    with KIND random, rooms, maze, tunnels, pockets or open) x --planners x --starts x
    --param values.

    Writes DIR/results.csv (one row a run, resumable: finished runs are skipped),
    DIR/summary.md and plots.
    """
    from gridcover.bench import bench

    grid_params: dict[str, list[str]] = {}
    for item in params:
        if "=" not in item:
            raise InvalidParameterError(f"--param {item!r}: expected NAME=V1,V2")
        k, v = item.split("=", 1)
        grid_params[k.strip()] = [x.strip() for x in v.split(",") if x.strip()]
    with _progress_bar(True) as bar:
        path = bench(
            list(maps),
            _planner_list(planners),
            out_dir,
            starts=starts,
            params=grid_params,
            jobs=jobs,
            scheduler=scheduler,
            progress=(lambda d, t: bar("runs", d, t)) if bar else None,
        )
    click.echo(f"wrote {path}, {Path(out_dir) / 'summary.md'} and plots")


@cli.command()
@click.option(
    "--out",
    "out_file",
    default="docs/paper-reproduction.md",
    show_default=True,
    metavar="FILE.md",
    help="Where to write the report.",
)
def reproduce(out_file: str) -> None:
    """Set the paper's claims (Rr 45.45 %, 1.71x, Table 1's coverage) beside measurements."""
    from gridcover.reproduce import reproduce as run_reproduce

    click.echo(f"wrote {run_reproduce(out_file)}")


@cli.command()
@click.argument("map_path", metavar="[MAP]", required=False)
@click.option("--port", type=click.IntRange(0, 65535), default=8765, show_default=True)
@click.option(
    "--host", default="127.0.0.1", show_default=True, help="Address to listen on (loopback)."
)
@click.option("--no-browser", is_flag=True, help="Do not open the page in a browser.")
def sim(map_path: str | None, port: int, host: str, no_browser: bool) -> None:
    """TRACC-Sim in the browser: edit a field, run planners, watch and compare them.

    Serves a local page (docs/sim.md) and opens it; MAP, if given, is the field it opens with.
    """
    from gridcover.web import serve

    grid = _load(map_path, None)[0] if map_path else None
    serve(grid, host=host, port=port, open_browser=not no_browser)


@cli.command()
def scenarios() -> None:
    """List the built-in scenarios."""
    from gridcover.scenarios import SCENARIOS

    for s in SCENARIOS.values():
        click.echo(f"{s.name:12s} {s.height}x{s.width}  {s.title}")


def _planner_list(text: str) -> list[str]:
    """``--planners``: comma-separated names, or ``all`` for every registered planner."""
    from gridcover.planners import planner_names

    names = [p.strip() for p in text.split(",") if p.strip()]
    return planner_names() if names == ["all"] else names


@cli.command()
@click.option("--verbose", "-v", is_flag=True, help="Also show citations and parameters.")
@click.option(
    "--markdown", is_flag=True, help="Print the registry as the Markdown table of the docs."
)
@click.option(
    "--check",
    "check_name",
    metavar="NAME",
    help="Run the planner contract on planner NAME (docs/adding-a-planner.md) and report.",
)
def planners(verbose: bool, markdown: bool, check_name: str | None) -> None:
    """List the registered planners (their declarations: goal, sensor, parameters)."""
    from gridcover.planners import PLANNERS

    if markdown:
        from gridcover.planners.docs import table

        click.echo(table())
        return
    if check_name is not None:
        from gridcover.planners import check_planner

        report = check_planner(check_name, raise_on_failure=False)
        click.echo(str(report))
        if not report.ok:
            sys.exit(1)
        return

    for p in PLANNERS.values():
        mode = "online" if p.online else "offline"
        click.echo(f"{p.name:16s} {mode}, goal={p.goal}, sensor={p.sensor}  {p.summary}")
        if verbose:
            click.echo(f"{'':16s} cite: {p.citation}")
            for ps in p.params:
                rng = f" choices {list(ps.choices)}" if ps.choices else ""
                if ps.low is not None or ps.high is not None:
                    rng += f" in [{ps.low}, {ps.high}]"
                click.echo(f"{'':16s} --param {ps.name}={ps.default}{rng}: {ps.help}")


def main(argv: list[str] | None = None) -> None:
    """Entry point: run the CLI, turning gridcover errors into one line and exit status 2."""
    try:
        cli.main(args=argv, prog_name="gridcover", standalone_mode=False)
    except click.exceptions.Abort:
        click.echo("gridcover: aborted", err=True)
        sys.exit(130)
    except click.ClickException as e:
        click.echo(f"gridcover: error: {e.format_message()}", err=True)
        sys.exit(e.exit_code)
    except GridcoverError as e:
        click.echo(f"gridcover: error: {e}", err=True)
        sys.exit(2)
    except KeyboardInterrupt:
        click.echo("gridcover: interrupted", err=True)
        sys.exit(130)


if __name__ == "__main__":
    main()
