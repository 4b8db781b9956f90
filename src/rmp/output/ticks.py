"""An axes' ticks drawn as fixed artists: one line collection of tick marks, one of grid lines,
and plain texts for the tick labels, the axis label and the offset text.

Matplotlib's own axis makes five artists per tick (two marks, a grid line, two labels), copies
their properties tick by tick and measures every label on each draw: about half the CPU time of
one of rmp's figures. Once a figure is laid out (its limits and its axes' boxes final),
:func:`fix_ticks` reads the ticks the axis would draw from its own locator and formatter
(:func:`axis_ticks`), hides the axis and adds a :class:`FixedTicks` that draws the same marks,
labels and grid at the same places, through the same transforms (so at any resolution).
"""

from __future__ import annotations

from dataclasses import dataclass

import matplotlib
import numpy as np
from matplotlib.artist import Artist, allow_rasterization
from matplotlib.collections import LineCollection
from matplotlib.font_manager import FontProperties
from matplotlib.text import Text
from matplotlib.transforms import Affine2D, Bbox, ScaledTranslation

from rmp.tolerances import TICK_IN_VIEW_RTOL

#: Gap (points) between an axis' tick labels and its offset text (``Axis.OFFSETTEXTPAD``).
OFFSET_PAD_PT = 3.0
#: Drawing order of ticks, labels and grid: matplotlib's axis with ``axes.axisbelow: line``.
AXIS_ZORDER = 1.5


@dataclass(frozen=True)
class AxisTicks:
    """The major ticks an axis draws: their data values ``locs (n,)`` inside the view, their
    labels (n strings) and the axis' offset text ("" when none)."""

    locs: np.ndarray
    labels: tuple[str, ...]
    offset: str


def axis_ticks(axis) -> AxisTicks:
    """The major ticks ``axis`` draws at its current view and size, as ``Axis._update_ticks``
    finds them: the locator's values formatted together, then those inside the view."""
    locs = np.asarray(axis.get_majorticklocs(), float)
    formatter = axis.get_major_formatter()
    labels = formatter.format_ticks(locs)
    lo, hi = sorted(axis.get_view_interval())
    slack = TICK_IN_VIEW_RTOL * (hi - lo)
    keep = (locs >= lo - slack) & (locs <= hi + slack)
    return AxisTicks(locs[keep], tuple(np.asarray(labels, object)[keep]), formatter.get_offset())


class FixedTicks(Artist):
    """The ticks of one axes made once (see the module), per axis name ("x", "y"): ``grid``
    and ``marks`` (line collections), ``labels`` (the tick labels' texts), ``axis_labels`` and
    ``offsets`` (texts); drawn in that order."""

    def __init__(self, ax) -> None:
        super().__init__()
        self.set_figure(ax.get_figure(root=False))
        self.set_zorder(AXIS_ZORDER)
        self.grid: dict[str, LineCollection] = {}
        self.marks: dict[str, LineCollection] = {}
        self.labels: dict[str, list[Text]] = {}
        self.axis_labels: dict[str, Text] = {}
        self.offsets: dict[str, Text] = {}
        self._ax = ax
        # axis name: its side, how far its marks reach out (points), its axis label's pad
        self._sides: dict[str, tuple[str, float, float]] = {}
        self._placed_for: tuple | None = None  # renderer, resolution, axes box last placed for

    def get_children(self) -> list[Artist]:
        labels = [t for texts in self.labels.values() for t in texts]
        return [*self.grid.values(), *self.marks.values(), *labels, *self.texts()[len(labels) :]]

    @allow_rasterization
    def draw(self, renderer) -> None:
        if not self.get_visible():
            return
        self._place(renderer)
        for child in self.get_children():
            child.draw(renderer)
        self.stale = False

    def texts(self) -> list[Text]:
        """Every text drawn: tick labels, axis labels and offset texts."""
        labels = [t for texts in self.labels.values() for t in texts]
        return [*labels, *self.axis_labels.values(), *self.offsets.values()]

    def _place(self, renderer) -> None:
        """Put the axis labels and offset texts outside the tick labels as drawn by
        ``renderer`` (as matplotlib's axis does on each draw; again only when the
        resolution or the axes' box changed)."""
        fig = self.get_figure(root=False)
        key = (type(renderer), fig.dpi, tuple(self._ax.bbox.extents))
        if key == self._placed_for:
            return
        self._placed_for = key
        for name, (side, out_pt, pad) in self._sides.items():
            outer = _outer_pt(self._ax, side, self.labels.get(name, []), renderer)
            sign = -1.0 if side in ("bottom", "left") else 1.0
            if name in self.axis_labels:
                gap = sign * (max(outer, out_pt) + pad) / 72.0
                shift = (0.0, gap) if name == "x" else (gap, 0.0)
                move = ScaledTranslation(*shift, fig.dpi_scale_trans)
                self.axis_labels[name].set_transform(self._ax.transAxes + move)
            if name in self.offsets:
                rise = -(outer + OFFSET_PAD_PT) if name == "x" else OFFSET_PAD_PT
                move = ScaledTranslation(0.0, rise / 72.0, fig.dpi_scale_trans)
                self.offsets[name].set_transform(self._ax.transAxes + move)

    def _own(self, artist):
        artist.set_figure(self.get_figure(root=False))
        artist.set_clip_on(False)
        return artist


def _tick_style(name: str) -> dict:
    """Matplotlib's style of the major ticks of axis ``name`` ("x" or "y"): the mark's length
    and width (points), the labels' gap from the axes (points), font and colour."""
    rc = matplotlib.rcParams
    colour = rc[f"{name}tick.color"]
    label_colour = (
        colour if rc[f"{name}tick.labelcolor"] == "inherit" else rc[f"{name}tick.labelcolor"]
    )
    size = rc[f"{name}tick.major.size"]
    outward = {"out": 1.0, "inout": 0.5, "in": 0.0}[rc[f"{name}tick.direction"]]
    return {
        "size": size,
        "width": rc[f"{name}tick.major.width"],
        "out": outward * size,
        "pad": outward * size + rc[f"{name}tick.major.pad"],
        "font": FontProperties(size=rc[f"{name}tick.labelsize"]),
        "colour": colour,
        "label_colour": label_colour,
    }


def _points_to_pixels(fig) -> Affine2D:
    return Affine2D().scale(1.0 / 72.0) + fig.dpi_scale_trans


def _marks(ax, name: str, side: str, locs: np.ndarray, style: dict) -> LineCollection:
    """The tick marks at ``locs`` on ``side`` of ``ax`` (one path drawn at every tick)."""
    sign = -1.0 if side in ("bottom", "left") else 1.0
    out, inward = style["out"], style["size"] - style["out"]
    if name == "x":
        segment = [(0.0, sign * out), (0.0, -sign * inward)]
        offsets = np.column_stack([locs, np.full(locs.size, 0.0 if sign < 0 else 1.0)])
        where = ax.get_xaxis_transform()
    else:
        segment = [(sign * out, 0.0), (-sign * inward, 0.0)]
        offsets = np.column_stack([np.full(locs.size, 0.0 if sign < 0 else 1.0), locs])
        where = ax.get_yaxis_transform()
    return LineCollection([segment], colors=[style["colour"]], linewidths=[style["width"]],
                          transform=_points_to_pixels(ax.get_figure(root=False)),
                          offsets=offsets, offset_transform=where)  # fmt: skip


def _grid(ax, name: str, locs: np.ndarray, alpha: float) -> LineCollection:
    """Grid lines across ``ax`` at ``locs`` of axis ``name`` (matplotlib's grid style)."""
    rc = matplotlib.rcParams
    ends = np.zeros((locs.size, 2, 2))
    ends[:, :, 0 if name == "x" else 1] = locs[:, None]
    ends[:, 1, 1 if name == "x" else 0] = 1.0
    where = ax.get_xaxis_transform() if name == "x" else ax.get_yaxis_transform()
    lines = LineCollection(ends, colors=[rc["grid.color"]], linewidths=[rc["grid.linewidth"]],
                           linestyles=rc["grid.linestyle"], alpha=alpha,
                           transform=where)  # fmt: skip
    lines.set_clip_path(ax.patch)
    return lines


def _label_texts(ax, name: str, side: str, ticks: AxisTicks, style: dict) -> list[Text]:
    """The tick labels, placed as matplotlib's ticks place them."""
    get = {("x", "bottom"): ax.get_xaxis_text1_transform,
           ("x", "top"): ax.get_xaxis_text2_transform,
           ("y", "left"): ax.get_yaxis_text1_transform,
           ("y", "right"): ax.get_yaxis_text2_transform}  # fmt: skip
    transform, va, ha = get[name, side](style["pad"])
    edge = 0.0 if side in ("bottom", "left") else 1.0
    xy = [(v, edge) if name == "x" else (edge, v) for v in ticks.locs]
    return [Text(x, y, s, fontproperties=style["font"], color=style["label_colour"],
                 verticalalignment=va, horizontalalignment=ha, transform=transform)
            for (x, y), s in zip(xy, ticks.labels, strict=True)]  # fmt: skip


def _outer_pt(ax, side: str, labels: list[Text], renderer) -> float:
    """Points from the axes' edge on ``side`` to the far side of its tick labels (0 without)."""
    edge = ax.bbox
    boxes = [t.get_window_extent(renderer) for t in labels if t.get_text()]
    if not boxes:
        return 0.0
    box = Bbox.union(boxes)
    px = {"bottom": edge.y0 - box.y0, "top": box.y1 - edge.y1,
          "left": edge.x0 - box.x0, "right": box.x1 - edge.x1}[side]  # fmt: skip
    return px * 72.0 / ax.get_figure(root=False).dpi


def _axis_label(axis, name: str, side: str) -> Text | None:
    """``axis``'s label on ``side``, placed by :meth:`FixedTicks._place` (as
    ``_update_label_position`` places it)."""
    label = axis.label
    if not label.get_text():
        return None
    edge = 0.0 if side in ("bottom", "left") else 1.0
    if name == "x":
        xy, va, rotation = (0.5, edge), ("top" if edge == 0.0 else "baseline"), 0.0
    else:
        xy, va, rotation = (edge, 0.5), ("bottom" if edge == 0.0 else "top"), 90.0
    return Text(*xy, label.get_text(), fontproperties=label.get_fontproperties(),
                color=label.get_color(), horizontalalignment="center", verticalalignment=va,
                rotation=rotation, rotation_mode="anchor")  # fmt: skip


def _offset_text(name: str, side: str, text: str, style: dict) -> Text:
    """The axis' offset text, placed by :meth:`FixedTicks._place`: below the x tick labels at
    the right end, or above the axes at the y axis' side (as
    ``_update_offset_text_position``)."""
    if name == "x":
        xy, va, ha = (1.0, 0.0), "top", "right"
    else:
        xy, va, ha = (0.0 if side == "left" else 1.0, 1.0), "baseline", side
    return Text(*xy, text, fontproperties=style["font"], color=style["label_colour"],
                verticalalignment=va, horizontalalignment=ha)  # fmt: skip


def fix_ticks(ax, x: str | None = "bottom", y: str | None = "left", x_labels: bool = True,
              y_labels: bool = True, grid_alpha: float | None = None) -> FixedTicks:  # fmt: skip
    """Replace the x and y axes of ``ax`` by a :class:`FixedTicks` of the ticks they would draw
    now: ticks on side ``x`` ("bottom", "top" or None: none) and ``y`` ("left", "right", None),
    tick labels where ``x_labels``/``y_labels``, the axis labels, grid lines with
    ``grid_alpha`` (None: no grid). Call it once the axes' limits and box are final."""
    fixed = FixedTicks(ax)
    for name, axis, side, with_labels in (
        ("x", ax.xaxis, x, x_labels),
        ("y", ax.yaxis, y, y_labels),
    ):
        axis.set_visible(False)
        if side is None:
            continue
        ticks, style = axis_ticks(axis), _tick_style(name)
        if grid_alpha is not None:
            fixed.grid[name] = fixed._own(_grid(ax, name, ticks.locs, grid_alpha))
            fixed.grid[name].set_clip_on(True)
        fixed.marks[name] = fixed._own(_marks(ax, name, side, ticks.locs, style))
        labels = _label_texts(ax, name, side, ticks, style) if with_labels else []
        if labels:
            fixed.labels[name] = [fixed._own(t) for t in labels]
        fixed._sides[name] = (side, style["out"] if ticks.locs.size else 0.0, axis.labelpad)
        label = _axis_label(axis, name, side)
        if label is not None:
            fixed.axis_labels[name] = fixed._own(label)
        if ticks.offset and labels:  # matplotlib hides it with the labels
            fixed.offsets[name] = fixed._own(_offset_text(name, side, ticks.offset, style))
    ax.add_artist(fixed)
    fixed.set_clip_on(False)
    fixed._place(ax.get_figure(root=False).canvas.get_renderer())  # measurable before a draw
    return fixed
