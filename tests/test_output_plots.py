"""Edge labels above the plots stay readable with many edges (thinned or rotated, never
overlapping on screen)."""

from __future__ import annotations

from types import SimpleNamespace

import matplotlib.pyplot as plt
import numpy as np
import pytest

from rmp.output.plots import costmap_figure, deviation_figure


def synthetic_costmap(n_edges: int, rows_per_edge: int = 20):
    """A cost map of ``n_edges`` edges, l = 100, with the structure the plots read."""
    n = n_edges * rows_per_edge
    k = np.linspace(0.0, 100.0 * n_edges, n)
    edge = np.minimum((k // 100.0).astype(int), n_edges - 1)
    a = np.arange(-30.0, 31.0, 1.0)
    cost = 0.1 + np.abs(np.sin(k[:, None] / 50.0 + a[None, :] / 20.0))
    return SimpleNamespace(
        k=k,
        dalpha_deg=a,
        cost_mm=cost,
        valid=np.ones_like(cost, bool),
        edge=edge,
        junction_rows=np.flatnonzero(np.diff(edge) != 0),
    )


def _label_boxes(fig):
    """Screen boxes of the visible texts above the axes (the edge labels), left to right."""
    renderer = fig.canvas.get_renderer()
    boxes = []
    for ax in fig.axes:
        top = ax.get_window_extent(renderer).y1
        for t in ax.texts:
            if t.get_visible() and t.get_text().startswith("edge"):
                bb = t.get_window_extent(renderer)
                assert bb.y0 >= top - 1.0, "edge labels sit above the axes"
                boxes.append(bb)
    return sorted(boxes, key=lambda b: b.x0)


def _figures(n_edges: int):
    cm = synthetic_costmap(n_edges)
    ids = [f"E{100 + m}" for m in range(n_edges)]
    k = cm.k
    dx = np.stack([np.sin(k / 80.0), np.cos(k / 90.0), 0.1 * k / k.max()], axis=1)
    yield costmap_figure(cm, k, np.zeros_like(k), edge_labels=ids, title="t")
    yield deviation_figure(k, dx, costmap=cm, edge_labels=ids, title="t")


@pytest.mark.parametrize("n_edges", [4, 19, 40, 150])
def test_edge_labels_never_overlap(n_edges):
    for fig in _figures(n_edges):
        boxes = _label_boxes(fig)
        assert boxes, "some edge labels are shown"
        for a, b in zip(boxes, boxes[1:], strict=False):
            assert a.x1 <= b.x0, f"labels overlap: {a} and {b}"
        # the first and the last edge always keep their label
        texts = [t for ax in fig.axes for t in ax.texts if t.get_text().startswith("edge")]
        assert texts[0].get_visible() and texts[-1].get_visible()
        if n_edges == 4:  # few edges: every one labelled, horizontal, with its id
            assert all(t.get_visible() and t.get_rotation() == 0 for t in texts)
            assert all("\n" in t.get_text() for t in texts)
        plt.close(fig)


def test_thirty_edges_are_rotated_or_thinned():
    # 30 two-line labels (about 50 px wide) do not fit side by side above an 11-inch figure
    for fig in _figures(30):
        texts = [t for ax in fig.axes for t in ax.texts if t.get_text().startswith("edge")]
        assert len(texts) == 30
        assert all(t.get_rotation() == 90 for t in texts) or not all(t.get_visible() for t in texts)
        plt.close(fig)
