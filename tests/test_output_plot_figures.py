"""What the two PNG figures contain and how they are drawn: the ticks drawn are the axes' own
(``FixedTicks``), the layout fits every text inside the figure, the cost map image equals
matplotlib's own image of the map, its hatching matplotlib's hatches, and the PNG writer's
bytes decode (by Pillow) to the drawn pixels."""

from __future__ import annotations

import io

import matplotlib
import numpy as np
import pytest
from matplotlib.collections import LineCollection
from matplotlib.colors import Normalize
from matplotlib.patches import Rectangle
from matplotlib.text import Text
from PIL import Image

from rmp.output import plots
from rmp.output.plot_data import MapView
from rmp.output.png import png_bytes
from rmp.output.ticks import FixedTicks


def map_view(n_edges=4, rows=40, cost_scale=1.0, cost_offset=0.3, collisions=True) -> MapView:
    """A map of ``n_edges`` edges (l = 100) with an invalid band and a collision block."""
    k = np.linspace(0.0, 100.0 * n_edges, n_edges * rows)
    a = np.arange(-180.0, 180.1, 5.0)
    K, A = np.meshgrid(k, a, indexing="ij")
    cost = cost_offset + cost_scale * np.sin(np.radians(A) + K / 80.0) ** 2
    reachable = ~((A > 60) & (A < 120))
    collision = ~((K > 150) & (K < 260) & (A < -90)) if collisions else np.ones_like(reachable)
    valid = reachable & collision
    edge = np.minimum((k // 100.0).astype(int), n_edges - 1)
    return MapView(k, a, np.where(valid, cost, np.nan), valid, edge,
                   np.flatnonzero(np.diff(edge) != 0),
                   {"reachable": reachable, "collision": collision})  # fmt: skip


def costmap(view: MapView, labels=("AB", "BC", "CD", "DA")):
    k = view.k
    title = "paper_square: trrt / work"
    return plots.costmap_figure(view, k, 20 * np.sin(k / 50.0), k, np.zeros_like(k),
                                edge_labels=list(labels), title=title)  # fmt: skip


def deviation(view: MapView, scale=1.0, labels=("AB", "BC", "CD", "DA")):
    k = view.k
    dx = scale * np.column_stack([np.sin(k / 30), 0.5 * np.cos(k / 40), -1.0 + 0 * k])
    ok = k > 50.0
    return plots.deviation_figure(k, dx, k, 1.5 * dx, costmap=view, edge_labels=list(labels),
                                  title="t", baseline_valid=ok,
                                  residual_mm=0.01 * np.abs(dx[:, 0]))  # fmt: skip


def drawn(fig):
    fig.canvas.draw()
    return fig, fig.canvas.get_renderer()


def fixed(ax) -> FixedTicks:
    """The ticks ``ax`` draws (its matplotlib axes are hidden)."""
    assert not ax.xaxis.get_visible() and not ax.yaxis.get_visible()
    (ticks,) = [a for a in ax.artists if isinstance(a, FixedTicks)]
    return ticks


def tick_labels(ax, name: str) -> list[Text]:
    """The drawn tick labels of axis ``name`` of ``ax``."""
    return fixed(ax).labels.get(name, [])


def axis_label(ax, name: str) -> str:
    """The drawn label of axis ``name`` of ``ax``."""
    return fixed(ax).axis_labels[name].get_text()


def visible_texts(fig) -> list[Text]:
    """Every text a reader sees: tick labels, axis labels, offsets, the axes' texts, legends
    and the title."""
    out = list(fig.texts)  # the title
    for ax in fig.axes:
        out += fixed(ax).texts()
        out += ax.texts
        if ax.get_legend() is not None:
            out += ax.get_legend().get_texts()
    return [t for t in out if t.get_visible() and t.get_text()]


# --- content ----------------------------------------------------------------------------------


def test_costmap_figure_has_its_parts():
    view = map_view()
    fig, _ = drawn(costmap(view))
    ax, cax = fig.axes
    assert axis_label(ax, "x") == "path parameter k (path units, l per edge)"
    assert axis_label(ax, "y") == "tool rotation δα (deg)"
    assert axis_label(cax, "y") == "TCP deviation |δx| (mm)"
    assert "x" not in fixed(cax).marks and fixed(cax).labels["y"]  # the bar's ticks: right
    assert [t.get_text() for t in fig.texts] == ["paper_square: trrt / work"]
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert legend == ["baseline", "planned", "invalid", "collision"]
    hatches = [h.get_hatch() for h in ax.get_legend().legend_handles[2:]]
    assert hatches == ["///", "xx"]
    # the colour bar spans the valid costs
    lo, hi = np.nanmin(view.cost_mm), np.nanmax(view.cost_mm)
    assert cax.get_ylim() == pytest.approx((lo, hi))
    (image,) = ax.images
    assert isinstance(image, plots.PixelImage)
    assert ax.get_xlim() == pytest.approx((view.k[0] - 0.5 * (view.k[1] - view.k[0]),
                                           view.k[-1] + 0.5 * (view.k[1] - view.k[0])))  # fmt: skip
    (junctions,) = [c for c in ax.collections if isinstance(c, LineCollection)]
    assert len(junctions.get_segments()) == view.junction_rows.size == 3
    for axes, name in ((ax, "x"), (ax, "y"), (cax, "y")):  # the ticks matplotlib would draw
        axis = axes.xaxis if name == "x" else axes.yaxis
        lo, hi = sorted(axis.get_view_interval())
        locs = [v for v in axis.get_majorticklocs() if lo <= v <= hi]
        assert len(locs) >= 3 and len(tick_labels(axes, name)) == len(locs)
        assert np.allclose(fixed(axes).marks[name].get_offsets()[:, int(name == "y")], locs)
    names = [t.get_text() for t in ax.texts]
    assert names == ["edge 1\nAB", "edge 2\nBC", "edge 3\nCD", "edge 4\nDA"]


def test_costmap_without_collisions_has_no_collision_entry():
    fig = costmap(map_view(collisions=False))
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert legend == ["baseline", "planned", "invalid"]


def test_deviation_figure_has_its_parts():
    view = map_view()
    fig, _ = drawn(deviation(view))
    top, bottom = fig.axes
    assert axis_label(top, "y") == "|δx| (mm)"
    assert axis_label(bottom, "y") == "deviation (mm), robot base frame"
    assert axis_label(bottom, "x") == "path parameter k (path units, l per edge)"
    assert top.get_shared_x_axes().joined(top, bottom)
    assert not tick_labels(top, "x") and "x" in fixed(top).marks  # ticks without labels
    assert [t.get_text() for t in tick_labels(bottom, "x")][:2] == ["0", "50"]
    for ax in (top, bottom):  # grid lines at the ticks of both axes
        for name in ("x", "y"):
            ticks = fixed(ax).marks[name].get_offsets()[:, int(name == "y")]
            grid = np.asarray(fixed(ax).grid[name].get_segments())[:, 0, int(name == "y")]
            assert ticks.size >= 3 and np.allclose(grid, ticks)
    assert [t.get_text() for t in top.get_legend().get_texts()] == [
        "baseline", "baseline, infeasible states", "planned, uncompensated",
        "planned, compensated",
    ]  # fmt: skip
    assert [t.get_text() for t in bottom.get_legend().get_texts()] == [
        "δx planned", "δy planned", "δz planned",
    ]  # fmt: skip
    for ax in (top, bottom):
        (junctions,) = [c for c in ax.collections if isinstance(c, LineCollection)]
        assert len(junctions.get_segments()) == view.junction_rows.size
    assert [t.get_text() for t in top.texts] == ["edge 1\nAB", "edge 2\nBC", "edge 3\nCD",
                                                 "edge 4\nDA"]  # fmt: skip
    assert len(bottom.texts) == 0


# --- layout -----------------------------------------------------------------------------------

CASES = {
    "paper_square": dict(),
    "tiny costs": dict(cost_scale=2e-5, cost_offset=1.23456),
    "wide costs": dict(cost_scale=-1234.5, cost_offset=0.0),
    "many edges": dict(n_edges=60, rows=8),
}


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("kind", ["costmap", "deviation"])
def test_every_text_is_inside_the_figure_and_clear_of_the_others(case, kind):
    view = map_view(**CASES[case])
    labels = [f"E{100 + m}-long-name" for m in range(view.edge.max() + 1)]
    scale = {"tiny costs": 1e-4, "wide costs": -2500.0}.get(case, 1.0)
    fig = costmap(view, labels) if kind == "costmap" else deviation(view, scale, labels)
    fig, renderer = drawn(fig)
    frame = fig.bbox
    texts = visible_texts(fig)
    boxes = {id(t): t.get_window_extent(renderer) for t in texts}
    for t in texts:
        b = boxes[id(t)]
        assert frame.x0 <= b.x0 and b.x1 <= frame.x1 and frame.y0 <= b.y0 and b.y1 <= frame.y1, (
            f"{t.get_text()!r} leaves the figure: {b}"
        )
    for ax in fig.axes:
        # axis labels clear of their tick labels; texts above the axes clear of the title
        for name, label in fixed(ax).axis_labels.items():
            for tick in tick_labels(ax, name):
                if tick.get_visible() and tick.get_text():
                    assert not boxes[id(label)].overlaps(boxes[id(tick)])
        for t in ax.texts:
            if t.get_visible():
                assert not boxes[id(t)].overlaps(boxes[id(fig.texts[0])])
                assert boxes[id(t)].y0 >= ax.bbox.y1
    for a, b in zip(fig.axes, fig.axes[1:], strict=False):  # the colour bar, the second axes
        assert not a.bbox.overlaps(b.bbox)


# --- the cost map image -----------------------------------------------------------------------


def _axes_canvas(draw) -> np.ndarray:
    """Pixels of a 6 × 4 inch figure whose axes (600 × 400 px, no decoration) ``draw`` fills."""
    fig = plots._figure((6, 4))
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_axis_off()
    plots._set_box(ax, fig, 50, 40, 600, 400)
    ax.set_xlim(0.0, 1.0)
    ax.set_ylim(0.0, 1.0)
    draw(fig, ax)
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba()).copy()


def test_map_image_is_matplotlibs_image_of_the_map():
    rng = np.random.default_rng(3)
    cost = rng.random((37, 23))
    valid = rng.random(cost.shape) > 0.2
    cmap = matplotlib.colormaps["viridis"].with_extremes(bad=plots.INVALID_GREY)
    norm = Normalize(0.0, 1.0)
    masked = np.ma.masked_where(~valid, cost)
    extent = (0.0, 1.0, 0.0, 1.0)

    def theirs(fig, ax):
        ax.imshow(masked.T, origin="lower", extent=extent, aspect="auto", cmap=cmap, norm=norm,
                  interpolation="nearest")  # fmt: skip

    def ours(fig, ax):
        image = plots.map_image(cmap(norm(masked), bytes=True), {}, 600, 400, fig.dpi)
        ax.add_image(plots.PixelImage(ax, image, extent))

    np.testing.assert_array_equal(_axes_canvas(ours), _axes_canvas(theirs))


def test_pixel_image_is_resampled_at_another_size():
    """Saved at twice the resolution, the map is resampled, the same way up: its rows of grey
    (the invalid band at the top) are where they are at the figure's own size."""
    fig, _ = drawn(costmap(map_view(collisions=False)))
    box = fig.axes[0].bbox
    cols = slice(round(box.x0) + 5, round(box.x1) - 5)

    def grey_rows(px, scale):
        rows = px[::-1][round(scale * box.y0) : round(scale * box.y1)]  # from the bottom
        grey = np.all(np.abs(rows[:, scale * cols.start : scale * cols.stop, :3] - 200.0) < 60, 2)
        return grey.mean(axis=1)[::scale]  # per row of the figure's own size

    small = np.asarray(fig.canvas.buffer_rgba()).astype(float)
    out = io.BytesIO()
    fig.savefig(out, format="png", dpi=2 * plots.DPI)
    big = np.asarray(Image.open(out).convert("RGBA")).astype(float)
    assert big.shape[:2] == (round(2 * 5.8 * plots.DPI), 2 * 11 * plots.DPI)
    a, b = grey_rows(small, 1), grey_rows(big, 2)
    n = min(a.size, b.size)
    assert a.max() > 0.5 and np.abs(a[:n] - b[:n]).mean() < 0.05


@pytest.mark.parametrize("hatch", ["///", "xx"])
def test_hatching_is_as_dense_as_matplotlibs(hatch):
    """The hatch lines darken the grey as much as matplotlib's hatch of a patch, and ``///``
    has its line spacing along a row."""

    def theirs(fig, ax):
        ax.add_patch(Rectangle((0, 0), 1, 1, facecolor=plots.INVALID_GREY, edgecolor="black",
                               hatch=hatch, lw=0))  # fmt: skip

    def ours(fig, ax):
        grey = np.array([200, 200, 200, 255], np.uint8)
        colours = np.broadcast_to(grey, (4, 4, 4)).copy()
        image = plots.map_image(colours, {hatch: np.ones((4, 4), bool)}, 600, 400, fig.dpi)
        ax.add_image(plots.PixelImage(ax, image, (0.0, 1.0, 0.0, 1.0)))

    a, b = (_axes_canvas(draw)[100:300, 150:550, 0].astype(float) for draw in (theirs, ours))
    assert (200.0 - b).mean() == pytest.approx((200.0 - a).mean(), rel=0.05)
    if hatch == "///":

        def spacing(px):
            starts = np.flatnonzero(np.diff((px < 100).astype(int), axis=1) == 1)
            return np.diff(starts).mean()

        for row in (10, 77, 150):
            assert spacing(b[row : row + 1]) == pytest.approx(spacing(a[row : row + 1]), abs=0.5)


# --- PNG bytes --------------------------------------------------------------------------------


@pytest.mark.parametrize("opaque", [True, False])
def test_png_bytes_decode_to_the_pixels(opaque):
    rng = np.random.default_rng(7)
    rgba = rng.integers(0, 256, (37, 53, 4), dtype=np.uint8)
    rgba[:, :20] = (200, 10, 30, 255)
    if opaque:
        rgba[..., 3] = 255
    im = Image.open(io.BytesIO(png_bytes(rgba, 130.0)))
    assert im.mode == ("RGB" if opaque else "RGBA")
    assert im.info["dpi"] == pytest.approx((130.0, 130.0), abs=0.01)
    np.testing.assert_array_equal(np.asarray(im.convert("RGBA")), rgba)


def test_png_bytes_refuse_other_arrays():
    with pytest.raises(ValueError, match="uint8"):
        png_bytes(np.zeros((4, 4, 3), np.uint8), 72.0)


def test_plot_png_is_the_drawn_figure_and_the_same_bytes_twice():
    view = map_view()
    k = view.k
    args = (view, k, 20 * np.sin(k / 50.0), k, np.zeros_like(k))
    kwargs = {"edge_labels": ["AB", "BC", "CD", "DA"], "title": "t"}
    first, second = plots.costmap_png(*args, **kwargs), plots.costmap_png(*args, **kwargs)
    assert first == second
    fig, _ = drawn(plots.costmap_figure(*args, **kwargs))
    decoded = np.asarray(Image.open(io.BytesIO(first)).convert("RGBA"))
    np.testing.assert_array_equal(decoded, np.asarray(fig.canvas.buffer_rgba()))
    dev = [plots.deviation_png(k, np.ones((k.size, 3)), costmap=view) for _ in range(2)]
    assert dev[0] == dev[1]
