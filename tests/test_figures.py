"""Figures are drawn for small grids (detailed) and large ones (rasterised)."""

from __future__ import annotations

import numpy as np
from PIL import Image

import gridcover
from gridcover.viz import plot_result


def test_small_figure(tmp_path):
    r = gridcover.cover(gridcover.get_scenario("paper-fig4").grid())
    f = tmp_path / "fig4.png"
    plot_result(r, f)
    with Image.open(f) as im:
        assert im.width > 600 and im.height > 600
        px = np.asarray(im.convert("RGB")).reshape(-1, 3)
    # the flow path's blue and the diverted path's green are both drawn
    assert ((px[:, 2] > 180) & (px[:, 0] < 60)).any()
    assert ((px[:, 1] > 130) & (px[:, 0] < 60) & (px[:, 2] < 90)).any()


def test_large_figure_is_rasterised(tmp_path):
    rng = np.random.default_rng(0)
    g = rng.random((300, 400)) < 0.2
    g[0, 0] = False
    r = gridcover.cover(g, start=(0, 0))
    f = tmp_path / "big.png"
    plot_result(r, f)
    with Image.open(f) as im:
        assert im.width > 500
