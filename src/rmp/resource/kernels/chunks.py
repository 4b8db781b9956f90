"""Bulk evaluation of the kernels in cache-sized chunks of states: the one chunking layer of the
resource model (IK, joint torques, TCP deviation and the state-cost chain all go through it)."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from rmp.resource.kernels.ik import Pose
from rmp.resource.kernels.soa import Vec3

#: States per chunk (the component arrays of a chunk stay in the CPU caches).
CHUNK = 8192


def evaluate_in_chunks(
    n: int,
    kernel: Callable[[slice], Sequence],
    widths: Sequence[int | None],
    dtypes=None,
    given: Sequence[np.ndarray | None] | None = None,
) -> list[np.ndarray]:
    """Run ``kernel(sl)`` on slices of at most :data:`CHUNK` of ``n`` states and gather results.

    ``kernel`` returns one entry per output: for width ``w`` a sequence of ``w`` components
    (arrays of shape (len(sl),) or constant floats), for width ``None`` one array. Returns
    arrays of shape (n, w) or (n,), dtype float unless ``dtypes`` says otherwise; an array of
    ``given`` (of that shape and dtype; None: a new one) is written in place of a new one.
    """
    dtypes = dtypes or [float] * len(widths)
    given = given or [None] * len(widths)
    outs = [
        np.empty(n if w is None else (n, w), dtype=dt) if g is None else g
        for w, dt, g in zip(widths, dtypes, given, strict=True)
    ]
    with np.errstate(invalid="ignore", divide="ignore"):
        for start in range(0, n, CHUNK):
            sl = slice(start, min(start + CHUNK, n))
            for out, result in zip(outs, kernel(sl), strict=True):
                if out.ndim == 1:
                    out[sl] = result
                else:
                    for i, comp in enumerate(result):
                        out[sl, i] = comp
    return outs


def flatten_poses(poses) -> tuple[np.ndarray, tuple[int, ...]]:
    """Poses of shape (..., 4, 4) as (n, 4, 4) and the batch shape ``...``."""
    t = np.asarray(poses, dtype=float)
    if t.shape[-2:] != (4, 4):
        raise ValueError(f"poses need shape (..., 4, 4), got {t.shape}")
    return t.reshape(-1, 4, 4), t.shape[:-2]


def columns(a: np.ndarray, sl: slice) -> list:
    """Columns of ``a[sl]`` (shape (n, k)) as k contiguous arrays."""
    return [np.ascontiguousarray(a[sl, i]) for i in range(a.shape[1])]


def pose_chunk(poses: np.ndarray, sl: slice) -> Pose:
    """:class:`~rmp.resource.kernels.ik.Pose` components of ``poses[sl]`` (shape (n, 4, 4))."""
    rows = tuple(Vec3(*(np.ascontiguousarray(poses[sl, i, j]) for j in range(3))) for i in range(3))
    return Pose(rows, Vec3(*(np.ascontiguousarray(poses[sl, i, 3]) for i in range(3))))


def status_chunk(status: np.ndarray, sl: slice):
    """The Status of the chunk: ``status`` itself when it is one value for all states."""
    return status if status.ndim == 0 else status[sl]
