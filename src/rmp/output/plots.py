"""PNG plots: the cost map with the planned and baseline paths (paper Fig. 10-11, 13) and the
deviation along the path (Fig. 14). Matplotlib with the Agg backend, no screen needed.

The figures are made as :class:`matplotlib.figure.Figure` on their own Agg canvas, without
``pyplot`` (no figure manager, and ``pyplot``'s import is not paid by a run).
"""

from __future__ import annotations

import io
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib import patheffects
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.layout_engine import TightLayoutEngine
from matplotlib.patches import Patch

#: PNG metadata without software/version/time stamps.
PNG_METADATA = {"Software": None}
DPI = 130
#: zlib level of the PNGs (3: a quarter larger than the default 6, in two thirds of the time).
PNG_COMPRESS_LEVEL = 3


def _figure(**subplots) -> tuple[Figure, object]:
    """A figure on its own Agg canvas and its axes (``Figure.subplots`` arguments)."""
    figsize, dpi = subplots.pop("figsize"), subplots.pop("dpi", DPI)
    fig = Figure(figsize=figsize, dpi=dpi)
    FigureCanvasAgg(fig)
    return fig, fig.subplots(**subplots)


def _tight_layout(fig) -> None:
    """``fig.tight_layout()`` without leaving a layout engine on the figure: with one,
    ``savefig`` draws the whole figure once more before the drawing it saves."""
    TightLayoutEngine(rect=None).execute(fig)  # the arguments of Figure.tight_layout()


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


def _overlap(texts, renderer, pad_px: float = 2.0) -> bool:
    """True when any two of ``texts`` (in drawing order, left to right) touch on screen."""
    boxes = [t.get_window_extent(renderer) for t in texts if t.get_visible()]
    return any(a.x1 + pad_px > b.x0 for a, b in zip(boxes, boxes[1:], strict=False))


def thin_labels(texts, renderer) -> None:
    """Hide labels until none overlap: keep every n-th (smallest such n), the first and last."""
    n = len(texts)
    for step in range(1, max(n, 1) + 1):
        keep = set(range(0, n, step))
        if n > 1:
            keep.add(n - 1)
            if step > 1 and (n - 1) % step:
                keep.discard((n - 1) // step * step)  # the last label needs its room
        for m, t in enumerate(texts):
            t.set_visible(m in keep)
        if not _overlap(texts, renderer):
            return


def _edge_labels(ax, spans, edge_labels) -> list:
    """The edge names above the axes, horizontal when they fit, else rotated, else thinned.

    Two lines (``edge m`` over its id) when every label fits; otherwise one line per edge
    rotated 90°; if those still overlap, :func:`thin_labels`.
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
                1.01,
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
    if not _overlap(texts, renderer):
        return texts
    for t in texts:
        t.remove()
    texts = place(" ", 90.0)
    thin_labels(texts, renderer)
    return texts


def _refit(fig, labels) -> None:
    """After the final layout: thin the edge labels again if the axes got narrower."""
    renderer = fig.canvas.get_renderer()
    if _overlap(labels, renderer):
        thin_labels(labels, renderer)


def _edge_decorations(ax, costmap, edge_labels, top_labels: bool = True) -> list:
    """Dashed lines at the edge junctions and (``top_labels``) the edge names above the axes;
    returns the label texts."""
    for kj in _junction_k(costmap):
        ax.axvline(kj, color="black", lw=1.0, ls="--", alpha=0.8, zorder=4)
    if not top_labels:
        return []
    return _edge_labels(ax, _edge_spans(costmap), edge_labels)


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


def _png(fig) -> bytes:
    """``fig`` as PNG bytes (then cleared)."""
    out = io.BytesIO()
    fig.savefig(
        out, format="png", metadata=PNG_METADATA,
        pil_kwargs={"compress_level": PNG_COMPRESS_LEVEL},
    )  # fmt: skip
    fig.clear()
    return out.getvalue()


def _collision_states(costmap) -> np.ndarray:
    """States (n_k, n_a) the robot reaches that a collision makes invalid."""
    layers = getattr(costmap, "layers", {}) or {}
    if "collision" not in layers:
        return np.zeros(np.shape(costmap.valid), bool)
    return np.asarray(layers["reachable"], bool) & ~np.asarray(layers["collision"], bool)


def costmap_figure(
    costmap,
    plan_k,
    plan_dalpha_deg,
    baseline_k=None,
    baseline_dalpha_deg=None,
    edge_labels=None,
    title: str | None = None,
) -> Path:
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
    masked = np.ma.masked_where(~valid, cost)
    dk = k[1] - k[0] if k.size > 1 else 1.0
    da = a[1] - a[0] if a.size > 1 else 1.0
    extent = (k[0] - dk / 2, k[-1] + dk / 2, a[0] - da / 2, a[-1] + da / 2)

    fig, ax = _figure(figsize=(11, 5.8))
    cmap = matplotlib.colormaps["viridis"].with_extremes(bad="#c8c8c8")
    vmin, vmax = (float(masked.min()), float(masked.max())) if masked.count() else (0.0, 1.0)
    img = ax.imshow(
        masked.T, origin="lower", extent=extent, aspect="auto", cmap=cmap, vmin=vmin, vmax=vmax,
        interpolation="nearest", zorder=1,
    )  # fmt: skip
    collides = _collision_states(costmap)
    for mask, hatch in ((~valid & ~collides, "///"), (collides, "xx")):
        if np.any(mask):
            ax.contourf(
                k, a, mask.T.astype(float), levels=[0.5, 1.5], colors="none", hatches=[hatch],
                zorder=2,
            )  # fmt: skip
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
    if np.any(~valid & ~collides):
        handles.append(Patch(facecolor="#c8c8c8", hatch="///", edgecolor="0.3", label="invalid"))
    if np.any(collides):
        handles.append(Patch(facecolor="#c8c8c8", hatch="xx", edgecolor="0.3", label="collision"))
    labels = _edge_decorations(ax, costmap, edge_labels)
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_xlabel("path parameter k (path units, l per edge)")
    ax.set_ylabel("tool rotation δα (deg)")
    cbar = fig.colorbar(img, ax=ax, pad=0.02)
    cbar.set_label("TCP deviation |δx| (mm)")
    ax.legend(handles=handles, loc="lower right", framealpha=0.9, fontsize=9)
    if title:
        fig.suptitle(title, fontsize=11)
    _tight_layout(fig)
    _refit(fig, labels)
    return fig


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
) -> Path:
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
    fig, (top, bottom) = _figure(
        nrows=2, ncols=1, figsize=(11, 6.8), sharex=True, gridspec_kw={"height_ratios": [1.1, 1]}
    )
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
    top.grid(alpha=0.3)
    for i, (name, color) in enumerate(zip(("δx", "δy", "δz"), ("#1f77b4", "#2ca02c", "#9467bd"),
                                          strict=True)):  # fmt: skip
        bottom.plot(k, dx[:, i], color=color, lw=1.5, label=f"{name} planned")
    bottom.axhline(0.0, color="black", lw=0.6)
    bottom.set_ylabel("deviation (mm), robot base frame")
    bottom.set_xlabel("path parameter k (path units, l per edge)")
    bottom.legend(loc="upper right", fontsize=9, ncol=3)
    bottom.grid(alpha=0.3)
    labels = []
    if k.size:
        bottom.set_xlim(float(np.nanmin(k)), float(np.nanmax(k)))
    if costmap is not None:
        labels = _edge_decorations(top, costmap, edge_labels, top_labels=True)
        _edge_decorations(bottom, costmap, edge_labels, top_labels=False)
    if title:
        fig.suptitle(title, fontsize=11)
    _tight_layout(fig)
    _refit(fig, labels)
    return fig
