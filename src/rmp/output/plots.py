"""PNG plots: the cost map with the planned and baseline paths (paper Fig. 10-11, 13) and the
deviation along the path (Fig. 14). Matplotlib with the Agg backend, no screen needed.

The figures are made as :class:`matplotlib.figure.Figure` on their own Agg canvas, without
``pyplot`` (no figure manager, and ``pyplot``'s import is not paid by a run). Each figure is
laid out once, before it is drawn, from the sizes of the texts at its borders (tick labels,
axis labels, title, edge labels): no tight layout, which measures every artist and lays out the
ticks a second time. Once laid out, each axes' ticks, tick labels, axis labels and grid are
made once as plain artists (:func:`rmp.output.ticks.fix_ticks`: the same ticks and pixels as
matplotlib's axes, at a fraction of their CPU time). The cost map, its grey invalid states and
their hatching are one RGBA image at the axes' size in pixels, the edge junctions one line
collection per axes, and the drawn pixels are stored by :func:`rmp.output.png.png_bytes`.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np
from matplotlib import patheffects
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize, to_rgba
from matplotlib.figure import Figure
from matplotlib.font_manager import FontProperties
from matplotlib.image import AxesImage
from matplotlib.patches import Patch
from matplotlib.text import Text
from matplotlib.transforms import IdentityTransform

from rmp.output.png import png_bytes
from rmp.output.ticks import axis_ticks, fix_ticks

DPI = 130
#: Space (points) between the figure's border and its texts, and between the two axes of the
#: deviation plot (tight layout's default pad: 1.08 times the 10 pt font).
PAD_PT = 10.8
#: A tick's length plus the gap to its label (points; matplotlib's 3.5 + 3.5).
TICK_PT = 7.0
#: Gap between the cost map and its colour bar, and the bar's width (points).
CBAR_GAP_PT = 13.0
CBAR_WIDTH_PT = 16.0
#: The edge labels stand this fraction of the axes' height above them.
LABEL_RISE = 0.01
#: Least gap (pixels) between two edge labels on screen.
LABEL_GAP_PX = 2.0
#: Height of the deviation plot's top axes relative to its bottom axes.
TOP_TO_BOTTOM = 1.1
#: Grey of the invalid states.
INVALID_GREY = "#c8c8c8"
#: Hatching of the invalid states: lines per inch along the k axis, in each direction (``///``
#: rising lines, ``xx`` rising and falling), and the lines' width in points (matplotlib's).
HATCH_LINES_PER_INCH = {"///": 9.0, "xx": 6.0}
HATCH_WIDTH_PT = 1.0
#: Opacity of the deviation plot's grid lines.
GRID_ALPHA = 0.3


def _figure(figsize: tuple[float, float]) -> Figure:
    """A figure on its own Agg canvas."""
    fig = Figure(figsize=figsize, dpi=DPI)
    FigureCanvasAgg(fig)
    return fig


def _png(fig) -> bytes:
    """``fig`` drawn once, as PNG bytes."""
    fig.canvas.draw()
    return png_bytes(np.asarray(fig.canvas.buffer_rgba()), fig.dpi)


# --- layout: sizes of the border texts, in pixels ---------------------------------------------


def _px(fig, points: float) -> float:
    """``points`` in pixels of ``fig``."""
    return points * fig.dpi / 72.0


def _tick_labels(axis) -> list[str]:
    """The major tick labels ``axis`` draws at its current view and size."""
    return list(axis_ticks(axis).labels)


def _text_box(fig, renderer, strings, size: str) -> tuple[float, float]:
    """Largest width and height (pixels) of ``strings`` in the font of ``size``, as texts of
    ``fig`` (whose sizes the drawn tick labels then reuse); the height is at least that of a
    line (matplotlib's ``"lp"``)."""
    prop = FontProperties(size=size)
    boxes = [Text(0.0, 0.0, s, fontproperties=prop, figure=fig).get_window_extent(renderer)
             for s in [*strings, "lp"]]  # fmt: skip
    width = max(b.width for b in boxes[:-1]) if len(boxes) > 1 else 0.0
    return width, max(b.height for b in boxes)


def _y_ticks_width(fig, ax, renderer) -> float:
    """Pixels left of ``ax`` taken by its y tick labels, ticks and y label."""
    size = matplotlib.rcParams["ytick.labelsize"]
    width, _ = _text_box(fig, renderer, _tick_labels(ax.yaxis), size)
    label = ax.yaxis.label.get_window_extent(renderer).width
    return width + _px(fig, TICK_PT + matplotlib.rcParams["axes.labelpad"]) + label


def _x_ticks_height(fig, ax, renderer) -> tuple[float, float]:
    """Pixels below ``ax`` taken by its x tick labels, ticks and x label, and the width of its
    widest x tick label."""
    width, height = _text_box(fig, renderer, _tick_labels(ax.xaxis),
                              matplotlib.rcParams["xtick.labelsize"])  # fmt: skip
    label = ax.xaxis.label.get_window_extent(renderer).height
    return height + _px(fig, TICK_PT + matplotlib.rcParams["axes.labelpad"]) + label, width


def _title_height(fig, title, renderer) -> float:
    """Pixels above the axes' texts taken by the figure's ``title`` (its suptitle text or None)
    and the border's pad."""
    pad = _px(fig, PAD_PT)
    if title is None:
        return pad
    # matplotlib puts the title's top 2 % of the height below the figure's
    return 0.02 * fig.bbox.height + title.get_window_extent(renderer).height + pad


def _set_box(ax, fig, left: float, bottom: float, width: float, height: float) -> None:
    """Place ``ax`` at whole pixels (an image at the axes' size is then drawn 1:1)."""
    w_fig, h_fig = fig.bbox.width, fig.bbox.height
    x0, y0 = round(left), round(bottom)
    w, h = max(1, int(width)), max(1, int(height))
    ax.set_position([x0 / w_fig, y0 / h_fig, w / w_fig, h / h_fig])


def _labels_height(labels, renderer) -> float:
    """Height (pixels) of the visible edge labels."""
    heights = [t.get_window_extent(renderer).height for t in labels if t.get_visible()]
    return max(heights, default=0.0)


def _top_free(fig, title, labels, renderer) -> float:
    """Pixels from the figure's bottom to where the edge labels above the top axes may end
    (below the title): the top axes' top plus its labels' rise."""
    return fig.bbox.height - _title_height(fig, title, renderer) - _labels_height(labels, renderer)


def _junction_k(costmap) -> np.ndarray:
    """k of every edge junction (between rows i and i+1)."""
    rows = np.asarray(costmap.junction_rows, int)
    k = np.asarray(costmap.k, float)
    if rows.size == 0:
        return np.empty(0)
    return 0.5 * (k[rows] + k[np.minimum(rows + 1, k.size - 1)])


def _edge_spans(costmap) -> list[tuple[float, float, int]]:
    """(k from, k to, edge) of every edge on the map."""
    k = np.asarray(costmap.k, float)
    edge = np.asarray(costmap.edge, int)
    cuts = np.concatenate([[k[0]], _junction_k(costmap), [k[-1]]])
    out = []
    for j in range(cuts.size - 1):
        mid = 0.5 * (cuts[j] + cuts[j + 1])
        e = int(edge[np.argmin(np.abs(k - mid))])
        out.append((float(cuts[j]), float(cuts[j + 1]), e))
    return out


def _break_at(k, y, breaks) -> tuple[np.ndarray, np.ndarray]:
    """Insert NaN between samples on either side of a break, so lines are not drawn across."""
    k = np.asarray(k, float)
    y = np.asarray(y, float)
    if k.size == 0 or len(breaks) == 0:
        return k, y
    side = np.searchsorted(np.asarray(breaks, float), k)
    jump = np.flatnonzero(np.diff(side) != 0) + 1
    return np.insert(k, jump, np.nan), np.insert(y, jump, np.nan)


def _collision_states(costmap) -> np.ndarray:
    """States (n_k, n_a) the robot reaches that a collision makes invalid."""
    layers = getattr(costmap, "layers", {}) or {}
    if "collision" not in layers:
        return np.zeros(np.shape(costmap.valid), bool)
    return np.asarray(layers["reachable"], bool) & ~np.asarray(layers["collision"], bool)


# --- edge labels ------------------------------------------------------------------------------


def _x_extents(texts, renderer) -> np.ndarray:
    """Screen x-extents (n, 2) of ``texts``, pixels."""
    return np.array([t.get_window_extent(renderer).intervalx for t in texts]).reshape(-1, 2)


def _touching(x: np.ndarray, keep: np.ndarray, pad_px: float = LABEL_GAP_PX) -> bool:
    """True when two neighbours among the kept labels (x-extents ``x (n, 2)``, left to right)
    come closer than ``pad_px``."""
    kept = x[keep]
    return bool(np.any(kept[:-1, 1] + pad_px > kept[1:, 0]))


def labels_kept(x: np.ndarray, pad_px: float = LABEL_GAP_PX) -> np.ndarray:
    """Which labels (x-extents ``x (n, 2)``, left to right) to show so that none touch: every
    n-th for the smallest such n, with the first and the last (bool, shape (n,))."""
    n = len(x)
    for step in range(1, max(n, 1) + 1):
        keep = np.zeros(n, bool)
        keep[::step] = True
        if n > 1:
            keep[n - 1] = True
            if step > 1 and (n - 1) % step:
                keep[(n - 1) // step * step] = False  # the last label needs its room
        if not _touching(x, keep, pad_px):
            break
    return keep


def thin_labels(texts, renderer) -> None:
    """Hide labels until none overlap: keep every n-th (smallest such n), the first and last."""
    for t, shown in zip(texts, labels_kept(_x_extents(texts, renderer)), strict=True):
        t.set_visible(bool(shown))


def _edge_labels(ax, spans, edge_labels) -> list:
    """The edge names above the axes, horizontal when they fit, else rotated, else thinned.

    Two lines (``edge m`` over its id) when every label fits; otherwise one line per edge
    rotated 90°; if those still overlap, :func:`thin_labels`. The axes' x-extent on screen must
    be final (the layout places the axes first).
    """

    def name(e: int, sep: str) -> str:
        label = f"edge {e + 1}"
        if edge_labels is not None and 0 <= e < len(edge_labels):
            label += f"{sep}{edge_labels[e]}"
        return label

    def place(sep: str, rotation: float) -> list:
        return [
            ax.text(
                0.5 * (k0 + k1),
                1.0 + LABEL_RISE,
                name(e, sep),
                transform=ax.get_xaxis_transform(),
                ha="center",
                va="bottom",
                fontsize=8,
                rotation=rotation,
            )  # fmt: skip
            for k0, k1, e in spans
        ]

    renderer = ax.figure.canvas.get_renderer()
    texts = place("\n", 0.0)
    if not _touching(_x_extents(texts, renderer), np.ones(len(texts), bool)):
        return texts
    for t in texts:
        t.remove()
    texts = place(" ", 90.0)
    thin_labels(texts, renderer)
    return texts


def _junction_lines(ax, costmap) -> None:
    """Dashed vertical lines at the edge junctions (one collection)."""
    kj = _junction_k(costmap)
    if kj.size:
        ax.vlines(kj, 0.0, 1.0, transform=ax.get_xaxis_transform(), colors="black",
                  linewidths=1.0, linestyles="--", alpha=0.8, zorder=4)  # fmt: skip


def costmap_png(costmap, plan_k, plan_dalpha_deg, *args, **kwargs) -> bytes:
    """The bytes of ``costmap.png`` (:func:`costmap_figure` has the parameters)."""
    return _png(costmap_figure(costmap, plan_k, plan_dalpha_deg, *args, **kwargs))


def deviation_png(k, dx_mm, *args, **kwargs) -> bytes:
    """The bytes of ``deviation.png`` (:func:`deviation_figure` has the parameters)."""
    return _png(deviation_figure(k, dx_mm, *args, **kwargs))


def plot_costmap(path, *args, **kwargs) -> Path:
    """Write ``costmap.png`` to ``path`` (:func:`costmap_figure` has the parameters)."""
    Path(path).write_bytes(costmap_png(*args, **kwargs))
    return Path(path)


def plot_deviation(path, *args, **kwargs) -> Path:
    """Write ``deviation.png`` to ``path`` (:func:`deviation_figure` has the parameters)."""
    Path(path).write_bytes(deviation_png(*args, **kwargs))
    return Path(path)


# --- the cost map as one image ----------------------------------------------------------------


def _cells_under_pixels(n_cells: int, n_px: int) -> np.ndarray:
    """Index (n_px,) of the cell under each pixel's centre, ``n_cells`` equal cells across
    ``n_px`` pixels (nearest-neighbour resampling)."""
    centres = (np.arange(n_px) + 0.5) * (n_cells / n_px)
    return np.minimum(centres.astype(np.intp), n_cells - 1)


def hatch_line(n: int, lines_per_px: float, width_px: float) -> np.ndarray:
    """Coverage (n,) uint8, 0-255, of the pixels along a row by anti-aliased lines at 45°,
    ``lines_per_px`` along the row and ``width_px`` wide: one minus the distance of a pixel's
    centre from the nearest line beyond half the width (the distance along the lines' normal)."""
    spacing = 1.0 / lines_per_px
    u = np.mod(np.arange(n, dtype=np.float32), np.float32(spacing))
    dist = np.minimum(u, spacing - u) * np.float32(np.sqrt(0.5))
    return np.round(255.0 * np.clip(0.5 * width_px + 0.5 - dist, 0.0, 1.0)).astype(np.uint8)


def hatch_coverage(shape: tuple[int, int], lines_per_px: float, width_px: float,
                   rising: bool = True) -> np.ndarray:  # fmt: skip
    """Coverage (rows from the bottom, columns) uint8 of pixels by the lines of
    :func:`hatch_line`, rising to the right (``rising``) or falling: a pixel's coverage depends
    on its column minus (plus) its row only, so this is a read-only view of one line."""
    h, w = shape
    line = hatch_line(h + w - 1, lines_per_px, width_px)
    windows = np.lib.stride_tricks.sliding_window_view(line, w)  # [i, x] = line[i + x]
    return windows[::-1] if rising else windows[:h]  # line[x - y + h - 1] or line[x + y]


def _rgba32(rgba) -> np.ndarray:
    """RGBA uint8 (..., 4) as one uint32 per pixel (..., )."""
    return np.ascontiguousarray(rgba, np.uint8).view(np.uint32)[..., 0]


def map_image(colours, hatched, width_px: int, height_px: int, dpi: float) -> np.ndarray:
    """The cost map as an RGBA image (height_px, width_px, 4) uint8, rows from the bottom.

    ``colours`` (n_k, n_a, 4) uint8 are the states' colours; ``hatched`` maps a hatch of
    :data:`HATCH_LINES_PER_INCH` to the states (n_k, n_a) bool it covers, which are invalid
    (grey): there the pixels are the grey darkened by black hatch lines.
    """
    n_k, n_a = colours.shape[:2]
    rows, cols = _cells_under_pixels(n_a, height_px), _cells_under_pixels(n_k, width_px)
    cells = _rgba32(colours.transpose(1, 0, 2))  # (n_a, n_k)
    image = np.take(np.take(cells, rows, axis=0), cols, axis=1)
    shape, width = image.shape, HATCH_WIDTH_PT * dpi / 72.0
    grey = np.array(to_rgba(INVALID_GREY)[:3]) * 255.0
    lut = np.empty((256, 4), np.uint8)  # the grey under a line covering 0 ... 255
    lut[:, :3] = np.round(grey[None, :] * (1.0 - np.arange(256)[:, None] / 255.0))
    lut[:, 3] = 255
    lut = _rgba32(lut)
    for hatch, states in hatched.items():
        if not states.any():
            continue
        where = np.take(np.take(np.ascontiguousarray(states.T), rows, axis=0), cols, axis=1)
        per_px = HATCH_LINES_PER_INCH[hatch] / dpi
        cover = hatch_coverage(shape, per_px, width, rising=True)
        if hatch == "xx":
            cover = np.maximum(cover, hatch_coverage(shape, per_px, width, rising=False))
        np.copyto(image, np.take(lut, cover), where=where)
    return image.view(np.uint8).reshape(*shape, 4)


class PixelImage(AxesImage):
    """An axes image made at the axes' size in pixels (rows from the bottom), drawn 1:1 without
    resampling; resampled as any image if the axes are drawn at another size."""

    def __init__(self, ax, pixels: np.ndarray, extent, **kwargs) -> None:
        super().__init__(ax, extent=extent, origin="lower", interpolation="nearest", **kwargs)
        self.set_data(pixels)  # rows from the bottom: origin "lower"
        self._pixels = pixels

    def make_image(self, renderer, magnification=1.0, unsampled=False):
        box = self.axes.bbox
        x0, y0 = round(box.x0), round(box.y0)
        size = (round(box.x1) - x0, round(box.y1) - y0)
        if magnification == 1.0 and not unsampled and size == self._pixels.shape[1::-1]:
            return self._pixels, x0, y0, IdentityTransform()
        return super().make_image(renderer, magnification, unsampled)


def costmap_figure(
    costmap,
    plan_k,
    plan_dalpha_deg,
    baseline_k=None,
    baseline_dalpha_deg=None,
    edge_labels=None,
    title: str | None = None,
) -> Figure:
    """The figure of ``costmap.png``: the state cost over k × δα, planned and baseline paths.

    Invalid states (unreachable, joint limits, wrist ...) are grey and hatched (``///``; cross-
    hatched ``xx`` where a collision takes them out); the edge junctions
    are dashed vertical lines with the edge names above; the colour bar is the TCP deviation in
    mm (Eq. 10). δα of each path point is in the frame of its own edge, as on the map.

    Parameters
    ----------
    costmap : CostMap
    plan_k, plan_dalpha_deg : array-like, shape (M,)
        The planned path (path points only, no corner turns).
    baseline_k, baseline_dalpha_deg : array-like, shape (B,), optional
        The non-optimised path.
    edge_labels : sequence of str, optional
        Edge ids, shown above the map.
    title : str, optional
    """
    k = np.asarray(costmap.k, float)
    a = np.asarray(costmap.dalpha_deg, float)
    cost = np.asarray(costmap.cost_mm, float)
    valid = np.asarray(costmap.valid, bool) & np.isfinite(cost)
    dk = k[1] - k[0] if k.size > 1 else 1.0
    da = a[1] - a[0] if a.size > 1 else 1.0
    extent = (k[0] - dk / 2, k[-1] + dk / 2, a[0] - da / 2, a[-1] + da / 2)
    vmin, vmax = (float(cost[valid].min()), float(cost[valid].max())) if valid.any() else (0.0, 1.0)
    cmap = matplotlib.colormaps["viridis"].with_extremes(bad=INVALID_GREY)
    norm = Normalize(vmin=vmin, vmax=vmax)

    fig = _figure((11, 5.8))
    ax, cax = fig.add_axes((0.1, 0.1, 0.7, 0.7)), fig.add_axes((0.85, 0.1, 0.03, 0.7))
    collides = _collision_states(costmap)
    breaks = _junction_k(costmap)
    handles = []
    outline = [patheffects.withStroke(linewidth=4.0, foreground="black")]
    if baseline_k is not None and baseline_dalpha_deg is not None:
        bk, ba = _break_at(baseline_k, baseline_dalpha_deg, breaks)
        (hb,) = ax.plot(
            bk, ba, color="white", lw=2.0, ls=(0, (4, 2)), label="baseline", zorder=5,
            path_effects=outline,
        )  # fmt: skip
        handles.append(hb)
    pk, pa = _break_at(plan_k, plan_dalpha_deg, breaks)
    (hp,) = ax.plot(
        pk, pa, color="#ff3b30", lw=2.2, label="planned", zorder=6,
        path_effects=[patheffects.withStroke(linewidth=4.2, foreground="white")],
    )  # fmt: skip
    handles.append(hp)
    hatched = {"///": ~valid & ~collides, "xx": ~valid & collides}
    if np.any(hatched["///"]):
        handles.append(Patch(facecolor=INVALID_GREY, hatch="///", edgecolor="0.3", label="invalid"))
    if np.any(hatched["xx"]):
        handles.append(
            Patch(facecolor=INVALID_GREY, hatch="xx", edgecolor="0.3", label="collision")
        )
    _junction_lines(ax, costmap)
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_xlabel("path parameter k (path units, l per edge)")
    ax.set_ylabel("tool rotation δα (deg)")
    cbar = fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), cax=cax)
    cbar.set_label("TCP deviation |δx| (mm)")
    ax.legend(handles=handles, loc="lower right", framealpha=0.9, fontsize=9)
    title_text = fig.suptitle(title, fontsize=11) if title else None
    _layout_costmap(fig, ax, cax, title_text, costmap, edge_labels)
    fix_ticks(ax)
    fix_ticks(cax, x=None, y="right")
    colours = cmap(norm(np.ma.masked_where(~valid, cost)), bytes=True)
    box = ax.bbox
    size = (round(box.x1) - round(box.x0), round(box.y1) - round(box.y0))
    ax.add_image(PixelImage(ax, map_image(colours, hatched, *size, fig.dpi), extent, zorder=1))
    return fig


def _layout_costmap(fig, ax, cax, title, costmap, edge_labels) -> None:
    """Place the map and its colour bar so their texts fit the figure, then the edge labels."""
    renderer = fig.canvas.get_renderer()
    pad = _px(fig, PAD_PT)
    left = pad + _y_ticks_width(fig, ax, renderer)
    bar = _y_ticks_width(fig, cax, renderer) + _px(fig, CBAR_GAP_PT + CBAR_WIDTH_PT)
    width = fig.bbox.width - left - bar - pad
    bottom = pad + _x_ticks_height(fig, ax, renderer)[0]
    height = 0.8 * (fig.bbox.height - bottom)  # the edge labels' height is not known yet
    _set_box(ax, fig, left, bottom, width, height)
    labels = _edge_labels(ax, _edge_spans(costmap), edge_labels)
    height = (_top_free(fig, title, labels, renderer) - bottom) / (1.0 + LABEL_RISE)
    _set_box(ax, fig, left, bottom, width, height)
    box = ax.get_window_extent()
    _set_box(cax, fig, box.x1 + _px(fig, CBAR_GAP_PT), box.y0, _px(fig, CBAR_WIDTH_PT), box.height)


def deviation_figure(
    k,
    dx_mm,
    baseline_k=None,
    baseline_dx_mm=None,
    costmap=None,
    edge_labels=None,
    title: str | None = None,
    baseline_valid=None,
    residual_mm=None,
) -> Figure:
    """The figure of ``deviation.png``: |δx| along k for the plan and the baseline (top), and
    the plan's δx, δy, δz (bottom), as in the paper's Fig. 14.

    Parameters
    ----------
    k : array-like, shape (M,)
        Path parameter of the planned path points.
    dx_mm : array-like, shape (M, 3)
        TCP deviation of the plan, robot base frame (Eq. 9).
    baseline_k, baseline_dx_mm : array-like, shapes (B,), (B, 3), optional
    costmap : CostMap, optional
        For the edge junction lines and labels.
    baseline_valid : array-like of bool, shape (B,), optional
        Validity of the baseline's states; invalid stretches are drawn dotted and pale.
    residual_mm : array-like, shape (M,), optional
        Predicted deviation of the loaded TCP after offline compensation (drawn beside the
        uncompensated deviation of the plan).
    """
    k = np.asarray(k, float)
    dx = np.asarray(dx_mm, float).reshape(-1, 3)
    fig = _figure((11, 6.8))
    top = fig.add_axes((0.1, 0.55, 0.8, 0.35))  # fig.axes: top, bottom (as subplots made them)
    bottom = fig.add_axes((0.1, 0.1, 0.8, 0.35), sharex=top)
    if baseline_k is not None and baseline_dx_mm is not None:
        bk = np.asarray(baseline_k, float)
        bdev = np.linalg.norm(np.asarray(baseline_dx_mm, float).reshape(-1, 3), axis=1)
        ok = np.ones(bk.size, bool) if baseline_valid is None else np.asarray(baseline_valid)
        # a point belongs to a drawn stretch when it or a neighbour is in that stretch
        near_ok = ok | np.r_[ok[1:], False] | np.r_[False, ok[:-1]]
        near_bad = ~ok | np.r_[~ok[1:], False] | np.r_[False, ~ok[:-1]]
        top.plot(bk, np.where(near_ok, bdev, np.nan), color="0.35", lw=1.6, ls="--",
                 label="baseline")  # fmt: skip
        if not ok.all():
            top.plot(bk, np.where(near_bad, bdev, np.nan), color="0.6", lw=1.4, ls=":",
                     label="baseline, infeasible states")  # fmt: skip
    planned = "planned, uncompensated" if residual_mm is not None else "planned"
    top.plot(k, np.linalg.norm(dx, axis=1), color="#e8262a", lw=1.8, label=planned)
    if residual_mm is not None:
        top.plot(k, np.asarray(residual_mm, float), color="#17becf", lw=1.8,
                 label="planned, compensated")  # fmt: skip
    top.set_ylabel("|δx| (mm)")
    top.legend(loc="upper right", fontsize=9)
    for i, (name, color) in enumerate(zip(("δx", "δy", "δz"), ("#1f77b4", "#2ca02c", "#9467bd"),
                                          strict=True)):  # fmt: skip
        bottom.plot(k, dx[:, i], color=color, lw=1.5, label=f"{name} planned")
    bottom.axhline(0.0, color="black", lw=0.6)
    bottom.set_ylabel("deviation (mm), robot base frame")
    bottom.set_xlabel("path parameter k (path units, l per edge)")
    bottom.legend(loc="upper right", fontsize=9, ncol=3)
    if k.size:
        bottom.set_xlim(float(np.nanmin(k)), float(np.nanmax(k)))
    if costmap is not None:
        _junction_lines(top, costmap)
        _junction_lines(bottom, costmap)
    title_text = fig.suptitle(title, fontsize=11) if title else None
    _layout_deviation(fig, top, bottom, title_text, costmap, edge_labels)
    fix_ticks(top, x_labels=False, grid_alpha=GRID_ALPHA)  # as subplots(sharex=True): no labels
    fix_ticks(bottom, grid_alpha=GRID_ALPHA)
    return fig


def _layout_deviation(fig, top, bottom, title, costmap, edge_labels) -> None:
    """Place the two axes so their texts fit the figure, then the edge labels above the top."""
    renderer = fig.canvas.get_renderer()
    pad = _px(fig, PAD_PT)
    left = pad + max(_y_ticks_width(fig, ax, renderer) for ax in (top, bottom))
    below, x_label_w = _x_ticks_height(fig, bottom, renderer)
    right = max(pad, 0.5 * x_label_w + LABEL_GAP_PX)  # the last k label is centred on the end
    width = fig.bbox.width - left - right
    below += pad
    gap = pad + _px(fig, 0.5 * TICK_PT)  # the top axes' ticks, no labels

    def place(top_height: float) -> None:
        bottom_height = top_height / TOP_TO_BOTTOM
        _set_box(bottom, fig, left, below, width, bottom_height)
        _set_box(top, fig, left, below + int(bottom_height) + gap, width, top_height)

    place(0.4 * fig.bbox.height)
    labels = [] if costmap is None else _edge_labels(top, _edge_spans(costmap), edge_labels)
    # the top axes' height h: below + h / TOP_TO_BOTTOM + gap + h (1 + LABEL_RISE) = free
    free = _top_free(fig, title, labels, renderer) - below - gap
    place(free / (1.0 + LABEL_RISE + 1.0 / TOP_TO_BOTTOM))
