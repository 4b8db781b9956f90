"""``plan``: Algorithm 2 on a cost map with the T-RRT, the exact grid optimum or the baseline.

Every result is re-scored by ``objectives.path_metrics`` so values of all planners compare. Each
T-RRT tree's path is resampled at every row and snapped to the grid by the closest feasible grid
path (least total |Δcolumn| to the resampled path, same DP machinery and constraints); its
corner turns are then the best ones for the objective given those rows; the plan keeps the tree
whose snapped path scores best. A returned T-RRT or grid path is always forward-only, within the
rate limit and valid.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from rmp.errors import InfeasibleTaskError, InputError
from rmp.median import median
from rmp.planning.baseline import baseline_path, constant_orientation_path
from rmp.planning.feasibility import Ends, blocking_of, plan_ends
from rmp.planning.grid import (
    DPSpec,
    backtrack,
    backtrack_batch,
    complete_corners_many,
    run_dp,
    runs,
    solve_objective,
    solve_objective_batch,
)
from rmp.planning.objectives import best_turn, check_objective, path_metrics
from rmp.planning.path import PlannedPath
from rmp.planning.problem import Problem, check_map, default_epsilon, prepare, start_goal
from rmp.rmpspace.costmap import CostMap
from rmp.settings import PLANNERS
from rmp.tolerances import GRID_SNAP, WINDOW_FLOOR


def _columns(cm: CostMap, a: np.ndarray) -> np.ndarray:
    u = (a - float(cm.dalpha_deg[0])) / cm.dalpha_step_deg
    j = np.rint(u)
    on = (np.abs(u - j) <= GRID_SNAP) & (j >= 0) & (j <= cm.n_alpha - 1)
    return np.where(on, j, -1).astype(np.int64)


@dataclass(frozen=True)
class _Task:
    """What every planner of one ``plan`` call shares: the map and the rate limit, the prepared
    map (None for the baselines: they only score a path), the objective, ε, the rotation limit,
    the start and goal columns (None for the baselines) and the start time; ``ends`` how they
    were chosen (``feasibility.plan_ends``; None: Eq. 15's, not yet checked); ``scored`` keeps
    the metrics of every path scored (a path is often scored again: the chosen tree when it is
    finished, a refinement that returns its own path)."""

    costmap: CostMap
    rate_deg_per_mm: float
    problem: Problem | None
    objective: str
    eps: float
    limit: float | None
    start: int | None
    goal: int | None
    t0: float
    ends: Ends | None = None
    scored: dict = field(default_factory=dict, compare=False, repr=False)

    def metrics(self, a: np.ndarray, corners):
        """``path_metrics`` of rows ``a`` (n_k,) and ``corners`` under the task's limits (the
        same inputs give the same numbers, so a path scored before is not scored again)."""
        a = np.asarray(a, dtype=float)
        corners = tuple(corners)
        key = (a.tobytes(), corners)
        m = self.scored.get(key)
        if m is None:
            cm, rate = self.costmap, self.rate_deg_per_mm
            m = self.scored[key] = path_metrics(cm, a, corners, self.eps, rate, self.limit)
        return m

    def infeasible(self, fallback: str) -> InfeasibleTaskError:
        """The error naming the first blocked band (``fallback`` when no band blocks)."""
        return _infeasible(self.problem, self.start, self.goal, self.limit, fallback)

    def gave_up(self, what: str) -> InfeasibleTaskError:
        """``InfeasibleTaskError`` naming the blocked band when the grid finds no path, else
        ``PlannerGaveUp(what)``: the task is feasible, the sampling planner missed it."""
        blocking = blocking_of(self.problem, self.start, self.goal, self.limit)
        if blocking is not None:
            return InfeasibleTaskError(blocking.message())
        return PlannerGaveUp(f"{what} (a feasible path exists)")


class PlannerGaveUp(InfeasibleTaskError):
    """The T-RRT found no path on a task the grid solves (exit 3 when not caught; ``rmp plan``
    writes the grid optimum instead, ``pipeline.run_planners``)."""


def _finish(task: _Task, planner: str, a, corners, seed, extra) -> PlannedPath:
    """The ``PlannedPath`` of rows ``a`` (n_k,) and ``corners``, scored by the evaluator."""
    seconds = time.perf_counter() - task.t0  # the plan, not its final scoring
    cm = task.costmap
    a = np.asarray(a, dtype=float)
    m = task.metrics(a, corners)
    return PlannedPath(
        planner=planner,
        objective=task.objective,
        k=np.asarray(cm.k, dtype=float).copy(),
        dalpha_deg=a,
        j=_columns(cm, a),
        cost_mm=m.cost_mm,
        corners=tuple(corners),
        rotation_deg=m.rotation_deg,
        corner_rotation_deg=m.corner_rotation_deg,
        value=m.value(task.objective),
        work=m.work,
        mean_mm=m.mean_mm,
        max_mm=m.max_mm,
        valid=m.valid,
        violations=m.violations,
        invalid_rows=m.invalid_rows,
        epsilon=task.eps,
        rate_deg_per_mm=task.rate_deg_per_mm,
        rotation_limit_deg=task.limit,
        seconds=seconds,
        seed=seed,
        extra=extra,
    )


def _infeasible(problem: Problem, start: int, goal: int, limit, fallback: str):
    blocking = blocking_of(problem, start, goal, limit)
    return InfeasibleTaskError(blocking.message() if blocking is not None else fallback)


def _rows_feasible(problem: Problem, cols: np.ndarray) -> bool:
    """Rows valid and in-edge steps within the rate window (corners checked separately)."""
    if not problem.valid[np.arange(problem.n_k), cols].all():
        return False
    step_ok = np.abs(np.diff(cols)) <= problem.window
    step_ok[problem.junction_at[:-1] >= 0] = True
    return bool(step_ok.all())


def _nearest_columns(problem: Problem, t: np.ndarray, start: int, goal: int) -> np.ndarray:
    """The grid path of least Σ |j_i - t_i| ignoring validity and the rate windows ≥ 1.

    Rows of a run with rate window 0 share one column (the integer nearest their median, the
    better of the two around it); other rows are rounded. The first and last rows are the start
    and goal columns (with their runs). Shape (n_k,).
    """
    n_a = problem.n_a
    cols = np.clip(np.rint(t), 0, n_a - 1).astype(np.int64)
    held = [(i0, i1) for i0, i1, kind in runs(problem) if kind == "hold"]
    for i0, i1 in held:
        seg = t[i0 : i1 + 1]
        lo = int(np.clip(np.floor(median(seg)), 0, n_a - 1))
        hi = min(lo + 1, n_a - 1)
        cols[i0 : i1 + 1] = hi if np.abs(hi - seg).sum() < np.abs(lo - seg).sum() else lo
    cols[0], cols[-1] = start, goal
    if held and held[0][0] == 0:
        cols[: held[0][1] + 1] = start
    if held and held[-1][1] == problem.n_k - 1:
        cols[held[-1][0] :] = goal
    return cols


def snap_to_grid(problem, target_deg, objective, eps, start, goal, limit):
    """A feasible grid path close to ``target_deg`` (n_k,) with its best corners; or None.

    The nearest grid path (``_nearest_columns``) when it is feasible (it is then the closest
    one); otherwise the DP path of least Σ |j_i - t_i| (t the target in column units) under all
    constraints. Corner turns are then the best ones for ``objective`` with the rows fixed (a
    DP over windings under a rotation limit). Returns ``(columns (n_k,), corners)``.
    """
    return snap_all(problem, [target_deg], objective, eps, start, goal, limit)[0]


#: Largest batch of tracking DPs (members × rows × columns) ``snap_all`` runs at once; each
#: member carries its own node costs (8 B a state).
SNAP_BATCH_STATES = 4_000_000


def snap_all(problem, targets, objective, eps, start, goal, limit):
    """``snap_to_grid`` of every target of ``targets`` (each (n_k,) degrees), in order; the
    tracking DPs of the targets whose nearest grid path is not feasible run side by side
    (``_tracking_paths``). A list of ``(columns (n_k,), corners)`` or None."""
    cm = problem.costmap
    t_of = [
        (np.asarray(target, dtype=float) - float(cm.dalpha_deg[0])) / cm.dalpha_step_deg
        for target in targets
    ]
    near = [_nearest_columns(problem, t, start, goal) for t in t_of]
    usable = [
        n
        for n, cols in enumerate(near)
        if limit is None and cols[0] == start and _rows_feasible(problem, cols)
    ]
    out: list = [None] * len(targets)
    found = complete_corners_many(problem, [near[n] for n in usable], objective, eps)
    for n, corners in zip(usable, found, strict=True):
        out[n] = None if corners is None else (near[n], corners)
    pending = [(n, t) for n, t in enumerate(t_of) if out[n] is None]
    tracked = [(n, res) for n, res in _tracking_paths(problem, pending, start, goal, limit)]
    tracked = [(n, res.columns) for n, res in tracked if res is not None]
    if limit is None:
        found = complete_corners_many(problem, [cols for _, cols in tracked], objective, eps)
        for (n, cols), corners in zip(tracked, found, strict=True):
            out[n] = (cols, corners)
        return out
    for n, cols in tracked:
        only = np.zeros((problem.n_k, problem.n_a), dtype=bool)
        only[np.arange(problem.n_k), cols] = True
        corners = solve_objective(problem, objective, eps, start, goal, limit, only).corners
        out[n] = (cols, corners)
    return out


class _TrackingCost:
    """The node costs ``|j - t_i|`` of the tracking DP, row by row on demand (``DPSpec.node``
    is only indexed by rows, row slices and ``[row, ..., columns]``): ``t`` (n_k,) or
    (n_k, n_b) in column units gives rows (n_a,) or (n_b, n_a), the same numbers as the whole
    array; ``[row, ..., columns]`` makes those columns alone."""

    def __init__(self, t: np.ndarray, n_a: int):
        self.t, self.cols = t, np.arange(n_a)

    def __getitem__(self, rows):
        if isinstance(rows, tuple):  # (row, ..., columns)
            return np.abs(self.cols[rows[-1]] - self.t[rows[0]][..., None])
        return np.abs(self.cols - self.t[rows][..., None])


def _tracking_paths(problem, pending, start, goal, limit):
    """``(n, DPResult or None)`` of the path of least Σ |j_i - t_i| for every ``(n, t)`` of
    ``pending`` (t (n_k,) in column units): one batch DP (``grid.run_dp``) for up to
    ``SNAP_BATCH_STATES`` states of members without a rotation limit, else one DP each."""
    n_k, n_a = problem.n_k, problem.n_a
    size = 1 if limit is not None else max(SNAP_BATCH_STATES // (n_k * n_a), 1)
    for g in range(0, len(pending), size):
        group = pending[g : g + size]
        if len(group) == 1:
            n, t = group[0]
            spec = DPSpec(mode="sum", node=_TrackingCost(t, n_a), mask=problem.valid)
            yield n, backtrack(problem, run_dp(problem, spec, start, limit), goal)
            continue
        t = np.stack([t for _, t in group], axis=1)  # (n_k, n_b)
        mask = np.broadcast_to(problem.valid[:, None, :], (n_k, len(group), n_a))
        spec = DPSpec(mode="sum", node=_TrackingCost(t, n_a), mask=mask)
        found = backtrack_batch(problem, run_dp(problem, spec, start), goal)
        for (n, _), res in zip(group, found, strict=True):
            yield n, res


def _tube(problem, columns, half_width_deg: float) -> np.ndarray:
    """The states within ±``half_width_deg`` of the path ``columns`` (n_k,), (n_k, n_a) bool:
    ``|j - columns| ≤ w`` as ``j - columns + w ∈ [0, 2w]`` (unsigned: one comparison)."""
    w = int(np.floor(half_width_deg / problem.costmap.dalpha_step_deg + WINDOW_FLOOR))
    d = np.arange(problem.n_a, dtype=np.int32)[None, :] - np.asarray(columns, np.int32)[:, None]
    d += w
    return d.view(np.uint32) <= 2 * w


def refine_in_tube(problem, columns, objective, eps, start, goal, limit, half_width_deg):
    """The best grid path within ±``half_width_deg`` of the path ``columns`` (n_k,): the exact
    DP (``grid.solve_objective``) on the states of that tube. ``columns`` itself lies in the
    tube, so a feasible path is always found; returns ``(columns (n_k,), corners)``."""
    tube = _tube(problem, columns, half_width_deg)
    res = solve_objective(problem, objective, eps, start, goal, limit, tube)
    return None if res is None else (res.columns, res.corners)


def refine_in_tubes(problem, paths, objective, eps, start, goal, limit, half_width_deg):
    """``refine_in_tube`` of every path of ``paths`` (each (n_k,) columns), one batch DP for
    all of them without a rotation limit (``grid.solve_objective_batch``: the same result for
    each path); a list of ``(columns (n_k,), corners)`` or None."""
    if limit is not None or len(paths) < 2:
        args = (objective, eps, start, goal, limit, half_width_deg)
        return [refine_in_tube(problem, cols, *args) for cols in paths]
    tubes = np.empty((problem.n_k, len(paths), problem.n_a), dtype=bool)
    for b, cols in enumerate(paths):
        tubes[:, b] = _tube(problem, cols, half_width_deg)
    found = solve_objective_batch(problem, objective, eps, start, goal, tubes)
    return [None if res is None else (res.columns, res.corners) for res in found]


def _check_arguments(planner, objective, time_limit_s, epsilon, rotation_limit_deg) -> None:
    """InputError for an unknown planner or objective or an out-of-range setting."""
    if planner not in PLANNERS:
        raise InputError(f"unknown planner {planner!r}; choose one of {', '.join(PLANNERS)}")
    check_objective(objective)
    if not (isinstance(time_limit_s, int | float) and np.isfinite(time_limit_s)) or (
        time_limit_s <= 0
    ):
        raise InputError(f"time limit must be positive, got {time_limit_s!r} s")
    if epsilon is not None and not (np.isfinite(epsilon) and epsilon >= 0):
        raise InputError(f"epsilon must be a non-negative number, got {epsilon!r}")
    if rotation_limit_deg is not None and not (rotation_limit_deg > 0):
        raise InputError(f"rotation limit must be positive, got {rotation_limit_deg!r} deg")


def plan(
    costmap: CostMap,
    planner: str = "trrt",
    objective: str = "work",
    *,
    seed: int | None = None,
    time_limit_s: float = 5.0,
    epsilon: float | None = None,
    rate_deg_per_mm: float = 2.0,
    rotation_limit_deg: float | None = None,
    settings=None,
    problem: Problem | None = None,
) -> PlannedPath:
    """Plan the tool rotation along the path over ``costmap`` (Algorithm 2).

    The T-RRT and the grid plan between Eq. 15's start and goal when a feasible path joins them,
    else between the reachable minimum of ``feasibility.plan_ends`` (``extra["ends"]``).

    Parameters
    ----------
    planner : ``"trrt"`` (OMPL T-RRT, the paper's planner), ``"grid"`` (exact DP optimum) or
        ``"none"`` (δα = 0, reported even when invalid).
    objective : ``"work"`` (Eq. 12), ``"mean"`` or ``"max"``.
    seed : T-RRT seed; reproducible only for the first plan of a process (see ``trrt``).
    time_limit_s : T-RRT time limit, > 0.
    epsilon : ε of Eq. 12 in mm per (k, δα°) length; default ``default_epsilon(costmap)``.
    rate_deg_per_mm : rotation-rate limit along the path.
    rotation_limit_deg : bound on the accumulated tool rotation, None for no bound.
    settings : ``trrt.TRRTSettings`` for the T-RRT.
    problem : ``prepare(costmap, rate_deg_per_mm)`` when the caller has it: the plans of one
        map then share its checks and the tables the planners cache in it (the same numbers).

    Raises
    ------
    InputError
        Unknown planner or objective, non-positive time limit or rate, negative ε, bad map;
        ``trrt`` where OMPL is not available.
    InfeasibleTaskError
        No valid start or goal, or no feasible path joins any start and goal (names the first
        k band and edge that blocks Eq. 15's start).
    PlannerGaveUp
        (an ``InfeasibleTaskError``) the T-RRT found no path although the grid finds one.
    """
    _check_arguments(planner, objective, time_limit_s, epsilon, rotation_limit_deg)
    if planner == "trrt":
        from rmp.planner_choice import choose_planner

        choose_planner("trrt")  # InputError without OMPL
        from rmp.planning import trrt  # noqa: F401 (OMPL's import is no part of the plan time)
    t0 = time.perf_counter()
    rate = float(rate_deg_per_mm)
    if planner == "none":
        check_map(costmap, rate_deg_per_mm)
        eps = default_epsilon(costmap) if epsilon is None else float(epsilon)
        task = _Task(costmap, rate, None, objective, eps, rotation_limit_deg, None, None, t0)
        a, corners = baseline_path(costmap, objective, eps)
        return _finish(task, "none", a, corners, None, {})
    problem = _prepared(costmap, rate_deg_per_mm, problem)
    eps = default_epsilon(costmap) if epsilon is None else float(epsilon)
    start, goal = start_goal(costmap)
    task = _Task(costmap, rate, problem, objective, eps, rotation_limit_deg, start, goal, t0)
    if planner == "grid":
        return _plan_grid(task)
    return _plan_trrt(task, seed, time_limit_s, settings)


def _with_ends(task: _Task) -> _Task:
    """The task with the ends every planner uses (``feasibility.plan_ends``: Eq. 15's pair
    when a feasible path joins it). Raises InfeasibleTaskError when no pair is joined."""
    ends = plan_ends(task.problem, task.limit)
    return replace(task, start=ends.start, goal=ends.goal, ends=ends)


def _eq15_ends(task: _Task) -> _Task:
    """The task with Eq. 15's ends recorded as the ends planned between (a path the planner
    found joins them)."""
    alpha = np.asarray(task.problem.costmap.dalpha_deg, dtype=float)
    return replace(task, ends=Ends(task.start, task.goal, task.start, task.goal, alpha))


def _prepared(costmap: CostMap, rate_deg_per_mm: float, problem: Problem | None) -> Problem:
    """``prepare(costmap, rate_deg_per_mm)``, or ``problem`` when it is that (ValueError when
    it was prepared from another map or rate)."""
    if problem is None:
        return prepare(costmap, rate_deg_per_mm)
    if problem.costmap is not costmap or problem.rate_deg_per_mm != float(rate_deg_per_mm):
        raise ValueError("problem was prepared from another cost map or rate limit")
    return problem


def _plan_grid(task: _Task) -> PlannedPath:
    """The exact grid optimum (``grid.solve_objective``); between Eq. 15's ends, or when no
    path joins them between the ends of ``plan_ends`` (checked only then: no DP more)."""
    alpha = np.asarray(task.problem.costmap.dalpha_deg, dtype=float)
    res = solve_objective(task.problem, task.objective, task.eps, task.start, task.goal, task.limit)
    if res is None:
        task = _with_ends(task)
        if task.ends.moved:
            args = (task.objective, task.eps, task.start, task.goal, task.limit)
            res = solve_objective(task.problem, *args)
        if res is None:
            raise task.infeasible("no feasible path")
    else:
        task = _eq15_ends(task)
    extra = {"start_column": task.start, "goal_column": task.goal, "dp_value": res.value}
    extra["ends"] = task.ends
    return _finish(task, "grid", alpha[res.columns], res.corners, None, extra)


def _plan_trrt(task: _Task, seed, time_limit_s, settings) -> PlannedPath:
    """The T-RRT's trees, each snapped to the grid; the best snapped path by the evaluator."""
    from rmp.planning import trrt

    settings = trrt.default_settings(task.objective) if settings is None else settings
    seeded = trrt.seed_ompl(seed)
    checked = []

    def missed() -> tuple[int, int]:  # no path yet: is Eq. 15's pair joined at all?
        checked.append(_with_ends(task))
        return checked[0].start, checked[0].goal

    run = trrt.solve_trrt(
        task.problem, task.objective, task.eps, task.start, task.goal, time_limit_s, settings,
        missed,
    )  # fmt: skip
    task = checked[0] if checked else _eq15_ends(task)
    best = None
    if run.exact:
        best, values, unrefined = _best_tree(task, run, settings.refine_deg)
    if best is None:
        if not checked:  # the trees join Eq. 15's ends on the planner's own model only: are
            task = _with_ends(task)  # they joined on the grid? (else PlannerGaveUp: other ends)
        if not run.exact:
            raise task.gave_up(f"T-RRT found no path within {time_limit_s:g} s")
        raise task.gave_up("T-RRT path cannot be made feasible")
    chosen, rows, columns, corners = best
    passes = trrt.refine_passes(task.problem, settings)
    if settings.refine_deg is not None and passes > 1:
        columns, corners = _refine_again(task, columns, corners, settings.refine_deg, passes - 1)
    snapped = np.asarray(task.problem.costmap.dalpha_deg, dtype=float)[columns]
    raw = _raw_metrics(task, rows)
    sol = run.solutions[chosen]
    extra = {
        "start_column": task.start,
        "goal_column": task.goal,
        "ends": task.ends,
        "vertices_k": sol.k,
        "vertices_coordinate_deg": sol.coordinate,
        "frame_offsets_deg": run.offsets,
        "n_vertices": int(sol.k.shape[0]),
        "trees": run.trees,
        "solved_trees": len(run.solutions),
        "chosen_tree": chosen,
        "tree_values": values,
        "unrefined_values": unrefined,
        "solve_seconds": float(sum(s.seconds for s in run.solutions)),
        "trrt_seconds": run.seconds,
        "state_cost_calls": run.state_cost_calls,
        "motion_checks": run.motion_checks,
        "attempts": run.attempts,
        "first_seed_in_process": seeded,
        "raw_value": raw.value(task.objective),
        "raw_valid": raw.valid,
        "snap_max_deg": float(np.max(np.abs(snapped - rows))),
        "settings": settings,
    }
    return _finish(task, "trrt", snapped, corners, seed, extra)


def _best_tree(task: _Task, run, refine_deg=None):
    """Every tree's path resampled at the rows and snapped (``snap_to_grid``), refined in a tube
    of ±``refine_deg`` around it (``refine_in_tube``; None: not refined) and scored by the
    evaluator (inf when invalid, NaN when it cannot be snapped).

    Returns ``((tree, rows (n_k,), columns (n_k,), corners) of the best or None, values,
    snapped values)``, the last before the refinement.
    """
    from rmp.planning import trrt

    problem = task.problem
    alpha = np.asarray(problem.costmap.dalpha_deg, dtype=float)

    def score(columns, corners) -> float:
        m = task.metrics(alpha[columns], corners)
        return m.value(task.objective) if m.valid else float("inf")

    rows_of = [trrt.resample_rows(problem, s.k, s.coordinate, run.offsets) for s in run.solutions]
    args = (task.objective, task.eps, task.start, task.goal, task.limit)
    snapped = snap_all(problem, rows_of, *args)
    solved = [n for n, sn in enumerate(snapped) if sn is not None]
    refined = {n: snapped[n] for n in solved}
    if refine_deg is not None:
        paths = [snapped[n][0] for n in solved]
        for n, found in zip(
            solved, refine_in_tubes(problem, paths, *args, refine_deg), strict=True
        ):
            refined[n] = found or snapped[n]
    best, best_value, values, unrefined = None, None, [], []
    for n, rows in enumerate(rows_of):
        if snapped[n] is None:
            values.append(float("nan"))
            unrefined.append(float("nan"))
            continue
        unrefined.append(score(*snapped[n]))
        columns, corners = refined[n]
        value = score(columns, corners)
        values.append(value)
        if best is None or value < best_value:
            best, best_value = (n, rows, columns, corners), value
    return best, values, unrefined


def _refine_again(task: _Task, columns, corners, refine_deg: float, passes: int):
    """``refine_in_tube`` around its own result, up to ``passes`` more times while a pass
    lowers the evaluator's value; returns the last improved ``(columns (n_k,), corners)``."""
    alpha = np.asarray(task.problem.costmap.dalpha_deg, dtype=float)
    args = (task.objective, task.eps, task.start, task.goal, task.limit, refine_deg)

    def value(cols, turns) -> float:
        m = task.metrics(alpha[cols], turns)
        return m.value(task.objective) if m.valid else float("inf")

    best = value(columns, corners)
    for _ in range(passes):
        found = refine_in_tube(task.problem, columns, *args)
        if found is None:
            break
        v = value(*found)
        if not v < best:
            break
        (columns, corners), best = found, v
    return columns, corners


def _raw_metrics(task: _Task, rows: np.ndarray):
    """The evaluator on the resampled (unsnapped) T-RRT rows (n_k,) with their best corners."""
    cm = task.problem.costmap
    corners = [
        best_turn(
            cm, jg.index, float(rows[jg.row]), float(rows[jg.row + 1]), task.objective, task.eps
        )
        for jg in task.problem.junctions
    ]
    return task.metrics(rows, corners)


def executable_baseline(
    costmap: CostMap,
    objective: str = "work",
    *,
    epsilon: float | None = None,
    rate_deg_per_mm: float = 2.0,
    rotation_limit_deg: float | None = None,
) -> PlannedPath | None:
    """The hand-written program's path: one tool orientation kept constant in the workpiece
    frame, the executable one closest to δα = 0 at the start (``constant_orientation_path``),
    scored by the evaluator (planner ``"constant"``, ``extra["dalpha_start_deg"]``); None when
    no constant orientation is executable."""
    check_objective(objective)
    t0 = time.perf_counter()
    found = constant_orientation_path(costmap)
    if found is None:
        return None
    phi, a, corners = found
    check_map(costmap, rate_deg_per_mm)
    eps = default_epsilon(costmap) if epsilon is None else float(epsilon)
    rate = float(rate_deg_per_mm)
    task = _Task(costmap, rate, None, objective, eps, rotation_limit_deg, None, None, t0)
    path = _finish(task, "constant", a, corners, None, {"dalpha_start_deg": phi})
    return path if path.valid else None
