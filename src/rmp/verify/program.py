"""``rmp verify``: check a KRL program against its job, independently of how it was planned.

The program is read back from the ``.src``/``.dat`` files (sub-programs followed). Every E6POS is
taken from ``$BASE`` to the robot base frame with the cell's base frame and solved by inverse
kinematics for its Status; the Turn then picks A1..A6 among the ±360° alternatives (the value with
the programmed sign, within the limits, nearest the previous point). Checks:

* setup — every motion runs with the cell's ``TOOL_DATA``/``BASE_DATA``; a tool frame given in
  the header equals the end-effector's flange → TCP frame;
* reachable — every E6POS has a joint solution with its Status (and the solution's Status is it);
* turn — the Turn matches the signs of the solved joints;
* joint limits — every target (E6POS and E6AXIS) within the axis ranges;
* path position — the TCP of every path and corner point within ``tol_mm`` of the job's milling
  path: the segment of its edge (ProductModel start → end) shifted by the process offset (Eq. 2);
* tool axis — the tool axis within ``tol_deg`` of the edge's tool axis (Eq. 1-2);
* path coverage — the path points of every edge reach its start and end;
* status — no Status change along a LIN motion (so none inside an edge);
* joint speed — mean joint speed of every LIN motion at the programmed speeds within the
  robot's maxima: time = max(distance / $VEL.CP, swivel / $VEL.ORI1, rotation / $VEL.ORI2);
* spindle — the spindle output on for every cutting motion, with the dwell waited before.

Approach, retract and home motions are exempt from the path checks, not from the others. A
compensated program (header) is checked on the predicted loaded TCP of its targets
(:mod:`rmp.verify.compensation`).
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field

import numpy as np

from rmp.krl.reader import KrlMotion, KrlProgram, read_krl
from rmp.motion.kinds import CUTTING
from rmp.motion.timing import angle_between, lin_joint_speeds
from rmp.resource import abc_from_matrix, ik_for_status, pose_from_xyzabc, status_turn, tcp_pose
from rmp.verify.compensation import path_poses

#: Default tolerances of the path checks.
TOL_MM = 0.01
TOL_DEG = 0.01
#: Joint values closer to 0 than this (rad) match either Turn sign.
TURN_ZERO_RAD = 1e-5


@dataclass(frozen=True)
class Check:
    """Result of one check: pass/fail, the worst value found and a one-line description."""

    name: str
    ok: bool
    text: str
    worst: float | None = None
    unit: str = ""


@dataclass
class VerifyReport:
    """All checks of one program; ``ok`` when every check passed.

    Attributes
    ----------
    program : str
        Main module name.
    files : list of str
        Files read.
    motions : list of KrlMotion
        The motions in execution order.
    q_rad : ndarray, shape (N, 6)
        Joint values of every motion target (NaN where unsolved).
    path_distance_mm : ndarray, shape (N,)
        Distance of the TCP from the milling path (NaN for exempt motions).
    checks : list of Check
    """

    program: str
    files: list[str]
    motions: list[KrlMotion]
    q_rad: np.ndarray
    path_distance_mm: np.ndarray
    checks: list[Check] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return all(c.ok for c in self.checks)

    def check(self, name: str) -> Check:
        """The check called ``name``."""
        for c in self.checks:
            if c.name == name:
                return c
        raise KeyError(name)

    def lines(self, unicode: bool = True) -> list[str]:
        """The report, one line per check, with a title and a verdict line."""
        good, bad = ("✓", "✗") if unicode else ("ok  ", "FAIL")
        width = max(len(c.name) for c in self.checks) if self.checks else 0
        out = [f"rmp verify {self.program}: {len(self.motions)} motions in {len(self.files)} files"]
        out += [f"{good if c.ok else bad} {c.name:<{width}}  {c.text}" for c in self.checks]
        failed = sum(not c.ok for c in self.checks)
        out.append(
            f"verify: all {len(self.checks)} checks passed"
            if not failed
            else f"verify: {failed} of {len(self.checks)} checks failed"
        )
        return out

    def print(self, stream=None) -> None:
        """Print :meth:`lines` (ASCII marks when the stream cannot encode ✓/✗)."""
        stream = stream or sys.stdout
        enc = getattr(stream, "encoding", None) or "ascii"
        try:
            "✓✗".encode(enc)
            uni = True
        except (UnicodeEncodeError, LookupError):
            uni = False
        stream.write("\n".join(self.lines(unicode=uni)) + "\n")

    def to_dict(self) -> dict:
        return {
            "program": self.program,
            "ok": self.ok,
            "motions": len(self.motions),
            "checks": [
                {
                    "name": c.name,
                    "ok": c.ok,
                    "text": c.text,
                    "worst": None
                    if c.worst is None or not np.isfinite(c.worst)
                    else float(c.worst),
                    "unit": c.unit,
                }
                for c in self.checks
            ],
        }


def select_turn(q, turn, q_min, q_max, q_start) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Choose every joint among ``q + 2πj`` (j = −1, 0, 1) by the programmed Turn.

    Preference: the sign the Turn bit asks for (bit i−1 set ⇔ Ai < 0) and within the limits,
    then within the limits alone (the Turn fits no valid solution), then the sign alone (the
    target is outside the limits); among equals the value nearest the previous point's.
    Joint values within :data:`TURN_ZERO_RAD` of 0 match either sign.

    Parameters
    ----------
    q : ndarray, shape (N, 6)
        IK solutions, rad.
    turn : ndarray of int, shape (N,)
    q_min, q_max : ndarray, shape (6,)
    q_start : ndarray, shape (6,)
        Joint values before the first point (tie-break only).

    Returns
    -------
    q_sel : ndarray, shape (N, 6)
    sign_ok : ndarray of bool, shape (N, 6)
        The chosen value has the Turn's sign.
    in_limits : ndarray of bool, shape (N, 6)
    """
    q = np.asarray(q, float)
    n = q.shape[0]
    cand = q[:, :, None] + 2 * np.pi * np.array([-1.0, 0.0, 1.0])  # (N, 6, 3)
    bits = ((np.asarray(turn, np.int64)[:, None] >> np.arange(6)) & 1).astype(bool)
    sign_ok = np.where(bits[:, :, None], cand < TURN_ZERO_RAD, cand > -TURN_ZERO_RAD)
    lim = (cand >= q_min[None, :, None] - 1e-9) & (cand <= q_max[None, :, None] + 1e-9)
    rank = np.where(sign_ok & lim, 0, np.where(lim, 1, np.where(sign_ok, 2, 3)))
    best = rank.min(axis=2, keepdims=True)
    tied = rank == best  # (N, 6, 3)
    # default pick: among the tied, the one nearest the IK value itself
    dist = np.where(tied, np.abs(cand - q[:, :, None]), np.inf)
    pick = np.argmin(dist, axis=2)
    q_sel = np.take_along_axis(cand, pick[:, :, None], axis=2)[:, :, 0]
    ambiguous = tied.sum(axis=2) > 1
    if np.any(ambiguous):  # rare: ranges wider than 360°: nearest the previous point
        for i, j in zip(*np.nonzero(ambiguous), strict=True):
            prev = q_start[j] if i == 0 else q_sel[i - 1, j]
            d = np.where(tied[i, j], np.abs(cand[i, j] - prev), np.inf)
            pick[i, j] = int(np.argmin(d))
            q_sel[i, j] = cand[i, j, pick[i, j]]
    idx = pick[:, :, None]
    return (
        q_sel,
        np.take_along_axis(sign_ok, idx, axis=2)[:, :, 0] if n else np.zeros((0, 6), bool),
        np.take_along_axis(lim, idx, axis=2)[:, :, 0] if n else np.zeros((0, 6), bool),
    )


def point_segment_distance(p, a, b) -> tuple[np.ndarray, np.ndarray]:
    """Distance of points from segments and the position along them.

    Parameters
    ----------
    p, a, b : array-like, shape (..., 3)
        Points, segment starts and ends (broadcast).

    Returns
    -------
    distance : ndarray, shape (...)
    s_mm : ndarray, shape (...)
        Distance from ``a`` of the point's projection, clamped to the segment.
    """
    p, a, b = (np.asarray(x, float) for x in (p, a, b))
    d = b - a
    length = np.linalg.norm(d, axis=-1)
    u = d / np.where(length > 0, length, 1.0)[..., None]
    s = np.clip(np.sum((p - a) * u, axis=-1), 0.0, length)
    closest = a + s[..., None] * u
    return np.linalg.norm(p - closest, axis=-1), s


def _fmt(value: float, spec: str) -> str:
    return "n/a" if value is None or not np.isfinite(value) else format(value, spec)


def _where(m: KrlMotion) -> str:
    name = m.point or "inline target"
    return f"{name} ({m.module} line {m.line})"


def verify_program(
    src_path,
    job,
    *,
    T_base_krlbase=None,
    tol_mm: float = TOL_MM,
    tol_deg: float = TOL_DEG,
    krl: KrlProgram | None = None,
) -> VerifyReport:
    """Read a KRL program and check it against ``job`` (see the module docstring).

    Parameters
    ----------
    src_path : path-like
        Main ``.src`` file.
    job : Job
        The job it was planned for (``job.cell``, ``job.product``, ``job.process``).
    T_base_krlbase : array-like, shape (4, 4), optional
        ``$BASE`` in the robot base frame; default: the cell's ``T_base_krlbase``.
    tol_mm, tol_deg : float
        Tolerances of the path position and tool-axis checks.
    krl : KrlProgram, optional
        ``src_path`` already read with :func:`~rmp.krl.reader.read_krl`.

    Raises
    ------
    InputError
        The program cannot be read.
    """

    prog = read_krl(src_path) if krl is None else krl
    motions = prog.motions
    cell = job.cell
    robot, ee = cell.robot, cell.end_effector
    if T_base_krlbase is None:
        T_base_krlbase = cell.T_base_krlbase
    T_base_krlbase = np.asarray(T_base_krlbase, float)
    n = len(motions)
    q_min, q_max = np.asarray(robot.q_min, float), np.asarray(robot.q_max, float)
    qdot_max = np.asarray(robot.qdot_max, float)
    checks: list[Check] = []

    is_pos = np.array([m.target == "E6POS" for m in motions], bool)
    values = np.array([m.values for m in motions], float).reshape(n, 6)
    status = np.array([-1 if m.status is None else m.status for m in motions], np.int64)
    turn = np.array([-1 if m.turn is None else m.turn for m in motions], np.int64)

    # ---- joint values of every target -------------------------------------------------------
    q = np.full((n, 6), np.nan)
    solved = np.zeros(n, bool)
    T_tcp = np.full((n, 4, 4), np.nan)
    if np.any(~is_pos):
        q[~is_pos] = np.radians(values[~is_pos])
        solved[~is_pos] = True
        T_tcp[~is_pos] = tcp_pose(robot, ee, q[~is_pos])
    pos_idx = np.flatnonzero(is_pos)
    if pos_idx.size:
        T_tcp[pos_idx] = T_base_krlbase @ pose_from_xyzabc(values[pos_idx])
        T_flange = T_tcp[pos_idx] @ np.linalg.inv(np.asarray(ee.T_flange_tcp, float))
        q_ik = np.full((pos_idx.size, 6), np.nan)
        ok_ik = np.zeros(pos_idx.size, bool)
        for s in np.unique(status[pos_idx]):
            if s < 0:
                continue
            sel = status[pos_idx] == s
            qs, oks = ik_for_status(robot, T_flange[sel], int(s))
            q_ik[sel] = np.asarray(qs, float)
            ok_ik[sel] = np.asarray(oks, bool) & np.all(np.isfinite(qs), axis=-1)
        solved[pos_idx] = ok_ik
        # Turn: pick the ±360° alternatives, in program order
        good = pos_idx[ok_ik]
        q_start = q[0] if n and not is_pos[0] else np.asarray(robot.home, float)
        q_sel, sign_ok, in_lim = select_turn(
            np.nan_to_num(q_ik[ok_ik]), np.where(turn[good] < 0, 0, turn[good]), q_min, q_max,
            np.nan_to_num(q_start),
        )  # fmt: skip
        q[good] = q_sel
        turn_bad = np.zeros(n, bool)
        turn_bad[good] = ~np.all(sign_ok, axis=1) | (turn[good] < 0)
    else:
        turn_bad = np.zeros(n, bool)

    # ---- setup --------------------------------------------------------------------------------
    tool_no, base_no = int(cell.tool_number), int(cell.base_number)
    wrong = [m for m in motions if m.tool != tool_no or m.base != base_no]
    problems = []
    if wrong:
        m = wrong[0]
        problems.append(
            f"{len(wrong)} motions not with TOOL_DATA[{tool_no}]/BASE_DATA[{base_no}] "
            f"(first {_where(m)}: tool {m.tool}, base {m.base})"
        )
    tool_hdr = prog.header_frames.get("TOOL_DATA")
    if tool_hdr is not None:
        T_ft = np.asarray(ee.T_flange_tcp, float)
        hdr = pose_from_xyzabc(np.array(tool_hdr[1]))
        d_pos = float(np.linalg.norm(hdr[:3, 3] - T_ft[:3, 3]))
        d_rot = float(np.degrees(np.arccos(np.clip((np.trace(hdr[:3, :3].T @ T_ft[:3, :3]) - 1)
                                                   / 2, -1, 1))))  # fmt: skip
        if tool_hdr[0] != tool_no or d_pos > 1e-3 or d_rot > 1e-3:
            abc = abc_from_matrix(T_ft[:3, :3])
            problems.append(
                f"header TOOL_DATA[{tool_hdr[0]}] differs from the cell's tool "
                f"(X {T_ft[0, 3]:.4f}, Y {T_ft[1, 3]:.4f}, Z {T_ft[2, 3]:.4f}, "
                f"A {abc[0]:.5f}, B {abc[1]:.5f}, C {abc[2]:.5f})"
            )
    checks.append(
        Check(
            "setup",
            not problems and n > 0,
            "; ".join(problems)
            if problems
            else (
                f"TOOL_DATA[{tool_no}], BASE_DATA[{base_no}] as in the cell"
                if n
                else "no motions in the program"
            ),
        )
    )

    # ---- reachable, turn, limits ------------------------------------------------------------
    S_chk = np.full(n, -1, np.int64)
    if np.any(solved):
        S_chk[solved] = np.asarray(status_turn(robot, q[solved])[0], np.int64)
    status_prog = np.where(is_pos, status, S_chk)
    unreach = np.flatnonzero(is_pos & (~solved | (S_chk != status)))
    checks.append(
        Check(
            "reachable",
            unreach.size == 0,
            f"{pos_idx.size - unreach.size} of {pos_idx.size} E6POS solved with their Status"
            + (f"; first failure {_where(motions[unreach[0]])}" if unreach.size else ""),
            float(unreach.size),
            "targets",
        )
    )
    tb = np.flatnonzero(turn_bad)
    checks.append(
        Check(
            "turn",
            tb.size == 0,
            "Turn matches the signs of the solved joints at every E6POS"
            if tb.size == 0
            else f"{tb.size} targets whose Turn fits no joint solution within the limits; "
            f"first {_where(motions[tb[0]])}",
            float(tb.size),
            "targets",
        )
    )
    margin = np.minimum(q - q_min, q_max - q)  # (n, 6) rad
    margin_deg = np.degrees(np.where(solved[:, None], margin, np.nan))
    if np.any(solved):
        flat = int(np.nanargmin(margin_deg))
        i_w, j_w = divmod(flat, 6)
        worst_margin = float(margin_deg[i_w, j_w])
        checks.append(
            Check(
                "joint limits",
                worst_margin >= -1e-7,
                f"worst margin {worst_margin:.3f} deg (A{j_w + 1} at {_where(motions[i_w])})",
                worst_margin,
                "deg",
            )
        )
    else:
        checks.append(Check("joint limits", False, "no solved targets", None, "deg"))

    # ---- path checks --------------------------------------------------------------------------
    dist = np.full(n, np.nan)
    T_path = path_poses(src_path, job, motions, q, solved, T_tcp)  # loaded TCP if compensated
    path_checks, coverage = _path_checks(job, motions, T_path, dist, tol_mm, tol_deg)
    checks += path_checks
    checks.append(coverage)

    # ---- status along LIN motions ------------------------------------------------------------
    changes = [
        i
        for i in range(1, n)
        if motions[i].command == "LIN"
        and status_prog[i] >= 0
        and status_prog[i - 1] >= 0
        and status_prog[i] != status_prog[i - 1]
    ]
    edge_changes = [i for i in changes if motions[i].kind == "path"]
    used = sorted({int(s) for s, m in zip(status_prog, motions, strict=True) if s >= 0
                   and m.command == "LIN"})  # fmt: skip
    checks.append(
        Check(
            "status",
            not changes,
            f"S {', '.join(map(str, used)) or '-'} constant along every LIN motion"
            if not changes
            else f"{len(changes)} Status changes on LIN motions ({len(edge_changes)} inside "
            f"edges); first {_where(motions[changes[0]])}: S {status_prog[changes[0] - 1]} -> "
            f"{status_prog[changes[0]]}",
            float(len(changes)),
            "changes",
        )
    )

    # ---- joint speeds ------------------------------------------------------------------------
    checks.append(_speed_check(motions, T_tcp, q, solved, qdot_max))

    # ---- spindle ---------------------------------------------------------------------------------
    checks.append(_spindle_check(motions, int(cell.spindle_output), float(cell.spindle_dwell_s)))

    return VerifyReport(prog.name, [str(p) for p in prog.files], motions, q, dist, checks)


def _path_geometry(job):
    """Edge segments of the milling path (with the process offset) and the expected tool axes."""
    product, process = job.product, job.process
    starts = np.asarray(product.starts_mm, float)
    ends = np.asarray(product.ends_mm, float)
    R = np.asarray(product.rotations, float)  # (n, 3, 3), columns x, y, z in the base frame
    T_proc = np.asarray(process.frames(np.array([0.0, 90.0])), float)  # (2, 4, 4)
    offset = T_proc[0, :3, 3]
    shift = R @ offset  # (n, 3)
    v0, v90 = T_proc[0, :3, 2], T_proc[1, :3, 2]
    fixed_axis = bool(angle_between(v0, v90) < 1e-9)  # δα turns about the tool axis itself
    return starts + shift, ends + shift, R, v0, fixed_axis


def _corner_arcs(job):
    """Arcs of outside corners: the tool centre goes round the vertex at the lateral offset.

    Returns a list of (m, centre (3,), tool axis (3,), radius) for every junction m → m+1
    when the process has a lateral (tool-radius) offset, else an empty list.
    """
    product, process = job.product, job.process
    offset = np.asarray(process.frames(np.array([0.0])), float)[0, :3, 3]
    radius = float(np.hypot(offset[0], offset[1]))
    if radius < 1e-9:
        return []
    ends = np.asarray(product.ends_mm, float)
    R = np.asarray(product.rotations, float)
    return [(m, ends[m] + R[m][:, 2] * offset[2], R[m][:, 2], radius) for m in range(len(ends) - 1)]


def _arc_distance(points, centre, axis, radius):
    """Distance of points (m, 3) from the circle of ``radius`` about ``axis`` through ``centre``."""
    w = points - centre
    axial = w @ axis
    radial = np.linalg.norm(w - axial[:, None] * axis, axis=-1)
    return np.hypot(radial - radius, axial)


def _with_arcs(dist, points, edge_sets, arcs):
    """Lower ``dist`` where a point of a corner (edges m and m+1) lies on that corner's arc."""
    for m, centre, axis, radius in arcs:
        sel = np.array([m in es and m + 1 in es for es in edge_sets], bool)
        if np.any(sel):
            dist[sel] = np.minimum(dist[sel], _arc_distance(points[sel], centre, axis, radius))
    return dist


def _nearest_on_edges(points, edge_sets, a, b):
    """Distance of each point from the nearest of its edges, and the position along each edge.

    Returns distance (m,), and for every edge e an (m,) array of positions along e (NaN where e
    is not one of the point's edges).
    """
    n_edges = a.shape[0]
    m = points.shape[0]
    best = np.full(m, np.inf)
    along = np.full((n_edges, m), np.nan)
    dist_e = np.full((n_edges, m), np.inf)
    for e in range(n_edges):
        sel = np.array([e in es for es in edge_sets], bool)
        if not np.any(sel):
            continue
        d, s = point_segment_distance(points[sel], a[e], b[e])
        dist_e[e, sel] = d
        along[e, sel] = s
        best[sel] = np.minimum(best[sel], d)
    return best, dist_e, along


def _path_checks(job, motions, T_tcp, dist, tol_mm, tol_deg):
    """Path position (targets and the middle of every cutting LIN), tool axis and coverage."""
    a, b, R, v0, fixed_axis = _path_geometry(job)
    n_edges = a.shape[0]
    lengths = np.linalg.norm(b - a, axis=-1)
    every = tuple(range(n_edges))
    kinds = [m.kind for m in motions]
    idx = np.array([i for i, k in enumerate(kinds) if k in ("path", "corner")], int)
    if idx.size == 0:
        text = "no path motions found (no ;FOLD EDGE sections): nothing to check"
        return [
            Check("path position", False, text, None, "mm"),
            Check("tool axis", False, "no path motions found", None, "deg"),
        ], Check("path coverage", False, "no path motions found", None, "mm")
    edge_sets = [motions[i].edges for i in idx]
    bad_edge = [i for i, es in zip(idx, edge_sets, strict=True)
                if any(not 0 <= e < n_edges for e in es)]  # fmt: skip
    # targets
    arcs = _corner_arcs(job)
    d_t, _, _ = _nearest_on_edges(T_tcp[idx, :3, 3], edge_sets, a, b)
    d_t = _with_arcs(d_t, T_tcp[idx, :3, 3], edge_sets, arcs)
    dist[idx] = d_t
    # the middle of every LIN between two cutting targets stays on the path too (no corner cut)
    seg = np.array(
        [i for i in range(1, len(motions)) if motions[i].command == "LIN"
         and kinds[i] in CUTTING and kinds[i - 1] in CUTTING],
        int,
    )  # fmt: skip
    if seg.size:
        sets = [
            tuple(set(motions[i].edges or every) | set(motions[i - 1].edges or every)) for i in seg
        ]
        mid = 0.5 * (T_tcp[seg, :3, 3] + T_tcp[seg - 1, :3, 3])
        d_m, _, _ = _nearest_on_edges(mid, sets, a, b)
        d_m = _with_arcs(d_m, mid, sets, arcs)
    else:
        d_m = np.zeros(0)
    # tool axis of path and corner targets
    ang = np.full(idx.size, np.inf)
    z = T_tcp[idx, :3, 2]
    for e in range(n_edges):
        sel = np.array([e in es for es in edge_sets], bool)
        if not np.any(sel):
            continue
        z_p = z[sel] @ R[e]  # tool axis in the edge's product frame
        if fixed_axis:
            ae = angle_between(z_p, v0[None])
        else:  # δα turns about the product z: only the polar angle is fixed
            ez = np.array([0.0, 0.0, 1.0])
            ae = np.abs(angle_between(z_p, ez[None]) - angle_between(v0, ez))
        ang[sel] = np.minimum(ang[sel], ae)
    ang_deg = np.degrees(ang)

    worst_t = float(d_t.max())
    worst_m = float(d_m.max()) if d_m.size else 0.0
    i_t = idx[int(np.argmax(d_t))]
    text = (
        f"max {_fmt(worst_t, '.4f')} mm at the targets ({_where(motions[i_t])}), "
        f"{_fmt(worst_m, '.4f')} mm between them; limit {tol_mm:g} mm, {idx.size} points"
    )
    if d_m.size and worst_m > tol_mm:
        text += f"; LIN to {_where(motions[seg[int(np.argmax(d_m))]])} leaves the path"
    if bad_edge:
        text += f"; {len(bad_edge)} motions name edges the job does not have"
    pos = Check(
        "path position",
        worst_t <= tol_mm and worst_m <= tol_mm and not bad_edge,
        text,
        max(worst_t, worst_m),
        "mm",
    )
    i_a = idx[int(np.argmax(ang_deg))]
    axis = Check(
        "tool axis",
        bool(ang_deg.max() <= tol_deg) and not bad_edge,
        f"max {_fmt(ang_deg.max(), '.5f')} deg from the edge's tool axis (limit {tol_deg:g} deg) "
        f"at {_where(motions[i_a])}",
        float(ang_deg.max()),
        "deg",
    )
    # coverage: every cutting target counts for each edge it lies on (a junction point ends one
    # edge and starts the next; the plunge target starts the first)
    cov_idx = np.array([i for i, k in enumerate(kinds) if k in CUTTING], int)
    cov_sets = [every] * cov_idx.size
    _, dist_e, along = _nearest_on_edges(T_tcp[cov_idx, :3, 3], cov_sets, a, b)
    gaps = np.empty(n_edges)
    for e in range(n_edges):
        on = dist_e[e] <= tol_mm
        if not np.any(on):
            gaps[e] = lengths[e]
        else:
            gaps[e] = max(float(along[e, on].min()), float(lengths[e] - along[e, on].max()))
    worst = int(np.argmax(gaps))
    ids = tuple(getattr(job.product, "edge_ids", ()) or ())
    label = f"edge {worst + 1}" + (f" ({ids[worst]})" if worst < len(ids) else "")
    ok = bool(gaps.max() <= tol_mm)
    cov = Check(
        "path coverage",
        ok,
        f"every edge milled from start to end (worst gap {gaps.max():.4f} mm, {label})"
        if ok
        else f"{label} not milled end to end: {gaps.max():.4f} mm missing",
        float(gaps.max()),
        "mm",
    )
    return [pos, axis], cov


def _speed_check(motions, T_tcp, q, solved, qdot_max) -> Check:
    n = len(motions)
    lin = np.array([i for i in range(1, n) if motions[i].command == "LIN"], int)
    if lin.size == 0:
        return Check("joint speed", True, "no LIN motions", 0.0, "%")
    no_vel = [i for i in lin if motions[i].vel_cp is None]
    unsolved = [i for i in lin if not (solved[i] and solved[i - 1])]
    lin = np.array([i for i in lin if i not in set(no_vel) | set(unsolved)], int)
    worst_ratio, where = 0.0, ""
    if lin.size:
        v = np.array([motions[i].vel_cp for i in lin]) * 1000.0  # mm/s
        o1 = np.array([motions[i].vel_ori1 or np.inf for i in lin])
        o2 = np.array([motions[i].vel_ori2 or np.inf for i in lin])
        speed = lin_joint_speeds(T_tcp[lin - 1], T_tcp[lin], q[lin] - q[lin - 1], v, o1, o2)
        ratio = speed / qdot_max
        flat = int(np.argmax(ratio))
        i_w, j_w = divmod(flat, 6)
        worst_ratio = float(ratio[i_w, j_w])
        m = motions[lin[i_w]]
        where = (
            f"A{j_w + 1} {np.degrees(speed[i_w, j_w]):.2f} of {np.degrees(qdot_max[j_w]):.0f} "
            f"deg/s at {_where(m)}"
        )
    problems = []
    if no_vel:
        problems.append(f"{len(no_vel)} LIN motions without $VEL.CP")
    if unsolved:
        problems.append(f"{len(unsolved)} LIN motions between unsolved targets")
    ok = worst_ratio <= 1.0 + 1e-9 and not problems
    text = f"worst {100 * worst_ratio:.1f} % of the axis maximum" + (f" ({where})" if where else "")
    if problems:
        text += "; " + "; ".join(problems)
    return Check("joint speed", ok, text, 100 * worst_ratio, "%")


def _spindle_check(motions, output: int, dwell_s: float) -> Check:
    cutting = [m for m in motions if m.kind in CUTTING]
    if not cutting:
        return Check("spindle", False, "no cutting motions found", None, "s")
    off = [m for m in cutting if m.output_on(output) is None]
    waited = min((m.output_on(output) or 0.0) for m in cutting if m.output_on(output) is not None) \
        if len(off) < len(cutting) else 0.0  # fmt: skip
    ok = not off and waited >= dwell_s - 1e-9
    if off:
        text = f"$OUT[{output}] off for {len(off)} cutting motions; first {_where(off[0])}"
    else:
        text = (
            f"$OUT[{output}] on for every cutting motion, {waited:.3f} s dwell before cutting "
            f"(cell: {dwell_s:.3f} s)"
        )
    return Check("spindle", ok, text, waited, "s")
