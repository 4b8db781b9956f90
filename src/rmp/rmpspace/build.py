"""Build the deviation cost map of an RMP space: the state cost of Eq. 8-11 on a (k, δα) grid.

For every grid state the commanded TCP frame f(k, δα) (Eq. 7) is solved by inverse kinematics in
one arm configuration (KUKA Status), the joint torques of Eq. 3-5 are computed from the link and
end-effector weights and the process force (in the feed frame of the path, the same for every
δα: :func:`feed_frames`), the joint deflections from Eq. 6 (Eq. 8), and the TCP
deviation δx = FK(q + δq) − FK(q) (Eq. 9) and its norm (Eq. 10). Validity layers: IK reachable,
joint limits, wrist-singularity margin |A5| ≥ margin, and joint speed: the LIN from a state to
the same tool rotation on the next row (δα held), at the programmed feed, turns no axis faster
than its limit (the timing model of :mod:`rmp.resource.timing`); and collisions of the robot
and the tool with the table, the fixtures and the workpiece (:mod:`rmp.rmpspace.collision`).
"""

from __future__ import annotations

from collections.abc import Callable
from contextlib import closing
from dataclasses import dataclass

import numpy as np

from rmp.errors import InfeasibleTaskError, InputError
from rmp.job.model import Job
from rmp.job.scene import collision_scene
from rmp.process import feed_frame, force_in_base
from rmp.resource import (
    evaluate_tcp_poses,
    ik_tcp_for_status,
    joint_deflection,
    joint_torques,
    tcp_deviation,
    within_limits,
    wrap_angle,
)
from rmp.resource.timing import lin_joint_speeds, row_steps_too_fast
from rmp.rmpspace.collision import GridCollisions, collision_fields, corner_collisions
from rmp.rmpspace.costmap import CostMap
from rmp.rmpspace.parallel import (
    PARALLEL_MIN_STATES,
    block_workers,
    map_blocks,
    shared_empty,
    tune_allocator,
)
from rmp.rmpspace.space import RmpSpace
from rmp.settings import DEFAULT_CORNER_SPEED_DEG_S

#: Largest grid the map builder accepts (k rows × δα columns); documented in docs/limits.md.
MAX_GRID_STATES = 20_000_000
#: Most δα columns (0.25° over a full turn): the corner turns cost memory ∝ columns².
MAX_ALPHA_COLUMNS = 1441
#: States per block of map rows evaluated at once: bounds the memory of the frames of a block
#: (the state-cost chain itself runs in cache-sized chunks inside ``rmp.resource``).
BLOCK_STATES = 65536
#: Axes whose values the motion unwraps (A4, A6): a row step turns them the short way (a slice
#: of the joint axis: a view, not a gathered copy).
WRIST_TURNS = slice(3, 6, 2)


@dataclass(frozen=True)
class GridSpec:
    """Grid steps of the cost map: ``dk`` path units and ``dalpha_step_deg`` degrees; the wrist
    margin and the orientation speed (``$VEL.ORI1/2``) of the joint-speed layer; the collision
    layer (``collisions``) with ``clearance_mm`` (None: the cell's ``CollisionClearance``)."""

    dk: float = 1.0
    dalpha_step_deg: float = 1.0
    wrist_margin_deg: float = 5.0
    corner_speed_deg_s: float = DEFAULT_CORNER_SPEED_DEG_S
    collisions: bool = True
    clearance_mm: float | None = None


def grid_axes(space: RmpSpace, grid: GridSpec, path=None) -> tuple[np.ndarray, np.ndarray]:
    """The k and δα sample points of the map, both ends included.

    ``path`` is the job file named in errors (grid steps come from its PlanningSettings or the
    command line).

    Returns
    -------
    k : ndarray, shape (n_k,)
    dalpha_deg : ndarray, shape (n_a,)
    """
    if path is None:
        path = space.process.path
    if not (np.isfinite(grid.dk) and grid.dk > 0):
        raise InputError(f"grid step dk must be positive, got {grid.dk:g}", path)
    if not (np.isfinite(grid.dalpha_step_deg) and grid.dalpha_step_deg > 0):
        raise InputError(f"grid step dalpha must be positive, got {grid.dalpha_step_deg:g}", path)
    l_units = float(space.product.l)
    per_edge = l_units / grid.dk
    if abs(per_edge - round(per_edge)) > 1e-9:
        raise InputError(f"grid step dk = {grid.dk:g} must divide l = {l_units:g}", path)
    n_k = int(round(space.k_max / grid.dk)) + 1
    span = space.dalpha_max_deg - space.dalpha_min_deg
    steps = span / grid.dalpha_step_deg
    if abs(steps - round(steps)) > 1e-9:
        raise InputError(
            f"grid step dalpha = {grid.dalpha_step_deg:g} deg must divide the rotation range "
            f"{span:g} deg",
            path,
        )
    n_a = int(round(steps)) + 1
    if n_k * n_a > MAX_GRID_STATES:
        raise InputError(
            f"cost map of {n_k} x {n_a} = {n_k * n_a} states exceeds the limit of "
            f"{MAX_GRID_STATES} states; use a coarser grid (--dk, --dalpha-step or the job's "
            "PlanningSettings)",
            path,
        )
    if n_a > MAX_ALPHA_COLUMNS:
        raise InputError(
            f"cost map of {n_a} tool rotations exceeds the limit of {MAX_ALPHA_COLUMNS} "
            "(0.25 deg over a full turn); use a coarser --dalpha-step or DalphaStep",
            path,
        )
    k = np.arange(n_k) * grid.dk
    dalpha = space.dalpha_min_deg + np.arange(n_a) * grid.dalpha_step_deg
    return k, dalpha


def feed_frames(space: RmpSpace, k, T_base_tcp) -> np.ndarray:
    """The frame of the process force at path parameters ``k`` (...,): x along the feed of the
    edge (``T_W^p(k)``, Algorithm 1), z the commanded tool axis of ``T_base_tcp (..., 4, 4)``.

    The force does not turn with δα (:func:`rmp.process.feed_frame`). Returns (..., 3, 3).
    """
    R_path = space.product.frames(np.asarray(k, float))[..., :3, :3]
    R_path = np.broadcast_to(R_path, np.shape(T_base_tcp)[:-2] + (3, 3))
    return feed_frame(R_path[..., :, 0], np.asarray(T_base_tcp)[..., :3, 2])


def grid_forces(job: Job, space: RmpSpace, k: np.ndarray, T: np.ndarray) -> np.ndarray:
    """The process force in the robot base frame (r, c, 3) at the frames ``T (r, c, 4, 4)`` of
    the rows ``k (r,)``: the feed frame (:func:`feed_frames`) applied to the job's force.

    Where the tool axis is the same bits along every row (a turn about the tool axis leaves it),
    the frame is computed once per row and broadcast over its columns (a read-only view).
    """
    axis = np.asarray(T).view(np.int64)[..., :3, 2]  # the bits of the tool axes
    if T.shape[1] > 1 and bool((axis == axis[:, :1]).all()):
        R_feed = feed_frames(space, k[:, None], T[:, :1])
    else:
        R_feed = feed_frames(space, k[:, None], T)
    force = force_in_base(R_feed, np.asarray(job.process.force_vector_N, float))
    return np.broadcast_to(force, T.shape[:-2] + (3,))


def _evaluate(job: Job, T: np.ndarray, force_base, status: int, wrist_margin_rad: float, out=None):
    """Evaluate the state-cost chain on frames ``T (N, 4, 4)`` with the process force
    ``force_base (N, 3)`` in the base frame (``rmp.resource`` evaluates them in cache-sized
    chunks); ``out``: arrays (N,) and (N, 3) the cost and dx are written into (returned).

    The cost counts only the deviation the controller leaves (the cell's
    ``DeflectionCompensation``): with ``gravity`` the deviation under the weights alone is taken
    off, ``FK(q + δq_all) − FK(q + δq_g)``, at the unloaded solution q of the target.

    Returns cost (N,), dx (N, 3), reachable (N,), in_limits (N,), wrist_ok (N,), q (N, 6) (NaN
    where unreachable).
    """
    cell = job.cell
    robot, ee, g = cell.robot, cell.end_effector, cell.gravity_base_mm_s2
    given = None if out is None else out[::-1]
    ev = evaluate_tcp_poses(robot, ee, T, force_base, g, status, False, given)  # NaN where not ok
    ok = ev.ok
    cost, dx = ev.cost_mm, ev.dx_mm
    if cell.controller_gravity:
        q = np.where(ok[:, None], ev.q, 0.0)
        dq_g = joint_deflection(robot.compliance, joint_torques(robot, ee, q, g, np.zeros(3)))
        d = dx - tcp_deviation(robot, ee, q, dq_g)
        cost = np.where(ok, np.sqrt(np.sum(d * d, axis=-1)), np.nan)
        dx = np.where(ok[:, None], d, np.nan)
        if out is not None:
            out[0][:], out[1][:] = cost, dx
            cost, dx = out
    limits = ok & ev.within_limits
    wrist = ok & (np.abs(ev.q[:, 4]) >= wrist_margin_rad)
    return cost, dx, ok, limits, wrist, ev.q


def status_sample(
    space: RmpSpace, k: np.ndarray, dalpha: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The coarse sub-grid the Status is chosen on: about 41 × 37 of the map's rows and columns.

    Returns the row indices (r,), the column indices (c,) and their TCP poses (r * c, 4, 4).
    """
    ki = np.unique(np.linspace(0, len(k) - 1, min(len(k), 41)).round().astype(int))
    ai = np.unique(np.linspace(0, len(dalpha) - 1, min(len(dalpha), 37)).round().astype(int))
    return ki, ai, space.grid_transform(k[ki], dalpha[ai]).reshape(-1, 4, 4)


def status_counts(job: Job, T: np.ndarray, wrist_margin_deg: float) -> list[int]:
    """For each KUKA Status 0-7, how many of the TCP poses ``T (n, 4, 4)`` it reaches within the
    joint limits and the wrist margin: only the IK of that Status (the same q, bit for bit, as
    the map's state-cost chain, which runs the same kernel on the same chunks)."""
    robot, ee = job.cell.robot, job.cell.end_effector
    margin = np.deg2rad(wrist_margin_deg)
    counts = []
    for status in range(8):
        q, ok = ik_tcp_for_status(robot, ee, T, status)
        valid = ok & within_limits(robot, q) & (np.abs(q[:, 4]) >= margin)
        counts.append(int(np.count_nonzero(valid)))
    return counts


def choose_status(
    job: Job,
    space: RmpSpace,
    k: np.ndarray,
    dalpha: np.ndarray,
    grid: GridSpec,
    named: int | None = None,
) -> int:
    """The arm configuration valid over most of the map (sampled on a coarse sub-grid).

    The job may name one (``named``, its ``Status`` setting); otherwise every Status 0-7 is
    tried on about 40 × 36 states (:func:`status_sample`) and the one with the most states
    within the joint limits and the wrist margin wins (:func:`status_counts`; lowest Status on
    a tie).
    """
    if named is not None:
        return int(named)
    counts = status_counts(job, status_sample(space, k, dalpha)[2], grid.wrist_margin_deg)
    best = int(np.argmax(counts))
    if counts[best] == 0:
        raise InfeasibleTaskError(
            "no arm configuration reaches any state of the task within the joint limits "
            "(is the workpiece placed within the robot's reach?)",
            job.path,
        )
    return best


def _corner_shift_deg(R_end: np.ndarray, R_next: np.ndarray) -> float:
    """Rotation ψ about the common tool axis with R_end · Rz(ψ) = R_next (degrees)."""
    M = R_end.T @ R_next
    return float(np.degrees(np.arctan2(M[1, 0], M[0, 0])))


@dataclass(frozen=True)
class _MapLayers:
    """Cost, deviation and validity layers of the (k, δα) grid, shape (n_k, n_a[, 3])."""

    cost: np.ndarray
    dx: np.ndarray
    reach: np.ndarray
    limits: np.ndarray
    wrist: np.ndarray
    too_fast: np.ndarray  # (n_k - 1, n_a): the same-column step from row i to row i + 1


def _step_too_fast(job: Job, T: np.ndarray, q: np.ndarray, ori_deg_s: float) -> np.ndarray:
    """Same-column row steps whose LIN at the feed overruns an axis speed limit.

    ``T (r, n_a, 4, 4)`` and ``q (r, n_a, 6)`` are consecutive map rows; step ``i`` is the LIN
    from row ``i`` to row ``i + 1`` at the same δα, timed by :func:`lin_joint_speeds` at
    ``$VEL.CP`` = the feed and ``$VEL.ORI1/2`` = ``ori_deg_s``, A4/A6 turning the short way
    (the motion unwraps them). Returns (r - 1, n_a) bool (False where a state is unreachable:
    that state is invalid already).
    """
    shape = q[1:].shape[:2]
    feed = float(job.process.feed_mm_min) / 60.0
    dq = q[1:] - q[:-1]
    dq[..., WRIST_TURNS] = wrap_angle(dq[..., WRIST_TURNS])  # A4/A6 unwrapped, as in the motion
    qdot_max = np.asarray(job.cell.robot.qdot_max, float)
    fast = row_steps_too_fast(T, dq, feed, ori_deg_s, ori_deg_s, qdot_max)  # rows share parts
    if fast is not None:
        return fast
    T0, T1 = T[:-1].reshape(-1, 4, 4), T[1:].reshape(-1, 4, 4)
    speed = lin_joint_speeds(T0, T1, dq.reshape(-1, 6), feed, ori_deg_s, ori_deg_s)
    with np.errstate(invalid="ignore"):
        return np.any(speed > qdot_max, axis=-1).reshape(shape)


def _evaluate_rows(
    job, space, k, dalpha, status, margin, ori_deg_s, out: _MapLayers, on_block, r0, r1
) -> tuple:
    """Rows ``r0 .. r1-1`` of the grid, written into their rows of ``out``: the map layers and
    the speed of the same-column steps inside the block; then ``on_block`` (if any) on the
    block. Returns ``(T, q)`` of the block's first and of its last row, (1, n_a, 4, 4) and
    (1, n_a, 6) (copies: the block's arrays are not kept)."""
    n_r, n_a = r1 - r0, len(dalpha)
    T = space.grid_transform(k[r0:r1], dalpha)
    force = grid_forces(job, space, k[r0:r1], T).reshape(-1, 3)
    rows = (out.cost[r0:r1].reshape(-1), out.dx[r0:r1].reshape(-1, 3))  # views: written into
    _, _, *layers, q = _evaluate(job, T.reshape(-1, 4, 4), force, status, margin, rows)
    for dest, src in zip((out.reach, out.limits, out.wrist), layers, strict=True):
        dest[r0:r1] = src.reshape(dest[r0:r1].shape)
    q = q.reshape(n_r, n_a, 6)
    out.too_fast[r0 : r1 - 1] = _step_too_fast(job, T, q, ori_deg_s)
    if on_block is not None:
        on_block(r0, r1, T, q, out.limits[r0:r1])
    return (T[:1].copy(), q[:1].copy()), (T[-1:].copy(), q[-1:].copy())


def row_blocks(n_k: int, n_a: int) -> list[tuple[int, int]]:
    """The blocks of map rows ``(r0, r1)`` evaluated at once (:data:`BLOCK_STATES` states)."""
    rows = max(1, BLOCK_STATES // n_a)
    return [(r0, min(n_k, r0 + rows)) for r0 in range(0, n_k, rows)]


def _evaluate_grid(
    job: Job,
    space: RmpSpace,
    k: np.ndarray,
    dalpha: np.ndarray,
    status: int,
    margin: float,
    ori_deg_s: float,
    on_progress: Callable[[int, int], None] | None = None,
    on_block: Callable[..., None] | None = None,
    workers: int = 1,
    meanwhile: Callable[[], object] | None = None,
) -> _MapLayers:
    """Eq. 7-11 on the grid ``k (n_k,)`` × ``dalpha (n_a,)``, a block of rows at a time, and the
    speed of the same-column steps between rows (a step across two blocks from the last row of
    one and the first of the next). The blocks are independent: on a large map they run in
    :func:`~rmp.rmpspace.parallel.map_blocks`' worker processes (each writing its own rows of
    the shared layers), with the
    same result. ``on_block(r0, r1, T, q, in_limits)`` sees the TCP frames (r1 - r0, n_a, 4, 4)
    and joint values (r1 - r0, n_a, 6) of every block, in the block's worker (blocks in
    different workers call it concurrently: it must only write the rows r0..r1 it is given,
    into arrays of :func:`~rmp.rmpspace.parallel.shared_empty`). ``workers``: the processes
    (:func:`~rmp.rmpspace.parallel.block_workers`); ``meanwhile()`` runs here while they
    compute."""
    n_k, n_a = len(k), len(dalpha)
    if n_k * n_a >= PARALLEL_MIN_STATES:
        tune_allocator()
    blocks = row_blocks(n_k, n_a)
    shared = workers > 1
    out = _MapLayers(
        shared_empty((n_k, n_a), float, shared),
        shared_empty((n_k, n_a, 3), float, shared),
        shared_empty((n_k, n_a), bool, shared),
        shared_empty((n_k, n_a), bool, shared),
        shared_empty((n_k, n_a), bool, shared),
        shared_empty((max(n_k - 1, 0), n_a), bool, shared),
    )
    out.too_fast[:] = False

    def block(rows):
        return _evaluate_rows(
            job, space, k, dalpha, status, margin, ori_deg_s, out, on_block, *rows
        )

    with closing(map_blocks(block, blocks, n_k * n_a, workers, meanwhile)) as results:
        _gather_blocks(job, out, blocks, results, ori_deg_s, n_k, on_progress)
    return out


def _gather_blocks(job, out: _MapLayers, blocks, results, ori_deg_s, n_k, on_progress) -> None:
    """Take the blocks in order: the row step from each block's last row to the next block's
    first row, and progress."""
    last = None  # (T, q) of the previous block's last row
    for (r0, r1), (first, end) in zip(blocks, results, strict=True):
        if last is not None:
            T_step, q_step = (
                np.concatenate([last[0], first[0]]),
                np.concatenate([last[1], first[1]]),
            )
            out.too_fast[r0 - 1] = _step_too_fast(job, T_step, q_step, ori_deg_s)[0]
        last = end
        if on_progress is not None:
            on_progress(r1, n_k)


def _corner_turns(
    job: Job,
    space: RmpSpace,
    k: np.ndarray,
    edge: np.ndarray,
    junction_rows: np.ndarray,
    step_deg: float,
    status: int,
    margin: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The in-place corner turns: a full circle of tool rotations at each junction row.

    Sampled in the frame of the ending segment at the corner point (a sharp vertex of the
    tool-centre path: a slot's corner or a trimmed inside corner), with the map's δα step; the
    force keeps the feed of the ending edge (the tool has not yet moved along the next one).

    Returns corner_alpha (n_c,), corner_cost (n_j, n_c), corner_valid (n_j, n_c) and the frame
    change ψ of each corner (n_j,) (see :func:`_corner_shift_deg`).
    """
    n_c = int(round(360.0 / step_deg))
    corner_alpha = -180.0 + np.arange(n_c) * step_deg
    n_j = len(junction_rows)
    corner_cost = np.empty((n_j, n_c))
    corner_valid = np.empty((n_j, n_c), bool)
    corner_shift = np.empty(n_j)
    if n_j:
        T = space.grid_transform(k[junction_rows], corner_alpha)
        force = grid_forces(job, space, k[junction_rows], T).reshape(-1, 3)
        c, _, _, li, wr, _ = _evaluate(job, T.reshape(-1, 4, 4), force, status, margin)
        corner_cost[:] = c.reshape(n_j, n_c)
        corner_valid[:] = (li & wr).reshape(n_j, n_c)
        ends, starts = space.product.end_rotations, space.product.rotations
        for j, i in enumerate(junction_rows):
            corner_shift[j] = _corner_shift_deg(ends[edge[i]], starts[edge[i + 1]])
    return corner_alpha, corner_cost, corner_valid, corner_shift


def frame_turn_deg_per_k(space: RmpSpace, k: np.ndarray, junction_rows: np.ndarray):
    """Signed turn of the product frame's x about the tool axis per path unit into every row
    (n_k,), degrees (0 at row 0; into the row after a junction it is measured from the next
    segment's start frame: the corner shift is the corner turn's); None when the path has no
    arc or smooth chain (every turn is 0)."""
    R = space.product.frames(k)[:, :3, :3]
    x, z = R[:, :, 0], R[:, :, 2]
    x0 = x[:-1].copy()
    nxt = space.product.edge_of(k[junction_rows + 1])
    x0[junction_rows] = space.product.rotations[nxt][:, :, 0]
    s = np.sum(np.cross(x0, x[1:]) * z[1:], axis=-1)
    c = np.sum(x0 * x[1:], axis=-1)
    turn = np.zeros(len(k))
    turn[1:] = np.degrees(np.arctan2(s, c)) / np.diff(k)
    return turn if np.any(turn != 0) else None


def _speed_layer(too_fast: np.ndarray, junction_rows: np.ndarray, reach: np.ndarray):
    """The ``joint_speed`` layer (n_k, n_a): a reachable state whose same-column step in from the
    previous row or out to the next row overruns an axis speed limit is invalid.

    Both ends of a too-fast step are taken out, so no path that holds δα across a row step can
    use it. The step from a junction row to the next edge's first row is the corner turn, not
    a row step (its columns are in different frames): it is not judged here.
    """
    steps = too_fast.copy()
    steps[junction_rows[junction_rows < len(steps)]] = False
    bad = np.zeros(reach.shape, bool)
    bad[1:] |= steps
    bad[:-1] |= steps
    return reach & ~bad


def build_costmap(
    job: Job,
    space: RmpSpace | None = None,
    grid: GridSpec | None = None,
    on_progress: Callable[[int, int], None] | None = None,
    grid_source: str | None = None,
    status: int | None = None,
    parallel_from: int | None = None,
    meanwhile: Callable[[], object] | None = None,
) -> CostMap:
    """Compute the cost map of a job's RMP space (Eq. 7-11 on a grid, with validity layers).

    Parameters
    ----------
    job : Job
        The interpreted job (product, process, cell).
    space : RmpSpace, optional
        The job's RMP space; built from the job when not given.
    grid : GridSpec, optional
        Grid steps and the wrist margin; defaults 1 path unit, 1 degree, 5 degrees.
    on_progress : callable, optional
        Called as ``on_progress(rows_done, n_k)`` while the map is computed.
    grid_source : str, optional
        Where the grid steps came from, named in grid errors (default: the job file).
    status : int, optional
        The KUKA Status to plan in (the job's setting); chosen from the map when None.
    parallel_from : int, optional
        Fewest states for which the map's rows run in worker processes (default
        :data:`~rmp.rmpspace.parallel.PARALLEL_MIN_STATES`;
        :data:`~rmp.rmpspace.parallel.IDLE_MIN_STATES` when nothing else of the run uses the
        cores meanwhile). The map is the same bytes either way.
    meanwhile : callable, optional
        Called once in this process while the worker processes compute the map's rows (at
        once when there are none): other work of the run, such as an import, then costs no
        wall time. This process then computes the corner turns, which need no row.

    Returns
    -------
    CostMap
        Cost, deviation vectors and validity on ``n_k × n_a`` states, plus the in-place corner
        turns at the edge junctions.
    """
    space = space or RmpSpace.from_job(job)
    grid = grid or GridSpec()
    k, dalpha = grid_axes(space, grid, grid_source or job.path)
    status = choose_status(job, space, k, dalpha, grid, named=status)
    margin = np.deg2rad(grid.wrist_margin_deg)
    scene = collision_scene(job, grid.clearance_mm) if grid.collisions else None
    n_states = len(k) * len(dalpha)
    workers = block_workers(len(row_blocks(len(k), len(dalpha))), n_states, parallel_from)
    T_flange_tcp = job.cell.end_effector.T_flange_tcp
    rows = GridCollisions(scene, (len(k), len(dalpha)), T_flange_tcp, workers > 1)
    edge = np.asarray(space.product.edge_of(k), int)
    junction_rows = np.flatnonzero(edge[:-1] != edge[1:])
    corners = []

    def beside_the_rows() -> None:  # here, while the workers compute the rows
        if meanwhile is not None:
            meanwhile()
        turns = _corner_turns(job, space, k, edge, junction_rows, grid.dalpha_step_deg, status,
                              margin)  # fmt: skip
        pair = corner_collisions(scene, space, T_flange_tcp, k[junction_rows], turns[0], status,
                                 turns[2])  # fmt: skip
        corners.extend([*turns, pair])

    layers = _evaluate_grid(
        job, space, k, dalpha, status, margin, grid.corner_speed_deg_s, on_progress, rows,
        workers, beside_the_rows,
    )  # fmt: skip
    speed_ok = _speed_layer(layers.too_fast, junction_rows, layers.reach)
    corner_alpha, corner_cost, corner_valid, corner_shift, corner_pair = corners
    collision_ok = rows.pair < 0
    return CostMap(
        k=k,
        dalpha_deg=dalpha,
        cost_mm=layers.cost,
        valid=layers.limits & layers.wrist & speed_ok & collision_ok,
        dx_mm=layers.dx,
        edge=edge,
        mm_per_k=np.asarray(space.product.mm_per_k(k), float),
        junction_rows=junction_rows,
        corner_shift_deg=corner_shift,
        corner_alpha_deg=corner_alpha,
        corner_cost_mm=corner_cost,
        corner_valid=corner_valid & (corner_pair < 0),
        layers={
            "reachable": layers.reach,
            "joint_limits": layers.limits,
            "wrist": layers.wrist,
            "joint_speed": speed_ok,
            **({} if scene is None else {"collision": layers.reach & collision_ok}),
        },
        status=status,
        turn_deg_per_k=frame_turn_deg_per_k(space, k, junction_rows),
        **collision_fields(scene, rows.pair, corner_pair),
    )
