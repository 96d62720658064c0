"""The ``gridcover`` command: thin commands over library calls.

Every error gridcover raises on purpose is printed as one line,
``gridcover: error: <message>``, with exit status 2; never a traceback.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import warnings
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import click

from gridcover.errors import GridcoverError, InvalidParameterError, MissingExtraError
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
        from gridcover.io.image import IMAGE_SUFFIXES

        suffix = Path(map_path).suffix.lower()
        if options.get("threshold") is not None and suffix not in IMAGE_SUFFIXES:
            yaml = " (a ROS YAML sets its own thresholds)" if suffix in (".yaml", ".yml") else ""
            raise GridcoverError(
                f"--threshold is for plain images only: {map_path} is not one{yaml}"
            )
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


def _xy(text: str | None, option: str, most: int) -> tuple[float, ...] | None:
    """``X,Y`` (or ``X,Y,YAW`` when ``most`` is 3) as floats; a one-line error otherwise."""
    if text is None:
        return None
    parts = [p.strip() for p in text.split(",")]
    form = "X,Y,YAW" if most == 3 else "X,Y"
    if not 2 <= len(parts) <= most:
        raise click.BadParameter(f"{text!r}: expected {form}", param_hint=option)
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise click.BadParameter(f"{text!r}: expected numbers {form}", param_hint=option) from None
    if not all(math.isfinite(v) for v in values):
        raise click.BadParameter(f"{text!r}: expected finite numbers", param_hint=option)
    return values


def _ends(
    grid: Grid,
    start: str | None,
    start_xy: str | None,
    end_xy: str | None,
    robot_radius: float | None,
) -> tuple[tuple[int, int], tuple[int, int] | None, str]:
    """The run's start, end point and how the start was chosen, all checked before planning."""
    from gridcover.api import resolve_ends
    from gridcover.summary import choose_start

    if start is not None and start_xy is not None:
        raise click.UsageError("give --start or --start-xy, not both")
    cell = None if start is None else parse_cell(start, grid.shape)
    sxy = _xy(start_xy, "--start-xy", 3)
    exy = _xy(end_xy, "--end-xy", 2)
    s, e, _ = resolve_ends(
        grid,
        cell,
        None if sxy is None else (sxy[0], sxy[1]),
        None,
        None if exy is None else (exy[0], exy[1]),
        robot_radius,
    )
    if sxy is not None:
        yaw = f", yaw {sxy[2]:g}" if len(sxy) == 3 else ""
        how = f"given as world ({sxy[0]:g}, {sxy[1]:g}{yaw})"
    elif cell is not None:
        how = "given"
    else:
        first, how = choose_start(grid)
        if first != s:
            how = "the cell nearest the top-left that keeps the robot's clearance"
    return s, e, how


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


def _check_inputs(
    map_path: str | None,
    overlay_out: str | None,
    outputs: dict[str, str | None],
) -> None:
    """Refuse, before the map is read and long before any planning, the options of ``run``
    that cannot work with its input: an overlay of a map drawn from no image, output files
    in folders that do not exist, or two options writing one file. (``_load`` refuses the
    map options a map cannot take, and ``load_map`` a cell size finer than the map's.)"""
    import os

    from gridcover.io.image import IMAGE_SUFFIXES

    suffix = Path(map_path).suffix.lower() if map_path else ""
    if overlay_out and suffix not in (".yaml", ".yml", *IMAGE_SUFFIXES):
        kind = "MovingAI" if suffix == ".map" else "text"
        what = f"{map_path} is a {kind} map" if map_path else "a scenario has no image"
        raise GridcoverError(
            "--overlay needs a map with an image (a ROS YAML or an image file): "
            f"{what}; draw it with --plot instead"
        )
    seen: dict[Path, str] = {}
    for option, name in outputs.items():
        if not name or name == "-":
            continue
        p = Path(name)
        folder = p.parent
        if p.is_dir():
            raise GridcoverError(f"{option} {name}: is a folder, not a file name")
        if not folder.is_dir():
            raise GridcoverError(f"{option} {name}: the folder {folder} does not exist")
        if not os.access(folder, os.W_OK):
            raise GridcoverError(f"{option} {name}: cannot write into the folder {folder}")
        key = p.resolve()
        if key in seen:
            raise GridcoverError(f"{seen[key]} and {option} both name {name}: give two files")
        seen[key] = option


COMPILE_NOTICE_AFTER = 0.5  # seconds of compiling before `gridcover run` says it is compiling
COMPILE_NOTICE = "gridcover: compiling planners, first run only, ~10 s (or ahead: gridcover warmup)"


def _needs_compiling(planner: str) -> bool | None:
    """Whether ``planner``'s kernel is missing from numba's disk cache (``None``: cannot tell).

    Cheap (one file check): gridcover's ``_jit`` deletes the whole package's cache when any
    source changed, and a planner's first run caches everything it uses, so the index of
    its ``resume`` function stands for all of it."""
    import os

    from gridcover.planners import get_planner

    try:
        index = get_planner(planner).load().resume._cache._cache_file._index_path
    except AttributeError:  # not a numba function, or numba's internals moved
        return None
    return not os.path.exists(index)


def _say_compiling() -> None:
    click.echo(COMPILE_NOTICE, err=True)


def _warm_first(planner: str, quiet: bool, sensor: str = "cross") -> None:
    """Compile ``planner`` (for ``sensor``) before the run, and say so on standard error when
    it is not in numba's disk cache and takes more than :data:`COMPILE_NOTICE_AFTER` seconds
    (when the cache state cannot be told — a sensor other than the cross, whose variant
    shares the cross's cache index — after 3 s, more than loading a cached planner ever
    takes). Never says anything on a warm cache, nor when ``quiet``."""
    import threading

    from gridcover.api import warmup

    cold = _needs_compiling(planner) if sensor == "cross" else None
    if quiet or cold is False:
        return  # cover() loads (or compiles) it without a word
    timer = threading.Timer(COMPILE_NOTICE_AFTER if cold else 3.0, _say_compiling)
    timer.daemon = True
    timer.start()
    try:
        warmup([planner], sensor=sensor)
    finally:
        timer.cancel()


ARG_MAX_BYTES = 131072  # Linux's MAX_ARG_STRLEN: the most one command-line argument holds


def _note_arg_limit(path: str, mode: str) -> None:
    """Warn when a nav_msgs/Path YAML is too big for ``ros2 topic pub ... "$(cat FILE)"``."""
    size = Path(path).stat().st_size
    if size > ARG_MAX_BYTES:
        click.echo(
            f"gridcover: note: {path} is {size / 1024:.0f} KiB, more than the 128 KiB one "
            'shell argument may hold: `ros2 topic pub /plan nav_msgs/msg/Path "$(cat '
            f'{path})"` would fail with "Argument list too long"'
            + ("; --waypoints-mode corners writes far fewer poses" if mode == "cells" else ""),
            err=True,
        )


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="gridcover")
def cli() -> None:
    """gridcover: complete-coverage path planning on grids whose obstacles are found on the way.

    Start with `gridcover run`: TRACC on the paper's 11x11 Fig. 4 region.
    """


@cli.command(short_help="Cover a map or a scenario with a planner.")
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
    "--start-xy",
    metavar="X,Y[,YAW]",
    help="Start in world coordinates (the map's frame, metres; cells on maps without one).",
)
@click.option(
    "--end-xy",
    metavar="X,Y",
    help="End point (a dock): after covering, the path goes there by the shortest safe path.",
)
@click.option(
    "--robot-radius",
    type=float,
    metavar="R",
    help="Keep the robot's centre R from every obstacle (metres on a ROS map, else cells).",
)
@click.option(
    "--param",
    "params",
    multiple=True,
    metavar="NAME=VALUE",
    help="A planner parameter; repeatable.",
)
@click.option(
    "--sensor",
    metavar="SPEC",
    help="What the robot senses from a cell: cross (default, the paper's 4 neighbours), "
    "square (8), square:R or disc:R (every cell within R, Chebyshev or Euclidean), each with "
    ":los for line of sight (e.g. disc:5:los, a lidar). docs/metrics.md.",
)
@click.option(
    "--motion",
    metavar="4|8",
    help="4 (default): steps to the 4 neighbours; 8: diagonal steps too, never cutting a "
    "corner (planners that support it: `gridcover planners -v`).",
)
@click.option(
    "--faults",
    metavar="SPEC",
    help='Simulate a faulty sensor: "miss=P, flip=P, seed=S" (readings missed and asked '
    "again, readings flipped; the run's stats count them; docs/mission.md).",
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
    "--waypoints-mode",
    type=click.Choice(["cells", "corners"]),
    help="cells: one waypoint per path cell (default); corners: the start, the end, every "
    "heading change, and one every --waypoint-spacing on straights (the same cells).",
)
@click.option(
    "--waypoint-spacing",
    type=float,
    metavar="METRES",
    help="Corners mode: a waypoint at least every METRES on straights (default 2; 0 no "
    "limit; cells on maps without a resolution, where the default is no limit).",
)
@click.option(
    "--frame-id",
    metavar="ID",
    help="The frame named in .yaml and .json waypoint files (default map).",
)
@click.option(
    "--geo-origin",
    metavar="LAT,LON[,HEADING]",
    help="Write the .geojson in WGS84: the map frame's (0,0) in degrees, and its x axis's "
    "bearing clockwise from north (default 90: x east).",
)
@click.option(
    "--speed",
    type=float,
    metavar="M/S",
    help="Estimate the route's time at this speed (cells/s on maps without a resolution); "
    "with --rosbag, the speed the poses are stamped at (default 0.5).",
)
@click.option(
    "--turn-time",
    type=float,
    metavar="SECONDS",
    help="With --speed: seconds a 90-degree turn takes; a U-turn counts 2 (default 0).",
)
@click.option(
    "--rosbag",
    "rosbag_out",
    metavar="DIR",
    help="Write a ROS 2 bag (rosbag2, MCAP): /map, /coverage/pose, /coverage/known, "
    "/coverage/path (docs/ros.md; needs gridcover[ros]).",
)
@click.option(
    "--known-every",
    type=click.IntRange(min=1),
    metavar="K",
    help="With --rosbag: a /coverage/known message every K path cells (default: ~100 in all).",
)
@click.option("--overwrite", is_flag=True, help="With --rosbag: replace a bag already in DIR.")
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
    start_xy: str | None,
    end_xy: str | None,
    robot_radius: float | None,
    params: tuple[str, ...],
    sensor: str | None,
    motion: str | None,
    faults: str | None,
    budget: int | None,
    cell_size: float | None,
    cell_pixels: int | None,
    threshold: float | None,
    waypoints_out: str | None,
    waypoints_mode: str | None,
    waypoint_spacing: float | None,
    frame_id: str | None,
    geo_origin: str | None,
    speed: float | None,
    turn_time: float | None,
    rosbag_out: str | None,
    known_every: int | None,
    overwrite: bool,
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
    from gridcover.io.waypoints import WAYPOINT_SUFFIXES, waypoint_options
    from gridcover.planners import get_planner
    from gridcover.result import RESULT_SUFFIXES
    from gridcover.route import check_speed, plan_route
    from gridcover.summary import run_report
    from gridcover.verify import verify
    from gridcover.viz.figure import FIGURE_SUFFIXES

    # check every option before the run, so no work is lost to a typo
    spec = get_planner(planner)
    sens = spec.check_sensor(sensor)
    mot = spec.check_motion(motion)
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
    wopts = waypoint_options(waypoints_out, waypoints_mode, waypoint_spacing, frame_id, geo_origin)
    check_speed(speed, turn_time)
    if rosbag_out is None and (known_every is not None or overwrite):
        raise GridcoverError(
            f"{'--overwrite' if overwrite else '--known-every'} needs --rosbag DIR"
        )
    if rosbag_out is not None:
        from gridcover.io.rosbag import check_rosbag_dir

        check_rosbag_dir(rosbag_out, overwrite=overwrite)
    _check_inputs(
        map_path,
        overlay_out,
        {"--json": json_out, "--out": out_file, "--plot": plot_out, "--overlay": overlay_out}
        | {"--waypoints": waypoints_out},
    )
    grid, source = _load(
        map_path, scenario, cell_size=cell_size, cell_pixels=cell_pixels, threshold=threshold
    )
    if wopts:
        wopts.check_grid(grid)
    given = _params(params)
    spec.resolve_params(given)  # fail on a bad parameter before the run
    s, e, how = _ends(grid, start, start_xy, end_xy, robot_radius)
    _warm_first(planner, quiet or json_out == "-", sens.name)
    with _progress_bar(grid.size >= PROGRESS_MIN_CELLS and not quiet) as progress:
        result = cover(
            grid,
            start=s,
            planner=planner,
            budget=budget,
            progress=progress,
            end=e,
            robot_radius=robot_radius,
            sensor=sens.name,
            motion=mot,
            faults=faults,
            **given,
        )
        if progress:
            progress("verifying", 0, None)
        verdict = verify(grid, result)
    route = plan_route(result.path, grid, speed, turn_time or 0.0)
    route_json = route.to_dict()
    route_json["waypoints"] = wopts.summary(result.path, grid) if wopts else None
    result = dataclasses.replace(result, metrics=result.metrics | {"route": route_json})
    to_stdout = json_out == "-"

    def echo(message: str) -> None:
        click.echo(message, err=to_stdout)

    for line in run_report(
        result, verdict, source=source, how=how, ids="rc" if ids == "rc" else "paper", quiet=quiet
    ):
        echo(line)
    if not quiet:
        echo(f"route: {route.describe()}")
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
        assert wopts is not None
        n = wopts.write(result)
        echo(f"wrote {waypoints_out} ({n} waypoints, {wopts.mode} mode)")
        if waypoints_out.lower().endswith((".yaml", ".yml")):
            _note_arg_limit(waypoints_out, wopts.mode)
    if rosbag_out:
        from gridcover.io.rosbag import DEFAULT_SPEED, write_rosbag

        bag = write_rosbag(
            rosbag_out,
            result,
            speed=speed or DEFAULT_SPEED,
            known_every=known_every,
            overwrite=overwrite,
            frame_id=wopts.frame_id if wopts else "map",
        )
        echo(bag.describe())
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


@cli.command(name="verify", short_help="Check a saved result against its map.")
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


@cli.command(short_help="Convert a map to another format (.txt, .map, .yaml).")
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


@cli.command(short_help="Describe a map: its size, resolution, cells and components.")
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


@cli.command(name="bench", short_help="Compare planners on many maps, starts and parameters.")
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
@click.option(
    "--sensor",
    "sensors",
    metavar="SPEC[,SPEC]",
    help="Sensor models to run every planner with (as `run --sensor`; default cross).",
)
@click.option(
    "--motion",
    "motions",
    metavar="4|8[,8]",
    help="Motion models to run every planner with (default 4); a planner is run only with "
    "the models it supports.",
)
@click.option("--out", "out_dir", required=True, metavar="DIR", help="Folder for the results.")
@click.option("--jobs", type=click.IntRange(min=1), help="Worker processes (default: the cores).")
@click.option(
    "--scheduler",
    metavar="ADDRESS",
    help="Run on a Dask scheduler: its address (tcp://HOST:8786) or scheduler file "
    "(pip install 'gridcover[dask]'; docs/bench.md).",
)
@click.option(
    "--repeat",
    type=click.IntRange(min=1),
    default=1,
    show_default=True,
    help="Time each run K times and keep the median times (the runs must agree).",
    metavar="K",
)
def bench_cmd(
    maps: tuple[str, ...],
    planners: str,
    starts: int,
    params: tuple[str, ...],
    sensors: str | None,
    motions: str | None,
    out_dir: str,
    jobs: int | None,
    scheduler: str | None,
    repeat: int,
) -> None:
    """Compare planners: MAPS (files, folders, or gen:KIND[:size=N][:seeds=A-B][:key=v]
    with KIND random, rooms, maze, tunnels, pockets or open) x --planners x --starts x
    --param values.

    Writes DIR/results.csv (one row a run, resumable: finished runs are skipped, and
    the command says how many; delete the file to run them again after an upgrade),
    DIR/summary.md, plots and one picture per map (DIR/paths/). Times exclude compiling:
    each worker warms each planner up before it times it.
    """
    from gridcover.bench import bench

    grid_params: dict[str, list[str]] = {}
    for item in params:
        if "=" not in item:
            raise InvalidParameterError(f"--param {item!r}: expected NAME=V1,V2")
        k, v = item.split("=", 1)
        grid_params[k.strip()] = [x.strip() for x in v.split(",") if x.strip()]
    names = _planner_list(planners)
    _bench_models(names, grid_params, sensors, motions)
    with _progress_bar(True) as bar:
        path = bench(
            list(maps),
            names,
            out_dir,
            starts=starts,
            params=grid_params,
            jobs=jobs,
            scheduler=scheduler,
            repeat=repeat,
            progress=(lambda d, t: bar("runs", d, t)) if bar else None,
            kept=lambda k, n: click.echo(
                f"gridcover: {k} of {n} runs are already in {Path(out_dir) / 'results.csv'} "
                "and kept, not run again (delete it, or use another --out, to run them anew)",
                err=True,
            ),
        )
    click.echo(f"wrote {path}, {Path(out_dir) / 'summary.md'} and plots")


def _bench_models(
    planners: list[str],
    grid_params: dict[str, list[str]],
    sensors: str | None,
    motions: str | None,
) -> None:
    """Put ``--sensor`` and ``--motion`` into the bench's sweep as the parameters ``sensor``
    and ``motion``, each value checked; say which planners sit some of them out."""
    from gridcover.bench.run import supports
    from gridcover.motion import parse_motion
    from gridcover.sensors import parse_sensor

    for key, given, parse in (("sensor", sensors, parse_sensor), ("motion", motions, parse_motion)):
        if given is None:
            continue
        values = [x.strip() for x in given.split(",") if x.strip()]
        if not values:
            raise InvalidParameterError(f"--{key} {given!r}: no value")
        for x in values:
            parse(x)
        grid_params[key] = [str(parse(x)) if key == "motion" else x for x in values]
    for key in ("sensor", "motion"):
        for x in grid_params.get(key, []):
            out = [p for p in planners if not supports(p, {key: x})]
            if len(out) == len(planners):
                raise InvalidParameterError(f"no planner of the bench runs with {key} {x}")
            if out:
                click.echo(f"gridcover: {', '.join(out)} not run with {key} {x}", err=True)


@cli.command(short_help="Set the paper's claims beside gridcover's measurements.")
@click.option(
    "--out",
    "out_file",
    default="paper-reproduction.md",
    show_default=True,
    metavar="FILE.md",
    help="Where to write the report; its folder must exist (the repository keeps its copy "
    "in docs/paper-reproduction.md).",
)
@click.pass_context
def reproduce(ctx: click.Context, out_file: str) -> None:
    """Set the paper's claims (Rr 45.45 %, 1.71x, Table 1's coverage) beside measurements.

    Runs every registered planner on the paper's scenarios and on seeded generated fields,
    and writes the Markdown report to --out; its header names the command that wrote it.
    """
    import shlex

    from gridcover.reproduce import reproduce as run_reproduce

    command = "gridcover reproduce"
    if ctx.get_parameter_source("out_file") is not click.core.ParameterSource.DEFAULT:
        command += f" --out {shlex.quote(out_file)}"
    click.echo(f"wrote {run_reproduce(out_file, command=command)}")


@cli.command(short_help="Compile the planners now, so that no first run waits for it.")
@click.option(
    "--planners",
    default="all",
    show_default=True,
    help="Comma-separated planner names (see `gridcover planners`), or `all`.",
)
@click.option(
    "--sensor",
    metavar="SPEC",
    help="Also compile the variant for sensors other than the cross (any such SPEC: one "
    "variant serves square, disc and :los alike).",
)
def warmup(planners: str, sensor: str | None) -> None:
    """Compile the planners' kernels ahead of their first run (or load them from the cache).

    numba compiles a planner the first time it runs after an install or an upgrade (about
    10 s for the first, 5 s for each other); this does it now, with a progress bar, and
    prints a line a planner: how long it took, and whether it was compiled or already in
    numba's disk cache. `gridcover sim` and `gridcover bench` warm their workers up too.
    """
    import time

    from gridcover.api import warmup as warm_planners
    from gridcover.planners import get_planner
    from gridcover.sensors import parse_sensor

    names = _planner_list(planners)
    if not names:
        raise click.UsageError("--planners: give planner names, or all")
    for name in names:
        get_planner(name)  # an unknown name fails before anything is compiled
    if sensor is not None:
        parse_sensor(sensor)
    t0 = time.perf_counter()
    with _progress_bar(True) as bar:
        for k, name in enumerate(names):
            bar("compiling planners", k, len(names))
            cold = _needs_compiling(name) if sensor is None else None
            took = warm_planners([name], sensor=sensor)[name]
            how = {True: "compiled", False: "from the cache", None: "ready"}[cold]
            click.echo(f"{name:16s} {took:6.1f} s  {how}")
        bar("compiling planners", len(names), len(names))
    n = len(names)
    click.echo(f"{n} planner{'s' if n > 1 else ''} ready in {time.perf_counter() - t0:.1f} s")


@cli.command(short_help="The browser simulator: edit fields, run and compare planners.")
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
    try:
        from gridcover.web import serve
    except ModuleNotFoundError as e:  # the web extra: starlette, uvicorn, python-multipart
        raise MissingExtraError("web", "gridcover sim", e.name) from None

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


@cli.command(short_help="List the planners: their goals, sensors and parameters.")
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
            motions = ", ".join(str(m) for m in p.motions)
            click.echo(
                f"{'':16s} sensors: {', '.join(p.sensors)} (each also :los); motions: {motions}"
            )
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


# -- missions: a robot drives (issue 14) ----------------------------------------------------------

DRIVE_EXIT_EOF = 3  # `drive` and `resume`: the robot closed the input before the mission's end


class _Robot:
    """The robot's side of ``gridcover drive``: JSON lines in and out (docs/mission.md)."""

    def __init__(self, grid: Grid | None) -> None:
        self.grid = grid if grid is not None and grid.resolution is not None else None

    def send(self, msg: dict[str, Any]) -> None:
        import json

        sys.stdout.write(json.dumps(msg, separators=(", ", ": ")) + "\n")
        sys.stdout.flush()

    def xy(self, cells: list[tuple[int, int]]) -> list[list[float]] | None:
        if self.grid is None or not cells:
            return None
        from gridcover.grid import cell_to_world

        return [[round(x, 6), round(y, 6)] for x, y in cell_to_world(cells, self.grid).tolist()]

    def ask(self, msg: dict[str, Any], *keys: str) -> tuple[str, Any] | None:
        """Send ``msg`` and read the robot's answer, an object with one of ``keys``: which,
        and its value. A line that is not one gets an ``error`` message and ``msg`` again.
        ``None`` at the end of input."""
        import json

        self.send(msg)
        while True:
            line = sys.stdin.readline()
            if not line:
                return None
            if not line.strip():
                continue
            try:
                got = json.loads(line)
                key = next((k for k in keys if isinstance(got, dict) and k in got), None)
                if key is None:
                    raise ValueError(
                        "expected an object with " + " or ".join(f'"{k}"' for k in keys)
                    )
                return key, got[key]
            except ValueError as e:
                self.send({"error": f"{e}; the request again follows"})
                self.send(msg)


def _readings(value: Any) -> dict[tuple[int, int], bool]:
    if not isinstance(value, list):
        raise InvalidParameterError('"readings": expected a list of [row, col, obstacle]')
    out: dict[tuple[int, int], bool] = {}
    for item in value:
        if not (isinstance(item, list) and len(item) == 3 and isinstance(item[2], (bool, int))):
            raise InvalidParameterError(f'"readings": {item!r} is not [row, col, obstacle]')
        r, c, v = item
        if not (isinstance(r, int) and isinstance(c, int)) or v not in (0, 1):
            raise InvalidParameterError(f'"readings": {item!r} is not [row, col, obstacle]')
        out[(r, c)] = bool(v)
    return out


def _drive_loop(m: Any, robot: _Robot, resumed: bool) -> None:
    """The protocol of ``gridcover drive`` (docs/mission.md) over a mission ``m``."""
    from gridcover.errors import InvalidStartError

    robot.send(
        {
            "mission": {
                "shape": list(m.shape),
                "start": list(m.start),
                "planner": m.planner,
                "params": m.params,
                "sensor": m.sensor,
                "motion": m.motion,
                "journal": None if m.journal is None else str(m.journal),
                "resumed": resumed,
                "position": list(m.position),
                "moves": m.moves,
            }
        }
    )
    while not m.done:
        need = m.to_sense()
        while need:
            msg: dict[str, Any] = {"sense": [list(c) for c in need]}
            xy = robot.xy(need)
            if xy is not None:
                msg["xy"] = xy
            got = robot.ask(msg, "readings")
            if got is None:
                return _robot_gone(m)
            try:
                m.observe(_readings(got[1]))
            except InvalidStartError:
                raise  # the start is an obstacle: no mission
            except GridcoverError as e:
                robot.send({"error": str(e)})
            need = m.missing()
        nxt = m.next_move()
        if nxt is None:
            break
        msg = {"move": list(nxt)}
        xy = robot.xy([nxt])
        if xy is not None:
            msg["xy"] = xy[0]
        while True:
            answer = robot.ask(msg, "arrived", "failed")
            if answer is None:
                return _robot_gone(m)
            key, cell = answer
            cell = tuple(cell) if isinstance(cell, list) else cell
            try:
                if key == "arrived":
                    m.arrived(cell)
                else:
                    m.failed(cell)
                break
            except GridcoverError as e:
                robot.send({"error": str(e)})
    r = m.result()
    done: dict[str, Any] = {
        "status": r.status,
        "moves": r.metrics["moves"],
        "coverage": r.metrics["coverage"],
        "obstacles_found": int(r.obstacles_found.shape[0]),
        "unsensed": int(r.unsensed.shape[0]),
    }
    if m.given_up:  # cells never read (--give-up)
        done["no_reading"] = [list(c) for c in m.given_up]
    robot.send({"done": done})


def _robot_gone(m: Any) -> None:
    """The robot closed its input: keep the journal, say how to resume, exit 3."""
    where = f"; carry on with: gridcover resume {m.journal}" if m.journal else ""
    click.echo(f"gridcover: the robot closed the input before the mission's end{where}", err=True)
    m.close()
    sys.exit(DRIVE_EXIT_EOF)


def _map_masks(grid: Grid, walls: bool) -> dict[str, Any]:
    from gridcover.grid import OBSTACLE, OUTSIDE

    out = grid.cells == OUTSIDE
    return {
        "outside": out if out.any() else None,
        "walls": (grid.cells == OBSTACLE) if walls else None,
    }


@cli.command(short_help="Drive a robot: a mission over JSON lines on stdin and stdout.")
@click.argument("map_path", required=False, metavar="[MAP]")
@click.option("--shape", metavar="H,W", help="The grid's size, when no MAP gives it.")
@click.option("--start", metavar="R,C|Cn", help="The start cell (default: the map's rule).")
@click.option("--start-xy", metavar="X,Y", help="The start in the map's world frame.")
@click.option("--planner", "-p", default="tracc", show_default=True, help="Registry name.")
@click.option("--param", "params", multiple=True, metavar="NAME=VALUE", help="Planner parameter.")
@click.option("--sensor", metavar="SPEC", help="cross (default), square, square:R, disc:R[:los].")
@click.option("--motion", metavar="4|8", help="4 (default) or 8 (diagonal steps too).")
@click.option("--journal", metavar="FILE.db", help="Record the mission here (a new file).")
@click.option("--durable", is_flag=True, help="The journal survives a power loss (slower).")
@click.option(
    "--walls/--no-walls",
    default=True,
    show_default=True,
    help="Take the MAP's obstacles as known walls (never asked for), or only its frame and "
    "outside cells.",
)
@click.option("--max-moves", type=int, metavar="N", help="Stop after N moves (status budget).")
@click.option(
    "--max-seconds", type=float, metavar="S", help="Stop after S seconds (status budget)."
)
@click.option(
    "--battery",
    type=int,
    metavar="MOVES",
    help="At most MOVES moves in all, ending on the start: the mission turns back in time "
    "(status battery_return).",
)
@click.option(
    "--give-up",
    type=int,
    metavar="N",
    help="A cell asked for N times and left out of each answer is given up: never entered, "
    "recorded not scanned (no reading). Default: asked for until it comes.",
)
def drive(
    map_path: str | None,
    shape: str | None,
    start: str | None,
    start_xy: str | None,
    planner: str,
    params: tuple[str, ...],
    sensor: str | None,
    motion: str | None,
    journal: str | None,
    durable: bool,
    walls: bool,
    max_moves: int | None,
    max_seconds: float | None,
    battery: int | None,
    give_up: int | None,
) -> None:
    """Run a coverage mission for a robot over JSON lines (docs/mission.md).

    gridcover writes one JSON object a line on standard output — "sense" (the cells it
    needs readings of), "move" (the next cell), "done" — and reads the robot's answers on
    standard input: {"readings": [[row, col, obstacle], ...]}, {"arrived": [row, col]} or
    {"failed": [row, col]} (the robot could not get there: the mission replans).
    With --journal, a mission whose process dies carries on with `gridcover resume`.
    """
    from gridcover.mission import Mission

    if (map_path is None) == (shape is None):
        raise click.UsageError("give a MAP or --shape H,W (not both)")
    grid: Grid | None = None
    masks: dict[str, Any] = {}
    if map_path is not None:
        grid, _ = _load(map_path, None)
        if start is not None and start_xy is not None:
            raise click.UsageError("give --start or --start-xy, not both")
        s, _, _ = _ends(grid, start, start_xy, None, None)
        h, w = grid.shape
        masks = _map_masks(grid, walls)
    else:
        try:
            h, w = (int(v) for v in str(shape).split(","))
        except ValueError:
            raise click.BadParameter(f"{shape!r}: expected H,W", param_hint="--shape") from None
        if start_xy is not None:
            raise click.UsageError("--start-xy needs a MAP with a world frame")
        if start is None:
            raise click.UsageError("--shape needs --start R,C")
        if h < 1 or w < 1:
            raise click.BadParameter(f"{shape!r}: both sides must be at least 1")
        s = parse_cell(start, (h, w))
    m = Mission(
        (h, w),
        s,
        planner,
        params=_params(params),
        journal=journal,
        sensor=sensor,
        motion=motion if motion is not None else 4,
        durable=durable,
        max_moves=max_moves,
        max_seconds=max_seconds,
        battery=battery,
        give_up=give_up,
        **masks,
    )
    _drive_loop(m, _Robot(grid), resumed=False)


@cli.command("resume", short_help="Carry on a journalled `drive` mission, as `drive` does.")
@click.argument("journal_path", metavar="MISSION.db")
@click.option("--map", "map_path", metavar="MAP", help="The mission's map: checked, and its frame.")
@click.option("--no-walls", is_flag=True, help="The mission took only the map's outside cells.")
@click.option("--planner", "-p", help="Check the journal's planner.")
@click.option("--param", "params", multiple=True, metavar="NAME=VALUE", help="Check a parameter.")
@click.option("--sensor", metavar="SPEC", help="Check the journal's sensor.")
@click.option("--motion", metavar="4|8", help="Check the journal's motion model.")
@click.option(
    "--durable/--no-durable", default=None, help="Change the journal's durability (default: kept)."
)
def resume_cmd(
    journal_path: str,
    map_path: str | None,
    no_walls: bool,
    planner: str | None,
    params: tuple[str, ...],
    sensor: str | None,
    motion: str | None,
    durable: bool | None,
) -> None:
    """Resume the mission journalled in MISSION.db and go on with the robot over JSON lines,
    exactly as `gridcover drive` (docs/mission.md): readings already journalled are not
    asked for again; a move handed out but not confirmed is handed out again. Options given
    must agree with the journal (else a one-line error, exit 2, the file untouched)."""
    from gridcover.mission import Mission

    expect: dict[str, Any] = {}
    grid: Grid | None = None
    if map_path is not None:
        grid, _ = _load(map_path, None)
        expect["shape"] = grid.shape
        expect.update(_map_masks(grid, not no_walls))
    for key, value in (("planner", planner), ("sensor", sensor), ("motion", motion)):
        if value is not None:
            expect[key] = value
    if params:
        expect["params"] = _params(params)
    m = Mission.resume(journal_path, durable=durable, **expect)
    _drive_loop(m, _Robot(grid), resumed=True)


@cli.command("record", short_help="The mission record: what was scanned, when, what was found.")
@click.argument("journal_path", metavar="MISSION.db")
@click.option("--csv", "csv_out", metavar="FILE.csv", help="Write a row per cell of the area.")
@click.option("--geojson", "geojson_out", metavar="FILE.geojson", help="Write a point per cell.")
@click.option("--map", "map_path", metavar="MAP", help="Give the cells in the map's world frame.")
@click.option(
    "--rosbag",
    "rosbag_out",
    metavar="DIR",
    help="Write the mission as a ROS 2 bag (rosbag2, MCAP), stamped with the journal's times "
    "(docs/ros.md; needs gridcover[ros]).",
)
@click.option("--overwrite", is_flag=True, help="With --rosbag: replace a bag already in DIR.")
def record_cmd(
    journal_path: str,
    csv_out: str | None,
    geojson_out: str | None,
    map_path: str | None,
    rosbag_out: str | None,
    overwrite: bool,
) -> None:
    """Write the record of the mission journalled in MISSION.db (which is only read): every
    cell of the area scanned, with the time it was first read and from where; every obstacle
    found (the suspected mines) and every wall of the map; every cell not scanned, with the
    reason. In the map's world frame with --map (cells outside the area are left out).
    Prints a summary line."""
    import collections
    import csv
    import json
    from datetime import UTC, datetime

    import numpy as np

    from gridcover.grid import cell_id, cell_to_world
    from gridcover.mission import record

    _check_inputs(None, None, {"--csv": csv_out, "--geojson": geojson_out})
    if rosbag_out is None and overwrite:
        raise GridcoverError("--overwrite needs --rosbag DIR")
    if rosbag_out is not None:
        from gridcover.io.rosbag import check_rosbag_dir

        check_rosbag_dir(rosbag_out, overwrite=overwrite)
    m, rows = record(journal_path)
    frame = Grid(np.zeros(m.shape, np.uint8)) if map_path is None else _load(map_path, None)[0]
    if frame.shape != m.shape:
        raise GridcoverError(
            f"--map {map_path}: a {frame.height}x{frame.width} map, the mission is "
            f"{m.shape[0]}x{m.shape[1]}"
        )
    xy = cell_to_world([(r.row, r.col) for r in rows], frame) if rows else np.zeros((0, 2))
    w = m.shape[1]

    def when(t: float | None) -> str:
        if t is None:
            return ""
        return datetime.fromtimestamp(t, UTC).isoformat(timespec="milliseconds")

    table = []
    for r, (x, y) in zip(rows, xy.tolist(), strict=True):
        table.append(
            {
                "row": r.row,
                "col": r.col,
                "id": cell_id((r.row, r.col), w),
                "x": round(x, 6),
                "y": round(y, 6),
                "status": r.status,
                "source": r.source,
                "first_read": when(r.first_read),
                "read_from_row": "" if r.read_from is None else r.read_from[0],
                "read_from_col": "" if r.read_from is None else r.read_from[1],
                "reason": r.reason,
            }
        )
    if csv_out:
        with open(csv_out, "w", newline="", encoding="utf-8") as f:
            out = csv.DictWriter(f, fieldnames=list(table[0]) if table else ["row", "col"])
            out.writeheader()
            out.writerows(table)
    if geojson_out:
        features = [
            {
                "type": "Feature",
                "geometry": {"type": "Point", "coordinates": [t["x"], t["y"]]},
                "properties": {k: v for k, v in t.items() if k not in ("x", "y")},
            }
            for t in table
        ]
        with open(geojson_out, "w", encoding="utf-8") as f:
            json.dump({"type": "FeatureCollection", "features": features}, f)
            f.write("\n")
    if rosbag_out:
        from gridcover.io.rosbag import write_mission_rosbag
        from gridcover.journal import read as read_journal

        in_area = np.zeros(m.shape, bool)
        walls = np.zeros(m.shape, bool)
        for r in rows:
            in_area[r.row, r.col] = True
            walls[r.row, r.col] = r.source == "map"
        bag = write_mission_rosbag(
            rosbag_out,
            m.path,
            read_journal(journal_path).events,
            m.shape,
            grid=None if map_path is None else frame,
            outside=~in_area,
            walls=walls,
            overwrite=overwrite,
        )
        click.echo(bag.describe())
    counts = collections.Counter(r.status for r in rows)
    state = "done" if m.done else "not finished"
    click.echo(
        f"{journal_path}: mission {state}, {m.moves:,} moves; {counts['scanned']:,} cells "
        f"scanned free, {counts['obstacle']:,} obstacles (found or on the map), "
        f"{counts['unscanned']:,} not scanned"
    )


if __name__ == "__main__":
    main()
