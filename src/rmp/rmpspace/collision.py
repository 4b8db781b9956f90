"""The ``collision`` validity layer of the cost map: robot, spindle and holder against the
table, the fixtures and the workpiece, coarse to fine over the (k, δα) grid.

A state is tested only where it matters (reachable within the joint limits).

* The tool's solids of revolution about the tool axis (spindle body, holder, cutter) stay where
  they are when the tool turns about its axis: one exact test per row decides them.
* The other bodies (robot envelopes, the bracket) need the link frames, taken first only at the
  coarse states (every :data:`COARSE` -th row and column): there their AABBs keep a gap g to
  every obstacle, and a state whose joints differ from its coarse anchor's by Δq moves no point
  of them by more than Σ ρ_i |Δq_i| (:func:`rmp.resource.collision.joint_reach`), so it is
  clear when that stays below g. The others go through the broad phase (exact AABBs,
  :func:`rmp.resource.collision.broad_phase`): a state whose bounds meet no obstacle's is
  clear. Among the rest the exact FCL test runs first on the coarse states; a fine state takes
  the verdict of its coarse cell when all four corners were decided and agree, and is tested
  itself otherwise. Then every state whose verdict differs from a neighbour's (the boundaries)
  is tested, until no taken verdict borders a different one.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np

from rmp.resource import ik_for_status
from rmp.resource.collision import (
    CollisionScene,
    aabb_gaps,
    body_aabbs,
    broad_phase,
    joint_reach,
    narrow_phase,
    parent_frames,
)
from rmp.resource.rotations import invert_pose
from rmp.rmpspace.parallel import shared_empty

#: Stride of the coarse sub-grid (rows and columns).
COARSE = 4
#: No pair (a clear state).
CLEAR = -1
#: The exact tests place a scene's shared FCL objects: one thread at a time (where the map's
#: blocks run on threads of one process).
_FCL_LOCK = threading.Lock()


def _narrow(scene: CollisionScene, parents: np.ndarray, cand: np.ndarray) -> np.ndarray:
    """:func:`~rmp.resource.collision.narrow_phase` under :data:`_FCL_LOCK`."""
    with _FCL_LOCK:
        return narrow_phase(scene, parents, cand)


@dataclass(frozen=True)
class CollisionLayer:
    """``pair (n_k, n_a)``: the first colliding pair of every state (-1 clear or untested);
    ``tested``: the number of exact tests run; ``labels`` name the pairs
    (:meth:`CollisionScene.pair_label`)."""

    pair: np.ndarray
    tested: int
    near: int = 0

    @property
    def ok(self) -> np.ndarray:
        return self.pair < 0


class FlangeFrames:
    """Flange frames ``T_tcp @ T_tcp_flange`` of TCP frames ``T_tcp (..., 4, 4)``, multiplied
    out only for the states indexed (``frames[mask]``, ``frames[rows, cols]``; the same bits as
    indexing the full product). ``T_tcp_flange`` None: ``T_tcp`` are the flange frames."""

    def __init__(self, T_tcp: np.ndarray, T_tcp_flange: np.ndarray | None = None):
        self.T = np.asarray(T_tcp, float)
        self.T_tcp_flange = T_tcp_flange

    def __getitem__(self, key) -> np.ndarray:
        T = self.T[key]
        return T if self.T_tcp_flange is None else T @ self.T_tcp_flange

    def flat(self) -> FlangeFrames:
        """The same frames over the flattened states (N, 4, 4)."""
        return FlangeFrames(self.T.reshape(-1, 4, 4), self.T_tcp_flange)


def _coarse_mask(shape, row_stride: int) -> np.ndarray:
    n_r, n_c = shape
    rows = np.zeros(n_r, bool)
    rows[::row_stride] = True
    rows[-1] = True
    cols = np.zeros(n_c, bool)
    cols[::COARSE] = True
    cols[-1] = True
    return rows[:, None] & cols[None, :]


def _inherit(pair, tested, flat, shape, row_stride):
    """Whether the states ``flat`` (flat indices, (m,)) take the verdict of their coarse cell
    (its four corners were tested and agree), and that verdict (its lower corner's pair)."""
    r, c = np.divmod(flat, shape[1])
    r_lo, c_lo = (r // row_stride) * row_stride, (c // COARSE) * COARSE
    r_hi, c_hi = (
        np.minimum(r_lo + row_stride, shape[0] - 1),
        np.minimum(c_lo + COARSE, shape[1] - 1),
    )
    corners = [pair[i, j] for i in (r_lo, r_hi) for j in (c_lo, c_hi)]
    done = [tested[i, j] for i in (r_lo, r_hi) for j in (c_lo, c_hi)]
    hit = [p >= 0 for p in corners]
    agree = np.all(done, axis=0) & (np.all(hit, axis=0) | ~np.any(hit, axis=0))
    return agree, corners[0]


def _any_body(near: np.ndarray) -> np.ndarray:
    """``near.any(axis=-1)`` of ``near (..., B')`` bool as an OR of its body columns."""
    out = near[..., 0].copy()
    for b in range(1, near.shape[-1]):
        out |= near[..., b]
    return out


def _borders(hit: np.ndarray) -> np.ndarray:
    """States whose verdict differs from a 4-neighbour's."""
    out = np.zeros_like(hit)
    dr = hit[1:] != hit[:-1]
    dc = hit[:, 1:] != hit[:, :-1]
    out[1:] |= dr
    out[:-1] |= dr
    out[:, 1:] |= dc
    out[:, :-1] |= dc
    return out


def _anchored_near(scene, q, T_flange, check, row_stride, sel) -> np.ndarray:
    """(n_r, n_c, B') bool: body ``sel[b]`` may be near an obstacle at the state (the anchor
    gap bound of the module docstring cannot clear it).

    The anchors are every ``row_stride``-th row and :data:`COARSE`-th column; the link frames,
    AABBs and gaps are computed on the judged anchors alone (n_ar, n_ac[, B'])."""
    n_r, n_c = check.shape
    rows, cols = np.arange(0, n_r, row_stride), np.arange(0, n_c, COARSE)
    at = check[np.ix_(rows, cols)]  # (n_ar, n_ac): the anchor is judged
    r_at, c_at = np.nonzero(at)
    parents = parent_frames(scene.robot, q[rows[r_at], cols[c_at]])
    parents[:, 7] = T_flange[rows[r_at], cols[c_at]]
    gap = np.full(at.shape + (sel.size,), -np.inf)
    gap[r_at, c_at] = aabb_gaps(scene, *body_aabbs(scene, parents[:, scene.links[sel]], sel), sel)
    rho = np.array([joint_reach(scene, [b]) for b in sel])  # (B', 6)
    moved = _against_anchors(np.subtract, q, q[np.ix_(rows, cols)], row_stride, float)
    np.abs(moved, out=moved)
    moved = moved @ rho.T  # (n_r, n_c, B')
    with np.errstate(invalid="ignore"):  # an unjudged anchor's gap is -inf: nothing is below it
        near = _against_anchors(np.less, moved, gap, row_stride, bool)
    np.invert(near, out=near)
    near &= check[..., None]
    return near


def _against_anchors(op, values: np.ndarray, anchored: np.ndarray, row_stride: int, dtype):
    """``op(values, spread)`` with ``spread`` the anchors' ``anchored (n_ar, n_ac, k)`` spread to
    every state of their cells (state (i, j) takes anchor (i // row_stride, j // COARSE)), for
    ``values (n_r, n_c, k)``: a new (n_r, n_c, k) array of ``dtype``. The anchors are spread
    along the columns only; along the rows a cell's ``row_stride`` rows share them by
    broadcasting."""
    n_r, n_c = values.shape[:2]
    by_col = np.repeat(anchored, COARSE, axis=1)[:, :n_c]  # (n_ar, n_c, k)
    out = np.empty(values.shape, dtype)
    full = (n_r // row_stride) * row_stride  # the rows of whole cells
    cells = (full // row_stride, row_stride) + values.shape[1:]
    op(values[:full].reshape(cells), by_col[: cells[0], None], out=out[:full].reshape(cells))
    if full < n_r:
        op(values[full:], by_col[cells[0]][None], out=out[full:])
    return out


def _coaxial_pairs(scene, T_flange, check, sel) -> np.ndarray:
    """The first colliding pair (n_r,) of the tool's solids of revolution ``sel`` on every row:
    turning δα about the tool axis leaves them in place, so one exact test per row decides."""
    out = np.full(check.shape[0], CLEAR, np.int64)
    rows = np.flatnonzero(check.any(axis=1))
    if sel.size == 0 or rows.size == 0:
        return out
    cols = np.argmax(check[rows], axis=1)
    parents = np.zeros((rows.size, 8, 4, 4))
    parents[:, 7] = T_flange[rows, cols]
    out[rows] = _narrow(scene, parents, broad_phase(scene, parents, sel))
    return out


def collision_layer(
    scene: CollisionScene,
    q: np.ndarray,
    T_flange: np.ndarray | FlangeFrames,
    check: np.ndarray,
    row_stride: int = COARSE,
) -> CollisionLayer:
    """The first colliding pair of every state of a grid of joint values ``q (n_r, n_c, 6)``
    with flange frames ``T_flange (n_r, n_c, 4, 4)`` (an array or :class:`FlangeFrames`).

    Only states with ``check (n_r, n_c)`` are judged (the others are returned clear);
    ``row_stride`` is the coarse row step (1: rows are unrelated, e.g. separate corners).
    """
    shape = check.shape
    pair = np.full(shape, CLEAR, np.int64)
    if scene.empty or not check.any():
        return CollisionLayer(pair, 0)
    if not isinstance(T_flange, FlangeFrames):
        T_flange = FlangeFrames(T_flange)
    row_pair = _coaxial_pairs(scene, T_flange, check, np.flatnonzero(scene.coaxial))
    row_hit = (row_pair >= 0)[:, None]
    others = np.flatnonzero(~scene.coaxial)
    layer = _other_pairs(scene, q, T_flange, check & ~row_hit, row_stride, others)
    pair = np.where(row_hit, row_pair[:, None], layer.pair)
    pair[~check] = CLEAR
    return CollisionLayer(pair, layer.tested + int(np.count_nonzero(row_hit)), layer.near)


def _other_pairs(scene, q, T_flange, check, row_stride, sel) -> CollisionLayer:
    """The layer of the bodies ``sel`` that turn with δα (robot envelopes, bracket): anchored
    cull, then the exact test coarse to fine (module docstring)."""
    shape = check.shape
    pair = np.full(shape, CLEAR, np.int64)
    if sel.size == 0 or not check.any():
        return CollisionLayer(pair, 0)
    body_near = _anchored_near(scene, q, T_flange, check, row_stride, sel)
    near = _any_body(body_near)
    if not near.any():
        return CollisionLayer(pair, 0)
    tested = ~near  # far from every obstacle: clear for certain
    q_flat = q.reshape(-1, 6)
    T_flat = T_flange.flat()

    def test(mask):
        idx = np.flatnonzero(mask & ~tested)
        if idx.size:
            parents = parent_frames(scene.robot, q_flat[idx])
            parents[:, 7] = T_flat[idx]
            cand = np.zeros((idx.size, len(scene.bodies), len(scene.obstacles)), bool)
            cand[:, sel] = body_near.reshape(-1, sel.size)[idx][..., None]
            cand &= broad_phase(scene, parents, sel) & scene.allowed[None]
            pair.flat[idx] = _narrow(scene, parents, cand)
        tested.flat[idx] = True
        return idx.size

    n = test(near & _coarse_mask(shape, row_stride))
    open_ = np.flatnonzero(near & ~tested)  # judged only at their cell's corners so far
    agree, verdict = _inherit(pair, tested, open_, shape, row_stride)
    taken = np.zeros(shape, bool)
    taken.flat[open_[agree]] = True
    pair.flat[open_[agree]] = verdict[agree]
    n += test(near & ~tested & ~taken)
    while True:
        todo = taken & _borders(pair >= 0)
        if not todo.any():
            break
        taken &= ~todo
        tested &= ~todo
        n += test(todo)
    return CollisionLayer(pair, n, int(near.sum()))


def pair_dtype(scene: CollisionScene | None) -> np.dtype:
    """The smallest signed integer type holding every pair index of ``scene`` and -1 (the
    pair layer of a long map is as large as its cost layer in int64)."""
    n = 0 if scene is None else int(scene.allowed.size)
    return np.dtype(np.int16 if n <= np.iinfo(np.int16).max else np.int32)


class GridCollisions:
    """The collision layer of a cost map, filled block by block as the map's rows are solved
    (the ``on_block`` callback of the map builder, called in the blocks' workers: each call
    writes its own rows): ``pair (n_k, n_a)`` of :func:`pair_dtype`, -1 clear; with ``shared``
    its arrays are in shared memory (:func:`~rmp.rmpspace.parallel.shared_empty`) for the
    worker processes."""

    def __init__(
        self, scene: CollisionScene | None, shape: tuple[int, int], T_flange_tcp, shared=False
    ):
        self.scene = scene
        self.pair = shared_empty(shape, pair_dtype(scene), shared)
        self.pair[:] = CLEAR
        self._tested = shared_empty(shape[:1], np.int64, shared)  # tests of the block at r0
        self._tested[:] = 0
        self.T_tcp_flange = invert_pose(np.asarray(T_flange_tcp, float))

    @property
    def tested(self) -> int:
        """The exact tests run over the blocks judged so far."""
        return int(self._tested.sum())

    def __call__(self, r0: int, r1: int, T: np.ndarray, q: np.ndarray, in_limits) -> None:
        """Judge map rows r0..r1: TCP frames ``T (r, n_a, 4, 4)``, joints ``q (r, n_a, 6)``."""
        if self.scene is None:
            return
        T_flange = FlangeFrames(T, self.T_tcp_flange)
        layer = collision_layer(self.scene, q, T_flange, np.asarray(in_limits, bool))
        self.pair[r0:r1] = layer.pair
        self._tested[r0] = layer.tested


def corner_collisions(
    scene: CollisionScene | None, space, T_flange_tcp, k_junction, corner_alpha, status, check
) -> np.ndarray:
    """First colliding pair (n_j, n_c) of the in-place corner turns at ``k_junction (n_j,)``
    and tool rotations ``corner_alpha (n_c,)`` (frame of the ending edge), for the states with
    ``check (n_j, n_c)``; the joint values are the Status ``status`` IK solution."""
    check = np.asarray(check, bool)
    if scene is None or not check.any():
        return np.full(check.shape, CLEAR, np.int64)
    T = space.grid_transform(np.asarray(k_junction, float), np.asarray(corner_alpha, float))
    T_flange = T @ invert_pose(np.asarray(T_flange_tcp, float))
    q, ok = ik_for_status(scene.robot, T_flange, status)
    return collision_layer(scene, np.nan_to_num(q), T_flange, check & ok, row_stride=1).pair


def collision_fields(scene: CollisionScene | None, pair, corner_pair) -> dict:
    """The collision entries of a :class:`CostMap` (none without a scene)."""
    if scene is None:
        return {}
    labels = tuple(scene.pair_label(i) for i in range(scene.allowed.size))
    return dict(collision_pair=pair, corner_collision_pair=corner_pair, collision_labels=labels)
