"""A real `gridcover sim` server for the simulator's tests: started on a free loopback
port, waited for until its workers have compiled every planner (`/api/health` says
`ready`), stopped afterwards. Shared by tests/test_sim_e2e.py and tests/test_sim_load.py."""

from __future__ import annotations

import contextlib
import json
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from collections.abc import Iterator
from pathlib import Path

import pytest


@contextlib.contextmanager
def running_server(log_path: Path, ready_within: float) -> Iterator[tuple[str, int]]:
    """``(base URL without a trailing slash, server pid)`` of a `gridcover sim` whose
    workers are ready; a server that exits or is not ready within ``ready_within`` seconds
    fails the test (its log in the message)."""
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    log = open(log_path, "wb")  # noqa: SIM115 - closed below, after the server
    proc = subprocess.Popen(
        [sys.executable, "-m", "gridcover", "sim", "--port", str(port), "--no-browser"],
        stdout=log,
        stderr=subprocess.STDOUT,
    )
    url = f"http://127.0.0.1:{port}"
    try:
        # the workers compile every planner's kernels first (a minute on a cold numba cache):
        # wait for /api/health to say so, so that the tests' own time-outs count only runs
        t0 = time.monotonic()
        while True:
            try:
                with urllib.request.urlopen(url + "/api/health", timeout=2) as r:
                    if json.loads(r.read())["ready"]:
                        break
            except (urllib.error.URLError, OSError):
                pass
            if proc.poll() is not None:
                pytest.fail(f"gridcover sim exited: {log_path.read_text()}")
            if time.monotonic() - t0 > ready_within:
                pytest.fail(f"gridcover sim's workers were not ready in {ready_within:g} s")
            time.sleep(0.1)
        yield url, proc.pid
    finally:
        proc.terminate()
        try:
            proc.wait(15)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(5)
        log.close()
