"""The fixed ticks of :mod:`rmp.output.ticks` draw what matplotlib's own axes draw: the same
tick values and labels, and the same pixels (marks, labels, axis labels, offset texts, grid),
on every side and at another resolution."""

from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image

from rmp.output import plots
from rmp.output.ticks import FixedTicks, axis_ticks, fix_ticks

#: (x limits, y limits) of the axes drawn: a cost map, tiny values with an offset text, wide
#: negative values, a short span far from zero.
LIMITS = {
    "map": ((-0.5, 400.5), (-182.5, 182.5)),
    "tiny": ((0.0, 3.0), (1.234560, 1.234580)),
    "wide": ((-12.0, 7.5), (-2500.0, 0.0)),
    "offset x": ((10000.001, 10000.004), (0.0, 1.0)),
}
#: fix_ticks arguments and the matplotlib calls that make its own axes look so.
SIDES = {
    "bottom left": ({}, lambda ax: None),
    "right, no x": ({"x": None, "y": "right"}, lambda ax: (
        ax.yaxis.tick_right(), ax.yaxis.set_label_position("right"), ax.xaxis.set_ticks([]),
        ax.set_xlabel(""))),
    "grid, no x labels": ({"x_labels": False, "grid_alpha": 0.3}, lambda ax: (
        ax.grid(alpha=0.3), ax.tick_params(axis="x", labelbottom=False))),
}  # fmt: skip


def _axes(limits):
    fig = plots._figure((6, 4))
    ax = fig.add_axes((0.2, 0.2, 0.6, 0.6))
    ax.set_xlim(*limits[0])
    ax.set_ylim(*limits[1])
    ax.set_xlabel("path parameter k")
    ax.set_ylabel("δα (deg)")
    ax.plot([limits[0][0], limits[0][1]], [limits[1][0], limits[1][1]], color="red")
    return fig, ax


def _pixels(fig, dpi=None) -> np.ndarray:
    if dpi is None:
        fig.canvas.draw()
        return np.asarray(fig.canvas.buffer_rgba()).copy()
    out = io.BytesIO()
    fig.savefig(out, format="png", dpi=dpi)
    return np.asarray(Image.open(out).convert("RGBA"))


@pytest.mark.parametrize("limits", LIMITS)
@pytest.mark.parametrize("sides", SIDES)
def test_fixed_ticks_draw_matplotlibs_axes(limits, sides):
    kwargs, style = SIDES[sides]
    theirs, ax = _axes(LIMITS[limits])
    style(ax)
    ours, ax2 = _axes(LIMITS[limits])
    style(ax2)
    fixed = fix_ticks(ax2, **kwargs)
    assert not ax2.xaxis.get_visible() and not ax2.yaxis.get_visible()
    assert fixed in ax2.artists
    np.testing.assert_array_equal(_pixels(ours), _pixels(theirs))


def test_fixed_ticks_are_the_axis_ticks_and_follow_the_resolution():
    theirs, ax = _axes(LIMITS["tiny"])
    ours, ax2 = _axes(LIMITS["tiny"])
    fixed = fix_ticks(ax2)
    theirs.canvas.draw()
    for name, axis in (("x", ax.xaxis), ("y", ax.yaxis)):
        drawn = [t for t in axis.get_major_ticks() if t.label1.get_visible()]
        lo, hi = sorted(axis.get_view_interval())
        shown = [t.label1.get_text() for t in drawn if lo <= t.get_loc() <= hi]
        assert [t.get_text() for t in fixed.labels[name]] == shown
        assert list(axis_ticks(axis).labels) == shown
    assert fixed.offsets["y"].get_text() == ax.yaxis.get_offset_text().get_text() != ""
    assert [t.get_text() for t in fixed.axis_labels.values()] == ["path parameter k", "δα (deg)"]
    # drawn at twice the resolution, the texts and marks are where matplotlib puts them
    np.testing.assert_array_equal(_pixels(ours, 2 * ours.dpi), _pixels(theirs, 2 * theirs.dpi))


def test_fixed_ticks_have_one_collection_per_axis():
    fig, ax = _axes(LIMITS["map"])
    fixed = fix_ticks(ax, grid_alpha=0.3)
    assert isinstance(fixed, FixedTicks)
    for name, axis in (("x", ax.xaxis), ("y", ax.yaxis)):
        locs = axis_ticks(axis).locs
        assert len(fixed.marks[name].get_offsets()) == locs.size == len(fixed.labels[name])
        grid = np.asarray(fixed.grid[name].get_segments())
        np.testing.assert_allclose(grid[:, 0, 0 if name == "x" else 1], locs)
