"""T-RRT over the RMP space (section 5.3, Algorithm 2) with OMPL 1.7's ``geometric.TRRT``.

The state space is ``RealVectorStateSpace(2)``: k in path units and the planner coordinate
``(δα + offset) · dalpha_scale`` (degrees, see ``TRRTSettings``), bounds from the map (Eq. 14);
start and goal from Eq. 15. The state cost is read from the map by bilinear interpolation in a
Python ``stateCost`` override of the objective:

* ``work`` → ``MechanicalWorkOptimizationObjective(si, ε)`` (Eq. 12), whose ``motionCost`` (what
  T-RRT's transition test sees) is the positive cost variation of the motion alone;
* ``mean`` → ``StateCostIntegralObjective`` (its ``motionCost`` also overridden: the mean cost
  of the motion's ends, i.e. the integral per unit length; see ``make_objective``);
* ``max`` → ``MinimaxObjective``.

The overridden ``stateCost`` returns the map cost minus the map's lowest valid cost: differences
(work) and orderings (max) are unchanged, and T-RRT's transition test then sees costs that start
at zero in the valleys.

The map side of every callback is ``trrt_map.MapModel``. Between a junction row and the next
row the state lies on the next edge, in its frame; the interpolation there uses the corner
circle seen from the next edge (``θ = δα + shift``) as the lower row. The motion validator
rejects ``Δk ≤ 0``, enforces ``|Δδα| ≤ rate · Δk · mm_per_k`` within an edge and checks every
grid cell the straight motion crosses (an off-grid state is valid when its surrounding grid
points are). A motion across one junction holds δα up to the corner, turns in place to
``δα₂ + shift`` (either sense, every swept corner sample valid, both neighbours of an end
between samples) and holds δα₂ in the next edge; motions across two junctions are rejected.

Half the samples come from ``RowSampler``: a row drawn uniformly, then one of its valid grid
states (the other half uniformly from the bounds), so a valid band one column wide (after a
corner, say) gets at least half as many samples per unit of k as open ground; OMPL's uniform
box sampler alone puts a fraction band/range of them there, and an extension
toward a sample outside the band leaves it and is rejected. The goal is ``ConnectGoal``: a tree
state counts as reaching RMP_goal (Eq. 15) when a valid motion joins it to RMP_goal, and the
path ends with that motion; a single goal state within a tolerance is hit only when the nearest
tree state to a goal sample happens to see it within the rate limit. With both, a map whose
second edge is valid in one column only plans at once; with neither, no tree found it in 5 s.

A plan grows ``TRRTSettings.trees`` independent trees one after the other (each from the start
to its first exact solution); the planner keeps the best of their paths by the shared evaluator
(``planner.plan``). OMPL's random generator is process-global and ``util.RNG.setSeed`` only takes
effect before the first sample of the process: a seed reproduces a plan only when it is the first
plan in a fresh process (``OMPL_SEED`` holds the process's seeding state). The number of trees
is fixed and a stalled tree restarts after a number of T-RRT iterations (``restart_after``,
counted by the motion validator, ``CheckBudget``), so the random stream is consumed in the same
order on every run; only the time limit can cut a search short, and trees not started when it
is reached are skipped.

Each tree's path is snapped to the grid and refined by the exact DP in a tube around it
(``TRRTSettings.refine_deg``, in ``planner``).

Where the product frame turns along arcs (``CostMap.turn_deg_per_k``), the coordinate follows
that turn (``trrt_map``: a band that turns with the frame is level, periodic across the ±180°
seam of δα) and dead-end states are invalid (``trrt_map.leads_to_goal``); the best tree's path
is refined again while that improves it (``TRRTSettings.refine_passes``). With the coordinate
δα + offset alone the tree met the seam inside an edge, where δα cannot wrap, and never reached
the goal of the shipped arc jobs.

Steps: ``TRRTSearch`` sets up OMPL once per plan, ``grow_tree`` runs one tree's searches,
``solve_trrt`` grows the trees; ``resample_rows`` turns a tree's vertices into one δα per row.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from rmp._ompl import base, geometric, util
from rmp.median import median
from rmp.planning.problem import Problem
from rmp.planning.trrt_map import MapModel, along_turn_deg, frame_offsets, full_circle
from rmp.tolerances import TRRT_BOUNDS_DEG


@dataclass(frozen=True)
class TRRTSettings:
    """T-RRT parameters (OMPL names); ``range_k`` is the extension length in planner units.

    ``range_k`` None is half the mean edge length in path units (l / 2: a motion crosses one
    junction at most). ``frontier_threshold`` None is half the range (OMPL's 1 % of the space
    extent exceeds the range on long paths, and its minimum-expansion control then rejects every
    extension). ``temp_change_factor`` is OMPL's: a failed transition multiplies the temperature
    by its exponential. ``goal_tolerance`` is the distance at which a tree state counts as the
    goal (the snapped path ends exactly on the goal column). ``frame`` is the second coordinate
    of the state space: ``"edge"`` is δα in each edge's own frame (Eq. 14); ``"continuous"``
    adds the shifts of the corners passed, so holding the coordinate across a junction means no
    physical turn; ``"aligned"`` (default) offsets each edge so the valid regions meet at the
    corners (``frame_offsets``). T-RRT's extension length (the range) bounds how far δα can jump
    in one motion, also through a corner: without an offset that lines the edges up, the tree
    cannot pass corners whose valid bands are shifted. ``dalpha_scale`` multiplies the second
    coordinate (OMPL's distance, range and sampling box see ``(k, scale · (δα + offset))``);
    None: ``1 / rate`` in path units per degree (the median rate limit per path unit, the
    frame's turn along arcs included), at least 0.25: a motion at the rate limit is then
    diagonal, also where the limit is a fraction of a column per row (long, many-cornered
    paths). ``transition``: what the
    transition test sees as a motion's cost (``make_objective``). ``trees``: independent trees
    per plan, the best path by the evaluator is kept. ``restart_after``: a tree without a
    solution after this many T-RRT iterations is restarted (the random stream goes on), the next
    budget twice as large, up to the time limit; counted in iterations, not seconds, so a seed
    reproduces its plan. The time to a first solution of forward-only, rate-limited RRTs is
    heavy-tailed (a tree whose frontier sits at dead ends, or whose temperature dropped to 0,
    never recovers). None: one search per tree. ``sampler``: ``"valid_rows"`` (default) draws a
    row uniformly, then one of its valid grid states (``RowSampler``: as many samples per unit
    of k in a narrow valid band as in a wide one, so a band of one column after a corner is
    entered as readily as open ground), mixed with OMPL's uniform sample of the bounds in a
    share ``box_share`` of the draws (valid-state samples alone crowd the tree's frontier where
    the valid region is wide, and T-RRT's frontier control then stalls some trees); ``"box"``
    is OMPL's uniform sampler alone.
    ``goal``: ``"connect"`` (default) counts a tree state as the goal when a valid motion joins
    it to RMP_goal (``ConnectGoal``; the path then ends with that motion, on Eq. 15's goal);
    ``"state"`` only a state within ``goal_tolerance`` of RMP_goal. ``refine_deg``: the snapped
    path of each tree is improved by the exact DP restricted to the states within ±refine_deg
    of it (``planner.refine_in_tube``: a local optimisation, like OMPL's path simplification,
    that keeps the tree's route through valleys and corners); None: no refinement.
    ``refine_passes``: the best tree's refined path is refined again around itself up to this
    many passes in all, while a pass improves it (each pass moves it by ``refine_deg`` at most);
    None: one pass on maps of straight edges, ``TURNING_REFINE_PASSES`` where the frame turns
    along arcs (``trrt_map.along_turn_deg``: there the tree holds δα up to a corner and turns in
    place where the optimum turns on the way, farther than one tube from it).
    """

    range_k: float | None = None
    goal_bias: float = 0.2
    init_temperature: float = 1e-4
    temp_change_factor: float = 0.2
    frontier_threshold: float | None = None
    frontier_node_ratio: float = 0.1
    goal_tolerance: float = 0.5
    frame: str = "aligned"
    dalpha_scale: float | None = None
    transition: str = "rise"
    trees: int = 8
    restart_after: int | None = 2000
    sampler: str = "valid_rows"
    box_share: float = 0.5
    goal: str = "connect"
    refine_deg: float | None = 20.0
    refine_passes: int | None = None
    extra: dict = field(default_factory=dict)


TURNING_REFINE_PASSES = 8
"""Refinement passes of the best tree (``TRRTSettings.refine_passes``) on a map whose frame
turns along arcs."""


def refine_passes(problem: Problem, settings: TRRTSettings) -> int:
    """How many tube refinements the best tree gets (``TRRTSettings.refine_passes``)."""
    if settings.refine_passes is not None:
        return max(int(settings.refine_passes), 1)
    return TURNING_REFINE_PASSES if np.any(along_turn_deg(problem)) else 1


@dataclass
class RawSolution:
    """One tree's path: vertices (k, δα + offset of their edge) and what its search did."""

    k: np.ndarray
    coordinate: np.ndarray
    seconds: float
    attempts: int = 1
    iterations: int = 0


@dataclass
class TRRTRun:
    """All trees of one plan: their solutions (solved trees only), the totals and the start
    and goal columns the trees were grown between.

    ``seconds`` includes the set-up (frame offsets, map tables); each solution's ``seconds`` is
    its tree's search alone.
    """

    solutions: list[RawSolution]
    offsets: np.ndarray
    seconds: float
    state_cost_calls: int
    motion_checks: int
    trees: int
    attempts: int
    start: int
    goal: int

    @property
    def exact(self) -> bool:
        return bool(self.solutions)


def default_settings(objective: str) -> TRRTSettings:
    """The settings of ``objective``: the same for all three, tuned with
    ``benchmarks/bench_planners_synthetic.py`` and on the shipped paper_square job.

    T-RRT's transition test sees the cost rise of each motion; a cold search (OMPL's
    ``temp_change_factor`` 0.2, near its default 0.1) follows the valleys of the map, and the
    best of 8 trees by the evaluator lands within a few per cent of the grid optimum for every
    objective on the shipped job.
    """
    del objective  # one setting serves all three
    return TRRTSettings()


class MapCosts:
    """State costs of planner states from the map model, less its lowest valid cost.

    ``inv`` undoes the coordinate scale (``coordinate_scale``); ``calls`` counts the map reads
    (one per state cost, two per motion cost). A read of a state seen before is answered from
    ``seen`` (the same number: OMPL reads a new state's cost in the transition test and again
    when the state joins the tree, and a tree state's cost in every motion from it).
    """

    def __init__(self, model: MapModel, inv: float):
        self._cost = model.cost
        self._floor = model.cost_floor
        self._inv = inv
        self.seen: dict[tuple[float, float], float] = {}
        self.calls = 0

    def _at(self, s) -> float:
        key = (s[0], s[1])
        c = self.seen.get(key)
        if c is None:
            c = self.seen[key] = self._cost(key[0], key[1] * self._inv)
        return c

    def state(self, s) -> float:
        """The cost of state ``s`` above the floor."""
        self.calls += 1
        return self._at(s) - self._floor

    def rise(self, s1, s2) -> float:
        """The positive cost variation from ``s1`` to ``s2`` (Eq. 12 without the length)."""
        self.calls += 2
        r = self._at(s2) - self._at(s1)
        return r if r > 0.0 else 0.0

    def mean(self, s1, s2) -> float:
        """The mean cost above the floor of the motion's ends (the integral per unit length)."""
        self.calls += 2
        floor = self._floor
        return 0.5 * ((self._at(s1) - floor) + (self._at(s2) - floor))


class WorkObjective(base.MechanicalWorkOptimizationObjective):
    """Eq. 12 (``MechanicalWorkOptimizationObjective``) with the map's state cost."""

    def __init__(self, si, costs: MapCosts, eps: float):
        super().__init__(si, eps)
        self.costs = costs

    def stateCost(self, s):  # noqa: N802 (OMPL's name)
        return base.Cost(self.costs.state(s))


class WorkRiseObjective(WorkObjective):
    """``WorkObjective`` whose motion cost, seen by the transition test, is the cost rise."""

    def motionCost(self, s1, s2):  # noqa: N802
        return base.Cost(self.costs.rise(s1, s2))


class MeanObjective(base.StateCostIntegralObjective):
    """The integral of the state cost; a motion costs the mean of its ends (per unit length:
    a cost growing with the motion length would freeze the temperature after the first
    accepted motion)."""

    def __init__(self, si, costs: MapCosts):
        super().__init__(si, False)
        self.costs = costs

    def stateCost(self, s):  # noqa: N802
        return base.Cost(self.costs.state(s))

    def motionCost(self, s1, s2):  # noqa: N802
        return base.Cost(self.costs.mean(s1, s2))


class MeanRiseObjective(MeanObjective):
    """``MeanObjective`` whose motion cost, seen by the transition test, is the cost rise."""

    def motionCost(self, s1, s2):  # noqa: N802
        return base.Cost(self.costs.rise(s1, s2))


class MaxObjective(base.MinimaxObjective):
    """The largest state cost along the path (``MinimaxObjective``)."""

    def __init__(self, si, costs: MapCosts):
        super().__init__(si)
        self.costs = costs

    def stateCost(self, s):  # noqa: N802
        return base.Cost(self.costs.state(s))


class MaxRiseObjective(MaxObjective):
    """``MaxObjective`` whose motion cost, seen by the transition test, is the cost rise."""

    def motionCost(self, s1, s2):  # noqa: N802
        return base.Cost(self.costs.rise(s1, s2))


def make_objective(objective: str, si, costs: MapCosts, eps: float, transition: str):
    """The OMPL objective of ``objective`` with the map's state cost.

    ``transition`` is what OMPL's T-RRT transition test sees as a motion's cost (the objective's
    ``motionCost``): ``"rise"`` the positive state-cost variation from the motion's start to its
    end (Jaillet et al.'s transition test, for every objective); ``"objective"`` the objective's
    own motion cost (work: rise + ε·length, Eq. 12; mean: the mean cost of the motion's ends,
    the integral per unit length; max: OMPL's minimax). OMPL divides the temperature by
    ``exp(motion cost / (0.1 · cost range))`` after an accepted transition; a motion cost well
    above the cost range of the tree (any absolute cost level, or ε·length on a flat landscape)
    overflows that to a temperature of exactly 0 and the tree never grows again.
    """
    by_rise = transition == "rise"
    if objective == "work":
        return (WorkRiseObjective if by_rise else WorkObjective)(si, costs, eps)
    if objective == "mean":
        return (MeanRiseObjective if by_rise else MeanObjective)(si, costs)
    return (MaxRiseObjective if by_rise else MaxObjective)(si, costs)


class MapMotionValidator(base.MotionValidator):
    """OMPL's motion check by ``MapModel.motion_ok``; ``checks`` counts the calls, ``budget``
    those of the current search (``CheckBudget``: one per T-RRT iteration)."""

    def __init__(self, si, model: MapModel, inv: float):
        super().__init__(si)
        self._ok = model.motion_ok
        self._inv = inv
        self.budget = CheckBudget()

    @property
    def checks(self) -> int:
        """Motion checks of all searches so far."""
        return self.budget.done + self.budget.n

    def checkMotion(self, s1, s2, *rest):  # noqa: N802 (OMPL's name)
        b = self.budget
        b.n += 1
        if b.n == b.budget:
            b.ptc.terminate()
        inv = self._inv
        return self._ok(s1[0], s1[1] * inv, s2[0], s2[1] * inv)


class RowSampler(base.StateSampler):
    """Uniform over the map's rows, then uniform over the row's valid grid states
    (``MapModel.row_samples``), or with probability ``box_share`` OMPL's uniform sample of the
    bounds; OMPL's random generator, so a seed reproduces the samples. A row without valid
    states falls back to the uniform sample of the bounds."""

    def __init__(self, space, model: MapModel, scale: float, box_share: float = 0.0):
        super().__init__(space)
        self._box_share = float(box_share)
        self._k, self._t, self._start, self._count = model.sampler_tables(scale)
        self._box = base.RealVectorStateSampler(space)
        self._rng = util.RNG()
        self._last = len(self._k) - 1

    def sampleUniform(self, state):  # noqa: N802 (OMPL's name)
        if self._box_share > 0.0 and self._rng.uniform01() < self._box_share:
            self._box.sampleUniform(state)
            return
        r = self._rng.uniformInt(0, self._last)
        n = self._count[r]
        if n == 0:
            self._box.sampleUniform(state)
            return
        state[0] = self._k[r]
        state[1] = self._t[self._start[r] + self._rng.uniformInt(0, n - 1)]

    def sampleUniformNear(self, state, near, distance):  # noqa: N802
        self._box.sampleUniformNear(state, near, distance)

    def sampleGaussian(self, state, mean, std):  # noqa: N802
        self._box.sampleGaussian(state, mean, std)


class ConnectGoal(base.GoalStates):
    """RMP_goal (Eq. 15) as a region: a state is in it when a valid motion (``motion_ok``,
    at most ``reach`` long in k) joins it to one of the goal states; the goal states are what
    goal biasing samples (OMPL's ``GoalStates``: in turn, without a Python call).
    ``joined(s)`` is the goal state that state ``s`` reaches, or None."""

    def __init__(self, si, model: MapModel, goals: list, reach: float, inv: float):
        super().__init__(si)
        self._ok, self._goals, self._reach, self._inv = model.motion_ok, goals, reach, inv
        for g in goals:
            self.addState(g)
        self.setThreshold(0.5)  # joined: 0; not joined: at least 1

    def joined(self, s):
        inv = self._inv
        for g in self._goals:
            dk = g[0] - s[0]
            if dk == 0.0 and s[1] == g[1]:
                return g
            if 0.0 < dk <= self._reach and self._ok(s[0], s[1] * inv, g[0], g[1] * inv):
                return g
        return None

    def distanceGoal(self, s):  # noqa: N802 (OMPL's name)
        if self.joined(s) is not None:
            return 0.0
        return min(math.hypot(g[0] - s[0], g[1] - s[1]) for g in self._goals) + 1.0


class ProcessSeed:
    """OMPL's random generator, global to the process: ``seed`` sets it and says whether this
    was the first seeding of the process (the only one OMPL guarantees to reproduce)."""

    def __init__(self):
        self.seeded = False

    def seed(self, seed: int | None) -> bool:
        """Seed the generator (None: leave it); True for the first seeding in this process."""
        if seed is None:
            return False
        first = not self.seeded
        util.RNG.setSeed(int(seed))
        self.seeded = True
        return first


OMPL_SEED = ProcessSeed()
"""The one seeding state of this process (OMPL's generator is process-global)."""


def seed_ompl(seed: int | None) -> bool:
    """Seed OMPL's process-global generator; True for the first seeding in this process.

    OMPL guarantees the seed only before the first sample of the process; re-seeding before a
    later plan reproduced runs with the 1.7.0 wheel too, but rmp promises reproducibility only
    for the first plan of a fresh process.
    """
    return OMPL_SEED.seed(seed)


class IterationBudget:
    """Termination condition of one search, evaluated once per T-RRT iteration: stop after
    ``budget`` iterations (None: no cap) or at ``deadline`` (``clock`` time); counts them. The
    plain form of ``CheckBudget`` (``TRRTSearch.COUNT_IN_CHECKS`` False), a Python call per
    iteration."""

    def __init__(self, budget: int | None, deadline: float, clock=time.perf_counter):
        self.budget, self.deadline, self.clock = budget, deadline, clock
        self.iterations = 0

    def __call__(self) -> bool:
        self.iterations += 1
        over = self.budget is not None and self.iterations > self.budget
        return over or self.clock() >= self.deadline


class CheckBudget:
    """The iteration budget of one search counted by the motion validator, with OMPL's timed
    condition for the deadline: no Python call per T-RRT iteration for the termination.

    Every iteration of OMPL's ``TRRT::solve`` checks exactly one motion (from the nearest tree
    state toward the sample, before any other test) and nothing else calls the validator;
    ``MapMotionValidator`` counts the checks in ``n``. The ``budget``-th check terminates
    ``ptc``, so the search stops after that iteration, as ``IterationBudget`` stops before
    iteration ``budget + 1``: the same iterations, the same trees. ``iterations(solved)`` is
    what ``IterationBudget`` counts (its calls: one per iteration, and the one that stopped an
    unsolved search; a solved search leaves the loop without another call).
    """

    def __init__(self):
        self.n, self.done, self.budget, self.ptc = 0, 0, -1, None

    def arm(self, budget: int | None, seconds: float):
        """A fresh count (``done`` adds the last one) and the termination condition of a search
        of at most ``budget`` iterations (None: no cap) and ``seconds``."""
        self.done += self.n
        self.n, self.budget = 0, -1 if budget is None else int(budget)
        self.ptc = ptc = base.timedPlannerTerminationCondition(max(float(seconds), 0.0))
        if budget is not None and budget <= 0:
            ptc.terminate()
        return ptc

    def iterations(self, solved: bool) -> int:
        return self.n if solved else self.n + 1


def coordinate_scale(problem: Problem, settings: TRRTSettings) -> float:
    """The factor of the planner's second coordinate (``TRRTSettings.dalpha_scale``)."""
    if settings.dalpha_scale is not None:
        return float(settings.dalpha_scale)
    cm = problem.costmap
    per_k = problem.rate_deg_per_mm * np.asarray(cm.mm_per_k)
    if cm.turn_deg_per_k is not None:  # the frame's turn widens the limit (rate_limit_deg)
        per_k = per_k + np.abs(np.asarray(cm.turn_deg_per_k, dtype=float))
    rate = median(per_k)
    return max(1.0 / rate, 0.25) if rate > 0 else 1.0


def extension_range(problem: Problem, settings: TRRTSettings) -> tuple[float, float]:
    """T-RRT's range and frontier threshold in planner units (``TRRTSettings``)."""
    cm = problem.costmap
    reach = settings.range_k
    if reach is None:
        reach = 0.5 * float(cm.k[-1] - cm.k[0]) / (len(problem.junctions) + 1)
    frontier = 0.5 * reach if settings.frontier_threshold is None else settings.frontier_threshold
    return reach, frontier


class TRRTSearch:
    """The OMPL set-up of one plan: state space (Eq. 14 bounds), validity checker, motion
    validator, objective, start and goal states (Eq. 15); ``attempt`` runs one T-RRT search.

    ``goal_values`` are the goal's planner coordinates (on a full-circle map every
    representative of the goal column within the bounds).
    """

    COUNT_IN_CHECKS = True
    """Count the iterations in the motion validator (``CheckBudget``); False: the termination
    condition is ``IterationBudget`` (a Python call per iteration; for comparisons)."""

    def __init__(self, problem, objective, eps, start, goal, settings: TRRTSettings):
        cm = problem.costmap
        self.settings = settings
        self.start, self.goal = int(start), int(goal)
        self.offsets = frame_offsets(problem, settings.frame)
        self.model = model = MapModel(problem, self.offsets, goal)
        self.scale = scale = coordinate_scale(problem, settings)
        self.inv = inv = 1.0 / scale
        self.k_start, self.k_goal = float(cm.k[0]), float(cm.k[-1])
        self.space = base.RealVectorStateSpace(2)
        bounds = base.RealVectorBounds(2)
        bounds.setLow(0, self.k_start)
        bounds.setHigh(0, self.k_goal)
        bounds.setLow(1, model.t_low * scale)
        bounds.setHigh(1, max(model.t_high, model.t_low + TRRT_BOUNDS_DEG) * scale)
        self.space.setBounds(bounds)
        if settings.sampler == "valid_rows":
            self.space.setStateSamplerAllocator(
                base.StateSamplerAllocator(
                    lambda space: RowSampler(space, model, scale, settings.box_share)
                )
            )
        elif settings.sampler != "box":
            raise ValueError(f"unknown T-RRT sampler {settings.sampler!r}")
        self.si = base.SpaceInformation(self.space)
        valid_fn = model.state_valid
        self.si.setStateValidityChecker(
            base.StateValidityCheckerFn(lambda s: valid_fn(s[0], s[1] * inv))
        )
        self.validator = MapMotionValidator(self.si, model, inv)
        self.si.setMotionValidator(self.validator)
        self.si.setup()
        self.t_start = float(cm.dalpha_deg[start]) + self.offsets[0]
        g0 = float(cm.dalpha_deg[goal]) + self.offsets[-1]
        if model.turning:
            self.t_start += model.turn[0]
            g0 += model.turn[-1]
        self.goal_values = self._goal_values(g0)
        self.costs = MapCosts(model, inv)
        self.objective = make_objective(objective, self.si, self.costs, eps, settings.transition)
        self.reach, self.frontier = extension_range(problem, settings)

    def _goal_values(self, g0: float) -> list[float]:
        if not self.model.wrap:
            return [g0]
        lo, hi = self.model.t_low, self.model.t_high
        return [g0 + 360.0 * m for m in range(-4, 5) if lo <= g0 + 360.0 * m <= hi]

    def state(self, k: float, t: float):
        """An OMPL state at path parameter ``k`` and planner coordinate ``t = δα + offset``."""
        s = base.State(self.space)
        s[0], s[1] = k, t * self.scale
        return s

    def problem_definition(self):
        """A fresh problem definition: start, goal (``TRRTSettings.goal``), objective."""
        s0 = self.state(self.k_start, self.t_start)
        pdef = base.ProblemDefinition(self.si)
        pdef.addStartState(s0)
        states = [self.state(self.k_goal, value) for value in self.goal_values]
        if self.settings.goal == "connect":
            goals = ConnectGoal(self.si, self.model, states, self.reach, self.inv)
        elif self.settings.goal == "state":
            goals = base.GoalStates(self.si)
            for g in states:
                goals.addState(g)
            goals.setThreshold(self.settings.goal_tolerance)
        else:
            raise ValueError(f"unknown T-RRT goal {self.settings.goal!r}")
        self.goal_region = goals  # OMPL keeps a reference; so does the search
        pdef.setGoal(goals)
        pdef.setOptimizationObjective(self.objective)
        return pdef

    def planner(self, pdef):
        """OMPL's T-RRT on ``pdef`` with the settings' parameters."""
        s = self.settings
        planner = geometric.TRRT(self.si)
        planner.setProblemDefinition(pdef)
        planner.setRange(self.reach)
        planner.setGoalBias(s.goal_bias)
        planner.setInitTemperature(s.init_temperature)
        planner.setTempChangeFactor(s.temp_change_factor)
        planner.setFrontierThreshold(self.frontier)
        planner.setFrontierNodeRatio(s.frontier_node_ratio)
        planner.setup()
        return planner

    def attempt(self, budget: int | None, deadline: float, clock=time.perf_counter):
        """One T-RRT search from the start for at most ``budget`` iterations (None: no cap) up
        to ``deadline`` (``clock`` time); the raw path (k, δα + offset) of an exact solution or
        None, and the iterations (``IterationBudget``'s count).

        The motion validator counts the iterations (``CheckBudget``); with ``COUNT_IN_CHECKS``
        False, ``IterationBudget`` is OMPL's termination condition instead (the same trees)."""
        pdef = self.problem_definition()
        planner = self.planner(pdef)
        if self.COUNT_IN_CHECKS:
            count = self.validator.budget
            planner.solve(count.arm(budget, deadline - clock()))
            solved = pdef.hasExactSolution()
            iterations = count.iterations(solved)
        else:
            self.validator.budget.arm(None, 0.0)
            stop = IterationBudget(budget, deadline, clock)
            planner.solve(
                base.PlannerTerminationCondition(base.PlannerTerminationConditionFn(stop))
            )
            solved, iterations = pdef.hasExactSolution(), stop.iterations
        if not solved:
            return None, iterations
        return self._raw_path(pdef), iterations

    def _raw_path(self, pdef):
        """The solution path of ``pdef`` as (k, δα + offset) arrays, with the motion into
        RMP_goal of a ``ConnectGoal``."""
        path = pdef.getSolutionPath()
        states = [path.getState(n) for n in range(path.getStateCount())]
        points = [(st[0], st[1]) for st in states]
        if isinstance(self.goal_region, ConnectGoal):
            g = self.goal_region.joined(states[-1])
            if g is not None and (g[0], g[1]) != points[-1]:
                points.append((g[0], g[1]))  # the motion into RMP_goal
        k = np.asarray([p[0] for p in points], dtype=float)
        coordinate = np.asarray([p[1] * self.inv for p in points], dtype=float)
        return k, coordinate


def grow_tree(search: TRRTSearch, deadline: float, clock=time.perf_counter, missed=None):
    """One tree: searches until its first exact solution, each restart with twice the budget
    of iterations (``TRRTSettings.restart_after``), up to ``deadline``.

    ``missed(search)``, if given, is called once when the first search ends without a
    solution; it returns the search to go on with (``search`` itself: the budgets go on
    doubling; another, between other ends: from the first budget again).
    Returns ``(solution or None, searches run, the search)``.
    """
    t_tree = clock()
    budget = search.settings.restart_after
    tries, iterations = 0, 0
    while clock() < deadline:
        raw, n = search.attempt(budget, deadline, clock)
        tries += 1
        iterations += n
        if raw is not None:
            k, coordinate = raw
            seconds = clock() - t_tree
            solution = RawSolution(k, coordinate, seconds, attempts=tries, iterations=iterations)
            return solution, tries, search
        if missed is not None:
            again, missed = missed(search), None
            if again is not search:
                search, budget = again, search.settings.restart_after
                continue
        if budget is not None:
            budget = 2 * budget
    return None, tries, search


def solve_trrt(
    problem: Problem,
    objective: str,
    eps: float,
    start: int,
    goal: int,
    time_limit_s: float,
    settings: TRRTSettings,
    missed=None,
) -> TRRTRun:
    """Grow ``settings.trees`` T-RRTs (OMPL) from (k_0, δα_start) to (k_max, δα_goal).

    Each tree runs to its first exact solution (restarted when it stalls); trees not started
    within ``time_limit_s`` are skipped. Returns every solved tree's raw path.

    ``missed()``, if given, is called once when the first tree's first search finds no path:
    it returns the ``(start, goal)`` columns to search between from then on (the same ones,
    or others when no feasible path joins these; it may raise InfeasibleTaskError).
    """
    clock = time.perf_counter
    t0 = clock()
    search = TRRTSearch(problem, objective, eps, start, goal, settings)
    deadline = t0 + float(time_limit_s)
    solutions, attempts, trees = [], 0, 0

    def other_ends(current: TRRTSearch) -> TRRTSearch:
        ends = missed()
        if tuple(ends) == (start, goal):
            return current
        return TRRTSearch(problem, objective, eps, *ends, settings)

    for _ in range(max(int(settings.trees), 1)):
        if clock() >= deadline:
            break
        trees += 1
        first = trees == 1 and missed is not None
        solution, tries, search = grow_tree(search, deadline, clock, other_ends if first else None)
        attempts += tries
        if solution is None:
            break  # out of time
        solutions.append(solution)
    return TRRTRun(
        solutions=solutions,
        offsets=search.offsets,
        seconds=clock() - t0,
        state_cost_calls=search.costs.calls,
        motion_checks=search.validator.checks,
        trees=trees,
        attempts=attempts,
        start=search.start,
        goal=search.goal,
    )


def resample_rows(
    problem: Problem, raw_k: np.ndarray, raw_a: np.ndarray, offsets: np.ndarray | None = None
) -> np.ndarray:
    """δα at every row from the vertices (k, t = δα + offset + turn), shape (n_k,).

    t linear in k between vertices of the same edge; a vertex pair across a junction holds the
    first δα up to the corner and the second one after it (the motion model of the validator;
    ``turn`` is ``trrt_map.along_turn_deg``, 0 on straight edges).
    """
    k = np.asarray(problem.costmap.k, dtype=float)
    jk = np.asarray([k[jg.row] for jg in problem.junctions])
    turn = along_turn_deg(problem)
    pieces = _edge_pieces(raw_k, raw_a, jk, k, turn)
    out = np.empty(problem.n_k)
    off = np.zeros(len(jk) + 1) if offsets is None else np.asarray(offsets, dtype=float)
    alpha = np.asarray(problem.costmap.dalpha_deg, dtype=float)
    centre = 0.5 * (alpha[0] + alpha[-1])
    for seg in range(len(jk) + 1):
        rows = np.flatnonzero(problem.segment == seg)
        pts = np.asarray(pieces[seg], dtype=float).reshape(-1, 2)
        a = np.interp(k[rows], pts[:, 0], pts[:, 1]) - off[seg] - turn[rows]
        if full_circle(problem):  # one representative for the whole edge (no wrap within it)
            a -= 360.0 * np.rint((np.mean(a) - centre) / 360.0)
        out[rows] = a
    return out


def _edge_pieces(raw_k, raw_a, jk, k, turn) -> list[list[tuple[float, float]]]:
    """``resample_rows``' vertices (k, t) of every edge: a vertex pair across a junction holds
    δα up to the corner and after it, so t there is the vertex's t plus the frame's turn along
    arcs between them (``trrt_map.along_turn_deg``; 0 on straight edges)."""
    frame = np.searchsorted(jk, raw_k, side="left")
    pieces: list[list[tuple[float, float]]] = [[] for _ in range(len(jk) + 1)]
    g = np.interp(raw_k, k, turn)
    gj = np.interp(jk, k, turn)
    for v in range(raw_k.shape[0] - 1):
        e1, e2 = int(frame[v]), int(frame[v + 1])
        pieces[e1].append((raw_k[v], raw_a[v]))
        if e2 != e1:
            pieces[e1].append((jk[e1], raw_a[v] + gj[e1] - g[v]))
            pieces[e2].append((jk[e1], raw_a[v + 1] + gj[e1] - g[v + 1]))
    pieces[int(frame[-1])].append((raw_k[-1], raw_a[-1]))
    return pieces
