"""The pictures of docs/bench.md: a bench on a Dask cluster, its dashboard, its output.

    PYTHONPATH=/path/to/bokeh python benchmarks/bench_dask_figures.py [OUT_DIR]

Starts a ``distributed.LocalCluster`` (2 worker processes, 1 thread each, the dashboard on
port 8790: it needs ``bokeh>=3.1``, which gridcover does not depend on — install it where
``PYTHONPATH`` finds it, e.g. ``pip install --target /tmp/bokeh --no-deps 'bokeh>=3.1'
pandas xyzservices pytz tzdata``), runs the real ``gridcover bench ... --scheduler ADDRESS``
in a subprocess over the shared MovingAI maps, takes a picture of the dashboard's
``/status`` page with chromium (playwright) while the runs go, and copies the bench's
``moves_vs_bound.png`` and one map's picture to ``docs/figures/bench-*.png``. Prints the
command, its output and how long it took, for docs/bench.md.
"""

from __future__ import annotations

import csv
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FIGURES = ROOT / "docs" / "figures"
MAPS = ROOT.parent / "shared" / "maps" / "movingai"
PLANNERS = "tracc,tracc-plus,boustrophedon,bsa,spiral-stc-full,lsp"
CHROMIUM = "/usr/bin/chromium"
DASHBOARD_PORT = 8790
SHOT_AFTER_ROWS = 120  # the dashboard's picture once this many rows are in results.csv


def _rows(csv_path: Path) -> int:
    if not csv_path.exists():
        return 0
    with open(csv_path, newline="") as f:
        return sum(1 for _ in csv.reader(f)) - 1


def _shoot(url: str, out: Path) -> None:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox", "--disable-gpu"])
        page = b.new_page(viewport={"width": 1400, "height": 860})
        page.goto(url)
        page.wait_for_timeout(4000)  # bokeh draws from its websocket: a few updates
        page.screenshot(path=str(out))
        b.close()


def main() -> None:
    from distributed import Client, LocalCluster

    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("/tmp/gridcover-bench-dask")
    shutil.rmtree(out, ignore_errors=True)
    with (
        LocalCluster(
            n_workers=2,
            processes=True,
            threads_per_worker=1,
            dashboard_address=f"127.0.0.1:{DASHBOARD_PORT}",
        ) as cluster,
        Client(cluster) as client,
    ):
        address = cluster.scheduler_address
        cmd = [
            str(Path(sys.executable).parent / "gridcover"),
            "bench",
            str(MAPS),
            "--planners",
            PLANNERS,
            "--scheduler",
            address,
            "--out",
            str(out),
        ]
        print("$", " ".join(cmd).replace(str(ROOT.parent), ".."), flush=True)
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        while proc.poll() is None and _rows(out / "results.csv") < SHOT_AFTER_ROWS:
            time.sleep(0.2)
        if proc.poll() is None:
            _shoot(f"{cluster.dashboard_link}", FIGURES / "bench-dask-dashboard.png")
        else:
            print("the bench ended before the dashboard's picture: no picture", flush=True)
        stdout, stderr = proc.communicate()
        took = time.perf_counter() - t0
        print(stdout.strip(), stderr.strip(), f"[{took:.0f} s, exit {proc.returncode}]", sep="\n")
        print("workers:", len(client.scheduler_info()["workers"]))
    shutil.copy(out / "moves_vs_bound.png", FIGURES / "bench-dask-moves.png")
    pictures = sorted((out / "paths").glob("*.png"))
    pick = next((p for p in pictures if "maze" in p.name), pictures[0])
    shutil.copy(pick, FIGURES / "bench-dask-map.png")
    print("rows:", _rows(out / "results.csv"), "map picture:", pick.name)


if __name__ == "__main__":
    main()
