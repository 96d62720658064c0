"""`gridcover sim` under load: a burst of 200 concurrent runs and page loads on loopback.

The real server (``python -m gridcover sim``, uvicorn on a free loopback port) is started,
waited for until ``/api/health`` says its workers have compiled every planner (a generous
bound: a cold numba cache takes a minute), and then hit with 200 requests at once. Every
answer must be a 200 or a 429 (with ``Retry-After`` and a JSON message), never a 5xx or a
dropped connection; the runs admitted at once stay within the server's own bound; the
server's memory stays bounded; and afterwards a normal run is answered. The figures are
printed (``pytest -s``) and recorded in docs/sim.md.
"""

from __future__ import annotations

import asyncio
import base64
import json
import threading
import time
import urllib.error
import urllib.request
from collections import Counter
from pathlib import Path
from typing import Any

import httpx
import numpy as np
import pytest

import gridcover.generate
from sim_server import running_server

Body = dict[str, Any] | None
REQUESTS = 200
RUN_SHARE = 3 / 5  # 120 runs, 80 page and asset loads
PLANNERS = ("tracc", "tracc-plus", "boustrophedon", "spiral-stc", "ccdstar", "lsp")
PAGES = ("/", "/static/sim.js", "/static/sim.css", "/static/icon.svg", "/api/meta")
READY_WITHIN = 300.0  # s: the workers' compilation on a cold cache, not what is tested
BURST_WITHIN = 120.0  # s: a hang detector, far above the burst's few seconds
MAX_SERVER_RSS = 600 << 20  # bytes: the server process (it runs no planner itself)


def _rss(pid: int) -> int:
    """The resident set of process ``pid`` in bytes (0 once it is gone)."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


def _children(pid: int) -> list[int]:
    try:
        text = Path(f"/proc/{pid}/task/{pid}/children").read_text()
    except OSError:
        return []
    return [int(x) for x in text.split()]


def _get(url: str, timeout: float = 2.0) -> Any:
    with urllib.request.urlopen(url, timeout=timeout) as r:
        return json.loads(r.read())


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Any:
    log_path = tmp_path_factory.mktemp("simload") / "server.log"
    with running_server(log_path, READY_WITHIN) as (url, pid):
        yield url, pid


def _field(seed: int) -> dict[str, Any]:
    g = gridcover.generate.random_field(40, 50, seed=seed)
    return {
        "name": f"load-{seed}",
        "height": g.height,
        "width": g.width,
        "cells": base64.b64encode(np.ascontiguousarray(g.cells).tobytes()).decode(),
        "start": [int(x) for x in g.default_start()],
    }


def _requests() -> list[tuple[str, str, Body]]:
    """The burst: runs of several planners on a few small fields, interleaved with loads of
    the page, its assets and /api/meta."""
    fields = [_field(seed) for seed in range(4)]
    out: list[tuple[str, str, Body]] = []
    n_runs = int(REQUESTS * RUN_SHARE)
    for i in range(REQUESTS):
        if i % 5 < 3 and sum(1 for m, _, _ in out if m == "POST") < n_runs:
            body = {"field": fields[i % 4], "planner": PLANNERS[i % len(PLANNERS)]}
            out.append(("POST", "/api/run", body))
        else:
            out.append(("GET", PAGES[i % len(PAGES)], None))
    return out


async def _burst(url: str, reqs: list[tuple[str, str, Body]]) -> list[Any]:
    limits = httpx.Limits(max_connections=REQUESTS, max_keepalive_connections=0)
    timeout = httpx.Timeout(BURST_WITHIN)
    async with httpx.AsyncClient(base_url=url, limits=limits, timeout=timeout) as client:

        async def one(method: str, path: str, body: Body) -> object:
            try:
                return await client.request(method, path, json=body)
            except httpx.HTTPError as e:  # a dropped or refused connection
                return e

        return await asyncio.wait_for(
            asyncio.gather(*(one(*r) for r in reqs)), timeout=BURST_WITHIN
        )


def test_a_burst_of_200_requests_is_answered_200_or_429_within_bounds(
    server: tuple[str, int],
) -> None:
    url, pid = server
    health = _get(url + "/api/health")
    bound = health["max_admitted"]
    assert bound == health["workers"] + _get(url + "/api/meta")["limits"]["max_waiting_runs"]
    refused_before = health["refused"]

    rss_before = _rss(pid)
    peak = {"server": rss_before, "all": 0}
    stop = threading.Event()

    def sample() -> None:
        while not stop.is_set():
            peak["server"] = max(peak["server"], _rss(pid))
            total = _rss(pid) + sum(_rss(c) for c in _children(pid))
            peak["all"] = max(peak["all"], total)
            time.sleep(0.02)

    sampler = threading.Thread(target=sample, daemon=True)
    sampler.start()
    reqs = _requests()
    t0 = time.monotonic()
    try:
        answers = asyncio.run(_burst(url, reqs))
    finally:
        took = time.monotonic() - t0
        stop.set()
        sampler.join(5)

    dropped = [(r, a) for r, a in zip(reqs, answers, strict=True) if isinstance(a, Exception)]
    assert not dropped, dropped[:3]
    statuses = Counter(
        (r[1] == "/api/run", a.status_code) for r, a in zip(reqs, answers, strict=True)
    )
    bad = {k: v for k, v in statuses.items() if k[1] not in (200, 429)}
    assert not bad, (bad, [a.text for a in answers if a.status_code not in (200, 429)][:3])
    assert statuses[(False, 429)] == 0, statuses  # only runs are ever refused as busy

    runs_ok: dict[str, set[str]] = {}
    n429 = 0
    for (_method, path, body), a in zip(reqs, answers, strict=True):
        if a.status_code == 429:
            n429 += 1
            assert int(a.headers["retry-after"]) >= 1
            msg = a.json()
            assert set(msg) == {"error"} and "waiting" in msg["error"], msg
        elif path == "/api/run":
            out = a.json()
            assert base64.b64decode(out["path"]), out["meta"]
            assert body is not None
            key = json.dumps([body["field"]["name"], body["planner"]])
            runs_ok.setdefault(key, set()).add(out["path"])
    # identical requests got identical runs, however loaded the server was
    assert all(len(v) == 1 for v in runs_ok.values()), {k: len(v) for k, v in runs_ok.items()}

    after = _get(url + "/api/health")
    assert after["peak_admitted"] <= bound, after
    assert after["refused"] - refused_before == n429, after
    assert after["running"] == 0 and after["waiting"] == 0, after
    assert after["compiles"] == 0, after  # ready meant warm: no run waited for a compilation
    assert peak["server"] < MAX_SERVER_RSS, peak

    # and afterwards a normal run is answered
    r = httpx.post(url + "/api/run", json={"field": _field(0)}, timeout=60)
    assert r.status_code == 200 and r.json()["meta"]["planner"] == "tracc"
    with urllib.request.urlopen(url + "/", timeout=5) as page:
        assert page.status == 200

    n200 = sum(v for (_, code), v in statuses.items() if code == 200)
    print(
        f"\nsim load: {len(reqs)} requests ({sum(1 for r in reqs if r[1] == '/api/run')} runs)"
        f" in {took:.2f} s: {n200} x 200, {n429} x 429 "
        f"(runs: {statuses[(True, 200)]} x 200, {statuses[(True, 429)]} x 429); "
        f"peak admitted {after['peak_admitted']} of {bound}; "
        f"server RSS {rss_before / 2**20:.0f} MiB before, max {peak['server'] / 2**20:.0f}, "
        f"after {_rss(pid) / 2**20:.0f}; "
        f"with its workers max {peak['all'] / 2**20:.0f} MiB"
    )
