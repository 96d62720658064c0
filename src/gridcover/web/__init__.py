"""TRACC-Sim in the browser: ``gridcover sim`` (``docs/sim.md``).

A local Starlette app served by uvicorn: a field editor, runs of any registered planner,
step-by-step playback on a canvas with the traversal log, metrics, comparison of two
planners, and exports. It consumes the library's public API, ``io``, ``generate``,
``scenarios`` and ``result``; nothing in gridcover imports it.
"""

from __future__ import annotations

import socket
import threading
import webbrowser

from gridcover.errors import GridcoverError
from gridcover.grid import Grid
from gridcover.web.app import Limits, create_app

__all__ = ["Limits", "create_app", "serve"]


def serve(
    grid: Grid | None = None,
    host: str = "127.0.0.1",
    port: int = 8765,
    open_browser: bool = True,
    limits: Limits | None = None,
    announce: bool = True,
) -> None:
    """Serve the simulator on ``host:port`` until interrupted (loopback by default)."""
    import uvicorn

    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
    except OSError as e:
        sock.close()
        raise GridcoverError(f"cannot listen on {host}:{port}: {e.strerror or e}") from None
    sock.listen(1024)  # a burst of connections waits here rather than being reset
    sock.set_inheritable(True)
    real_port = sock.getsockname()[1]
    shown = f"[{host}]" if family == socket.AF_INET6 else host
    url = f"http://{shown}:{real_port}/"
    app = create_app(grid, limits)
    config = uvicorn.Config(
        app,
        log_level="warning",
        timeout_keep_alive=5,
        limit_concurrency=512,  # past this uvicorn answers 503; runs are bounded far below
        server_header=False,
    )
    server = uvicorn.Server(config)
    if announce:
        print(f"gridcover sim: serving on {url} (Ctrl+C to stop)", flush=True)
    if open_browser:
        threading.Timer(1.0, webbrowser.open, args=(url,)).start()
    server.run(sockets=[sock])
