"""The simulator's web app (Starlette): the page, its assets, and a small JSON API.

Endpoints (``docs/sim.md``):

* ``GET /`` — the page; ``GET /static/…`` — its script and style (from the package).
* ``GET /api/health`` — ``{"ready": …}``: true once every worker has compiled every
  planner's kernels (10-60 s after a start on a cold numba cache); the run counters.
* ``GET /api/meta`` — planners with their declared parameters, scenarios, generators,
  limits, and the field given on the command line.
* ``GET /api/scenario/{name}`` — a built-in field.
* ``POST /api/generate`` — ``{"kind", "height", "width", "seed", ...}`` → a field.
* ``POST /api/upload`` — multipart ``files`` (a map, or a ROS YAML with its image) → a field.
* ``POST /api/run`` — ``{"field", "planner", "params", "sensor"?, "motion"?, "budget"?}`` →
  the run, compact, with the sensor's footprint (offsets and line-of-sight rays).
* ``POST /api/result`` — the same request → the ``gridcover.result/1`` JSON, as a download.

A field travels as ``{"name", "height", "width", "cells", "start"}`` with ``cells`` the
row-major ``uint8`` cell values (0 free, 1 obstacle, 2 outside) in base64, ``start``
``[row, col]``. A run's path, step kinds and cell lists travel as base64 little-endian
``int32`` flat indices ``row * width + col`` (``uint8`` for the kinds).

Every refusal is a 4xx with ``{"error": "<one line>"}``; a run refused because
``max_waiting_runs`` runs already wait for the workers is a 429 with a ``Retry-After``
header. The server process never runs a
planner itself (see :mod:`gridcover.web.runner`).
"""

from __future__ import annotations

import base64
import binascii
import functools
import json
import warnings
from collections.abc import AsyncIterator, Awaitable, Callable, MutableMapping
from contextlib import asynccontextmanager
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import anyio.to_thread
import numpy as np
from starlette.applications import Starlette
from starlette.datastructures import UploadFile
from starlette.exceptions import HTTPException
from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse, Response
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from gridcover.errors import GridcoverError, MapTooLargeError
from gridcover.grid import OUTSIDE, Grid
from gridcover.web.runner import RunBusyError, RunFailedError, RunPool, RunTimeoutError

__all__ = ["STATIC", "Limits", "create_app", "field_json"]

STATIC = Path(__file__).parent / "static"
_CSP = (
    "default-src 'self'; img-src 'self' data: blob:; style-src 'self'; script-src 'self'; "
    "connect-src 'self'; object-src 'none'; base-uri 'none'; frame-ancestors 'none'"
)

Scope = MutableMapping[str, Any]
Message = MutableMapping[str, Any]
Receive = Callable[[], Awaitable[Message]]
Send = Callable[[Message], Awaitable[None]]
ASGIApp = Callable[[Scope, Receive, Send], Awaitable[None]]


@dataclass(frozen=True)
class Limits:
    """What the server accepts; a request past any of these gets a 4xx."""

    max_body_bytes: int = 32 << 20  #: any request body (uploads included)
    max_upload_files: int = 4  #: files in one upload (a ROS YAML and its image: 2)
    max_cells: int = 4_000_000  #: cells of a field (2000 x 2000)
    max_image_pixels: int = 64_000_000  #: pixels of an uploaded image, before coarsening
    run_timeout: float = 30.0  #: seconds a run may take before it is stopped
    max_waiting_runs: int = 16  #: runs that may wait for a worker at once
    workers: int = 2  #: worker processes running planners


class ApiError(Exception):
    """A refusal: an HTTP status and a one-line message."""

    def __init__(self, status: int, message: str) -> None:
        super().__init__(message)
        self.status = status
        self.message = message


class _BodyTooLarge(Exception):
    pass


class _LimitBody:
    """ASGI middleware: refuse request bodies over ``limit`` bytes (413), declared or not."""

    def __init__(self, app: ASGIApp, limit: int) -> None:
        self.app = app
        self.limit = limit

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        for k, v in scope.get("headers", []):
            if k == b"content-length":
                try:
                    declared = int(v)
                except ValueError:
                    await _error(400, "bad Content-Length header")(scope, receive, send)
                    return
                if declared > self.limit:
                    await _too_large(self.limit)(scope, receive, send)
                    return
        seen = 0

        async def counted() -> Message:
            nonlocal seen
            msg = await receive()
            if msg["type"] == "http.request":
                seen += len(msg.get("body", b""))
                if seen > self.limit:
                    raise _BodyTooLarge
            return msg

        started = False

        async def tracked(msg: Message) -> None:
            nonlocal started
            if msg["type"] == "http.response.start":
                started = True
            await send(msg)

        try:
            await self.app(scope, counted, tracked)
        except _BodyTooLarge:
            if not started:
                await _too_large(self.limit)(scope, receive, send)


def _error(status: int, message: str) -> JSONResponse:
    return JSONResponse({"error": message}, status_code=status)


def _too_large(limit: int) -> JSONResponse:
    return _error(413, f"request body over the {limit // (1 << 20)} MiB limit")


def field_json(grid: Grid, name: str | None = None) -> dict[str, Any]:
    """A grid as the API's field object, with the grid's default start."""
    s = grid.default_start()
    out: dict[str, Any] = {
        "name": name or grid.name,
        "height": grid.height,
        "width": grid.width,
        "cells": base64.b64encode(np.ascontiguousarray(grid.cells).tobytes()).decode("ascii"),
        "start": [int(s[0]), int(s[1])],
    }
    if grid.resolution is not None:
        out["resolution"] = grid.resolution
        out["origin"] = list(grid.origin or ())
    return out


def _int(obj: dict[str, Any], key: str, low: int, high: int, default: int | None = None) -> int:
    v = obj.get(key, default)
    if isinstance(v, bool) or not isinstance(v, int):
        raise ApiError(400, f"{key} must be an integer, got {json.dumps(v)}")
    if not low <= v <= high:
        raise ApiError(400, f"{key} = {v} must lie in [{low}, {high}]")
    return v


def _check_cells(h: int, w: int, limits: Limits) -> None:
    if h * w > limits.max_cells:
        raise ApiError(
            413, f"{h}x{w} = {h * w} cells is over the limit of {limits.max_cells} cells"
        )


def _parse_field(obj: Any, limits: Limits) -> tuple[Grid, tuple[int, int]]:
    if not isinstance(obj, dict):
        raise ApiError(400, "field must be an object with height, width, cells and start")
    h = _int(obj, "height", 1, limits.max_cells)
    w = _int(obj, "width", 1, limits.max_cells)
    _check_cells(h, w, limits)
    cells = obj.get("cells")
    if not isinstance(cells, str):
        raise ApiError(400, "field.cells must be a base64 string of height*width bytes")
    try:
        raw = base64.b64decode(cells, validate=True)
    except (binascii.Error, ValueError):
        raise ApiError(400, "field.cells is not valid base64") from None
    if len(raw) != h * w:
        raise ApiError(400, f"field.cells has {len(raw)} bytes, expected {h}*{w} = {h * w}")
    a = np.frombuffer(raw, np.uint8).reshape(h, w)
    if int(a.max()) > OUTSIDE:
        raise ApiError(400, "field.cells values must be 0 (free), 1 (obstacle) or 2 (outside)")
    name = obj.get("name", "<sim>")
    grid = Grid(a, name=str(name)[:200] if name is not None else "<sim>")
    st = obj.get("start")
    if st is None:
        start = grid.default_start()
    else:
        if (
            not isinstance(st, list)
            or len(st) != 2
            or not all(isinstance(x, int) and not isinstance(x, bool) for x in st)
        ):
            raise ApiError(400, "field.start must be [row, col] integers")
        start = grid.check_start((st[0], st[1]))
    return grid, start


async def _json_body(request: Request) -> dict[str, Any]:
    raw = await request.body()
    if not raw:
        raise ApiError(400, "empty request body; expected a JSON object")
    try:
        obj = json.loads(raw)
    except (ValueError, RecursionError) as e:
        raise ApiError(400, f"malformed JSON: {e}") from None
    if not isinstance(obj, dict):
        raise ApiError(400, "the request body must be a JSON object")
    return obj


def _planner_json() -> list[dict[str, Any]]:
    """The registry for the page: each planner's :meth:`PlannerSpec.to_dict`, plus the sensor
    kinds and motion models it runs with (the page offers only those)."""
    from gridcover.planners import PLANNERS

    out = []
    for spec in PLANNERS.values():
        d = spec.to_dict()  # it lists them itself; the page relies on them
        d.setdefault("sensors", list(spec.sensors))
        d.setdefault("motions", [int(m) for m in getattr(spec, "motions", (4,))])
        out.append(d)
    return out


def _check_sensor(spec: Any, value: Any) -> Any:
    """The run's :class:`~gridcover.sensors.Sensor` (through the planner's own check: a bad
    spec, or a kind the planner does not run with, is a one-line 400)."""
    if value is not None and not isinstance(value, str):
        raise ApiError(
            400,
            f"sensor must be a spec such as cross, square:2 or disc:3:los, got {json.dumps(value)}",
        )
    return spec.check_sensor(value)


def _check_motion(spec: Any, body: dict[str, Any]) -> int:
    """The run's motion model, 4 or 8, one the planner declares."""
    m = body.get("motion", 4)
    if isinstance(m, bool) or m not in (4, 8):
        raise ApiError(400, f"motion must be 4 or 8, got {json.dumps(m)}")
    check = getattr(spec, "check_motion", None)
    if check is not None:
        check(m)  # the library's own one-line refusal
    motions = tuple(getattr(spec, "motions", (4,)))
    if m not in motions:
        raise ApiError(
            400,
            f"planner {spec.name} does not run with motion {m} "
            f"(it supports: {', '.join(map(str, motions))})",
        )
    return int(m)


@functools.lru_cache(maxsize=64)
def footprint_json(sensor: Any) -> dict[str, Any]:
    """A sensor's footprint for the page: its canonical ``name``, ``los``, the ``offsets``
    ``[[drow, dcol], …]`` (the agent's cell first) and, for line of sight, each offset's ray
    — the offsets ``ray_cells[ray_ptr[q]:ray_ptr[q + 1]]`` that block it when an obstacle
    (:meth:`gridcover.sensors.Sensor.rays`)."""
    ptr, cells = sensor.rays if sensor.los else (None, None)
    return {
        "name": sensor.name,
        "los": bool(sensor.los),
        "offsets": sensor.offsets.tolist(),
        "ray_ptr": ptr.tolist() if ptr is not None else None,
        "ray_cells": cells.tolist() if cells is not None else None,
    }


def create_app(
    initial: Grid | None = None,
    limits: Limits | None = None,
    pool: RunPool | None = None,
) -> Starlette:
    """The simulator app. ``initial`` is the field the page opens with (the CLI's MAP);
    ``pool`` runs the planners (default: a :class:`RunPool` started with the app)."""
    lim = limits or Limits()
    own_pool = pool is None
    runs = pool or RunPool(
        workers=lim.workers, timeout=lim.run_timeout, max_waiting=lim.max_waiting_runs
    )
    initial_json = field_json(initial) if initial is not None else None

    async def index(request: Request) -> Response:
        return FileResponse(STATIC / "index.html", media_type="text/html")

    async def meta(request: Request) -> Response:
        from gridcover.generate import GENERATORS
        from gridcover.scenarios import SCENARIOS

        return JSONResponse(
            {
                "version": _version(),
                "planners": _planner_json(),
                "scenarios": [{"name": s.name, "title": s.title} for s in SCENARIOS.values()],
                "generators": list(GENERATORS),
                "limits": asdict(lim),
                "initial": initial_json,
            }
        )

    async def health(request: Request) -> Response:
        return JSONResponse(runs.status())

    async def scenario(request: Request) -> Response:
        from gridcover.scenarios import get_scenario

        s = get_scenario(str(request.path_params["name"]))
        out = field_json(s.grid())
        out["title"] = s.title
        out["notes"] = s.notes
        return JSONResponse(out)

    async def generate(request: Request) -> Response:
        from gridcover.generate import GENERATORS

        body = await _json_body(request)
        kind = body.get("kind")
        if kind not in GENERATORS:
            raise ApiError(
                400, f"kind must be one of {', '.join(GENERATORS)}, got {json.dumps(kind)}"
            )
        h = _int(body, "height", 1, lim.max_cells)
        w = _int(body, "width", 1, lim.max_cells)
        _check_cells(h, w, lim)
        seed = _int(body, "seed", 0, 2**32 - 1, 0)
        kwargs: dict[str, Any] = {}
        if kind == "random" and "density" in body:
            d = body["density"]
            if isinstance(d, bool) or not isinstance(d, (int, float)):
                raise ApiError(400, "density must be a number in [0, 1)")
            kwargs["density"] = float(d)
        gen = GENERATORS[str(kind)]

        def make() -> Grid:
            return gen(h, w, seed=seed, **kwargs)

        grid = await anyio.to_thread.run_sync(make)
        return JSONResponse(field_json(grid))

    async def upload(request: Request) -> Response:
        try:
            form = await request.form(
                max_files=lim.max_upload_files, max_fields=8, max_part_size=lim.max_body_bytes
            )
        except HTTPException as e:
            raise ApiError(400, f"bad upload: {e.detail}") from None
        except _BodyTooLarge:
            raise
        except Exception as e:  # python-multipart's errors vary
            raise ApiError(400, f"bad upload: not a readable multipart form ({e})") from None
        try:
            files = [f for f in form.getlist("files") if isinstance(f, UploadFile)]
            if not files:
                raise ApiError(400, "upload the map as multipart field 'files'")
            cp_raw = form.get("cell_pixels")
            cell_pixels: int | None = None
            if isinstance(cp_raw, str) and cp_raw.strip():
                try:
                    cell_pixels = int(cp_raw)
                except ValueError:
                    raise ApiError(400, "cell_pixels must be an integer") from None
                if not 1 <= cell_pixels <= 1000:
                    raise ApiError(400, "cell_pixels must lie in [1, 1000]")
            blobs: dict[str, bytes] = {}
            for f in files:
                name = Path(f.filename or "").name  # load_files checks the name itself
                if name in blobs:
                    raise ApiError(400, f"file {name} uploaded twice")
                blobs[name] = await f.read()
        finally:
            await form.close()
        grid, main = await anyio.to_thread.run_sync(_load_upload, blobs, cell_pixels, lim)
        return JSONResponse(field_json(grid, name=main))

    async def run(request: Request) -> Response:
        job = await _job(request, "run")
        footprint = job.pop("footprint")
        out = await anyio.to_thread.run_sync(runs.run, job)

        def b64(b: bytes) -> str:
            return base64.b64encode(b).decode("ascii")

        return JSONResponse(
            {
                "meta": out["meta"],
                "footprint": footprint,
                "path": b64(out["path"]),
                "kinds": b64(out["kinds"]),
                "obstacles_found": b64(out["obstacles_found"]),
                "unsensed": b64(out["unsensed"]),
                "blocked": b64(out["blocked"]),
            }
        )

    async def result(request: Request) -> Response:
        job = await _job(request, "json")
        job.pop("footprint", None)
        text = await anyio.to_thread.run_sync(runs.run, job)
        return Response(
            text,
            media_type="application/json",
            headers={"Content-Disposition": 'attachment; filename="gridcover-result.json"'},
        )

    async def _job(request: Request, op: str) -> dict[str, Any]:
        from gridcover.planners import get_planner

        body = await _json_body(request)
        unknown = set(body) - {"field", "planner", "params", "sensor", "motion", "budget"}
        if unknown:
            raise ApiError(400, f"unknown field(s) in the request: {', '.join(sorted(unknown))}")
        grid, start = _parse_field(body.get("field"), lim)
        planner = body.get("planner", "tracc")
        if not isinstance(planner, str):
            raise ApiError(400, "planner must be a name (see /api/meta)")
        spec = get_planner(planner)
        params = body.get("params", {})
        if not isinstance(params, dict):
            raise ApiError(400, "params must be an object of NAME: VALUE")
        values = spec.resolve_params(params)
        sensor = _check_sensor(spec, body.get("sensor")).capped(grid.height, grid.width)
        motion = _check_motion(spec, body)
        budget = body.get("budget")
        if budget is not None:
            budget = _int(body, "budget", 0, 2**31 - 1)
        return {
            "op": op,
            "height": grid.height,
            "width": grid.width,
            "cells": np.ascontiguousarray(grid.cells).tobytes(),
            "start": list(start),
            "name": grid.name,
            "planner": spec.name,
            "params": values,
            "sensor": sensor.name,
            "motion": motion,
            "budget": budget,
            "footprint": footprint_json(sensor) if op == "run" else None,
        }

    async def on_api_error(request: Request, exc: Exception) -> Response:
        assert isinstance(exc, ApiError)
        return _error(exc.status, exc.message)

    async def on_user_error(request: Request, exc: Exception) -> Response:
        status = 404 if type(exc).__name__ == "UnknownScenarioError" else 400
        return _error(status, str(exc))

    async def on_http(request: Request, exc: Exception) -> Response:
        assert isinstance(exc, HTTPException)
        return _error(exc.status_code, str(exc.detail))

    async def on_timeout(request: Request, exc: Exception) -> Response:
        return _error(422, str(exc))

    async def on_busy(request: Request, exc: Exception) -> Response:
        retry = getattr(exc, "retry_after", 1)
        return JSONResponse(
            {"error": str(exc)}, status_code=429, headers={"Retry-After": str(int(retry))}
        )

    async def on_failed(request: Request, exc: Exception) -> Response:
        return _error(500, str(exc))

    async def on_crash(request: Request, exc: Exception) -> Response:
        return _error(500, f"internal error: {type(exc).__name__}: {exc}")

    @asynccontextmanager
    async def lifespan(app: Starlette) -> AsyncIterator[None]:
        if own_pool:
            runs.start()
        try:
            yield
        finally:
            if own_pool:
                runs.close()

    app = Starlette(
        routes=[
            Route("/", index),
            Route("/api/meta", meta),
            Route("/api/health", health),
            Route("/api/scenario/{name}", scenario),
            Route("/api/generate", generate, methods=["POST"]),
            Route("/api/upload", upload, methods=["POST"]),
            Route("/api/run", run, methods=["POST"]),
            Route("/api/result", result, methods=["POST"]),
            Mount("/static", app=StaticFiles(directory=STATIC), name="static"),
        ],
        exception_handlers={
            ApiError: on_api_error,
            GridcoverError: on_user_error,
            HTTPException: on_http,
            RunTimeoutError: on_timeout,
            RunBusyError: on_busy,
            RunFailedError: on_failed,
            Exception: on_crash,
        },
        lifespan=lifespan,
    )
    app.add_middleware(_Headers)
    app.add_middleware(_LimitBody, limit=lim.max_body_bytes)
    return app


class _Headers:
    """ASGI middleware: a strict Content-Security-Policy (the page loads nothing from
    elsewhere) and no MIME sniffing."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return

        async def with_headers(msg: Message) -> None:
            if msg["type"] == "http.response.start":
                headers = list(msg.get("headers", []))
                headers.append((b"content-security-policy", _CSP.encode()))
                headers.append((b"x-content-type-options", b"nosniff"))
                headers.append((b"cache-control", b"no-store"))
                msg["headers"] = headers
            await send(msg)

        await self.app(scope, receive, with_headers)


def _version() -> str:
    from gridcover import __version__

    return __version__


def _load_upload(blobs: dict[str, bytes], cell_pixels: int | None, lim: Limits) -> tuple[Grid, str]:
    """Read the uploaded files (:func:`gridcover.io.load_files`) within the limits: a map
    over them is a 413, any other refusal a 400."""
    from gridcover.io import load_files

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            return load_files(
                blobs,
                cell_pixels=cell_pixels,
                max_pixels=lim.max_image_pixels,
                max_cells=lim.max_cells,
            )
        except MapTooLargeError as e:
            raise ApiError(413, str(e)) from None
        except GridcoverError as e:
            raise ApiError(400, str(e)) from None
